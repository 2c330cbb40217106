"""The diagnosis FINDS what a JSBSim flight has and the imported model lacks.

The product's promise: "compare the model with measurements, see where it fails, learn which
physical effect is missing, add it, and watch the error fall". ``test_jsbsim_diagnosis.py``
checks that the diagnosis names nothing a JSBSim aircraft lacks; here each flight has one
effect hidden in it (:mod:`tests.importers.jsbsim_hidden`: inserted by the harness around
JSBSim, not in the imported model), on the propeller aircraft the importer takes through
JSBSim's full trim (``J3Cub`` 100 ft/s, ``pa28`` 140 ft/s, 3000 ft). Each case: a clean 120 s
aileron sweep and a clean 120 s rudder sweep, the composite estimate over 0.3-10 rad/s, the
diagnosis from the imported model (its free parameters refitted), then:

- the verdict names the right effect (for the sensor lag: out of catalog, on ``p`` alone);
- its fitted size is within :data:`SIZE_TOLERANCE` (10 %) of the truth. Why 10 %: it is the
  diagnosis' own accuracy of a parameter (D3, CIFER's), and the model's structural error on
  these aircraft (JSBSim's propeller couples the longitudinal motion in: 0.2-0.6 dB,
  1.6-2.7 deg, ``docs/model.md``) is up to 2.7 deg, i.e. 4.7 ms of delay at 10 rad/s, 8 % of
  the 60 ms delay, which the free derivatives and the effect's parameter trade between them;
- adding it (with its fitted parameters) and refitting lowers the chi-square and J the
  diagnosis reports, and the next diagnosis names nothing.

The null control: the same flights without a hidden effect name nothing (both aircraft).

Measured (``python -m reports.jsbsim_hidden``): the delay is named and removed;
the sensor lag is located in ``p`` and its proposal removes it; the actuator lag is the one
acceptable candidate, sized within 3 %, removing the misfit, and named (it was
``out_of_catalog`` until the verdict stopped weighing a correction outside the catalog against
a candidate that leaves nothing beyond the noise and the tolerance). In light turbulence (the last
test): the null names nothing; the delay is named on both (pa28 52.3 +- 3.0 ms, J3Cub 55.9 +-
8.0 ms, truth 60: the propeller's structural misfit trades a few ms into tau through the free
Cl_p, Cl_da, and the standard errors, corrected for the residuals' correlation along frequency,
cover it); the actuator lag is named on the pa28 (70.7 +- 6.6 ms), not determined on the J3Cub
(xfail); the sensor lag is out of catalog on p on the pa28, unseen on the J3Cub (xfail).
"""

import math

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from app.identification.compare import compare_model  # noqa: E402
from app.identification.diagnose import diagnose  # noqa: E402
from app.identification.fit import fit  # noqa: E402
from app.physics.model import LateralModel  # noqa: E402
from app.schemas.model import EffectSpec  # noqa: E402
from tests.importers.jsbsim_diagnosis import BAND, iterate  # noqa: E402
from tests.importers.jsbsim_hidden import (  # noqa: E402
    TRIMS,
    TRUTH,
    imported_model,
    measurement,
)

SIZE_TOLERANCE = 0.10  # relative: see the module docstring
NAMED = ("missing_confirmed", "missing_single_record")


def _steps(history) -> list[tuple]:
    return [
        (s.diagnosis.kind, s.effect, s.parameters, round(s.reduced_chi_square, 3), round(s.J, 2))
        for s in history
    ]


@pytest.mark.parametrize("trim", list(TRIMS))
def test_the_null_control_names_nothing(trim):
    """The same two sweeps, nothing hidden: the propeller's longitudinal coupling, outside the
    model, is not mistaken for an effect (reduced chi-square 0.14 J3Cub, 0.18 pa28)."""
    history = iterate(imported_model(trim), measurement(trim, None), max_steps=2)
    assert len(history) == 1 and history[0].effect is None, _steps(history)
    assert history[0].diagnosis.kind == "nothing_missing", history[0].diagnosis.explanation


