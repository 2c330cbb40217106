"""The frequency-dependent terms from which the lateral system ``(s I - A(s)) x = B(s) delta_a``
is assembled (seed eqs. 5-13).

The base aircraft fills them with its quasi-steady values; each effect (``app.physics.effects``)
then adds to or replaces some of them. Every term broadcasts against the Laplace variable
``s`` (shape ``(..., n)``), so that one assembly evaluates a whole batch of parameter sets.
"""

from dataclasses import dataclass, field

import numpy as np

from app.physics.aircraft import Aircraft, Value

FORCE_AXES = ("Cy", "Cl", "Cn")
MOTION_VARIABLES = ("beta", "p", "r", "da")
DERIVATIVE_SLOTS = tuple(f"{axis}_{var}" for axis in FORCE_AXES for var in MOTION_VARIABLES)
"""Names of the total non-dimensional derivatives, e.g. ``Cn_beta`` or ``Cl_da``."""


@dataclass
class LateralTerms:
    """Non-dimensional derivatives and filters of one model at the frequencies ``s``.

    Attributes
    ----------
    s : Laplace variable, rad/s (complex)
    derivatives : total derivative per slot (``Cy_beta`` ... ``Cn_da``), excluding the vertical
        tail's sideslip contribution; per rad, rates non-dimensional by ``bw / 2V``
    sidewash : ``sigma / beta`` at the tail, rad/rad (seed eq. 1; steady: ``dsigma_dbeta``)
    tail_sideforce : tail side-force slope ``(Cy)_v / alpha_v``, per rad (seed eq. 2;
        steady: ``Cy_beta_v``)
    Ixz : product of inertia, slug ft^2 (kg m^2); zero in the seed
    input_filter : multiplies the aileron input (actuator, delay), dimensionless
    output_filter : per channel ``beta, p, r, phi``: multiplies the measured response
        (sensors), dimensionless; shape broadcasting to ``(4, ..., n)``
    """

    s: np.ndarray
    derivatives: dict[str, Value]
    sidewash: Value
    tail_sideforce: Value
    Ixz: Value = 0.0
    input_filter: Value = 1.0
    output_filter: list[Value] = field(default_factory=lambda: [1.0, 1.0, 1.0, 1.0])

    @classmethod
    def quasi_steady(cls, aircraft: Aircraft, s: np.ndarray) -> "LateralTerms":
        """The seed's steady model: constant derivatives, seed eqs. 11-13."""
        a = aircraft
        derivatives: dict[str, Value] = {
            "Cy_beta": 0.0, "Cy_p": a.Cy_p, "Cy_r": a.Cy_r, "Cy_da": 0.0,
            "Cl_beta": a.Cl_beta_wf, "Cl_p": a.Cl_p, "Cl_r": a.Cl_r, "Cl_da": a.Cl_da,
            "Cn_beta": a.Cn_beta_wf, "Cn_p": a.Cn_p, "Cn_r": a.Cn_r, "Cn_da": a.Cn_da,
        }  # fmt: skip
        return cls(s=s, derivatives=derivatives, sidewash=a.dsigma_dbeta,
                   tail_sideforce=a.Cy_beta_v)  # fmt: skip

    def add(self, slot: str, value: Value) -> None:
        """Add ``value`` to the derivative ``slot`` (e.g. ``"Cn_beta"``)."""
        self.derivatives[slot] = self.derivatives[slot] + value

    def total_derivatives(self, aircraft: Aircraft) -> dict[str, Value]:
        """All derivatives with the vertical tail's sideslip terms added (seed eqs. 4-6, 11-13).

        ``(Cy)_v / beta = tail_sideforce * (1 - sidewash)``; the tail enters ``Cy`` scaled by
        ``Sv / Sw``, ``Cn`` by ``-Sv lv / (Sw l_ref)`` and ``Cl`` by ``+Sv Zv / (Sw l_ref)``,
        with ``l_ref`` the tail-moment reference length (``cw`` as printed in the seed).
        """
        a = aircraft
        tail = self.tail_sideforce * (1.0 - self.sidewash)
        area_ratio = a.tail_area / a.wing_area
        l_ref = a.tail_reference_length
        total = dict(self.derivatives)
        total["Cy_beta"] = total["Cy_beta"] + area_ratio * tail
        total["Cl_beta"] = total["Cl_beta"] + area_ratio * a.Zv / l_ref * tail
        total["Cn_beta"] = total["Cn_beta"] - area_ratio * a.lv / l_ref * tail
        return total
