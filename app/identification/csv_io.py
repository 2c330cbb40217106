"""Measurements uploaded as CSV text, read into the shape of the JSON measurement.

Two kinds, told apart by the header (line 1):

- a frequency response, its frequency in a column ``omega_rad_s`` (rad/s) or ``freq_hz`` (or
  ``frequency_hz``; Hz, read as ``omega = 2 pi f``), in one of three layouts:

  - long, one row per channel and frequency:
    ``omega_rad_s,channel,mag_db,phase_deg[,coherence]``, a channel name such as ``beta``
    (its aileron response), ``r/delta_r`` or the short ``r/dr``;
  - long with the pair in two columns: ``omega_rad_s,input,output,mag_db,phase_deg
    [,coherence]``, the input ``delta_a``, ``delta_r`` or the short ``da``, ``dr``, the
    output one of ``beta,p,r,phi,ay``;
  - wide, one row per frequency: ``omega_rad_s`` and per channel the columns
    ``<channel>_mag_db``, ``<channel>_phase_deg`` and optionally ``<channel>_coherence``,
    e.g. ``p/da_mag_db,p/da_phase_deg,p/da_coherence,r/dr_mag_db,r/dr_phase_deg``;

  dB, deg (wrapped or unwrapped: the phase is read into a complex response, any 360-degree
  branch gives the same measurement), coherence in [0, 1], an empty or ``nan`` coherence cell
  being unknown (taken as 1, as a channel without coherence); in the long layouts every
  channel lists the same frequencies in the same order;
- a time history, one row per sample: ``t``, ``delta_a`` and/or ``delta_r``, and any of
  ``beta,p,r,phi,ay`` (s, rad, rad/s, ft/s^2 or m/s^2); one file per record (manoeuvre). An
  empty or ``nan`` cell is a missing sample: the estimation refuses the gap by its sample
  index and time.

Lines end in LF, CRLF or a bare CR. A number is written in ASCII as a data system writes it
(digits, sign, decimal point, exponent; ``nan``, ``inf``), a header has at most
:data:`MAX_COLUMNS` columns and a cell at most :data:`MAX_CELL_CHARS` characters.

Layout errors (a missing or unknown column, a non-numeric cell, a ragged row) raise
:class:`CsvFormatError` naming the file and the line; the values themselves are checked where
the JSON measurement is.
"""

import csv
import io
import math
import re
import warnings
from collections import Counter
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from app.identification.errors import CsvFormatError
from app.physics.channels import INPUTS, OUTPUTS, channel_name, pair_name

FREQUENCY_COLUMNS = {"omega_rad_s": 1.0, "freq_hz": 2.0 * math.pi, "frequency_hz": 2.0 * math.pi}
"""A frequency column's name -> rad/s per unit of it."""
QUANTITIES = {"mag_db": "magnitude_db", "phase_deg": "phase_deg", "coherence": "coherence"}
"""A frequency response's columns (long) or column suffixes (wide) -> the JSON names."""
REQUIRED_QUANTITIES = ("mag_db", "phase_deg")
TIME_COLUMNS = ("t",)
FREQUENCY_LAYOUTS = (
    "omega_rad_s (or freq_hz) then channel,mag_db,phase_deg[,coherence] (long), "
    "input,output,mag_db,phase_deg[,coherence] (long, the pair in two columns), or per "
    "channel <channel>_mag_db,<channel>_phase_deg[,<channel>_coherence] (wide, e.g. "
    "p/da_mag_db)"
)
LAYOUTS = (
    f"a frequency response ({FREQUENCY_LAYOUTS}) or a time history (t, any of "
    f"{','.join(INPUTS)} and any of {','.join(OUTPUTS)})"
)

MAX_COLUMNS = 2 * (1 + len(OUTPUTS) * len(INPUTS) * len(QUANTITIES))
"""Most columns a header may have, 62: twice the widest layout's (the wide frequency response,
its frequency and 3 columns for each of the 5 x 2 pairs), so that a file with a few columns too
many is still told which; a longer header is refused before any check of its columns."""
MAX_CELL_CHARS = csv.field_size_limit()
"""Most characters of a cell: the CSV reader's limit (its default, 131072), far above any
number or column name."""
NUMBER = re.compile(
    r"[+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:e[+-]?\d+)?|nan|inf|infinity)", re.ASCII | re.IGNORECASE
)
"""A number as a data system writes it: ASCII digits, a sign, a decimal point and an exponent,
or ``nan`` / ``inf`` (``float()`` would also take ``1_000`` and the digits of other scripts)."""

