"""Imports go one way, api -> services -> schemas -> identification -> physics (docs/
architecture.md): each layer's modules import only the layers below it, and no module reaches
itself through its imports (a circle), not even through an import inside a function."""

import ast
import graphlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
APP = ROOT / "app"

LAYERS = {
    "physics": ("app.physics",),
    "importers": ("app.importers",),
    "identification": ("app.identification", "app.physics"),
    "store": ("app.store", "app.config"),
    "schemas": ("app.schemas", "app.identification", "app.physics", "app.config"),
    "services": (
        "app.services",
        "app.schemas",
        "app.identification",
        "app.physics",
        "app.importers",
        "app.store",
        "app.config",
    ),  # fmt: skip
    # the api maps the lower layers' exceptions to statuses: their error types, nothing else
    "api": (
        "app.api",
        "app.services",
        "app.schemas",
        "app.store",
        "app.config",
        "app.physics.errors",
        "=app.importers",
    ),  # fmt: skip
}
"""Layer (a package of ``app``) -> the modules it may import, with what they hold; ``=``: that
module alone (the api imports the importer's exception types from ``app.importers``)."""


def allowed_by(name: str, entries: tuple[str, ...]) -> bool:
    """Whether module ``name`` is one the layer's ``entries`` allow."""
    return name == "app" or any(
        name == e.lstrip("=") or (not e.startswith("=") and name.startswith(e + "."))
        for e in entries
    )


def imported(path: Path) -> set[str]:
    """The modules that ``path`` imports anywhere in it, as written (``from a.b import c``:
    ``a.b.c``, which is a module or a name in ``a.b``)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return names


def modules(*packages: str) -> dict[str, Path]:
    """Module name -> file, of every module of ``packages`` (folders of the repository)."""
    found = {}
    for package in packages:
        for path in sorted((ROOT / package).rglob("*.py")):
            name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            found[name.removesuffix(".__init__")] = path
    return found


def module_of(name: str, known: dict[str, Path]) -> str | None:
    """The module ``name`` refers to (itself, or the module that holds the name), or None
    outside ``known``."""
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def graph(*packages: str) -> dict[str, set[str]]:
    """Module -> the modules of ``packages`` it imports."""
    known = modules(*packages)
    edges = {}
    for name, path in known.items():
        targets = {module_of(n, known) for n in imported(path)}
        edges[name] = {t for t in targets if t is not None and t != name}
    return edges


@pytest.mark.parametrize(("layer", "allowed"), LAYERS.items())
def test_a_layer_imports_only_the_layers_below_it(layer, allowed):
    known = modules("app")
    for path in sorted((APP / layer).rglob("*.py")):
        inside = {module_of(n, known) for n in imported(path)} - {None}
        outside = sorted(n for n in inside if not allowed_by(n, allowed))
        assert not outside, f"{path.relative_to(APP)} imports {outside}; allowed: {allowed}"


@pytest.mark.parametrize(
    "packages", [("app",), ("bench", "load", "harness"), ("tests", "reports", "bench", "harness")]
)
def test_no_module_imports_itself_through_others(packages):
    try:
        graphlib.TopologicalSorter(graph(*packages)).prepare()
    except graphlib.CycleError as err:
        pytest.fail(f"an import circle: {' -> '.join(err.args[1])}")


def test_the_benchmarks_and_the_load_tests_share_a_harness_that_imports_neither():
    edges = graph("bench", "load", "harness")
    assert not any(t.startswith(("bench", "load")) for n in edges if n.startswith("harness")
                   for t in edges[n])  # fmt: skip
    assert not any(t.startswith("bench") for n in edges if n.startswith("load") for t in edges[n])


def test_no_test_imports_a_report():
    edges = graph("tests", "reports")
    assert not any(
        t.startswith("reports") for n in edges if n.startswith("tests") for t in edges[n]
    )


def test_the_detector_sees_a_circle_through_an_import_inside_a_function(tmp_path):
    (tmp_path / "first.py").write_text("import second\n")
    (tmp_path / "second.py").write_text("def late():\n    from first import x\n")
    names = {p.stem: p for p in tmp_path.glob("*.py")}
    edges = {n: {module_of(m, names) for m in imported(p)} - {None} for n, p in names.items()}
    with pytest.raises(graphlib.CycleError):
        graphlib.TopologicalSorter(edges).prepare()


def test_the_estimation_does_not_import_the_synthesiser():
    edges = graph("app")
    assert "app.identification.synthesize" not in edges["app.identification.spectra"]
