"""The diagnosis finds a fin whose side force lags the sideslip, in JSBSim data it did not make.

The data: :mod:`tests.importers.jsbsim_fin_lag`, a private copy of the J3Cub whose fin's share
of the sideslip side force, rolling and yawing moments follows the sideslip through
``1 / (tau s + 1)``, ``tau = 0.08 s`` (trim and steady responses the stock's), flown with the
existing machinery: open-loop aileron and rudder sweeps (no wings-leveller: the machinery has
none), 120 s each; the same sweeps 4 times larger in light MIL-F-8785C turbulence with 2 %
sensor noise (the replicate); a calm 3-2-1-1 and doublet, 1 deg / 2 deg (the verification
manoeuvre, not fitted). The model: the stock J3Cub imported through ``POST /v1/aircraft/jsbsim``
plus the fin's geometry (its file's area and arm, an assumed height, Zv and Helmbold slope),
through the HTTP API with the defaults a user would use (the estimate's band the sweep's,
0.3-10 rad/s). ``unsteady_tail_sideforce`` with ``y = 1`` and ``z = cv / (2 V tau)`` is exactly
the hidden lag.

Measured (python /tmp script over these helpers; defaults): the stepwise selection from the
imported model enters unsteady_tail_sideforce alone (chi-square 5594 -> 197, p 1e-191); the
verdict ``missing_confirmed``: y 0.87 +- 0.07, z 0.195 +- 0.018, a lag of 87 +- 8 ms (truth
80), the held Cy_r, Cn_r named as together nearly reproducing its signature, the Dutch roll
2.23 rad/s, damping ratio 0.279 without it and 0.222 with it, sideslip_rate_derivatives
distinguishable (BIC higher by 138). Before the fin (main 7855e72, ten derivatives free): not
determined, reduced chi-square 0.32, the lag absorbed by the derivatives.
"""

import functools
import math

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from tests.importers import jsbsim_fin_lag as fin_lag  # noqa: E402
from tests.importers.jsbsim_diagnosis import BAND  # noqa: E402
from tests.importers.jsbsim_flights import OUTPUTS  # noqa: E402
from tests.importers.jsbsim_hidden import conditions  # noqa: E402
from tests.importers.jsbsim_reference import (  # noqa: E402
    _trim,
    frequency_response,
    jsbsim_lateral_reference,
    open_aircraft,
)

pytestmark = pytest.mark.slow

LAG_TOLERANCE = 0.30  # relative, on the fitted lag time cv / (2 z V)
NAMED = ("missing_confirmed", "missing_single_record")
QUASI_STEADY = "sideslip_rate_derivatives"
EFFECT = "unsteady_tail_sideforce"
IMPORT = {"aircraft": fin_lag.AIRCRAFT, "airspeed_fps": 100.0, "altitude_ft": 3000.0}


@functools.cache
def _client():
    from app.main import app
    from tests.api.conftest import ASGIClient

    return ASGIClient(app)


def _post(url: str, body: dict) -> dict:
    response = _client().post(url, json=body)
    assert response.status_code == 200, response.text[:2000]
    return response.json()


@functools.cache
def _imported() -> dict:
    return _post("/v1/aircraft/jsbsim", IMPORT)


def _aircraft() -> dict:
    """The imported whole-airframe aircraft with the fin: what the file gives, and the rest."""
    answer = _imported()
    fin = fin_lag.fin()
    given = {k: v for k, v in answer["fin"]["found"].items()}
    return {**answer["aircraft"], **fin, **given}


def _record_json(record) -> dict:
    out = {"t": record.t.tolist(), "delta_a": record.delta_a.tolist()}
    out["delta_r"] = record.delta_r.tolist()
    out.update({o: record.outputs[o].tolist() for o in OUTPUTS})
    return out


def _measurement_json(records) -> dict:
    return {
        "kind": "time_history",
        "records": [_record_json(r) for r in records],
        "band_rad_s": list(BAND),
    }


@functools.cache
def _diagnosis(lagged: bool) -> dict:
    body = {
        "model": {"aircraft": _aircraft()},
        "measurement": _measurement_json(fin_lag.sweep_records(lagged)),
        "replicates": [_measurement_json(fin_lag.turbulent_records(lagged))],
    }
    return _post("/v1/diagnose", body)


def _candidate(d: dict, effect: str) -> dict:
    return next(c for c in d["ranking"] if c["effect"] == effect)


