"""A fin on the whole airframe (docs/model.md (F1)-(F3)): the seed's unsteady tail on any aircraft.

The references are independent of the assembly: a five-state system written out by hand (the
fin's lag as a state) for python-control, and the seed's own split form of the Navion.
"""

import control
import numpy as np
import pytest

from app.physics.aircraft import NAVION, Aircraft
from app.physics.effects import CATALOG
from app.physics.fin import FinShare, helmbold_lift_slope
from app.physics.model import LateralModel
from tests.reference import G_IMPERIAL, WHOLE_AIRFRAME, written_out_state_space

FIN = {"tail_area": 38.0, "tail_chord": 4.4, "lv": 19.5, "Zv": 3.1, "Cy_beta_v": -2.6}
OMEGA = np.geomspace(0.05, 60.0, 300)  # rad/s


def _whole(**fin: float) -> Aircraft:
    return Aircraft(tail="none", **WHOLE_AIRFRAME, **fin)


def _unsteady(aircraft: Aircraft, *names: str, **params: dict) -> LateralModel:
    return LateralModel(aircraft, tuple(CATALOG[n](params.get(n)) for n in names))


def test_a_fin_leaves_the_steady_responses_of_the_whole_airframe_unchanged():
    bare = LateralModel(_whole()).frequency_response(OMEGA)
    finned = LateralModel(_whole(**FIN, dsigma_dbeta=-0.1, wing_chord=5.0))

    np.testing.assert_allclose(finned.frequency_response(OMEGA), bare, rtol=1e-12, atol=0)
    # the unsteady terms vanish at s = 0: A(0) of the fin's lag is the steady A
    lagged = _unsteady(finned.aircraft, "unsteady_tail_sideforce")
    np.testing.assert_allclose(lagged.state_space(0.0)[0], finned.state_space(0.0)[0], rtol=1e-12)


def test_the_fin_lag_is_python_controls_five_state_system():
    """``Hy = Cy_v [1 - y s / (s + a)]`` with no sidewash adds ``-(Sv/S) Cy_v y (beta - a w)``
    to the fin's side force (and its arms' moments), ``w' = -a w + beta`` (docs/model.md (F1))."""
    y, z = 0.7, 0.25
    aircraft = _whole(**FIN)
    a = 2 * z * aircraft.V / FIN["tail_chord"]
    A4, B4, C4, D4 = written_out_state_space(WHOLE_AIRFRAME)
    n = WHOLE_AIRFRAME
    qs = 0.5 * n["rho"] * n["V"] ** 2 * n["wing_area"]
    ratio = FIN["tail_area"] / n["wing_area"]
    # per unit g = -Cy_v y (beta - a w): side force, then the moments about the CG (arms lv, Zv)
    dcy, dcl, dcn = ratio, ratio * FIN["Zv"] / n["span"], -ratio * FIN["lv"] / n["span"]
    inertia = np.array([[n["Ix"], -n["Ixz"]], [-n["Ixz"], n["Iz"]]])
    pdot, rdot = np.linalg.solve(inertia, qs * n["span"] * np.array([dcl, dcn]))
    f = np.array([qs / (n["mass"] * n["V"]) * dcy, pdot, rdot, 0.0])
    gain = -FIN["Cy_beta_v"] * y
    A = np.zeros((5, 5))
    A[:4, :4] = A4
    A[:4, 0] += gain * f
    A[:4, 4] = -gain * a * f
    A[4, 0], A[4, 4] = 1.0, -a
    B = np.vstack([B4, [0.0, 0.0]])
    ay = n["V"] * f[0] + n["sensor_x"] * f[2] - n["sensor_z"] * f[1]
    C = np.zeros((5, 5))
    C[:, :4] = C4
    C[4, 0] += gain * ay
    C[4, 4] = -gain * a * ay
    expected = control.frequency_response(control.ss(A, B, C, D4), OMEGA).frdata
    assert aircraft.gravity == G_IMPERIAL

    got = _unsteady(aircraft, "unsteady_tail_sideforce", unsteady_tail_sideforce={
        "y": y, "z": z}).frequency_response(OMEGA)  # fmt: skip

    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=0)
    assert (
        np.max(np.abs(np.log(np.abs(got / LateralModel(aircraft).frequency_response(OMEGA))))) > 0.1
    )


