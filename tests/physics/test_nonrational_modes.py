"""Modes of a non-rational model against an analytic equivalent: a tabulated seed eq. 2.

The seed's tail side force ``dCy_v(t) = Cy_beta_v [1 - y exp(-lam t)]``, ``lam = 2 z V / cv``
(seed eq. 2), tabulated and used through ``tabulated_indicial``, must give the modes of the
analytic ``unsteady_tail_sideforce`` (a rational term: ``Hy = Cy_beta_v [1 - y s / (s + lam)]``)
to within what the interpolation error allows, whatever the length of the table: the 2 s, 20 s
and 200 s tables are the same function on the frequency axis, and so must be their modes.

The tolerance is derived, not tuned. With the root ``s = sigma + j omega`` and ``g = f - f_end``,
linear interpolation errs by at most ``h^2 / 8 max|g''|`` on a segment of length ``h``, and
``|g''| = lam^2 y |Cy_beta_v| exp(-lam t)``; the transform ``s L[f](s)`` weighs the error by
``|s| exp(-sigma t)``, so its error is at most
``|s| sum_k h_k^3 / 8 lam^2 y |Cy_beta_v| exp(-lam t_k - sigma t_(k+1))`` (seed eq. 2's tail after
the table, ``exp(-lam T) < 1e-90``, adds nothing). The root moves by ``|ds / dln Hy|`` times the
relative error of the term; ``ds / dln Hy`` is taken from the analytic model by scaling
``Cy_beta_v``, which scales ``Hy`` alone. A factor 2 covers the first-order expansion.
"""

import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects.tabulated_indicial import SETTLED_TOLERANCE, TabulatedIndicial
from app.physics.effects.unsteady_tail_sideforce import UnsteadyTailSideforce
from app.physics.model import LateralModel
from app.physics.modes import Mode, modes
from tests.reference import NAVION_NUMBERS

N = NAVION_NUMBERS
Y, Z = 0.151, 0.680  # docs/model.md: seed eq. 2
LAM = 2.0 * Z * N["V"] / N["tail_chord"]  # 1/s: 105.3, time constant 9.5 ms
AMPLITUDE = Y * abs(N["Cy_beta_v"])  # the lagging part of dCy_v, per rad
TRANSIENT_S = 40.0 / LAM  # 0.38 s: exp(-40) y = 6e-19, below the round-off of dCy_v
LENGTHS_S = (2.0, 20.0, 200.0)
SPACINGS_S = (2e-3, 1e-3, 5e-4)  # over the transient: 0.21, 0.11 and 0.05 time constants
TAIL_RATIO = 1.05  # spacing growth after the transient, where the table is flat
SAFETY = 2.0  # first-order expansion of the root in the term's error


def _times(length_s: float, spacing_s: float) -> np.ndarray:
    """Uniform ``spacing_s`` over the transient, then spacings growing by 5 % to the end."""
    transient = np.arange(0.0, TRANSIENT_S, spacing_s)
    gaps = spacing_s * TAIL_RATIO ** np.arange(1, 2000)
    tail = transient[-1] + np.cumsum(gaps)
    return np.append(np.concatenate([transient, tail[tail < length_s]]), length_s)


def _eq_2(t: np.ndarray) -> np.ndarray:
    return N["Cy_beta_v"] * (1.0 - Y * np.exp(-LAM * t))


