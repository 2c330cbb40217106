"""The model with its aileron loop closed, against python-control and the closed-loop
equations solved at each frequency."""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.channels import INPUTS, STATES
from app.physics.closed_loop import Feedback, close_loop, closed_loop_response
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.physics.state_space import realise

OMEGA = np.logspace(-2, 2, 200)  # rad/s
AIRCRAFT = NAVION.with_values(Cy_dr=0.1, Cl_dr=0.01, Cn_dr=-0.07)
UNSTEADY = tuple(CATALOG[name]() for name in SEED_UNSTEADY)
LEVELLER = Feedback(k_beta=0.1, k_p=0.2, k_r=-0.3, k_phi=0.5)  # rad/rad, rad per rad/s


def relative_error(response: np.ndarray, reference: np.ndarray) -> float:
    """Largest error over frequency of each row, a fraction of the row's largest magnitude."""
    scale = np.max(np.abs(reference), axis=-1, keepdims=True)
    return float(np.max(np.abs(response - reference) / scale))


@pytest.mark.parametrize(
    "effects",
    [(), (CATALOG["actuator_lag"](), CATALOG["sideslip_vane_lag"]())],
    ids=["steady", "lags"],
)
def test_closed_loop_matches_python_control_feedback(effects):
    model = LateralModel(AIRCRAFT, effects)
    system = realise(model)
    plant = control.ss(system.A, system.B, system.C, system.D)
    gain = np.zeros((len(INPUTS), 5))
    gain[INPUTS.index("delta_a")] = LEVELLER.row
    loop = control.feedback(plant, gain, sign=-1)  # u = v - gain y
    y = control.frequency_response(loop, OMEGA).frdata[:, INPUTS.index("delta_r")]
    aileron = -np.tensordot(LEVELLER.row, y, axes=1)
    reference = np.concatenate([y, aileron[None]])
    assert relative_error(closed_loop_response(model, OMEGA, LEVELLER), reference) < 1e-9


def test_unsteady_closed_loop_matches_the_equations_solved_at_each_frequency():
    """The seed's non-rational terms: no state space exists, so the reference solves
    ``(s I - A(s) + B_a(s) K) x = B_r(s)`` with the model's own ``s``-dependent matrices."""
    model = LateralModel(AIRCRAFT, UNSTEADY)
    s = 1j * OMEGA
    A, B, C, D = model.state_space(s)
    k = LEVELLER.row[: len(STATES)]
    a_closed = A - B[..., :, :1] * k[None, None, :]
    x = np.linalg.solve(s[:, None, None] * np.eye(4) - a_closed, B[..., :, 1:])[..., 0]
    aileron = -x @ k
    u = np.stack([aileron, np.ones_like(aileron)], -1)
    y = np.einsum("nij,nj->ni", C, x) + np.einsum("nij,nj->ni", D, u)
    reference = np.concatenate([y.T, aileron[None]])
    assert relative_error(closed_loop_response(model, OMEGA, LEVELLER), reference) < 1e-9


def test_no_feedback_leaves_the_open_loop_rudder_response():
    model = LateralModel(AIRCRAFT, UNSTEADY)
    open_loop = model.frequency_response(OMEGA)
    closed = closed_loop_response(model, OMEGA, Feedback())
    assert np.array_equal(closed[:5], open_loop[:, 1])
    assert not np.any(closed[5])


def test_a_loop_closed_on_its_pole_is_refused():
    """A bank-angle gain alone on a pure roll integrator ``p = L delta_a / (s - Lp)``: with
    ``k_phi`` and ``k_p`` chosen, ``1 + K H_a`` vanishes at a chosen frequency."""
    w = 2.0  # rad/s
    h_a = np.zeros((5, 2, 1), dtype=complex)
    h_a[1, 0] = 1.0 / (1j * w)  # p per delta_a, rad/s per rad (a roll integrator)
    h_a[3, 0] = 1.0 / (1j * w) ** 2  # phi
    feedback = Feedback(k_phi=w**2)  # 1 + k_phi / (j w)^2 = 0
    with pytest.raises(PhysicsError, match="pole on the imaginary axis") as caught:
        close_loop(h_a, feedback)
    assert caught.value.field == "feedback"


def test_a_gain_that_is_not_finite_names_itself():
    with pytest.raises(PhysicsError) as caught:
        Feedback(k_p=float("nan"))
    assert caught.value.field == "feedback.k_p"