def _navion_in_both_forms() -> tuple[Aircraft, Aircraft]:
    """The seed's Navion as its split with the span reference, and as a whole airframe with the
    totals of seed eqs. 5-6 worked out here plus the same fin."""
    seed = Aircraft(**{**NAVION.__dict__, "tail_moment_reference": "span"})
    n = NAVION
    tail = n.tail_area / n.wing_area * n.Cy_beta_v * (1 - n.dsigma_dbeta)
    whole = Aircraft(**{
        **NAVION.__dict__, "tail": "none", "Cy_beta": tail,
        "Cl_beta": n.Cl_beta + n.Zv / n.span * tail, "Cn_beta": n.Cn_beta - n.lv / n.span * tail,
    })  # fmt: skip
    return seed, whole


@pytest.mark.parametrize(
    "effects",
    [(), ("unsteady_tail_sideforce",), ("unsteady_sidewash",),
     ("unsteady_sidewash", "unsteady_tail_sideforce")],
)  # fmt: skip
def test_the_navion_in_both_forms_gives_the_same_responses(effects):
    seed, whole = _navion_in_both_forms()

    np.testing.assert_allclose(
        _unsteady(whole, *effects).frequency_response(OMEGA),
        _unsteady(seed, *effects).frequency_response(OMEGA),
        rtol=1e-10, atol=0,
    )  # fmt: skip


def test_a_whole_airframe_without_a_fin_says_what_the_tail_effects_lack():
    reason = CATALOG["unsteady_tail_sideforce"]().why_inapplicable(_whole())
    partial = CATALOG["unsteady_tail_sideforce"]().why_inapplicable(_whole(tail_area=38.0, lv=19.5))
    sidewash = CATALOG["unsteady_sidewash"]().why_inapplicable(_whole(**FIN, wing_chord=5.0))

    assert "tail_area" in reason and "tail_chord" in reason
    assert "Zv" in partial and "Cy_beta_v" in partial and "tail_area" not in partial
    assert "dsigma_dbeta" in sidewash
    assert CATALOG["unsteady_tail_sideforce"]().why_inapplicable(_whole(**FIN)) is None


def test_the_fin_share_is_the_seed_tail_term_on_the_span():
    share = FinShare.of(_whole(**FIN, dsigma_dbeta=-0.1))
    side = 38.0 / 250.0 * -2.6 * 1.1

    assert share is not None and share.Cy_beta == pytest.approx(side, rel=1e-14)
    assert share.Cn_beta == pytest.approx(-19.5 / 41.0 * side, rel=1e-14) and share.Cn_beta > 0
    assert share.Cl_beta == pytest.approx(3.1 / 41.0 * side, rel=1e-14)
    assert share.problems(WHOLE_AIRFRAME["Cy_beta"]) == []
    wrong = FinShare.of(_whole(**{**FIN, "Cy_beta_v": 2.6}))
    assert wrong is not None and wrong.problems(-0.72)[0][0][0] == "Cy_beta_v"
    big = FinShare.of(_whole(**{**FIN, "tail_area": 90.0}))  # -0.94 of the airframe's -0.72
    assert big is not None and "Cy_beta" in big.problems(WHOLE_AIRFRAME["Cy_beta"])[0][0]


@pytest.mark.parametrize("aspect", [0.5, 1.0, 2.0, 6.0])
def test_helmbold_lift_slope_against_its_limits(aspect):
    """Low aspect ratio: slender-body theory ``pi A / 2``; high: lifting-line ``2 pi A / (A + 2)``
    within the formula's own difference from it; sweep lowers the slope."""
    area = 10.0
    span = np.sqrt(aspect * area)
    slope = helmbold_lift_slope(span, area, endplate_factor=1.0)

    assert slope == pytest.approx(2 * np.pi * aspect / (2 + np.sqrt(aspect**2 + 4)), rel=1e-14)
    if aspect <= 0.5:
        assert slope == pytest.approx(np.pi * aspect / 2, rel=0.07)
    if aspect >= 6.0:
        assert slope == pytest.approx(2 * np.pi * aspect / (aspect + 2), rel=0.06)
    assert helmbold_lift_slope(span, area, 0.5, endplate_factor=1.0) < slope
    assert slope < 2 * np.pi