Row = tuple[int, list[str]]  # (line number, cells)


def read_measurement(files: Sequence[tuple[str, str]]) -> dict[str, Any]:
    """The JSON-shaped measurement of uploaded files ``(file name, text)``.

    Returns
    -------
    ``{"kind": "frequency_response", "omega_rad_s": [...], "channels": {...}}`` from one file,
    or ``{"kind": "time_history", "records": [{"t": [...], "delta_a": [...], ...}, ...]}`` with
    one record per file

    Raises
    ------
    CsvFormatError
        naming the file and line; ``field`` is ``measurement.<file index>``
    """
    if not files:
        raise CsvFormatError("no measurement file was uploaded", field="measurement")
    tables = [_table(i, name, text) for i, (name, text) in enumerate(files)]
    kinds = {kind for kind, _ in tables}
    if kinds == {"time_history"}:
        return {"kind": "time_history", "records": [record for _, record in tables]}
    if len(tables) > 1:
        raise CsvFormatError(
            f"{len(tables)} files were uploaded: a frequency response is one file (several "
            "files are records of time histories)",
            field="measurement",
        )
    return {"kind": "frequency_response", **tables[0][1]}


def read_records(files: Sequence[tuple[str, str]], field: str) -> list[dict[str, list[float]]]:
    """The time-history records of uploaded files ``(file name, text)``, one per file, for a
    form field other than the measurement (``field``: a study's ``verification``).

    Raises
    ------
    CsvFormatError
        naming the file and line; ``field`` is ``<field>.<file index>``
    """
    tables = [_table(i, name, text, field) for i, (name, text) in enumerate(files)]
    for index, (kind, _) in enumerate(tables):
        if kind != "time_history":
            what = kind.replace("_", " ")
            message = f"file {index} ({files[index][0]}) is a {what}, not a record"
            raise CsvFormatError(message, field=f"{field}.{index}")
    return [record for _, record in tables]


def _table(
    index: int, name: str, text: str, form_field: str = "measurement"
) -> tuple[str, dict[str, Any]]:
    where = f"file {index} ({name})"
    field = f"{form_field}.{index}"
    rows = _rows(text.removeprefix("\ufeff"))
    try:
        header = next(rows, None)
        if header is None:
            raise CsvFormatError("it is empty")
        line, columns = header[0], _header(header)
        if any(c in FREQUENCY_COLUMNS for c in columns):
            return "frequency_response", _frequency_response(columns, rows)
        if "t" in columns:
            return "time_history", _time_history(columns, rows, text)
        raise CsvFormatError(f"line {line}: the header {columns} is not {LAYOUTS}")
    except CsvFormatError as err:
        raise CsvFormatError(f"{where}, {err}", field=field) from err


def _rows(text: str) -> Iterator[Row]:
    """``(line number, cells)`` of each non-blank row (lines ended by LF, CRLF or CR); raise
    at a cell over :data:`MAX_CELL_CHARS` characters, the one row the CSV reader refuses."""
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        for cells in reader:
            if any(cell.strip() for cell in cells):
                yield reader.line_num, cells
    except csv.Error:  # reading lines as they are (newline=""), the one error it raises
        raise CsvFormatError(
            f"line {reader.line_num}: a cell is longer than {MAX_CELL_CHARS} characters, the "
            "most a cell may have"
        ) from None


def _header(row: Row) -> list[str]:
    """The column names of the header row; raise past :data:`MAX_COLUMNS` columns."""
    line, cells = row
    if len(cells) > MAX_COLUMNS:
        raise CsvFormatError(
            f"line {line}: the header has {len(cells)} columns; at most {MAX_COLUMNS} (twice "
            f"the widest layout's, a wide frequency response of every pair); expected {LAYOUTS}"
        )
    return [c.strip() for c in cells]


def _repeated(columns: list[str]) -> list[str]:
    """The column names given more than once, sorted."""
    return sorted(c for c, count in Counter(columns).items() if count > 1)


