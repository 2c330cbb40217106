"""Without the optional extra ``jsbsim``, the importer raises its own error and nothing else."""

import sys

import pytest

from app.importers import JSBSimImportError, JSBSimNotInstalledError, import_jsbsim_aircraft


def test_import_without_jsbsim_raises_not_installed(monkeypatch):
    monkeypatch.setitem(sys.modules, "jsbsim", None)  # makes `import jsbsim` fail
    with pytest.raises(JSBSimNotInstalledError, match=r"pip install '\.\[jsbsim\]'") as caught:
        import_jsbsim_aircraft("T37", airspeed_fps=400.0, altitude_ft=10000.0)
    assert isinstance(caught.value, JSBSimImportError) and isinstance(caught.value, ImportError)
    assert isinstance(caught.value.__cause__, ImportError)


def test_an_isolated_import_that_runs_past_its_limit_is_stopped():
    pytest.importorskip("jsbsim")
    from app.importers.isolated import import_jsbsim_isolated
    from app.importers.jsbsim import JSBSimTrimError

    with pytest.raises(JSBSimTrimError, match="did not finish"):
        import_jsbsim_isolated("T37", airspeed_fps=400.0, altitude_ft=10000.0, time_limit_s=1e-3)


def test_an_isolated_import_answers_what_the_import_in_process_answers():
    pytest.importorskip("jsbsim")
    from app.importers.isolated import import_jsbsim_isolated

    isolated = import_jsbsim_isolated("T37", airspeed_fps=400.0, altitude_ft=10000.0)

    assert isolated == import_jsbsim_aircraft("T37", airspeed_fps=400.0, altitude_ft=10000.0)
