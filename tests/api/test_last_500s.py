"""Inputs that an adversarial test found answered with a 500, each now a 422 located at the
offending field with its reason, or a 200 with finite numbers: CSV uploads with bare-CR line
ends, a cell past the CSV reader's limit, a header of thousands of columns, numbers in other
notations than ASCII decimal; a simulation whose model overflows double precision; a state-space
band whose lag rates overflow; time histories whose samples overflow single precision, an
estimate's band below what the records resolve, and outputs that do not move."""

import json
import math
from typing import Any

import numpy as np
import pytest

from app.schemas.simulation import EXAMPLE_INPUTS

MODEL = json.dumps({"aircraft": {"preset": "navion"}})
FREQUENCY_CSV = (
    "omega_rad_s,channel,mag_db,phase_deg,coherence\n1.0,r,1.7,-53.5,0.95\n"
    "4.0,r,7.7,-84.2,0.97\n5.0,r,11.4,-159.9,0.98\n"
)
UPLOADS = ("/v1/compare/upload", "/v1/studies/upload")


def upload(client, url: str, text: str, **options: str) -> Any:
    files = [("measurement", ("run.csv", text.encode(), "text/csv"))]
    return client.post(url, data={"model": MODEL, **options}, files=files)


def refusal(response) -> tuple[list, str]:
    """The first error's location and message of a 422."""
    assert response.status_code == 422, response.text
    error = response.json()["detail"][0]
    return error["loc"], error["msg"]


def numbers(value: Any) -> list[float]:
    """Every number in a JSON answer."""
    if isinstance(value, dict):
        return [x for v in value.values() for x in numbers(v)]
    if isinstance(value, list):
        return [x for v in value for x in numbers(v)]
    return [value] if isinstance(value, int | float) and not isinstance(value, bool) else []


def assert_finite(response) -> None:
    assert response.status_code in (200, 201), response.text
    assert all(math.isfinite(x) for x in numbers(json.loads(response.text)))


# -- CSV uploads ---------------------------------------------------------------------------------
@pytest.mark.parametrize("url", UPLOADS)
@pytest.mark.parametrize("line_end", ["\r", "\r\n"])
def test_bare_cr_line_ends_are_line_ends(client, store, url, line_end):
    assert_finite(upload(client, url, FREQUENCY_CSV.replace("\n", line_end), averages="20"))
    short = "t,delta_a,p\r0,0,0\r1,0,0\r".replace("\r", line_end)  # the 27 bytes
    loc, msg = refusal(upload(client, url, short))
    assert loc[-3:] == ["records", 0, "t"] and "at least 16 samples, got 2" in msg


@pytest.mark.parametrize(
    "text",
    [
        "t,delta_a," + "p" * 131_073 + "\n0,0,0\n",  # a header cell
        "omega_rad_s,channel,mag_db,phase_deg\n1,r," + "1" * 131_073 + ",3\n",
        "t,delta_a,p\n0,0,0\n1,0," + "x" * 131_073 + "\n",  # read row by row
    ],
    ids=["header", "frequency-response cell", "time-history cell"],
)
def test_a_cell_past_the_csv_readers_limit_is_refused_naming_it(client, text):
    loc, msg = refusal(upload(client, UPLOADS[0], text))
    assert loc == ["body", "measurement", 0] and "longer than 131072 characters" in msg


@pytest.mark.parametrize(
    "first",
    ["omega_rad_s", "omega_rad_s,channel,mag_db,phase_deg", "t,delta_a"],
    ids=["wide", "long", "time history"],
)
def test_a_header_of_thousands_of_columns_is_refused_at_its_count(client, first):
    header = ",".join([first, *(f"c{i}" for i in range(21_000))])
    loc, msg = refusal(upload(client, UPLOADS[0], header + "\n"))
    assert loc == ["body", "measurement", 0] and "at most 62" in msg


TIME_HISTORY_ROWS = "".join(f"{0.02 * k:.2f},{0.01 * (-1) ** k},{0.001 * k}\n" for k in range(40))


