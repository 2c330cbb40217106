"""``python -m load`` (``make load``): run the load test and the floods, print their tables,
and write their sections of BENCHMARKS.md in place (``make bench`` writes the load test's
section with the others)."""

import os
import re
from collections.abc import Callable
from datetime import UTC, datetime

from harness.report import OUTPUT, Row, markdown_table
from load import floods, run

SECTIONS = ((run.TITLE, run.rows), (floods.TITLE, floods.rows))
"""Each section's title and the function that measures its rows (its docstring, the method)."""


def main() -> None:
    """Measure, print, and replace (or append) each section of :data:`SECTIONS`."""
    missed = []
    for title, rows in SECTIONS:
        missed += write_section(title, rows)
    verdict = f"goals missed: {missed}" if missed else "every goal met"
    print(f"wrote the sections of {OUTPUT}; {verdict}")


def write_section(title: str, rows: Callable[[], list[Row]]) -> list[str]:
    """Measure one section, print it, write it into BENCHMARKS.md; the goals it missed."""
    table = rows()
    print(f"## {title}\n\n{markdown_table(table)}\n", flush=True)
    now = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    load_average = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    method = " ".join((rows.__doc__ or "").split())
    section = "\n\n".join([
        f"## {title}",
        f"{method} This section alone was refreshed by `make load` on {now} (load average "
        f"at its end: {load_average}).",
        markdown_table(table),
    ])  # fmt: skip
    OUTPUT.write_text(replace_section(OUTPUT.read_text() if OUTPUT.exists() else "", section))
    return [row.measurement for row in table if row.passed is False]


def replace_section(document: str, section: str) -> str:
    """``document`` with the section of the same ``## `` title replaced, or ``section`` appended."""
    title = section.split("\n", 1)[0]
    pattern = re.compile(rf"^{re.escape(title)}\n.*?(?=^## |\Z)", re.MULTILINE | re.DOTALL)
    if pattern.search(document):
        return pattern.sub(lambda _: section + "\n\n", document, count=1).rstrip("\n") + "\n"
    return document.rstrip("\n") + "\n\n" + section + "\n"


if __name__ == "__main__":
    main()
