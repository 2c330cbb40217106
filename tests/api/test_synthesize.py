"""POST /v1/synthesize: the measurement it returns is what ingestion accepts, exact where no noise
is asked for (MODEL.md's table), seeded, and every bad input is a 422 naming the field."""

import numpy as np
import pytest

from app.schemas.measurement import FrequencyResponseMeasurement, TimeHistoryMeasurement

URL = "/v1/synthesize"
UNSTEADY = {"effects": [{"name": "unsteady_sidewash"}, {"name": "unsteady_tail_sideforce"}]}
MULTISINE = {
    "kind": "multisine",
    "amplitude_rad": 0.02,
    "band_rad_s": [0.5, 15.0],
    "duration_s": 60.0,
    "sample_rate_hz": 50.0,
}
TABLE = {  # MODEL.md, unsteady model: omega rad/s -> channel -> (dB, deg)
    1.0: {"beta": (-18.502, -2.37), "p": (12.808, -8.63), "r": (1.728, -53.43)},
    5.0: {"beta": (0.147, -70.22), "p": (9.085, 10.32), "r": (15.058, -159.35)},
    10.0: {"beta": (-22.473, -150.96), "p": (10.239, -44.25), "r": (-9.888, 93.02)},
}


def wrapped(degrees: float) -> float:
    """Into (-180, 180]."""
    return 180.0 - (180.0 - degrees) % 360.0


def test_exact_frequency_response_is_the_reference_and_ingestion_accepts_it(client):
    body = {
        "truth": UNSTEADY,
        "frequency_response": {"frequency": {"omega": [1.0, 5.0, 10.0]}, "coherence": 1.0},
    }
    response = client.post(URL, json=body)
    assert response.status_code == 200, response.text
    measurement = response.json()["measurement"]
    FrequencyResponseMeasurement.model_validate(measurement)
    assert measurement["averages"] == 20.0
    for i, omega in enumerate(measurement["omega_rad_s"]):
        for channel, (db, deg) in TABLE[omega].items():
            got = measurement["channels"][channel]
            assert got["magnitude_db"][i] == pytest.approx(db, abs=1e-3)
            assert wrapped(got["phase_deg"][i]) == pytest.approx(deg, abs=1e-2)
            assert got["coherence"][i] == 1.0


def test_truth_comes_back_resolved(client):
    body = {
        "truth": {"aircraft": {"Cn_r": -0.12}, "effects": [{"name": "time_delay"}]},
        "frequency_response": {},
    }
    response = client.post(URL, json=body)
    assert response.status_code == 200, response.text
    truth = response.json()["truth"]
    assert truth["aircraft"]["Cn_r"] == -0.12
    assert truth["aircraft"]["mass"] == 91.55
    assert truth["effects"] == [{"name": "time_delay", "params": {"tau": 0.03}, "settings": {}}]


def test_noisy_frequency_response_scatters_by_the_h1_error_and_is_seeded(client):
    """coherence 0.8, 5 averages: eps = sqrt(0.2) / (sqrt(0.8) sqrt(10)) = 0.1581 (by hand)."""
    grid = {"start": 0.5, "stop": 20, "points": 400}
    recipe = {"frequency": grid, "averages": 5, "channels": ["r"]}

    def synthesize(coherence: float, seed: int):
        body = {"coherence": coherence, "seed": seed, **recipe}
        return client.post(URL, json={"truth": UNSTEADY, "frequency_response": body})

    exact = synthesize(1.0, 0).json()["measurement"]["channels"]["r"]
    first, again, other = synthesize(0.8, 1), synthesize(0.8, 1), synthesize(0.8, 2)
    assert first.status_code == 200, first.text
    assert first.json() == again.json()
    assert first.json() != other.json()
    r = first.json()["measurement"]["channels"]
    assert list(r) == ["r"]
    ln_ratio = (np.array(r["r"]["magnitude_db"]) - exact["magnitude_db"]) / (20 / np.log(10))
    phase = np.radians(np.array(r["r"]["phase_deg"]) - exact["phase_deg"])
    phase = (phase + np.pi) % (2 * np.pi) - np.pi
    assert np.std(ln_ratio) == pytest.approx(0.1581, rel=0.1)  # 400 points: 3.5 % per std
    assert np.std(phase) == pytest.approx(0.1581, rel=0.1)


