"""The vertical fin of a whole airframe: its steady share of the sideslip derivatives and, when
only its geometry is known, an estimate of its lift slope (docs/model.md (F1)-(F3))."""

import math
from dataclasses import dataclass

from app.physics.aircraft import FIN_FIELDS, Aircraft

RAYMER_ENDPLATE_FACTOR = 1.55
"""Effective over geometric aspect ratio of a conventional fin: the fuselage and the horizontal
tail act as end plates (Raymer, *Aircraft Design: A Conceptual Approach*, the vertical tail's
effective aspect ratio, about 1.55 for a conventional tail)."""


def helmbold_lift_slope(
    tail_span: float,
    tail_area: float,
    sweep_rad: float = 0.0,
    endplate_factor: float = RAYMER_ENDPLATE_FACTOR,
) -> float:
    """The fin's lift slope, per rad, by Helmbold's lifting-surface formula with the DATCOM
    sweep correction, incompressible (USAF DATCOM 4.1.3.2, with ``kappa = 1``, ``M = 0``)::

        a = 2 pi A / (2 + sqrt(A^2 (1 + tan^2(Lambda_c/2)) + 4)),   A = k b_v^2 / S_v

    Parameters
    ----------
    tail_span : the fin's height from its root, ``b_v``, ft (m)
    tail_area : its area ``S_v``, ft^2 (m^2)
    sweep_rad : the sweep of its half-chord line, rad
    endplate_factor : ``k``, the effective aspect ratio over the geometric one

    Returns
    -------
    The slope ``dC_L,v / d alpha_v > 0`` on ``S_v``, per rad; the seed's ``(Cy_beta)_ss,v`` is
    its negative. An estimate (a few per cent on isolated planforms; the end-plate factor's
    uncertainty dominates on an aircraft).
    """
    aspect = endplate_factor * tail_span**2 / tail_area
    return (
        2.0 * math.pi * aspect
        / (2.0 + math.sqrt(aspect**2 * (1.0 + math.tan(sweep_rad) ** 2) + 4.0))
    )  # fmt: skip


@dataclass(frozen=True)
class FinShare:
    """The fin's steady share of the whole airframe's sideslip derivatives, per rad.

    ``Cy_beta = (Sv / S) Cy_beta_v (1 - dsigma_dbeta)``, ``Cl_beta = (Zv / b) Cy_beta`` share,
    ``Cn_beta = -(lv / b)`` times it (docs/model.md (F2)).
    """

    Cy_beta: float
    Cl_beta: float
    Cn_beta: float

    @classmethod
    def of(cls, aircraft: Aircraft) -> "FinShare | None":
        """The share of ``aircraft``'s fin, or None when it describes none."""
        a = aircraft
        if a.fin_missing(FIN_FIELDS):
            return None
        side = a.tail_area / a.wing_area * a.Cy_beta_v * (1.0 - a.sidewash_gradient)
        return cls(float(side), float(a.Zv / a.span * side), float(-a.lv / a.span * side))

    def problems(self, whole_Cy_beta: float) -> list[tuple[tuple[str, ...], str]]:
        """Why this share cannot be the fin of an airframe whose ``Cy_beta`` is
        ``whole_Cy_beta`` (per rad), each ``(fields, reason)``.

        A fin's side force opposes the sideslip (``Cy_beta`` share < 0, so its yawing moment
        is stabilising); the fuselage's and the wing's sideslip side force oppose it too, so
        the whole airframe's ``Cy_beta`` is at least as negative as the fin's share.
        """
        if not self.Cy_beta < 0.0:
            return [(
                ("Cy_beta_v", "dsigma_dbeta"),
                f"the fin's side force per rad of sideslip, (Sv/S) Cy_beta_v (1 - dsigma_dbeta) "
                f"= {self.Cy_beta:.4g}, must be negative: a fin's side force opposes the "
                "sideslip (its lift slope is positive, Cy_beta_v < 0)",
            )]  # fmt: skip
        if not whole_Cy_beta <= self.Cy_beta:
            return [(
                ("Cy_beta", "Cy_beta_v", "tail_area"),
                f"the fin's share of Cy_beta, {self.Cy_beta:.4g}, is larger in magnitude than "
                f"the whole airframe's Cy_beta = {whole_Cy_beta:.4g}: the fuselage and wing would "
                "then push into the sideslip; check the fin's area and lift slope",
            )]  # fmt: skip
        return []
