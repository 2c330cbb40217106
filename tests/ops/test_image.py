"""The image's files, without building it (``make image`` builds and checks it, as root, in
about 3 minutes from scratch): the public Dockerfile keeps its public default base, both bases
get the same venv, and the offline scripts parse."""

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCKERFILE = (ROOT / "Dockerfile").read_text()


def test_the_public_default_base_is_python_slim_and_every_stage_uses_the_argument():
    before_first_from = DOCKERFILE.split("\nFROM ", 1)[0]
    assert "ARG BASE_IMAGE=python:3.11-slim" in before_first_from
    stages = re.findall(r"^FROM (\S+)", DOCKERFILE, flags=re.MULTILINE)
    assert stages and all(stage == "${BASE_IMAGE}" for stage in stages)


def test_both_bases_run_the_service_from_one_venv_on_path():
    assert "python3 -m venv /opt/venv" in DOCKERFILE
    assert re.search(r"PATH=/opt/venv/bin:", DOCKERFILE)
    # The offline build installs from the wheelhouse only, the public one from the source.
    assert '--no-index --find-links /wheelhouse "lateral-dynamics[service,jsbsim]"' in DOCKERFILE
    assert 'pip install ".[service,jsbsim]"' in DOCKERFILE


def test_the_data_volume_and_the_service_user_are_kept():
    assert "VOLUME /srv/data" in DOCKERFILE
    assert "--uid 1000 service" in DOCKERFILE
    assert "USER service" in DOCKERFILE


def test_the_offline_scripts_parse_and_stop_at_the_first_error():
    for name in ("build.sh", "check.sh"):
        script = ROOT / "ops" / "image" / name
        subprocess.run(["bash", "-n", str(script)], check=True)
        assert "set -euo pipefail" in script.read_text()


def test_the_wheelhouse_folder_exists_for_the_dockerfiles_copy():
    assert (ROOT / "ops" / "image" / "wheelhouse" / ".gitignore").is_file()
    assert "COPY ops/image/wheelhouse/ /wheelhouse/" in DOCKERFILE