def test_output_noise_coherence_peaks_where_the_response_does(client):
    recipe = {"coherence": {"r": 0.98}, "coherence_model": "output_noise", "channels": ["r"]}
    response = client.post(URL, json={"truth": UNSTEADY, "frequency_response": recipe})
    assert response.status_code == 200, response.text
    r = response.json()["measurement"]["channels"]["r"]
    exact_recipe = {"coherence": 1.0, "channels": ["r"]}
    exact = client.post(URL, json={"truth": UNSTEADY, "frequency_response": exact_recipe})
    exact = exact.json()["measurement"]["channels"]["r"]
    top = int(np.argmax(exact["magnitude_db"]))
    assert r["coherence"][top] == pytest.approx(0.98)
    assert max(r["coherence"]) == pytest.approx(0.98)
    assert min(r["coherence"]) < 0.6  # the roll-off at 30 rad/s is 30 dB below the peak


@pytest.mark.parametrize("kind", ["multisine", "chirp"])
def test_time_histories_are_what_ingestion_accepts(client, kind):
    recipe = {"input": {**MULTISINE, "kind": kind}, "noise": {"p": 0.002}, "records": 2}
    response = client.post(URL, json={"truth": UNSTEADY, "time_history": {**recipe, "seed": 5}})
    assert response.status_code == 200, response.text
    measurement = response.json()["measurement"]
    estimated = TimeHistoryMeasurement.model_validate(measurement).to_measurement()
    assert set(estimated.channels) == {"beta", "p", "r", "phi"}
    assert measurement["band_rad_s"] == [0.5, 15.0]  # estimated where the input excites
    assert measurement["period_s"] == 60.0  # each record one period: exact at the harmonics
    assert estimated.omega[0] >= 0.5 and estimated.omega[-1] <= 15.0
    records = measurement["records"]
    assert len(records) == 2
    assert set(records[0]) == {"t", "delta_a", "beta", "p", "r", "phi"}
    assert len(records[0]["t"]) == 3000
    assert records[0]["t"][1] == pytest.approx(0.02)
    assert np.max(np.abs(records[0]["delta_a"])) == pytest.approx(0.02)
    assert records[0]["delta_a"] == records[1]["delta_a"]
    assert records[0]["beta"] == records[1]["beta"]  # no beta noise asked for
    assert records[0]["p"] != records[1]["p"]
    again = client.post(URL, json={"truth": UNSTEADY, "time_history": {**recipe, "seed": 5}})
    assert again.json() == response.json()


def test_time_history_channels_subset_and_a_band_too_low_for_the_estimation(client):
    """One 60 s record holds under 4 segments of two cycles at 0.2 rad/s (63 s): no band is
    set."""
    low = {**MULTISINE, "band_rad_s": [0.2, 15.0]}
    body = {"truth": {}, "time_history": {"input": low, "channels": ["r", "beta"]}}
    response = client.post(URL, json=body)
    assert response.status_code == 200, response.text
    measurement = response.json()["measurement"]
    assert set(measurement["records"][0]) == {"t", "delta_a", "beta", "r"}
    assert "band_rad_s" not in measurement and "period_s" not in measurement
    TimeHistoryMeasurement.model_validate(measurement)


def test_records_carry_their_period_for_an_exact_estimate(client):
    body = {"truth": {}, "time_history": {"input": MULTISINE, "noise": {"p": 1e-3}, "records": 2}}
    response = client.post(URL, json=body)
    assert response.status_code == 200, response.text
    measurement = response.json()["measurement"]
    assert measurement["period_s"] == 60.0 and measurement["band_rad_s"] == [0.5, 15.0]
    estimated = TimeHistoryMeasurement.model_validate(measurement).to_measurement()
    assert estimated.averages == 2  # one period per record, at the harmonics of 1/60 Hz
    harmonics = estimated.omega / (2 * np.pi / 60.0)
    np.testing.assert_allclose(harmonics[:20], np.arange(5, 25), atol=1e-9)  # from 0.5 rad/s


FR = {"frequency": {"omega": [1.0, 2.0, 3.0]}}