def _check_header(
    columns: list[str], required: Sequence[str], optional: Sequence[str]
) -> dict[str, int]:
    """Column name -> position; raise on a missing, unknown or repeated column."""
    given, known = set(columns), {*required, *optional}
    repeated = _repeated(columns)
    missing = [c for c in required if c not in given]
    unknown = [c for c in columns if c not in known]
    expected = ",".join(required) + "".join(f"[,{c}]" for c in optional)
    for problem, names in (("repeated", repeated), ("missing", missing), ("unknown", unknown)):
        if names:
            raise CsvFormatError(
                f"line 1: {problem} column(s) {names}; expected the columns {expected}"
            )
    return {c: i for i, c in enumerate(columns)}


def _cells(row: Row, width: int) -> list[str]:
    line, cells = row
    if len(cells) != width:
        raise CsvFormatError(f"line {line}: {len(cells)} cells where the header has {width}")
    return [c.strip() for c in cells]


def _number(row: Row, column: str, cell: str, *, blank_is_gap: bool = False) -> float:
    if blank_is_gap and cell == "":
        return float("nan")
    if NUMBER.fullmatch(cell) is None:
        raise CsvFormatError(
            f"line {row[0]}, column {column!r}: {cell!r} is not a number (ASCII digits, sign, "
            "decimal point and exponent, or nan)"
        )
    return float(cell)


# -- frequency responses -------------------------------------------------------------------------
Columns = dict[str, int]
"""A channel's quantities (``mag_db``, ``phase_deg``, ``coherence``) -> their cell positions."""


def _frequency_response(columns: list[str], rows: Iterator[Row]) -> dict[str, Any]:
    frequency = _frequency_column(columns)
    if "channel" in columns:
        position = _check_header(
            columns, (frequency, "channel", *REQUIRED_QUANTITIES), ("coherence",)
        )

        def channels_of(line: int, cells: list[str]) -> list[tuple[str, Columns]]:
            return [(_channel(line, cells[position["channel"]]), position)]

    elif "input" in columns or "output" in columns:
        required = (frequency, "input", "output", *REQUIRED_QUANTITIES)
        position = _check_header(columns, required, ("coherence",))

        def channels_of(line: int, cells: list[str]) -> list[tuple[str, Columns]]:
            output, input_ = cells[position["output"]], cells[position["input"]]
            return [(_channel(line, f"{output}/{input_}"), position)]

    else:
        wide = list(_wide_header(columns, frequency).items())

        def channels_of(line: int, cells: list[str]) -> list[tuple[str, Columns]]:
            return wide

    data: dict[str, dict[str, list[float]]] = {}  # channel -> "line" (int), "frequency", ...
    for row in rows:
        cells = _cells(row, len(columns))
        frequency_value = _number(row, frequency, cells[columns.index(frequency)])
        for channel, where in channels_of(row[0], cells):
            values = data.setdefault(channel, {"line": [], "frequency": []})
            values["line"].append(row[0])
            values["frequency"].append(frequency_value)
            for quantity in QUANTITIES:
                if quantity in where:
                    column = columns[where[quantity]]
                    cell = cells[where[quantity]]
                    unknown = quantity == "coherence"  # an empty cell: not measured there
                    number = _number(row, column, cell, blank_is_gap=unknown)
                    values.setdefault(quantity, []).append(number)
    if not data:
        raise CsvFormatError("line 2: the file has a header but no data row")
    grid = _common_grid(data, frequency)
    scale = FREQUENCY_COLUMNS[frequency]
    return {
        "omega_rad_s": [scale * f for f in grid],
        "channels": {
            channel: {QUANTITIES[q]: v for q, v in values.items() if q in QUANTITIES}
            for channel, values in data.items()
        },
    }


def _frequency_column(columns: list[str]) -> str:
    given = [c for c in columns if c in FREQUENCY_COLUMNS]
    if len(given) > 1:
        raise CsvFormatError(
            f"line 1: {len(given)} frequency columns {given}; give one of {list(FREQUENCY_COLUMNS)}"
        )
    return given[0]


def _channel(line: int, name: str) -> str:
    try:
        return channel_name(name)
    except ValueError as err:
        raise CsvFormatError(f"line {line}: {err}") from None