def _summary(d: dict) -> list:
    return [
        (c["effect"], c["p_value"], {k: round(v["value"], 4) for k, v in c["parameters"].items()})
        for c in d["ranking"][:5]
    ]


# --- The data ------------------------------------------------------------------------------


def test_the_copy_trims_exactly_as_the_stock_aircraft():
    """The lag acts only in motion: the copy's trim (alpha, bank, sideslip, lateral commands,
    aerodynamic side force and moments) is the stock's to the last digits, beta_lag = beta."""
    c = conditions(fin_lag.TRIM)
    props = (
        "aero/alpha-rad", "aero/beta-rad", "attitude/phi-rad", "fcs/aileron-cmd-norm",
        "fcs/rudder-cmd-norm", "forces/fby-aero-lbs", "moments/l-aero-lbsft",
        "moments/n-aero-lbsft",
    )  # fmt: skip
    values = []
    for name in (fin_lag.AIRCRAFT, fin_lag.lagged_copy(fin_lag.TAU_S)):
        fdm = open_aircraft(name)
        _trim(fdm, c["airspeed_fps"], c["altitude_ft"], c["latitude_deg"])
        values.append([fdm[p] for p in props])
    assert values[1] == pytest.approx(values[0], rel=1e-9, abs=1e-9)
    assert fdm[fin_lag.BETA_LAG] == pytest.approx(fdm["aero/beta-rad"], abs=1e-12)


def test_the_fin_is_a_plausible_share_of_the_imported_airframe():
    """The fin's shares: 65 % of the import's Cy_beta, 70 % of its Cn_beta, 10 % of Cl_beta."""
    ac, share = _imported()["aircraft"], fin_lag.fin_shares()
    for axis, (low, high) in {"Cy": (0.4, 0.9), "Cn": (0.4, 1.0), "Cl": (0.0, 0.3)}.items():
        assert low < share[axis] / ac[f"{axis}_beta"] < high, (axis, share, ac[f"{axis}_beta"])


def test_the_lag_changes_the_response_by_a_measurable_amount():
    """tau = 0.08 s: the largest change over 0.3-12 rad/s is 2.2 dB and 11.8 deg."""
    omega = np.logspace(math.log10(0.3), math.log10(12.0), 300)
    change = fin_lag.predicted_change(fin_lag.TAU_S, omega)
    db = max(e[0] for e in change.values())
    deg = max(e[1] for e in change.values())
    assert 1.5 <= db <= 4.0 or 8.0 <= deg <= 20.0, change


def _flown_and_predicted_ratios():
    """Per pair, the lagged over the stock flight's estimate, and the same ratio predicted
    (JSBSim's linearisation with the fin's lag), at points of coherence >= 0.9 in both."""
    ref = jsbsim_lateral_reference(fin_lag.AIRCRAFT, **conditions(fin_lag.TRIM))
    stock, lagged = fin_lag.measurement(False), fin_lag.measurement(True)
    omega = lagged.omega
    H0 = frequency_response(ref.A, ref.B, ref.C, ref.D, omega)
    H1 = frequency_response(*fin_lag.lagged_state_space(ref.A, ref.B, ref.C, ref.D,
                                                         fin_lag.TAU_S), omega)  # fmt: skip
    out = {}
    for name, channel in lagged.channels.items():
        output, _, input_ = name.partition("/")
        i, k = OUTPUTS.index(output), ("delta_a", "delta_r").index(input_ or "delta_a")
        keep = (channel.coherence >= 0.9) & (stock.channels[name].coherence >= 0.9)
        flown = channel.response[keep] / stock.channels[name].response[keep]
        out[name] = (flown, (H1[i, k] / H0[i, k])[keep], omega[keep])
    return out


def test_the_flown_lag_is_the_predicted_one():
    """The hidden lag as flown (lagged / stock estimate) against the prediction: within
    0.3 dB and 1.5 deg on every pair where both estimates are coherent (measured: 0.08 dB,
    0.6 deg; phi/delta_r 0.22 dB, 1.2 deg)."""
    for name, (flown, predicted, _) in _flown_and_predicted_ratios().items():
        error = flown / predicted
        assert np.max(np.abs(20.0 * np.log10(np.abs(error)))) < 0.3, name
        assert np.max(np.abs(np.degrees(np.angle(error)))) < 1.5, name


