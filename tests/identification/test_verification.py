"""Time-domain verification: a record simulated from a known model, with known biases."""

import numpy as np
import pytest

from app.identification.errors import MeasurementError
from app.identification.measurement import TimeRecord
from app.identification.verification import cifer_weights, verdict, verify
from app.physics.aircraft import NAVION
from app.physics.channels import OUTPUTS
from app.physics.model import LateralModel
from app.physics.simulation import simulate

DT = 0.02
T = np.arange(0.0, 20.0, DT) + 100.0  # any start
AIRCRAFT = NAVION.with_values(Cy_dr=0.1, Cl_dr=0.01, Cn_dr=-0.07)
TRUTH = LateralModel(AIRCRAFT)
TRIM = {"delta_a": 0.01, "delta_r": -0.02}  # rad: the recorded inputs include the trim


def manoeuvre() -> tuple[np.ndarray, np.ndarray]:
    """A 3-2-1-1 on the aileron and a doublet on the rudder, deflections from trim."""
    s = T - T[0]
    da = 0.05 * (((s >= 1) & (s < 2.5)) * 1.0 - ((s >= 2.5) & (s < 3.5))
                 + ((s >= 3.5) & (s < 4)) - ((s >= 4) & (s < 4.5)))  # fmt: skip
    dr = 0.04 * (((s >= 8) & (s < 9)) * 1.0 - ((s >= 9) & (s < 10)))
    return da, dr


def record(model: LateralModel = TRUTH, offsets: dict[str, float] | None = None) -> TimeRecord:
    """The model's noise-free response to :func:`manoeuvre`, plus ``offsets`` per output."""
    da, dr = manoeuvre()
    y = simulate(model, DT, np.stack([da, dr])).outputs
    outputs = {o: y[i] + (offsets or {}).get(o, 0.0) for i, o in enumerate(OUTPUTS)}
    return TimeRecord(T, da + TRIM["delta_a"], outputs, delta_r=dr + TRIM["delta_r"])


def test_the_truth_matches_its_own_record():
    result = verify(TRUTH, record())
    assert result.jrms < 1e-6
    assert all(fit.tic < 1e-8 for fit in result.outputs.values())
    assert result.input_trim == pytest.approx(TRIM)
    assert verdict(result).startswith("Jrms = ")
    assert "good" in verdict(result)


def test_a_wrong_derivative_raises_jrms_beyond_the_guideline():
    wrong = LateralModel(AIRCRAFT.with_values(Cn_beta_wf=0.5 * AIRCRAFT.derivative("Cn_beta_wf")))
    right, off = verify(TRUTH, record()), verify(wrong, record())
    assert off.jrms > 1e6 * right.jrms
    assert off.jrms > 1.0
    assert "poor" in verdict(off)


def test_a_known_bias_is_recovered_and_leaves_no_residual():
    offsets = {"r": 0.01, "ay": -0.3}  # rad/s, ft/s^2
    result = verify(TRUTH, record(offsets=offsets))
    for name in OUTPUTS:
        assert result.outputs[name].bias == pytest.approx(offsets.get(name, 0.0), abs=1e-9)
    assert result.jrms < 1e-6


def test_a_linear_drift_is_recovered_when_asked():
    truth = record()
    drifting = dict(truth.outputs, phi=truth.outputs["phi"] + 0.002 + 0.001 * (T - T[0]))
    measured = TimeRecord(T, truth.delta_a, drifting, delta_r=truth.delta_r)
    assert verify(TRUTH, measured).jrms > 0.1
    result = verify(TRUTH, measured, drift=True)
    assert result.outputs["phi"].bias == pytest.approx(0.002, abs=1e-9)
    assert result.outputs["phi"].drift_per_s == pytest.approx(0.001, abs=1e-10)
    assert result.jrms < 1e-6


def test_jrms_weighs_a_residual_in_cifer_units():
    # A bias-free error of 1 deg on beta alone over five outputs: Jrms = sqrt(1 / 5).
    truth = record()
    ones = np.where(np.arange(T.size) % 2 == 0, 1.0, -1.0) / (180 / np.pi)  # +-1 deg, zero mean
    measured = TimeRecord(T, truth.delta_a, dict(truth.outputs, beta=truth.outputs["beta"] + ones),
                          delta_r=truth.delta_r)  # fmt: skip
    assert verify(TRUTH, measured).jrms == pytest.approx(np.sqrt(1 / 5), rel=1e-3)
    assert cifer_weights("si")["ay"] == pytest.approx(1 / 0.3048**2)


def test_a_record_without_outputs_is_refused():
    truth = record()
    with pytest.raises(MeasurementError, match="needs a measured output"):
        verify(TRUTH, TimeRecord(T, truth.delta_a, {}, delta_r=truth.delta_r))
