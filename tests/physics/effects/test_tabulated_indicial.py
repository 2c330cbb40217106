"""``tabulated_indicial`` against the seed's analytic transfers and direct Fourier integrals.

Seed eq. 2 and the exponential part of eq. 1 have closed-form transfers (eq. 14); sampled
densely, the table's transform must approach them as the square of the sample spacing. A
table in the style of seed Fig. 1 (eq. 1 away from its singular point, straight lines across
it, the steady value after three chords) is checked against ``scipy.integrate.quad`` of the
interpolated table: ``H = f_end + j omega int_0^t_end (f(t) - f_end) exp(-j omega t) dt``.
"""

import numpy as np
import pytest
from scipy import integrate

from app.physics.aircraft import NAVION
from app.physics.effects import tabulated_indicial
from app.physics.effects.tabulated_indicial import TabulatedIndicial, step_transform
from app.physics.effects.unsteady_sidewash import UnsteadySidewash
from app.physics.effects.unsteady_tail_sideforce import UnsteadyTailSideforce
from app.physics.errors import EffectConflictError, ParameterError
from app.physics.model import LateralModel
from app.physics.modes import modes

a = NAVION
Y, Z, F, G, H = 0.151, 0.680, 0.318, 3.04, 1.330  # MODEL.md: seed eqs. 1-2
TAIL_RATE = 2.0 * Z * a.V / a.tail_chord  # 1/s, seed eq. 2
SIDEWASH_RATE = H * a.V / a.wing_chord  # 1/s, exponential part of seed eq. 1
T0 = 2.0 * (a.lv - a.wing_chord) / a.V  # s, singular point of seed eq. 1
CHORD_TIME = a.wing_chord / a.V  # s to travel one wing chord
S = 1j * np.logspace(-2, 2, 400)  # rad/s
SAMPLES = 2000  # a dense table: the interpolation error is below 1e-5 here
DENSE_TOLERANCE = 1e-4  # relative, against the closed forms
QUAD_TOLERANCE = 1e-9  # relative, against the numerical Fourier integral


