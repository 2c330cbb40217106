"""The exported OpenAPI document is the contract: it must match the app and be documented."""

import json
from pathlib import Path

from app.main import app
from app.openapi_export import render

EXPORTED = Path(__file__).resolve().parents[1] / "openapi" / "openapi.json"
FASTAPI_SCHEMAS = ("HTTPValidationError", "ValidationError")
"""Schemas FastAPI itself adds (the 422 body); not ours to document."""


def test_exported_openapi_is_current():
    assert EXPORTED.read_text(encoding="utf-8") == render(), (
        "openapi/openapi.json is stale: run `make openapi` and commit it"
    )


def test_every_operation_has_a_summary_and_a_description():
    undocumented = [
        f"{method.upper()} {path}"
        for path, operations in app.openapi()["paths"].items()
        for method, operation in operations.items()
        if not operation.get("summary") or not operation.get("description")
    ]
    assert undocumented == []


def test_every_field_of_every_schema_has_a_description():
    schemas = json.loads(render())["components"]["schemas"]
    undocumented = [
        f"{name}.{field}"
        for name, schema in schemas.items()
        if name not in FASTAPI_SCHEMAS
        for field, spec in schema.get("properties", {}).items()
        if "description" not in spec
    ]
    assert undocumented == []


def test_every_schema_has_a_description_and_an_example():
    schemas = json.loads(render())["components"]["schemas"]
    lacking = [
        name
        for name, schema in schemas.items()
        if name not in FASTAPI_SCHEMAS
        and not ("description" in schema and ("examples" in schema or "example" in schema))
    ]
    assert lacking == []
