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


# -- the field's other layouts of a frequency response -------------------------------------------
EXPECTED = read_measurement([("fr.csv", FREQUENCY)])


def test_the_pair_in_input_and_output_columns_reads_as_the_channel_column():
    text = """omega_rad_s,input,output,mag_db,phase_deg,coherence
1.0,da,r,1.7,-53.5,0.95
4.0,delta_a,r,7.7,-84.2,0.97
1.0,dr,p,12.8,-8.6,0.99
4.0,delta_r,p,10.5,-5.0,0.98
"""
    data = read_measurement([("fr.csv", text)])
    assert data["omega_rad_s"] == [1.0, 4.0]
    assert data["channels"] == {
        "r/delta_a": EXPECTED["channels"]["r"],
        "p/delta_r": EXPECTED["channels"]["p"],
    }


def test_a_wide_file_has_one_row_per_frequency_and_columns_per_channel():
    header = "omega_rad_s,r/da_mag_db,r/da_phase_deg,r/da_coherence,p/delta_r_mag_db,"
    text = (
        header
        + """p/delta_r_phase_deg
1.0,1.7,-53.5,0.95,12.8,-8.6
4.0,7.7,-84.2,0.97,10.5,-5.0
"""
    )
    data = read_measurement([("fr.csv", text)])
    assert data == {
        "kind": "frequency_response",
        "omega_rad_s": [1.0, 4.0],
        "channels": {
            "r/delta_a": EXPECTED["channels"]["r"],
            "p/delta_r": {"magnitude_db": [12.8, 10.5], "phase_deg": [-8.6, -5.0]},
        },
    }
    bare = read_measurement([("fr.csv", text.replace("r/da_", "r_"))])
    assert bare["channels"]["r"] == EXPECTED["channels"]["r"]


@pytest.mark.parametrize("column", ["freq_hz", "frequency_hz"])
@pytest.mark.parametrize("layout", ["long", "pairs", "wide"])
def test_a_frequency_in_hz_is_read_as_2_pi_f(column, layout):
    texts = {
        "long": f"{column},channel,mag_db,phase_deg\n0.5,r,1,2\n2.0,r,3,4\n0.5,p,5,6\n2.0,p,7,8\n",
        "pairs": f"{column},input,output,mag_db,phase_deg\n0.5,da,r,1,2\n2.0,da,r,3,4\n",
        "wide": f"{column},r_mag_db,r_phase_deg\n0.5,1,2\n2.0,3,4\n",
    }
    data = read_measurement([("fr.csv", texts[layout])])
    assert data["omega_rad_s"] == [2 * math.pi * 0.5, 2 * math.pi * 2.0] == [math.pi, 4 * math.pi]


def test_an_empty_or_nan_coherence_cell_is_unknown():
    text = "omega_rad_s,channel,mag_db,phase_deg,coherence\n1,r,1,2,0.9\n2,r,3,4,\n3,r,5,6,nan\n"
    coherence = read_measurement([("fr.csv", text)])["channels"]["r"]["coherence"]
    assert coherence[0] == 0.9 and math.isnan(coherence[1]) and math.isnan(coherence[2])
    wide = "omega_rad_s,r_mag_db,r_phase_deg,r_coherence\n1,1,2,\n"
    assert math.isnan(read_measurement([("fr.csv", wide)])["channels"]["r"]["coherence"][0])


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "omega_rad_s,freq_hz,channel,mag_db,phase_deg\n1,1,r,2,3\n",
            "line 1: 2 frequency columns ['omega_rad_s', 'freq_hz']",
        ),
        (
            "freq_hz,input,output,mag_db,phase_deg\n1,da,yaw,2,3\n",
            "line 2: unknown channel 'yaw/da'",
        ),
        ("freq_hz,output,mag_db,phase_deg\n1,r,2,3\n", "line 1: missing column(s) ['input']"),
        (
            "omega_rad_s,channel,mag_db,phase_deg\n1,r,2,3\n2,r,3,4\n1,p,1,2\n3,p,1,2\n",
            "line 5: channel 'p' row 2 has omega_rad_s = 3.0 where channel 'r' has 2.0",
        ),
        (
            "freq_hz,input,output,mag_db,phase_deg\n1,da,r,2,3\n1,dr,r,2,3\n2,da,r,2,3\n",
            "line 3: channel 'r/delta_r' has 1 rows, channel 'r/delta_a' has 2",
        ),
        (
            "omega_rad_s,r_mag_db,r_phase_deg,r_gain\n1,2,3,4\n",
            "line 1: unknown column(s) ['r_gain']",
        ),
        (
            "omega_rad_s,r_mag_db,r_phase_deg,yaw_mag_db\n1,2,3,4\n",
            "line 1: unknown column(s) ['yaw_mag_db']",
        ),
        (
            "omega_rad_s,mag_db,phase_deg\n1,2,3\n",
            "line 1: unknown column(s) ['mag_db', 'phase_deg']",
        ),
        ("omega_rad_s\n1\n", "line 1: no channel column"),
        (
            "omega_rad_s,r/da_mag_db,r/da_phase_deg,p_mag_db\n1,2,3,4\n",
            "line 1: missing column(s) ['p_phase_deg']",
        ),
        (
            "omega_rad_s,r_mag_db,r_phase_deg,r/da_coherence\n1,2,3,4\n",
            "line 1: 'r' and 'r/da' (column 'r/da_coherence') are the same pair 'r/delta_a'",
        ),
        ("omega_rad_s,r_mag_db,r_mag_db\n1,2,3\n", "line 1: repeated column(s) ['r_mag_db']"),
        (
            "omega_rad_s,r_mag_db,r_phase_deg\n1,2,3\n2,,3\n",
            "line 3, column 'r_mag_db': '' is not a number",
        ),
        ("freq_hz,r_mag_db,r_phase_deg\n1,2\n", "line 2: 2 cells where the header has 3"),
        ("freq_hz,r_mag_db,r_phase_deg\nx,2,3\n", "line 2, column 'freq_hz': 'x' is not a number"),
    ],
)
def test_the_other_layouts_errors_name_the_file_and_line(text, message):
    with pytest.raises(CsvFormatError, match="file 0 \\(m.csv\\)") as err:
        read_measurement([("m.csv", text)])
    assert message in str(err.value)
    assert err.value.field == "measurement.0"
