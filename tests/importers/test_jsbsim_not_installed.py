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