def _tail_table(samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Seed eq. 2 sampled uniformly over 0.3 s (31 time constants)."""
    t = np.linspace(0.0, 0.3, samples)
    return t, a.Cy_beta_v * (1.0 - Y * np.exp(-TAIL_RATE * t))


def _tail_transfer(s):
    return a.Cy_beta_v * (1.0 - Y * s / (s + TAIL_RATE))  # seed eq. 14, Hy


def _worst(got, expected) -> float:
    return float(np.max(np.abs(got - expected) / np.abs(expected)))


def test_dense_tail_table_matches_seed_eq_2_transfer():
    assert _worst(step_transform(S, *_tail_table(SAMPLES)), _tail_transfer(S)) < DENSE_TOLERANCE


def test_tail_table_error_falls_as_the_square_of_the_spacing():
    errors = [
        _worst(step_transform(S, *_tail_table(n)), _tail_transfer(S)) for n in (250, 500, 1000)
    ]

    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    # each halving of the spacing (n - 1 intervals double, nearly) divides the error by ~4
    assert np.all((ratios > 3.7) & (ratios < 4.3)), errors


def test_tail_table_transform_holds_off_the_imaginary_axis():
    """Root finding evaluates the table at complex ``s``; the closed form holds for
    ``Re s > -TAIL_RATE``."""
    s = np.array([-0.4 + 5.0j, -3.0 + 1.0j, 2.0 + 0.0j, -8.0 - 20.0j])

    assert _worst(step_transform(s, *_tail_table(SAMPLES)), _tail_transfer(s)) < DENSE_TOLERANCE


def test_dense_sidewash_table_matches_the_exponential_part_of_seed_eq_1():
    t = np.linspace(0.0, 0.6, 4 * SAMPLES)  # 34 time constants; steeper start (G = 3.04)
    table = a.dsigma_dbeta * (1.0 - G * np.exp(-SIDEWASH_RATE * t))
    expected = a.dsigma_dbeta * (1.0 - G * S / (S + SIDEWASH_RATE))
    # the same through the catalog's analytic effect with its singular term switched off
    analytic = LateralModel(a, (UnsteadySidewash({"F": 0.0}),)).terms(S).sidewash

    assert _worst(analytic, expected) < 1e-13
    assert _worst(step_transform(S, t, table), expected) < DENSE_TOLERANCE


def _fig1_table() -> tuple[np.ndarray, np.ndarray]:
    """Seed eq. 1 outside one chord of travel either side of ``T0``, joined linearly across
    it, and the steady value once the wake is three chords past ``T0`` (seed Fig. 1)."""
    before = np.linspace(0.0, T0 - CHORD_TIME, 25)
    after = np.linspace(T0 + CHORD_TIME, T0 + 3.0 * CHORD_TIME, 8)[:-1]
    t = np.concatenate([before, after])
    eq_1 = a.dsigma_dbeta * (
        1.0 - F / (a.lv / a.wing_chord - 1.0 - a.V * t / (2.0 * a.wing_chord))
        - G * np.exp(-SIDEWASH_RATE * t)
    )  # fmt: skip
    return np.append(t, T0 + 3.0 * CHORD_TIME), np.append(eq_1, a.dsigma_dbeta)


def _quad_transfer(t: np.ndarray, f: np.ndarray, omega: float) -> complex:
    """``f_end + j omega int (f - f_end) exp(-j omega t) dt`` of ``np.interp``, per segment."""

    def g(x):
        return np.interp(x, t, f) - f[-1]

    integral = 0j
    if t[0] > 0.0:
        integral += (f[0] - f[-1]) * (1.0 - np.exp(-1j * omega * t[0])) / (1j * omega)
    for lo, hi in zip(t[:-1], t[1:], strict=True):
        cos = integrate.quad(g, lo, hi, weight="cos", wvar=omega, epsabs=1e-15, epsrel=1e-13)
        sin = integrate.quad(g, lo, hi, weight="sin", wvar=omega, epsabs=1e-15, epsrel=1e-13)
        integral += cos[0] - 1j * sin[0]
    return f[-1] + 1j * omega * integral


@pytest.mark.parametrize("omega", [0.05, 0.7, 3.0, 5.0, 12.0, 60.0])
@pytest.mark.parametrize("shift_s", [0.0, 0.01])
def test_fig1_style_table_matches_a_numerical_fourier_integral(omega, shift_s):
    t, f = _fig1_table()
    t = t + shift_s  # a table that starts late holds its first value from t = 0

    expected = _quad_transfer(t, f, omega)

    assert abs(step_transform(np.array([1j * omega]), t, f)[0] - expected) < QUAD_TOLERANCE * abs(
        expected
    )


def test_transform_tends_to_the_last_value_at_zero_frequency():
    t, f = _fig1_table()

    got = step_transform(np.array([0.0, 1e-9j, 1e-6j]), t, f)

    np.testing.assert_allclose(got, a.dsigma_dbeta, rtol=1e-5)
    assert got[0] == pytest.approx(a.dsigma_dbeta, rel=1e-14)


def test_chunked_evaluation_gives_the_same_transform(monkeypatch):
    t, f = _tail_table(300)
    whole = step_transform(S, t, f)

    monkeypatch.setattr(tabulated_indicial, "CHUNK_ELEMENTS", 1000)

    np.testing.assert_allclose(step_transform(S, t, f), whole, rtol=1e-13)


def _tail_effect(k: float = 1.0) -> TabulatedIndicial:
    t, f = _tail_table(SAMPLES)
    return TabulatedIndicial({"k": k}, replaces_term="tail_sideforce", time_s=t.tolist(),
                             value=f.tolist())  # fmt: skip


def test_model_with_tail_table_matches_the_seed_unsteady_model():
    omega = np.logspace(-2, 2, 300)
    sidewash = UnsteadySidewash()
    seed = LateralModel(a, (sidewash, UnsteadyTailSideforce())).frequency_response(omega)[:4, 0]

    tabulated = LateralModel(a, (sidewash, _tail_effect())).frequency_response(omega)[:4, 0]

    assert _worst(tabulated, seed) < DENSE_TOLERANCE


def test_model_with_tail_table_has_the_seed_modes():
    seed = modes(LateralModel(a, (UnsteadyTailSideforce(),)))

    tabulated = modes(LateralModel(a, (_tail_effect(),)))

    assert all(m.converged for m in tabulated)
    np.testing.assert_allclose([m.eigenvalue for m in tabulated], [m.eigenvalue for m in seed],
                               rtol=1e-5)  # fmt: skip


def test_scale_multiplies_the_tabulated_term():
    terms = LateralModel(a, (_tail_effect(0.5),)).terms(S)

    assert _worst(terms.tail_sideforce, 0.5 * _tail_transfer(S)) < DENSE_TOLERANCE


def test_sidewash_table_conflicts_with_the_analytic_sidewash():
    t, f = _fig1_table()
    table = TabulatedIndicial(replaces_term="sidewash", time_s=t, value=f)

    with pytest.raises(EffectConflictError, match="sidewash") as error:
        LateralModel(a, (UnsteadySidewash(), table))

    assert error.value.field == "tabulated_indicial"
    assert (table.replaces, TabulatedIndicial.replaces) == ("sidewash", None)


def test_tail_table_conflicts_with_the_analytic_tail_sideforce_only():
    LateralModel(a, (UnsteadySidewash(), _tail_effect()))  # different terms: accepted

    with pytest.raises(EffectConflictError, match="tail_sideforce"):
        LateralModel(a, (_tail_effect(), UnsteadyTailSideforce()))


GOOD = {"replaces_term": "sidewash", "time_s": [0.0, 0.1, 0.2, 0.3], "value": [0.3, 0.1, 0.0, -0.1]}
BAD_SETTINGS = [
    ({"time_s": [0.0, 0.1, 0.2], "value": [1.0, 0.5, 0.0]}, "time_s", "4 to 20000"),
    ({"time_s": [0.0, 0.2, 0.1, 0.3]}, "time_s", "strictly increasing"),
    ({"time_s": [0.0, 0.1, 0.1, 0.3]}, "time_s", "strictly increasing"),
    ({"time_s": [-0.1, 0.1, 0.2, 0.3]}, "time_s", ">= 0"),
    ({"time_s": [0.0, 0.1, float("nan"), 0.3]}, "time_s", "finite"),
    ({"value": [0.3, 0.1, 0.0]}, "value", "list of 4 numbers"),
    ({"value": [0.3, 0.1, float("inf"), 0.0]}, "value", "finite"),
    ({"value": "flat"}, "value", "numbers"),
    ({"replaces_term": "downwash"}, "replaces_term", "sidewash"),
    ({"scale": 2.0}, "scale", "unknown setting"),
]


@pytest.mark.parametrize(("change", "field", "message"), BAD_SETTINGS)
def test_bad_table_raises_parameter_error_naming_the_field(change, field, message):
    with pytest.raises(ParameterError, match=message) as error:
        TabulatedIndicial(**{**GOOD, **change})

    assert error.value.field == f"tabulated_indicial.{field}"


@pytest.mark.parametrize("missing", ["replaces_term", "time_s", "value"])
def test_missing_table_setting_is_named(missing):
    settings = {k: v for k, v in GOOD.items() if k != missing}

    with pytest.raises(ParameterError, match="required") as error:
        TabulatedIndicial(**settings)

    assert error.value.field == f"tabulated_indicial.{missing}"
