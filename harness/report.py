"""The rows a benchmark section returns, and their rendering as text and Markdown."""

import os
import platform
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

OUTPUT = Path(__file__).resolve().parent.parent / "BENCHMARKS.md"
"""The benchmarks' document: written by ``make bench``, its load sections by ``python -m load``."""


@dataclass(frozen=True)
class Row:
    """One measured figure.

    Attributes
    ----------
    measurement : what was measured, in words
    value : the figure, in ``unit``
    unit : its unit (``"ms"``, ``"x"`` for a ratio, ``"req/s"``)
    goal : the goal as text (``">= 20 x"``), empty when the row is for context
    passed : whether the figure meets the goal; None without a goal
    """

    measurement: str
    value: float
    unit: str
    goal: str = ""
    passed: bool | None = None

    @property
    def result(self) -> str:
        """``"pass"``, ``"FAIL"`` or empty."""
        return {True: "pass", False: "FAIL", None: ""}[self.passed]


Section = tuple[str, Callable[[], list[Row]]]
"""A section: its title and the function that measures its rows (its docstring explains how)."""


def markdown_table(rows: Sequence[Row]) -> str:
    """The rows as a Markdown table: measurement, value, goal, result."""
    lines = ["| Measurement | Value | Goal | Result |", "|---|---:|---|---|"]
    lines += [
        f"| {r.measurement} | {f'{r.value:.4g} {r.unit}'.strip()} | {r.goal} | {r.result} |"
        for r in rows
    ]
    return "\n".join(lines)


def machine() -> str:
    """One line on the machine and the library versions the figures depend on."""
    versions = ", ".join(
        f"{name} {metadata.version(name)}" for name in ("numpy", "scipy", "control", "fastapi")
    )
    return (
        f"{platform.machine()} {_cpu_model()}, {len(os.sched_getaffinity(0))} CPUs (nproc), "
        f"{platform.system()} {platform.release()}; Python {platform.python_version()}, "
        f"{versions}"
    )


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            names = [line.split(":", 1)[1].strip() for line in cpuinfo if "model name" in line]
    except OSError:
        names = []
    return names[0] if names else platform.processor()


def document(sections: Sequence[tuple[str, str, list[Row]]]) -> str:
    """BENCHMARKS.md: date, machine, then per section its title, method and table."""
    now = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    parts = [
        "# Benchmarks",
        f"Written by `make bench` (`python -m bench`) on {now}; every figure from that one run.",
        f"Machine: {machine()}.",
        "Load average (1, 5, 15 min) at the end of the run: "
        + ", ".join(f"{x:.2f}" for x in os.getloadavg())
        + " (other processes inflate both the timings and their baselines).",
    ]
    for title, method, rows in sections:
        parts += [f"## {title}", method, markdown_table(rows)]
    return "\n\n".join(parts) + "\n"
