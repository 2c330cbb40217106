"""The equation-error start of the output-error fit: the filtered state equation holds at the
truth (a linear filter commutes with a linear system), within the central difference's
truncation; and the start applies only where it can."""

import numpy as np

from app.identification.equation_error import (
    STATES,
    _EquationErrorProblem,
    _filtered,
    equation_error_start,
    input_band,
)
from app.identification.fit import Budget, default_free
from app.identification.output_error import _prepare, fit_output_error, recorded_pairs
from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG
from app.physics.model import LateralModel
from tests.identification import test_output_error as closed_loop


def _clean_record():
    """The closed-loop T37 leveller record of test_output_error, without any noise (scipy's
    lsim of the model's state space: independent of the code under test)."""
    noise, closed_loop.NOISE = closed_loop.NOISE, {k: 0.0 for k in closed_loop.NOISE}
    try:
        return closed_loop.closed_loop_record(2, surface_noise=0.0)
    finally:
        closed_loop.NOISE = noise


def test_filtered_state_equation_holds_at_the_truth_within_the_difference_truncation() -> None:
    """At the truth each weighted equation residual (a fraction of its derivative's RMS) is
    below ``(w dt)^2 / 6``, the central difference's relative error at the top of the input
    band ``w`` (0.64 % at 9.8 rad/s, 50 Hz; measured 0.09-0.2 %); at the 20 % perturbed start
    it is ten times the truth's or more for the equations the free derivatives enter
    (measured 17-90 times)."""
    record = _clean_record()
    (r,), _, _ = _prepare([record], closed_loop.TRIM)
    free = default_free(closed_loop.TRUTH, recorded_pairs([record]))
    filtered = _filtered(r.dt, r.inputs, dict(zip(r.outputs, r.measured, strict=True)))
    problem = _EquationErrorProblem(closed_loop.TRUTH, [filtered], free, {})
    bound = (input_band(r.dt, r.inputs) * r.dt) ** 2 / 6

    def rms(model: LateralModel) -> np.ndarray:
        theta = np.array([model.parameter_values()[n] for n in free])
        residual = problem.data_residuals(theta).reshape(len(STATES), -1)
        return np.sqrt(np.mean(residual**2, axis=1))

    at_truth, at_start = rms(closed_loop.TRUTH), rms(closed_loop._perturbed(2))
    assert np.all(at_truth < bound)
    assert np.all(at_start[:3] > 10 * at_truth[:3])  # beta, p, r: phi' = p has no free derivative


def test_no_start_without_a_state_space_or_a_measured_state() -> None:
    """An unsteady airframe term (on the Navion's seed tail) has no finite state space; a
    record without ``phi`` lacks a state: the fit then starts from the given values, and says
    so."""
    record = closed_loop.closed_loop_record(3)
    (r,), _, _ = _prepare([record], closed_loop.TRIM)
    outputs = dict(zip(r.outputs, r.measured, strict=True))
    unsteady = LateralModel(NAVION, (CATALOG["unsteady_tail_sideforce"](),))
    names = ("Cl_p", "Cn_r")
    assert equation_error_start(unsteady, [(r.dt, r.inputs, outputs)], names, {},
                                Budget(10, 10)) is None  # fmt: skip
    without_phi = {k: v for k, v in outputs.items() if k != "phi"}
    assert equation_error_start(closed_loop.TRUTH, [(r.dt, r.inputs, without_phi)], names, {},
                                Budget(10, 10)) is None  # fmt: skip
    lacking = closed_loop.TimeRecord(record.t, record.delta_a,
                                     {k: v for k, v in record.outputs.items() if k != "phi"},
                                     delta_r=record.delta_r)  # fmt: skip
    result = fit_output_error(closed_loop.TRUTH, [lacking], list(names), trim=closed_loop.TRIM)
    assert result.start == "given"


def test_a_far_start_is_replaced_by_the_equation_error_estimate() -> None:
    """From a start 50 % off on Cl_p, Cn_r, Cl_da, the equation-error estimate has the lower
    output-error cost (it is close to the truth on this record): the fit starts there."""
    record = closed_loop.closed_loop_record(4)
    truth = closed_loop.TRUTH.parameter_values()
    names = ["Cl_p", "Cn_r", "Cl_da"]
    far = closed_loop.TRUTH.with_values({n: 1.5 * truth[n] for n in names})
    result = fit_output_error(far, [record], names, trim=closed_loop.TRIM, time_limit_s=30)
    assert result.start == "equation_error"
    assert result.fit.status == "converged"
    for name, estimate in result.fit.estimates.items():
        assert abs(estimate.value - truth[name]) < 4 * estimate.std, name
