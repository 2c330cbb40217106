"""Fuzzing every operation of openapi/openapi.json with schemathesis, against the app in process.

Run by ``make fuzz`` (not by ``make test``: the file name is outside pytest's ``test_*.py``
pattern). ``FUZZ_EXAMPLES`` bounds the generated cases per operation (default 25). Every
answer must be a non-5xx status that the operation documents, with a body and headers that
match its schema. With ``FUZZ_API_KEY`` set, the service requires that key and every case
sends it (the owner-scoped paths of the studies).
"""

import os
import tempfile
from pathlib import Path

import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

SCRATCH = tempfile.TemporaryDirectory(prefix="fuzz-")
os.environ["DATABASE_URL"] = f"sqlite:///{SCRATCH.name}/studies.db"  # before the app reads it
KEY = os.environ.get("FUZZ_API_KEY")
if KEY:
    os.environ["API_KEYS"] = KEY

from app.main import app  # noqa: E402

SPEC = Path(__file__).resolve().parents[2] / "openapi" / "openapi.json"
EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "25"))
CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
]

schema = schemathesis.openapi.from_path(SPEC)
schema.app = app


@schema.parametrize()
@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
def test_every_answer_is_documented_and_no_5xx(case):
    case.call_and_validate(checks=CHECKS, headers={"X-API-Key": KEY} if KEY else None)
