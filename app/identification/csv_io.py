"""Measurements uploaded as CSV text, read into the shape of the JSON measurement.

Two layouts, told apart by the header (line 1):

- a frequency response, one row per channel and frequency:
  ``omega_rad_s,channel,mag_db,phase_deg[,coherence]`` (rad/s, a channel name such as ``beta``
  (its aileron response), ``r/delta_r`` or the short ``r/dr``, dB, deg, in [0, 1]); every
  channel lists the same frequencies in the same order;
- a time history, one row per sample: ``t``, ``delta_a`` and/or ``delta_r``, and any of
  ``beta,p,r,phi,ay`` (s, rad, rad/s, ft/s^2 or m/s^2); one file per record (manoeuvre). An
  empty or ``nan`` cell is a missing sample: the estimation refuses the gap by its sample
  index and time.

Layout errors (a missing or unknown column, a non-numeric cell, a ragged row) raise
:class:`CsvFormatError` naming the file and the line; the values themselves are checked where
the JSON measurement is.
"""

import csv
import io
import warnings
from collections.abc import Iterator, Sequence

import numpy as np

from app.identification.errors import CsvFormatError
from app.physics.channels import INPUTS, OUTPUTS, channel_name

FREQUENCY_COLUMNS = ("omega_rad_s", "channel", "mag_db", "phase_deg")
FREQUENCY_OPTIONAL = ("coherence",)
TIME_COLUMNS = ("t",)
LAYOUTS = (
    "a frequency response (omega_rad_s,channel,mag_db,phase_deg[,coherence]) or a time "
    f"history (t, any of {','.join(INPUTS)} and any of {','.join(OUTPUTS)})"
)

Row = tuple[int, list[str]]  # (line number, cells)


def read_measurement(files: Sequence[tuple[str, str]]) -> dict:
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


def _table(index: int, name: str, text: str) -> tuple[str, dict]:
    where = f"file {index} ({name})"
    field = f"measurement.{index}"
    rows = _rows(text.removeprefix("\ufeff"))
    header = next(rows, None)
    if header is None:
        raise CsvFormatError(f"{where} is empty", field=field)
    line, columns = header[0], [c.strip() for c in header[1]]
    try:
        if "omega_rad_s" in columns:
            return "frequency_response", _frequency_response(columns, rows)
        if "t" in columns:
            return "time_history", _time_history(columns, rows, text)
        raise CsvFormatError(f"line {line}: the header {columns} is not {LAYOUTS}")
    except CsvFormatError as err:
        raise CsvFormatError(f"{where}, {err}", field=field) from err


def _rows(text: str) -> Iterator[Row]:
    """``(line number, cells)`` of each non-blank row."""
    reader = csv.reader(io.StringIO(text))
    for cells in reader:
        if any(cell.strip() for cell in cells):
            yield reader.line_num, cells


def _check_header(
    columns: list[str], required: Sequence[str], optional: Sequence[str]
) -> dict[str, int]:
    """Column name -> position; raise on a missing, unknown or repeated column."""
    repeated = sorted({c for c in columns if columns.count(c) > 1})
    missing = [c for c in required if c not in columns]
    unknown = [c for c in columns if c not in (*required, *optional)]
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
    try:
        return float(cell)
    except ValueError:
        raise CsvFormatError(
            f"line {row[0]}, column {column!r}: {cell!r} is not a number"
        ) from None


# -- frequency responses -------------------------------------------------------------------------
def _frequency_response(columns: list[str], rows: Iterator[Row]) -> dict:
    position = _check_header(columns, FREQUENCY_COLUMNS, FREQUENCY_OPTIONAL)
    numeric = [c for c in ("omega_rad_s", "mag_db", "phase_deg", "coherence") if c in position]
    data: dict[str, dict[str, list]] = {}
    for row in rows:
        cells = _cells(row, len(columns))
        try:
            channel = channel_name(cells[position["channel"]])
        except ValueError as err:
            raise CsvFormatError(f"line {row[0]}: {err}") from None
        values = data.setdefault(channel, {"line": [], **{c: [] for c in numeric}})
        values["line"].append(row[0])
        for column in numeric:
            values[column].append(_number(row, column, cells[position[column]]))
    if not data:
        raise CsvFormatError("line 2: the file has a header but no data row")
    omega = _common_grid(data)
    names = {"mag_db": "magnitude_db", "phase_deg": "phase_deg", "coherence": "coherence"}
    return {
        "omega_rad_s": omega,
        "channels": {
            channel: {names[c]: v for c, v in values.items() if c in names}
            for channel, values in data.items()
        },
    }


def _common_grid(data: dict[str, dict[str, list]]) -> list[float]:
    """The frequencies every channel lists; raise at the first line where a channel departs."""
    (first, reference), *others = data.items()
    omega = reference["omega_rad_s"]
    for channel, values in others:
        for k, (line, value) in enumerate(zip(values["line"], values["omega_rad_s"], strict=True)):
            if k >= len(omega) or value != omega[k]:
                expected = f"{omega[k]}" if k < len(omega) else "no further row"
                raise CsvFormatError(
                    f"line {line}: channel {channel!r} row {k + 1} has omega_rad_s = {value} "
                    f"where channel {first!r} has {expected}; every channel must list the same "
                    "frequencies in the same order"
                )
        if len(values["omega_rad_s"]) < len(omega):
            raise CsvFormatError(
                f"line {values['line'][-1]}: channel {channel!r} has "
                f"{len(values['omega_rad_s'])} rows, channel {first!r} has {len(omega)}"
            )
    return omega


# -- time histories ------------------------------------------------------------------------------
def _time_history(columns: list[str], rows: Iterator[Row], text: str) -> dict:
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
            table = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
    except ValueError:
        return None
    return table if table.shape[1] == width or table.size == 0 else None