def test_the_service_model_with_the_effect_is_the_flown_lag():
    """The service's model with unsteady_tail_sideforce (y = 1, z = cv / (2 V tau)) over the
    model without: the flown ratio, within the same 0.3 dB and 1.5 deg."""
    effect = {"name": EFFECT, "params": {"y": 1.0, "z": fin_lag.z_of(fin_lag.TAU_S)}}
    ratios = _flown_and_predicted_ratios()
    omega = sorted({float(w) for _, _, om in ratios.values() for w in om})
    body = {
        "aircraft": _aircraft(),
        "models": {"steady": {"effects": []}, "lagged": {"effects": [effect]}},
        "frequency": {"omega": omega},
    }
    answer = _post("/v1/frequency-response", body)
    index = {w: j for j, w in enumerate(answer["omega_rad_s"])}
    for name, (flown, _, om) in ratios.items():
        pair = name if "/" in name else f"{name}"
        responses = answer["responses"]
        h = [
            np.array([complex(r["real"][index[float(w)]], r["imag"][index[float(w)]])
                      for w in om])
            for r in (responses["lagged"][pair], responses["steady"][pair])
        ]  # fmt: skip
        error = flown / (h[0] / h[1])
        assert np.max(np.abs(20.0 * np.log10(np.abs(error)))) < 0.3, name
        assert np.max(np.abs(np.degrees(np.angle(error)))) < 1.5, name


# --- The diagnosis -------------------------------------------------------------------------


def test_the_diagnosis_names_the_lagging_fin_and_sizes_its_lag():
    """Named: unsteady_tail_sideforce, or its quasi-steady limit sideslip_rate_derivatives
    with the unsteady tail stated as an alternative the data cannot separate; the fitted lag
    time cv / (2 z V) within 30 % of tau."""
    d = _diagnosis(True)
    verdict = d["verdict"]
    assert verdict["kind"] in NAMED, (verdict, _summary(d))
    assert verdict["missing_effect"] in (EFFECT, QUASI_STEADY), (verdict, _summary(d))
    if verdict["missing_effect"] == QUASI_STEADY:
        named = _candidate(d, QUASI_STEADY)
        assert EFFECT in named["aliases"] or EFFECT in verdict["explanation"], verdict
    candidate = _candidate(d, EFFECT)
    z = candidate["parameters"][f"{EFFECT}.z"]["value"]
    lag = fin_lag.lag_time_s(z)
    assert abs(lag - fin_lag.TAU_S) <= LAG_TOLERANCE * fin_lag.TAU_S, (lag, candidate)


def test_the_turbulent_replicate_confirms_it_or_is_inconclusive():
    """The replicate confirms it, or is inconclusive: it lacked the power (below 0.8) to show
    the effect at its fitted size; it never refutes it (a replicate with the power that the
    effect does not help)."""
    d = _diagnosis(True)
    named = _candidate(d, d["verdict"]["missing_effect"] or EFFECT)
    (replicate,) = named["replication"]
    assert replicate["verdict"] in ("confirmed", "inconclusive"), replicate
    if replicate["verdict"] == "inconclusive":
        assert replicate["power"] < 0.8, replicate


def test_on_the_stock_aircraft_it_names_nothing():
    d = _diagnosis(False)
    assert d["verdict"]["missing_effect"] is None, (d["verdict"], _summary(d))


def test_the_effect_lowers_jrms_on_the_manoeuvre_not_fitted():
    """Add the named effect with its fitted parameters, refit (POST /v1/fit), verify both
    fits on the 3-2-1-1 and doublet (POST /v1/verify): Jrms falls."""
    d = _diagnosis(True)
    effect = d["verdict"]["missing_effect"] or EFFECT
    params = {
        k.split(".", 1)[1]: v["value"] for k, v in _candidate(d, effect)["parameters"].items()
    }
    measurement = _measurement_json(fin_lag.sweep_records(True))
    start = {"aircraft": _aircraft(), "effects": [{"name": effect, "params": params}]}
    with_effect = _post("/v1/fit", {"model": start, "measurement": measurement})["model"]
    record = _record_json(fin_lag.verification_record(True))
    jrms = {
        key: _post("/v1/verify", {"model": model, "record": record})["jrms"]
        for key, model in (("without", d["baseline_model"]), ("with", with_effect))
    }
    assert jrms["with"] < jrms["without"], jrms