@pytest.mark.parametrize(
    ("body", "loc", "words"),
    [
        ({"truth": {}}, ["frequency_response"], "exactly one"),
        ({"truth": {}, "frequency_response": FR, "time_history": {"input": MULTISINE}},
         ["frequency_response"], "exactly one"),
        ({"truth": {"effects": [{"name": "vortex"}]}, "frequency_response": FR},
         ["truth", "effects", 0, "name"], "unknown effect"),
        ({"truth": {"effects": [{"name": "time_delay", "params": {"tau": 9}}]},
          "frequency_response": FR}, ["truth", "effects", 0, "params", "tau"], "bounds"),
        ({"truth": {}, "frequency_response": {**FR, "coherence": 0}},
         ["frequency_response", "coherence"], "greater than 0"),
        ({"truth": {}, "frequency_response": {**FR, "coherence": [0.9, 0.9]}},
         ["frequency_response", "coherence"], "3 values"),
        ({"truth": {}, "frequency_response": {**FR, "coherence": {"p": [0.9, 0.9]}}},
         ["frequency_response", "coherence", "p"], "3 values"),
        ({"truth": {}, "frequency_response": {**FR, "coherence": {"p": 0.9}}},
         ["frequency_response", "coherence"], "no coherence for channels"),
        ({"truth": {}, "frequency_response": {**FR, "coherence": [0.9] * 3,
          "coherence_model": "output_noise"}}, ["frequency_response", "coherence"], "one peak"),
        ({"truth": {}, "frequency_response": {**FR, "averages": 0.5}},
         ["frequency_response", "averages"], "greater than or equal to 1"),
        ({"truth": {}, "frequency_response": {**FR, "channels": ["yaw"]}},
         ["frequency_response", "channels", 0], "unknown channel 'yaw'"),
        ({"truth": {}, "frequency_response": {**FR, "channels": ["p", "p"]}},
         ["frequency_response", "channels"], "listed twice"),
        ({"truth": {}, "frequency_response": {**FR, "seed": -1}},
         ["frequency_response", "seed"], "greater than or equal to 0"),
        ({"truth": {}, "frequency_response": {"frequency": {"omega": [2.0, 1.0]}}},
         ["frequency_response", "frequency", "omega", 1], "strictly increasing"),
    ],
)  # fmt: skip
def test_bad_frequency_response_recipes_are_422_naming_the_field(client, body, loc, words):
    response = client.post(URL, json=body)
    assert response.status_code == 422, response.text
    errors = response.json()["detail"]
    assert any(e["loc"][1 : 1 + len(loc)] == loc and words in e["msg"] for e in errors), errors


@pytest.mark.parametrize(
    ("change", "loc", "words"),
    [
        ({"kind": "square"}, ["input", "kind"], "'chirp' or 'multisine'"),
        ({"amplitude_rad": -0.1}, ["input", "amplitude_rad"], "greater than 0"),
        ({"band_rad_s": [0.5, 200.0]}, ["input", "band_rad_s"], "Nyquist"),
        ({"band_rad_s": [0.05, 10.0]}, ["input", "band_rad_s"], "one cycle per record"),
        ({"band_rad_s": [2.0, 2.1]}, ["input", "band_rad_s"], "harmonics"),
        ({"band_rad_s": [5.0, 1.0]}, ["input", "band_rad_s"], "low < high"),
        ({"duration_s": 0.1}, ["input", "duration_s"], "at least 16"),
        ({"duration_s": 3000.0}, ["input", "duration_s"], "MAX_SYNTHESIS_SAMPLES"),
        ({"sample_rate_hz": 0}, ["input", "sample_rate_hz"], "greater than 0"),
    ],
)
def test_bad_inputs_are_422_naming_the_field(client, change, loc, words):
    body = {"truth": {}, "time_history": {"input": {**MULTISINE, **change}}}
    response = client.post(URL, json=body)
    assert response.status_code == 422, response.text
    errors = response.json()["detail"]
    expected = ["body", "time_history", *loc]
    assert any(e["loc"][: len(expected)] == expected and words in e["msg"] for e in errors), errors


@pytest.mark.parametrize(
    ("change", "loc", "words"),
    [
        ({"records": 0}, ["records"], "greater than or equal to 1"),
        ({"records": 101}, ["records"], "MAX_RECORDS"),
        ({"records": 40}, ["records"], "MAX_SYNTHESIS_SAMPLES"),  # 40 x 3000 > 100000
        ({"noise": {"p": -0.1}}, ["noise", "p"], "greater than or equal to 0"),
        ({"noise": {"yaw": 0.1}}, ["noise", "yaw"], "Extra inputs"),
        ({"channels": []}, ["channels"], "at least 1"),
    ],
)
def test_bad_time_history_recipes_are_422_naming_the_field(client, change, loc, words):
    body = {"truth": {}, "time_history": {"input": MULTISINE, **change}}
    response = client.post(URL, json=body)
    assert response.status_code == 422, response.text
    errors = response.json()["detail"]
    expected = ["body", "time_history", *loc]
    assert any(e["loc"][: len(expected)] == expected and words in e["msg"] for e in errors), errors


def test_a_truth_without_control_power_is_422_not_minus_infinity_db(client):
    truth = {"aircraft": {"Cl_da": 0.0, "Cn_da": 0.0}}
    response = client.post(URL, json={"truth": truth, "frequency_response": FR})
    assert response.status_code == 422, response.text
    assert response.json()["detail"][0]["loc"] == ["body", "truth"]
