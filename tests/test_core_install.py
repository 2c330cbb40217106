"""The core installs and runs on numpy and scipy alone: ``pip install .`` into a fresh virtual
environment, then the Navion's response, modes and an estimate from ``app.physics`` and
``app.identification``, with none of the web stack installed."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

USE = """
import importlib.util, sys
import numpy as np
from app.physics import NAVION, LateralModel, modes
from app.identification import chirp, estimate_frequency_response, noisy_time_histories
web = [m for m in ("fastapi", "pydantic", "sqlalchemy", "uvicorn", "threadpoolctl")
       if importlib.util.find_spec(m) is not None]
assert not web, f"installed with the core: {web}"
model = LateralModel(NAVION)
assert model.frequency_response(np.array([1.0])).shape == (5, 2, 1)
dutch_roll = next(m for m in modes(model) if m.name == "dutch_roll")
aileron = chirp(0.02, (0.3, 12.0), duration=60.0, sample_rate=50.0)
records = noisy_time_histories(model, aileron, 50.0, {"p": 1e-3}, seed=0, channels=("p",))
measurement = estimate_frequency_response(records)
print(f"{dutch_roll.natural_frequency_rad_s:.2f} {sorted(measurement.channels)}")
"""


@pytest.mark.slow
def test_pip_install_gives_the_core_without_the_web_stack(tmp_path):
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    shutil.copytree(ROOT / "app", source / "app", ignore=shutil.ignore_patterns("__pycache__"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    install = [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    subprocess.run([*install, str(source)], check=True, timeout=900)
    alone = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # the installed app
    ran = subprocess.run([str(python), "-c", USE], cwd=tmp_path, env=alone,
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.split() == ["4.89", "['p']"]