def _wide_header(columns: list[str], frequency: str) -> dict[str, Columns]:
    """Channel -> its quantities' positions, from the columns ``<channel>_<quantity>``."""
    repeated = _repeated(columns)
    if repeated:
        raise CsvFormatError(f"line 1: repeated column(s) {repeated}")
    channels: dict[str, Columns] = {}
    spelled: dict[str, str] = {}  # pair -> the channel name its first column spells
    unknown = []
    for i, column in enumerate(columns):
        if column == frequency:
            continue
        name, quantity = _wide_column(column)
        try:
            pair = pair_name(name)
        except ValueError:
            unknown.append(column)
            continue
        if quantity not in QUANTITIES:
            unknown.append(column)
            continue
        if spelled.setdefault(pair, name) != name:
            raise CsvFormatError(
                f"line 1: {spelled[pair]!r} and {name!r} (column {column!r}) are the same pair "
                f"{pair!r}; give it once"
            )
        channels.setdefault(channel_name(name), {})[quantity] = i
    if unknown:
        raise CsvFormatError(
            f"line 1: unknown column(s) {unknown}; expected the columns {FREQUENCY_LAYOUTS}"
        )
    if not channels:
        raise CsvFormatError(f"line 1: no channel column; expected the columns {FREQUENCY_LAYOUTS}")
    missing = [
        f"{name}_{quantity}"
        for name, where in zip(spelled.values(), channels.values(), strict=True)
        for quantity in REQUIRED_QUANTITIES
        if quantity not in where
    ]
    if missing:
        raise CsvFormatError(
            f"line 1: missing column(s) {missing}; each channel needs <channel>_mag_db and "
            "<channel>_phase_deg"
        )
    return channels


def _wide_column(column: str) -> tuple[str, str]:
    """``"p/da_mag_db"`` -> ``("p/da", "mag_db")``; ``(column, "")`` when no quantity ends it."""
    for quantity in QUANTITIES:
        if column.endswith(f"_{quantity}"):
            return column.removesuffix(f"_{quantity}"), quantity
    return column, ""


def _common_grid(data: dict[str, dict[str, list[float]]], frequency: str) -> list[float]:
    """The frequencies every channel lists; raise at the first line where a channel departs."""
    (first, reference), *others = data.items()
    grid = reference["frequency"]
    for channel, values in others:
        for k, (line, value) in enumerate(zip(values["line"], values["frequency"], strict=True)):
            if k >= len(grid) or value != grid[k]:
                expected = f"{grid[k]}" if k < len(grid) else "no further row"
                raise CsvFormatError(
                    f"line {line}: channel {channel!r} row {k + 1} has {frequency} = {value} "
                    f"where channel {first!r} has {expected}; every channel must list the same "
                    "frequencies in the same order"
                )
        if len(values["frequency"]) < len(grid):
            raise CsvFormatError(
                f"line {values['line'][-1]}: channel {channel!r} has "
                f"{len(values['frequency'])} rows, channel {first!r} has {len(grid)}"
            )
    return grid


# -- time histories ------------------------------------------------------------------------------
def _time_history(columns: list[str], rows: Iterator[Row], text: str) -> dict[str, list[float]]:
    position = _check_header(columns, TIME_COLUMNS, (*INPUTS, *OUTPUTS))
    if not any(name in position for name in INPUTS):
        raise CsvFormatError(f"line 1: no input column; expected one of {list(INPUTS)}")
    table = _fast_table(text, len(columns))
    if table is None:
        table = _slow_table(columns, rows)
    if table.shape[0] == 0:
        raise CsvFormatError("line 2: the file has a header but no data row")
    return {name: table[:, i].tolist() for name, i in position.items()}


def _slow_table(columns: list[str], rows: Iterator[Row]) -> np.ndarray:
    """The numbers row by row, naming the first line that is ragged or has a bad cell."""
    values = []
    for row in rows:
        cells = _cells(row, len(columns))
        values.append(
            [_number(row, c, x, blank_is_gap=True) for c, x in zip(columns, cells, strict=True)]
        )
    return np.array(values, dtype=float).reshape(-1, len(columns))


def _fast_table(text: str, width: int) -> np.ndarray | None:
    """The numbers below the header by numpy's C parser, or None when any row is irregular
    (then the row-by-row reader finds and names the line)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
            lines = io.StringIO(text, newline="")  # LF, CRLF or CR
            table = np.loadtxt(lines, delimiter=",", skiprows=1, ndmin=2)
    except ValueError:
        return None
    return table if table.shape[1] == width or table.size == 0 else None