def _with_round_off(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """The table as a solver that stops at its round-off writes it: once settled, each value
    one unit in the last place either side of the final value, or on it (seeded)."""
    rng = np.random.default_rng(7)
    flicker = f.copy()
    settled = np.flatnonzero(t > TRANSIENT_S)[:-1]  # the last value is the final value
    towards = np.where(rng.integers(0, 2, settled.size) == 1, np.inf, -np.inf)
    moved = np.nextafter(f[settled], towards)
    flicker[settled] = np.where(rng.integers(0, 3, settled.size) == 0, f[settled], moved)
    return flicker


def _table_model(t: np.ndarray, f: np.ndarray) -> LateralModel:
    table = TabulatedIndicial(replaces_term="tail_sideforce", time_s=t.tolist(), value=f.tolist())
    return LateralModel(NAVION, (table,))


def _by_name(found: list[Mode]) -> dict[str, Mode]:
    return {mode.name: mode for mode in found}


ANALYTIC = _by_name(modes(LateralModel(NAVION, (UnsteadyTailSideforce(),))))


def _root_sensitivity(name: str) -> complex:
    """``ds / dln Hy`` of the analytic model's mode ``name``, 1/s."""
    step = 1e-6
    scaled = NAVION.with_values(Cy_beta_v=NAVION.Cy_beta_v * (1.0 + step))
    moved = _by_name(modes(LateralModel(scaled, (UnsteadyTailSideforce(),))))[name]
    return (moved.eigenvalue - ANALYTIC[name].eigenvalue) / step


def _hy(s: complex) -> complex:
    return N["Cy_beta_v"] * (1.0 - Y * s / (s + LAM))


def _tolerance(name: str, t: np.ndarray) -> float:
    """Bound of the table's root error (module docstring), 1/s, plus the settled tail's
    replacement by the final value (values within ``SETTLED_TOLERANCE`` of it; the true
    ``g`` is below that from ``t_settle`` on and decays at ``lam``)."""
    s = ANALYTIC[name].eigenvalue
    sigma = s.real
    h = np.diff(t)
    interpolation = abs(s) * np.sum(
        h**3 / 8.0 * LAM**2 * AMPLITUDE * np.exp(-LAM * t[:-1] - sigma * t[1:])
    )
    floor = SETTLED_TOLERANCE * abs(N["Cy_beta_v"])
    after = np.searchsorted(t, np.log(AMPLITUDE / floor) / LAM)  # first sample with |g| <= floor
    settled = abs(s) * floor * np.exp(-sigma * t[after]) * (h[after - 1] + 1.0 / (LAM + sigma))
    relative = (interpolation + settled) / abs(_hy(s))
    return SAFETY * abs(_root_sensitivity(name)) * relative


TABLES = [
    pytest.param(length, spacing, noisy, id=f"{length:g}s-h{spacing:g}{'-roundoff' * noisy}")
    for length in LENGTHS_S
    for spacing in SPACINGS_S
    for noisy in (False, True)
]


@pytest.mark.parametrize(("length_s", "spacing_s", "round_off"), TABLES)
def test_tabulated_eq_2_has_the_analytic_modes_whatever_the_table_length(
    length_s, spacing_s, round_off
):
    t = _times(length_s, spacing_s)
    f = _eq_2(t)
    if round_off:
        f = _with_round_off(t, f)

    found = _by_name(modes(_table_model(t, f)))

    assert set(found) == set(ANALYTIC)
    for name, mode in found.items():
        error = abs(mode.eigenvalue - ANALYTIC[name].eigenvalue)
        assert mode.converged, (name, mode)
        assert error <= _tolerance(name, t), (name, error, _tolerance(name, t))


def test_dutch_roll_error_falls_as_the_square_of_the_spacing():
    errors = []
    for spacing in SPACINGS_S:
        t = _times(2.0, spacing)
        dutch_roll = _by_name(modes(_table_model(t, _eq_2(t))))["dutch_roll"]
        errors.append(abs(dutch_roll.eigenvalue - ANALYTIC["dutch_roll"].eigenvalue))

    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 3.5) & (ratios < 4.5)), errors  # halving h quarters the error


def test_the_three_lengths_agree_on_the_frequency_axis():
    """The premise: the tables differ on the axis by nothing the response could show."""
    s = 1j * np.logspace(-2, 2, 200)
    transforms = []
    for length in LENGTHS_S:
        t = _times(length, SPACINGS_S[-1])
        transforms.append(_table_model(t, _with_round_off(t, _eq_2(t))).terms(s).tail_sideforce)

    for other in transforms[1:]:
        np.testing.assert_allclose(other, transforms[0], rtol=1e-13, atol=0)


@pytest.mark.parametrize("residual", [1e-8, 1e-6, 1e-4])
@pytest.mark.parametrize("length_s", [20.0, 200.0])
def test_a_tail_that_never_settles_gives_a_dutch_roll_said_not_converged(length_s, residual):
    """A solver's residual left in the tail (relative to ``Cy_beta_v``, seeded): the same
    table as before on the axis within ``residual``, but off it, at the Dutch roll, its tail
    weighs up to ``exp(0.56 length_s)``. Before the fix the 20 s table with a 1e-4 residual
    gave a damping ratio of 0.062 (analytic 0.115) with ``converged`` true."""
    t = _times(length_s, 1e-3)
    f = _eq_2(t)
    tail = t > TRANSIENT_S
    tail[-1] = False  # the last value is the final value
    f[tail] += residual * abs(N["Cy_beta_v"]) * np.random.default_rng(1).standard_normal(tail.sum())

    dutch_roll = _by_name(modes(_table_model(t, f)))["dutch_roll"]

    error = abs(dutch_roll.eigenvalue - ANALYTIC["dutch_roll"].eigenvalue)
    assert not dutch_roll.converged, (error, dutch_roll)
    assert dutch_roll.reason
