"""No timing tells another key's study from a missing id (README, "Access control"), through a
real server: the answers are the same 404, and so is their duration, statistically.

:func:`load.oracle.owner_timings` sends the two kinds in interleaved pairs. The test asserts
that a bootstrap 99 % confidence interval of the median of the paired differences lies within
:data:`TOLERANCE_MS`, in one of :data:`ATTEMPTS` measurements (a loaded machine can widen one
interval; a real difference fails them all). Before the owner was a condition of the query,
another key's study of 20,000 points answered about 11 to 40 ms slower, far outside it.
"""

from harness.server import loopback_server
from harness.timing import median_difference_interval
from load.oracle import KEYS, owner_timings

POINTS = 20_000
PAIRS = 300
ATTEMPTS = 3
TOLERANCE_MS = 0.5
"""Half-width that the difference's interval must stay within, ms: above the noise of a loopback
request on a loaded two-core machine, far below what loading the study would cost."""


def test_another_keys_study_costs_what_a_missing_id_costs(tmp_path):
    environment = {"API_KEYS": KEYS, "ACCESS_LOG": "false"}
    attempts = []
    with loopback_server(environment=environment, log=tmp_path / "server.log") as server:
        for _ in range(ATTEMPTS):  # the machine's noise can widen one interval, not all
            others, missing = owner_timings(server.url, points=POINTS, pairs=PAIRS)
            difference, low, high = median_difference_interval(others, missing)
            print(
                f"median difference {difference:+.3f} ms, 99 % interval [{low:+.3f}, {high:+.3f}]"
            )
            attempts.append((difference, low, high))
            if low > -TOLERANCE_MS and high < TOLERANCE_MS:
                return
    raise AssertionError(f"no attempt within +-{TOLERANCE_MS} ms: {attempts}")
