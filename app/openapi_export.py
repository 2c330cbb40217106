"""Write the service's OpenAPI document: ``python -m app.openapi_export openapi/openapi.json``."""

import json
import sys
from pathlib import Path

from app.main import app


def render() -> str:
    """The app's OpenAPI document as stable, indented JSON text."""
    return json.dumps(app.openapi(), indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def main(argv: list[str]) -> None:
    """Write the document to the path given (default: openapi/openapi.json)."""
    path = Path(argv[0] if argv else "openapi/openapi.json")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render(), encoding="utf-8")
    print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv[1:])
