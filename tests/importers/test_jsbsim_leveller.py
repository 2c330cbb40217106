"""Issue 22's acceptance on JSBSim: a rudder sweep flown with a wings-leveller on the aileron,
fitted alone by the time-domain output error (``POST /v1/fit/time-domain``'s
:func:`~app.identification.output_error.fit_output_error`).

The flight, the noise, the 20 % perturbed start and the reference (JSBSim's linearisation in
the model's derivatives) are :mod:`tests.importers.jsbsim_leveller_flights`'s, which prints
every figure: ``python -m reports.jsbsim_leveller``.

- **Without the drag due to sideslip** (a private copy of the ``t6texan2``, its
  ``qbar S 0.23 |beta|`` drag set to 0, nothing lateral changed): the record alone determines
  all 15 default free derivatives and each is within 2 stated sigma (measured: max |z| 1.31,
  standardised RMS 1.0). This is the estimator's acceptance: the flight's physics are those of
  the lateral model, and the fit finds them from a closed-loop record.
- **The stock aircraft** (a strict xfail): its sideslip drag bleeds airspeed while the sweep
  crosses the Dutch roll (by 0.1-0.2 % of 300 ft/s, then a phugoid), and the Dutch roll's
  frequency, proportional to the airspeed, drops with it. At a resonance of damping ratio ~0.1
  that is a 2 % miss in ``p`` (the linearisation against the 0.2 deg flight; 0.14 % without
  the drag), which the fit takes into the roll derivatives (9 of 15 within 2 sigma, max |z|
  10.5). A constant-speed lateral model cannot represent it, and the two halves of the record
  share it, so no stated sigma covers it: see ``docs/estimation.md``.
"""

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from tests.importers.jsbsim_leveller_flights import run, without_sideslip_drag  # noqa: E402

pytestmark = pytest.mark.slow

AMPLITUDE_DEG = 0.2  # the rudder sweep's, the flight helpers' default
COVERAGE = 1.5  # the bound on a standardised RMS


def _standardised(aircraft: str | None) -> tuple[np.ndarray, dict]:
    out = run(AMPLITUDE_DEG, aircraft=aircraft)
    assert out["result"].fit.status == "converged"
    z = np.array([row[-1] for row in out["rows"]], dtype=float)  # None -> nan: not determined
    return z, out


def test_the_leveller_record_alone_gives_every_derivative_within_2_sigma():
    z, out = _standardised(without_sideslip_drag())
    assert np.all(np.isfinite(z)), [row[0] for row in out["rows"] if row[-1] is None]
    assert np.all(np.abs(z) < 2.0), dict(zip([row[0] for row in out["rows"]], z, strict=True))
    assert np.sqrt(np.mean(z**2)) <= COVERAGE


@pytest.mark.xfail(
    strict=True,
    reason="the stock t6texan2's drag due to sideslip slows it through the Dutch roll; the "
    "constant-speed lateral model takes the frequency drop into the roll derivatives",
)
def test_the_stock_aircraft_leveller_record_gives_every_derivative_within_2_sigma():
    z, _ = _standardised(None)
    assert np.all(np.isfinite(z)) and np.all(np.abs(z) < 2.0)