@pytest.mark.parametrize("trim", list(TRIMS))
def test_a_hidden_time_delay_is_named_sized_and_removed(trim):
    """60 ms on both commands: ``time_delay`` named (tau 58.2 ms on both aircraft: the same
    fit on the null records shifted by exactly 60 ms gives the same, so the 3 % is the
    estimate's and the structure's, not the flight's), chi-square and J fall, then nothing."""
    history = iterate(imported_model(trim), measurement(trim, "time_delay"), max_steps=3)
    first = history[0]
    assert first.effect == "time_delay" and first.diagnosis.kind in NAMED, _steps(history)
    tau = first.parameters["time_delay.tau"]
    assert abs(tau - TRUTH["time_delay"]) <= SIZE_TOLERANCE * TRUTH["time_delay"], tau
    assert first.reduced_chi_square_after < first.reduced_chi_square, _steps(history)
    assert first.J_after < first.J, _steps(history)
    assert len(history) == 2 and history[1].effect is None, _steps(history)
    assert history[1].diagnosis.kind == "nothing_missing", history[1].diagnosis.explanation


@pytest.mark.parametrize("trim", list(TRIMS))
def test_a_hidden_actuator_lag_is_the_one_candidate_that_explains_it_and_removes_it(trim):
    """80 ms on the aileron: ``actuator_lag`` is the best acceptable candidate, any other
    (a time delay, which the derivatives the selection holds let through as well) worse by
    more than the verdict's BIC margin, its tau within 10 % (79.5 ms J3Cub), its refit lowers
    chi-square and J, and the diagnosis of the model with it names nothing."""
    model, data = imported_model(trim), measurement(trim, "actuator_lag")
    d = diagnose(model, data)
    acceptable = [c for c in d.ranking if c.acceptable]
    assert acceptable and acceptable[0].effect == "actuator_lag", d.explanation
    assert all(c.delta_bic - acceptable[0].delta_bic > 6.0 for c in acceptable[1:]), d.explanation
    best = acceptable[0]
    tau = best.parameters["actuator_lag.tau"].value
    assert abs(tau - TRUTH["actuator_lag"]) <= SIZE_TOLERANCE * TRUTH["actuator_lag"], tau
    assert best.fit.chi_square_after < d.baseline.chi_square_after
    assert best.comparison.J < d.baseline_comparison.J
    after = diagnose(best.fit.model, data)
    assert after.missing_effect is None and after.kind == "nothing_missing", after.explanation


@pytest.mark.parametrize("trim", list(TRIMS))
def test_a_hidden_actuator_lag_is_named(trim):
    d = diagnose(imported_model(trim), measurement(trim, "actuator_lag"))
    assert d.missing_effect == "actuator_lag" and d.kind in NAMED, (d.kind, d.explanation)


def _proposal_response(proposal: dict, omega: np.ndarray) -> np.ndarray:
    s = 1j * omega
    settings = proposal["settings"]
    k = proposal["params"]["k"]
    N = np.polyval(settings["numerator"], s)
    D = np.polyval(settings["denominator"], s)
    return k * N / D * np.exp(-s * settings.get("delay_s", 0.0))


def equivalent_lag_s(proposal: dict) -> float:
    """The proposal's phase slope at low frequency, ``-d(phase)/d(omega)`` at 0 (s): for
    ``k (n s + 1) / (d s + 1) exp(-s delay)``, ``d - n + delay``; a first-order lag's tau."""
    settings = proposal["settings"]
    numerator, denominator = settings["numerator"], settings["denominator"]
    n = numerator[-2] / numerator[-1] if len(numerator) > 1 else 0.0
    d = denominator[-2] / denominator[-1] if len(denominator) > 1 else 0.0
    return d - n + settings.get("delay_s", 0.0)


@pytest.mark.parametrize("trim", list(TRIMS))
def test_a_hidden_sensor_lag_on_p_is_out_of_catalog_on_p_sized_and_removed(trim):
    """50 ms on the p sensor: no aircraft effect named; out of catalog, "p alone"; the proposal
    (a custom_transfer on output:p) is within 10 % of the true lag as an equivalent lag and
    within the diagnosis' tolerance (0.5 dB, 3.8 deg) of its response over the band; added and
    refitted it lowers chi-square and J, and the next diagnosis names nothing.

    The proposal's form is a pole/zero, not a pure lag: pole 17.9/16.8 rad/s (56/60 ms, 12/19 %
    off), zero 197/118 rad/s, the zero's lead of a few deg taking up the structural misfit the
    null flight has too; as an equivalent lag (pole's tau less zero's) it is 50.8/51.1 ms."""
    model, data = imported_model(trim), measurement(trim, "sensor_lag_p")
    d = diagnose(model, data)
    assert d.missing_effect is None and d.kind == "out_of_catalog", d.explanation
    (finding,) = [f for f in d.findings if f.kind == "out_of_catalog"]
    assert "p alone" in finding.explanation, finding.explanation
    proposal = finding.proposal
    assert proposal["settings"]["target"] == "output:p", proposal
    tau = TRUTH["sensor_lag_p"]
    assert abs(equivalent_lag_s(proposal) - tau) <= SIZE_TOLERANCE * tau, proposal
    omega = np.logspace(math.log10(BAND[0]), math.log10(BAND[1]), 200)
    ratio = _proposal_response(proposal, omega) * (tau * 1j * omega + 1.0)
    assert np.max(np.abs(20.0 * np.log10(np.abs(ratio)))) <= d.tolerance.magnitude_db, proposal
    assert np.max(np.abs(np.degrees(np.angle(ratio)))) <= d.tolerance.phase_deg, proposal
    effect = EffectSpec.model_validate(proposal).to_effect()
    refit = fit(LateralModel(model.aircraft, (*model.effects, effect)), data)
    assert refit.chi_square_after < d.baseline.chi_square_after
    assert compare_model(refit.model, data).J < d.baseline_comparison.J
    after = diagnose(refit.model, data)
    assert after.missing_effect is None and after.kind == "nothing_missing", after.explanation


