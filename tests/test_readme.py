"""The README's "Use it from Python" example runs and prints what the README shows."""

import contextlib
import io
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


def blocks(section: str) -> tuple[str, str]:
    """The Python block of a README ``section`` and the text block after it."""
    text = README.read_text().split(f"## {section}\n", 1)[1].split("\n## ", 1)[0]
    code = re.search(r"```python\n(.*?)```", text, re.S)
    shown = re.search(r"```text\n(.*?)```", text, re.S)
    assert code and shown, f"README section {section!r} lacks its python or text block"
    return code.group(1), shown.group(1)


@pytest.mark.slow
def test_the_python_example_prints_what_the_readme_shows():
    pytest.importorskip("jsbsim")
    code, shown = blocks("Use it from Python")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, str(README), "exec"), {})  # noqa: S102 (the README's own code)
    assert printed.getvalue() == shown