@pytest.mark.parametrize("cell", ["1_000", "\u0661\u0662\u0663", "\uff11", "1e1_0"])
@pytest.mark.parametrize("kind", ["frequency response", "time history"])
def test_a_number_not_in_ascii_decimal_notation_is_refused(client, cell, kind):
    if kind == "frequency response":
        text = FREQUENCY_CSV.replace("7.7", cell)
    else:
        text = "t,delta_a,p\n" + TIME_HISTORY_ROWS.replace("0.001", cell, 1)
    loc, msg = refusal(upload(client, UPLOADS[0], text))
    assert loc == ["body", "measurement", 0] and f"{cell!r} is not a number" in msg


# -- models ----------------------------------------------------------------------------------------
UNSTEADY = [{"name": "unsteady_sidewash"}, {"name": "unsteady_tail_sideforce"}]


@pytest.mark.parametrize("effects", [[], UNSTEADY], ids=["exact", "fft"])
@pytest.mark.parametrize(
    "aircraft",
    [{"Cl_p": 1e300}, {"Cl_p": -1e300}, {"mass": 1e-300}, {"Cn_da": 1e300}, {"Ix": 1e-300}],
)
def test_a_simulation_whose_model_overflows_is_refused(client, aircraft, effects):
    model = {"aircraft": {"preset": "navion", **aircraft}, "effects": effects}
    loc, msg = refusal(client.post("/v1/simulate", json={"model": model, **EXAMPLE_INPUTS}))
    assert loc == ["body", "model"] and "overflows double precision" in msg


@pytest.mark.parametrize("band", [[1e-300, 1e300], [1e303, 1e308]])
def test_a_state_space_band_out_of_double_precision_is_refused(client, band):
    model = {"aircraft": {"preset": "navion"}, "effects": [{"name": "unsteady_sidewash"}]}
    response = client.post("/v1/models/state-space", json={"model": model, "band_rad_s": band})
    loc, msg = refusal(response)
    assert loc == ["body", "band_rad_s"] and "band" in msg


# -- time histories ------------------------------------------------------------------------------
def record(input_scale: float = 1.0, output_scale: float = 1.0) -> dict[str, list[float]]:
    """40 s of a white aileron at 50 Hz and a roll rate that lags it."""
    rng = np.random.default_rng(3)
    t = np.arange(2000) * 0.02
    u = 0.01 * rng.standard_normal(t.size)
    p = np.convolve(u, np.exp(-0.1 * np.arange(50)))[: t.size] + 1e-4 * rng.standard_normal(t.size)
    u, p = input_scale * u, output_scale * p
    return {"t": t.tolist(), "delta_a": u.tolist(), "p": p.tolist()}


def estimate(client, url: str, measurement: dict) -> Any:
    body: dict[str, Any] = {"measurement": {"kind": "time_history", **measurement}}
    if url == "/v1/compare":
        body["model"] = {"aircraft": {"preset": "navion"}}
    return client.post(url, json=body)


ESTIMATES = ("/v1/measurements/estimate", "/v1/compare")


@pytest.mark.parametrize("url", ESTIMATES)
@pytest.mark.parametrize(
    "scales, signal",
    [((1e154, 1.0), "delta_a"), ((1e300, 1.0), "delta_a"), ((1.0, 1e300), "p")],
)
def test_samples_that_overflow_single_precision_are_refused(client, url, scales, signal):
    loc, msg = refusal(estimate(client, url, {"records": [record(*scales)]}))
    assert loc[-3:] == ["records", 0, signal] and "out of the range" in msg and "1e+09" in msg


@pytest.mark.parametrize("url", ESTIMATES)
def test_a_band_below_what_the_records_resolve_is_refused(client, url):
    loc, msg = refusal(estimate(client, url, {"records": [record()], "band_rad_s": [1e-300, 1]}))
    assert loc[-1] == "band_rad_s" and "outside what the records can resolve" in msg


@pytest.mark.parametrize("url", ESTIMATES)
@pytest.mark.parametrize("value", [0.0, 1.5])
def test_an_output_that_does_not_move_is_said_so(client, url, value):
    still = {**record(), "p": [value] * 2000}
    loc, msg = refusal(estimate(client, url, {"records": [still]}))
    assert loc[-3:] == ["records", 0, "p"] and "p does not move" in msg
