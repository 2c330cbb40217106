"""CSV uploads read into the JSON measurement's shape, and their layout errors by line."""

import math

import numpy as np
import pytest

from app.identification.csv_io import read_measurement
from app.identification.errors import CsvFormatError

FREQUENCY = """omega_rad_s,channel,mag_db,phase_deg,coherence
1.0,r,1.7,-53.5,0.95
4.0,r,7.7,-84.2,0.97
1.0,p,12.8,-8.6,0.99
4.0,p,10.5,-5.0,0.98
"""


def test_a_frequency_response_is_grouped_by_channel_on_one_grid():
    data = read_measurement([("fr.csv", FREQUENCY)])
    assert data == {
        "kind": "frequency_response",
        "omega_rad_s": [1.0, 4.0],
        "channels": {
            "r": {
                "magnitude_db": [1.7, 7.7],
                "phase_deg": [-53.5, -84.2],
                "coherence": [0.95, 0.97],
            },
            "p": {
                "magnitude_db": [12.8, 10.5],
                "phase_deg": [-8.6, -5.0],
                "coherence": [0.99, 0.98],
            },
        },
    }


def test_blank_lines_spaces_and_a_byte_order_mark_are_tolerated():
    text = "\ufeff omega_rad_s , channel,mag_db,phase_deg\n\n1.0, r ,1.7,-53.5\n\n"
    data = read_measurement([("fr.csv", text)])
    assert data["channels"] == {"r": {"magnitude_db": [1.7], "phase_deg": [-53.5]}}


def test_time_histories_are_one_record_per_file_with_empty_cells_as_gaps():
    first = "t,delta_a,p\n0,0.01,0.1\n0.1,0.02,\n0.2,0.03,0.3\n"
    second = "t,delta_a,p\n0,0.0,0.0\n0.1,0.1,0.2\n"
    data = read_measurement([("a.csv", first), ("b.csv", second)])
    assert data["kind"] == "time_history"
    a, b = data["records"]
    assert a["t"] == [0.0, 0.1, 0.2] and a["delta_a"] == [0.01, 0.02, 0.03]
    assert a["p"][0] == 0.1 and np.isnan(a["p"][1])
    assert b == {"t": [0.0, 0.1], "delta_a": [0.0, 0.1], "p": [0.0, 0.2]}


def test_a_long_regular_time_history_is_read_exactly():
    t = np.arange(1000) / 50.0
    rows = "\n".join(f"{x!r},{math.sin(x)!r},{math.cos(x)!r}" for x in t.tolist())
    data = read_measurement([("run.csv", "t,delta_a,r\n" + rows)])
    record = data["records"][0]
    assert record["t"] == t.tolist() and record["r"] == np.cos(t).tolist()


@pytest.mark.parametrize(
    "text, message",
    [
        ("omega_rad_s,channel,mag_db\n1,r,2\n", "line 1: missing column(s) ['phase_deg']"),
        ("t,delta_a,yaw\n0,1,2\n", "line 1: unknown column(s) ['yaw']"),
        ("t,delta_a,p,p\n0,1,2,3\n", "line 1: repeated column(s) ['p']"),
        ("a,b\n1,2\n", "line 1: the header ['a', 'b'] is not a frequency response"),
        ("omega_rad_s,channel,mag_db,phase_deg\n1,r,2,3\n2,r,two,3\n", "line 3, column 'mag_db'"),
        ("t,delta_a,p\n0,1,2\n\n0.1,1\n", "line 4: 2 cells where the header has 3"),
        ("t,delta_a,p\n0,1,x\n", "line 2, column 'p': 'x' is not a number"),
        ("omega_rad_s,channel,mag_db,phase_deg\n1,yaw,2,3\n", "line 2: unknown channel 'yaw'"),
        ("omega_rad_s,channel,mag_db,phase_deg\n", "line 2: the file has a header but no data"),
        ("t,delta_a,p\n", "line 2: the file has a header but no data"),
        ("", "is empty"),
    ],
)
def test_layout_errors_name_the_file_and_line(text, message):
    with pytest.raises(CsvFormatError, match="file 0 \\(m.csv\\)") as err:
        read_measurement([("m.csv", text)])
    assert message in str(err.value)
    assert err.value.field == "measurement.0"


def test_channels_on_different_grids_are_refused_at_the_first_departing_line():
    text = FREQUENCY.replace("4.0,p", "5.0,p")
    with pytest.raises(CsvFormatError, match="line 5: channel 'p' row 2 has omega_rad_s = 5.0"):
        read_measurement([("fr.csv", text)])
    short = "\n".join(FREQUENCY.splitlines()[:-1])
    with pytest.raises(CsvFormatError, match="channel 'p' has 1 rows, channel 'r' has 2"):
        read_measurement([("fr.csv", short)])


def test_a_frequency_response_is_one_file():
    with pytest.raises(CsvFormatError, match="a frequency response is one file"):
        read_measurement([("a.csv", FREQUENCY), ("b.csv", FREQUENCY)])
    with pytest.raises(CsvFormatError, match="no measurement file"):
        read_measurement([])