# --- In light turbulence -----------------------------------------------------------------
# The same sweeps 4 times larger in JSBSim's MIL-F-8785C turbulence of severity 1 ("light",
# seeded), as jsbsim_diagnosis.turbulent_measurement: on these slow, light aircraft it leaves
# only 5 (J3Cub) and 7 (pa28) of the 10 pairs coherent enough to keep. The gusts are process
# noise, whose effect on a fitted parameter the fit states as its standard error: the size
# tolerance is 10 % or 3 standard errors, the larger.

TURBULENT_XFAIL = {
    ("J3Cub", "actuator_lag"): (
        "not_determined: actuator_lag lowers chi-square 260.2 -> 215.8 (p = 5.6e-5) but tau "
        "= 119 +- 34 ms (truth 80) is not determined (standard error > 20 %); only 5 pairs kept"
    ),
    ("J3Cub", "sensor_lag_p"): (
        "nothing_missing: reduced chi-square 1.28 with p/delta_r dropped (coherence), the lag "
        "on p/delta_a alone is within the tolerance (0.5 dB, 3.8 deg) of the gusts' scatter"
    ),
}


def _turbulent_cases():
    for trim in TRIMS:
        for hidden in (None, *TRUTH):
            reason = TURBULENT_XFAIL.get((trim, hidden))
            marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
            yield pytest.param(trim, hidden, marks=marks, id=f"{trim}-{hidden}")


@pytest.mark.parametrize(("trim", "hidden"), list(_turbulent_cases()))
def test_in_light_turbulence(trim, hidden):
    from tests.importers.jsbsim_hidden import turbulent_measurement

    model, data = imported_model(trim), turbulent_measurement(trim, hidden)
    if hidden == "sensor_lag_p":
        d = diagnose(model, data)
        assert d.missing_effect is None and d.kind == "out_of_catalog", d.explanation
        (finding,) = [f for f in d.findings if f.kind == "out_of_catalog"]
        assert "p alone" in finding.explanation, finding.explanation
        assert finding.proposal["settings"]["target"] == "output:p", finding.proposal
        tau = TRUTH[hidden]
        assert abs(equivalent_lag_s(finding.proposal) - tau) <= SIZE_TOLERANCE * tau
        effect = EffectSpec.model_validate(finding.proposal).to_effect()
        refit = fit(LateralModel(model.aircraft, (*model.effects, effect)), data)
        assert refit.chi_square_after < d.baseline.chi_square_after
        assert compare_model(refit.model, data).J < d.baseline_comparison.J
        after = diagnose(refit.model, data)
        assert after.missing_effect is None, after.explanation
        return
    history = iterate(model, data, max_steps=3)
    first = history[0]
    if hidden is None:
        assert len(history) == 1 and first.effect is None, _steps(history)
        return
    assert first.effect == hidden and first.diagnosis.kind in NAMED, _steps(history)
    (estimate,) = next(c for c in first.diagnosis.ranking if c.effect == hidden).parameters.values()
    tolerance = max(SIZE_TOLERANCE * TRUTH[hidden], 3.0 * estimate.std)
    assert abs(estimate.value - TRUTH[hidden]) <= tolerance, (estimate, tolerance)
    assert first.reduced_chi_square_after < first.reduced_chi_square, _steps(history)
    assert first.J_after < first.J, _steps(history)
    assert len(history) == 2 and history[1].effect is None, _steps(history)
