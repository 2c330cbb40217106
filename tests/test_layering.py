"""Imports go one way (api -> services -> schemas -> identification -> physics): each layer's
modules import only the layers below it."""

import ast
from pathlib import Path

import pytest

APP = Path(__file__).resolve().parent.parent / "app"


def imported(path: Path) -> set[str]:
    """The ``app.*`` modules that ``path`` imports."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return {n for n in names if n == "app" or n.startswith("app.")}


@pytest.mark.parametrize(
    ("layer", "allowed"),
    [
        ("physics", ("app.physics",)),
        ("importers", ("app.importers",)),
        ("identification", ("app.identification", "app.physics")),
        ("schemas", ("app.schemas", "app.identification", "app.physics", "app.config")),
    ],
)
def test_a_layer_imports_only_the_layers_below_it(layer, allowed):
    for path in sorted((APP / layer).rglob("*.py")):
        outside = {n for n in imported(path) if not n.startswith(allowed)}
        assert not outside, f"{path.relative_to(APP)} imports {sorted(outside)}"


def test_the_estimation_does_not_import_the_synthesiser():
    assert "app.identification.synthesize" not in imported(APP / "identification" / "spectra.py")
