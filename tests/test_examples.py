"""The library's examples run as written: every ``Examples`` section of the public entry points
(``from app.physics import ...``, ``from app.identification import ...``) is a doctest."""

import doctest
import importlib

import pytest

MODULES = [
    "app.physics",
    "app.physics.modes",
    "app.physics.simulation",
    "app.physics.state_space",
    "app.identification",
    "app.identification.spectra",
    "app.identification.compare",
    "app.identification.fit",
    "app.identification.diagnose",
    "app.identification.output_error",
    "app.identification.verification",
]


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_give_what_they_show(name):
    module = importlib.import_module(name)
    flags = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS
    result = doctest.testmod(module, optionflags=flags, verbose=False)
    assert result.attempted > 0, f"{name} has no example"
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed"
