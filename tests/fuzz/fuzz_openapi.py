"""Fuzzing every operation of openapi/openapi.json with schemathesis, against the app in process.

Run by ``make fuzz`` with :mod:`tests.fuzz.fuzz_hostile` (not by ``make test``: the file names
are outside pytest's ``test_*.py`` pattern). Every answer must be a non-5xx status that the
operation documents, with a body and headers that match its schema (and ``/readyz`` may be a
503 while its workers start).

The environment chooses the run (:mod:`tests.fuzz.target`): ``FUZZ_EXAMPLES`` bounds the
generated cases per operation (default 25); with ``FUZZ_API_KEY`` set, the service requires
that key and every case sends it (the owner-scoped paths of the studies). With
``FUZZ_STORE=down`` (PostgreSQL stopped) or ``FUZZ_STORE=hung`` (a proxy that accepts and never
answers), only the ``/v1/studies`` operations are fuzzed, and the one 5xx allowed is the 503
of the store, with ``Retry-After``; each case may wait for the connect timeout (2 s), so keep
``FUZZ_EXAMPLES`` small there.
"""

from hypothesis import HealthCheck, Phase, settings
from schemathesis import Case, Response
from schemathesis.checks import CheckContext, not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from tests.fuzz.target import EXAMPLES, HEADERS, OUTAGE, schema

DOCUMENTED = [
    status_code_conformance,
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
]


def only_a_store_503(ctx: CheckContext, response: Response, case: Case) -> None:
    """In a store outage, no 5xx besides a 503 with ``Retry-After``."""
    if response.status_code >= 500:
        assert response.status_code == 503, f"{response.status_code} in a store outage"
        assert "retry-after" in response.headers, "a 503 without Retry-After"


def no_5xx_but_a_starting_replica(ctx: CheckContext, response: Response, case: Case) -> None:
    """No 5xx, but the documented 503 of ``/readyz`` while the worker processes start: each
    case runs the app's lifespan afresh (schemathesis' ASGI client), which starts them, and a
    replica is not ready until they are (its body's ``checks`` say so)."""
    if case.path == "/readyz" and response.status_code == 503:
        workers = response.json()["checks"].get("workers", "")
        assert workers.startswith("starting: "), response.text
        return
    not_a_server_error(ctx, response, case)


CHECKS = [only_a_store_503 if OUTAGE else no_5xx_but_a_starting_replica, *DOCUMENTED]
PHASES = (Phase.generate,) if OUTAGE else tuple(Phase)
"""In an outage, only the ``FUZZ_EXAMPLES`` generated cases: not the documented examples nor the
coverage cases (hundreds), since each case may wait for the connect timeout."""


@schema.parametrize()
@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=list(HealthCheck),
    phases=PHASES,
)
def test_every_answer_is_documented_and_no_5xx(case):
    case.call_and_validate(checks=CHECKS, headers=HEADERS or None)
