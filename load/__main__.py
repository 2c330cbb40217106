"""``python -m load`` (``make load``): run the load test, print its table, and write its
section of BENCHMARKS.md in place (``make bench`` writes the same section with the others)."""

import os
import re
from datetime import UTC, datetime

from bench.__main__ import OUTPUT
from bench.report import markdown_table
from load.run import TITLE, rows


def main() -> None:
    """Measure, print, and replace (or append) the section titled :data:`load.run.TITLE`."""
    table = rows()
    print(f"## {TITLE}\n\n{markdown_table(table)}\n", flush=True)
    now = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    load_average = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    method = " ".join((rows.__doc__ or "").split())
    section = "\n\n".join([
        f"## {TITLE}",
        f"{method} This section alone was refreshed by `make load` on {now} (load average "
        f"at its end: {load_average}).",
        markdown_table(table),
    ])  # fmt: skip
    OUTPUT.write_text(replace_section(OUTPUT.read_text() if OUTPUT.exists() else "", section))
    missed = [row.measurement for row in table if row.passed is False]
    verdict = f"goals missed: {missed}" if missed else "every goal met"
    print(f"wrote its section of {OUTPUT}; {verdict}")


def replace_section(document: str, section: str) -> str:
    """``document`` with the section of the same ``## `` title replaced, or ``section`` appended."""
    title = section.split("\n", 1)[0]
    pattern = re.compile(rf"^{re.escape(title)}\n.*?(?=^## |\Z)", re.MULTILINE | re.DOTALL)
    if pattern.search(document):
        return pattern.sub(lambda _: section + "\n\n", document, count=1).rstrip("\n") + "\n"
    return document.rstrip("\n") + "\n\n" + section + "\n"


if __name__ == "__main__":
    main()
