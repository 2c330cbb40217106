"""A lateral model: an aircraft plus a list of physical effects, solved at many frequencies.

The state is ``x = [beta, p, r, phi]`` (rad, rad/s, rad/s, rad), the input the aileron
``delta_a`` (rad); the equations of motion are seed eqs. 7-10 with the coefficients of
eqs. 5, 6 and 11-13, each effect adding to or replacing some of the terms.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from app.physics.aircraft import DERIVATIVES, Aircraft, Value
from app.physics.effects import Effect
from app.physics.errors import EffectConflictError, ParameterError, SingularFrequencyError
from app.physics.terms import LateralTerms

SINGULAR_TOLERANCE = 1e-13
"""``|det| / (product of row norms)`` below which ``s I - A`` counts as singular."""


@dataclass(frozen=True)
class StateSpaceRows:
    """Dimensional coefficients of seed eqs. 7-10 at each frequency (primed by ``Ixz``).

    ``beta' = Yb beta + Yp p + Yr r + Yphi phi + Yda u``,
    ``p' = Lb beta + Lp p + Lr r + Lda u``, ``r' = Nb beta + Np p + Nr r + Nda u``,
    ``phi' = p``, with ``u = input_filter * delta_a``. Units: 1/s for the ``beta`` row's
    rate terms, 1/s^2 for the moment rows' sideslip and control terms, 1/s for their rate terms.
    """

    Yb: Value
    Yp: Value
    Yr: Value
    Yphi: Value
    Yda: Value
    Lb: Value
    Lp: Value
    Lr: Value
    Lda: Value
    Nb: Value
    Np: Value
    Nr: Value
    Nda: Value

    @classmethod
    def assemble(cls, aircraft: Aircraft, terms: LateralTerms) -> "StateSpaceRows":
        """Seed eqs. 7-9 with ``Ix p' - Ixz r' = L`` and ``Iz r' - Ixz p' = N``."""
        a = aircraft
        c = terms.total_derivatives(a)
        half_span_time = a.span / (2.0 * a.V)  # s: rates are non-dimensional by bw / 2V
        side = a.rho * a.V * a.wing_area / (2.0 * a.mass)  # 1/s
        moment = 0.5 * a.rho * a.V**2 * a.wing_area * a.span  # lb ft per unit coefficient
        L = {k: moment / a.Ix * c[f"Cl_{k}"] for k in ("beta", "p", "r", "da")}
        N = {k: moment / a.Iz * c[f"Cn_{k}"] for k in ("beta", "p", "r", "da")}
        ixz = terms.Ixz
        if np.any(ixz):
            det = 1.0 - ixz**2 / (a.Ix * a.Iz)
            L, N = (
                {k: (L[k] + ixz / a.Ix * N[k]) / det for k in L},
                {k: (N[k] + ixz / a.Iz * L[k]) / det for k in N},
            )
        return cls(
            Yb=side * c["Cy_beta"],
            Yp=side * c["Cy_p"] * half_span_time,
            Yr=side * c["Cy_r"] * half_span_time - 1.0,
            Yphi=a.gravity / a.V,
            Yda=side * c["Cy_da"],
            Lb=L["beta"], Lp=L["p"] * half_span_time, Lr=L["r"] * half_span_time, Lda=L["da"],
            Nb=N["beta"], Np=N["p"] * half_span_time, Nr=N["r"] * half_span_time, Nda=N["da"],
        )  # fmt: skip


@dataclass(frozen=True)
class LateralModel:
    """An aircraft plus physical effects; immutable.

    Parameters are named as the aircraft's derivatives (``"Cn_r"``) or ``"<effect>.<param>"``
    (``"unsteady_sidewash.F"``).
    """

    aircraft: Aircraft
    effects: tuple[Effect, ...] = field(default=())

    def __post_init__(self) -> None:
        names = [e.name for e in self.effects]
        for name in set(names):
            if names.count(name) > 1:
                raise EffectConflictError(f"effect {name!r} is listed twice", field=name)
        replaced: dict[str, str] = {}
        for effect in self.effects:
            if effect.replaces and effect.replaces in replaced:
                raise EffectConflictError(
                    f"{effect.name!r} and {replaced[effect.replaces]!r} both replace the "
                    f"{effect.replaces} term; keep one",
                    field=effect.name,
                )
            if effect.replaces:
                replaced[effect.replaces] = effect.name

    # -- parameters -------------------------------------------------------------------------
    def parameter_values(self) -> dict[str, float]:
        """Every parameter a fit may free: the aircraft's derivatives, then the effects'."""
        values = {name: float(getattr(self.aircraft, name)) for name in DERIVATIVES}
        for effect in self.effects:
            values.update({f"{effect.name}.{k}": v for k, v in effect.values.items()})
        return values

    def with_values(self, values: Mapping[str, float]) -> "LateralModel":
        """A validated copy with some parameters replaced (names as in :meth:`parameter_values`)."""
        aircraft_values, effect_values = self._split(values)
        effects = tuple(
            e.with_values(effect_values[e.name]) if e.name in effect_values else e
            for e in self.effects
        )
        return LateralModel(self.aircraft.with_values(**aircraft_values), effects)

    def _split(self, values: Mapping[str, Value]) -> tuple[dict, dict[str, dict]]:
        aircraft_values: dict[str, Value] = {}
        effect_values: dict[str, dict[str, Value]] = {}
        effects = {e.name: e for e in self.effects}
        for name, value in values.items():
            effect_name, _, param = name.rpartition(".")
            if not effect_name and name in DERIVATIVES:
                aircraft_values[name] = value
            elif effect_name in effects and param in effects[effect_name].values:
                effect_values.setdefault(effect_name, {})[param] = value
            else:
                raise ParameterError(
                    f"unknown parameter {name!r}: expected an aircraft derivative "
                    f"{DERIVATIVES} or <effect>.<param> of an effect in the model",
                    field=name,
                )
        return aircraft_values, effect_values

    # -- assembly ---------------------------------------------------------------------------
    def terms(self, s: np.ndarray, values: Mapping[str, Value] | None = None) -> LateralTerms:
        """The model's terms at ``s`` (rad/s), optionally with other parameter ``values``."""
        return self._resolve(s, values)[1]

    def _resolve(
        self, s: np.ndarray, values: Mapping[str, Value] | None
    ) -> tuple[Aircraft, LateralTerms]:
        aircraft_values, effect_values = self._split(values or {})
        aircraft = self.aircraft.with_values(**aircraft_values)
        terms = LateralTerms.quasi_steady(aircraft, s)
        for effect in self.effects:
            effect.apply(terms, aircraft, {**effect.values, **effect_values.get(effect.name, {})})
        return aircraft, terms

    def system_matrices(self, s: Value) -> tuple[np.ndarray, np.ndarray]:
        """``A(s)`` (shape ``(..., 4, 4)``) and ``B(s)`` (``(..., 4)``) of seed eqs. 7-10."""
        aircraft, t = self._resolve(np.asarray(s, dtype=complex), None)
        r = StateSpaceRows.assemble(aircraft, t)
        z = np.zeros(np.broadcast_shapes(np.shape(s), np.shape(r.Yb), np.shape(r.Lb)))
        one = z + 1.0
        A = np.stack([
            np.stack([z + r.Yb, z + r.Yp, z + r.Yr, z + r.Yphi], -1),
            np.stack([z + r.Lb, z + r.Lp, z + r.Lr, z], -1),
            np.stack([z + r.Nb, z + r.Np, z + r.Nr, z], -1),
            np.stack([z, one, z, z], -1),
        ], -2)  # fmt: skip
        B = np.stack([z + r.Yda, z + r.Lda, z + r.Nda, z], -1) * (z + t.input_filter)[..., None]
        return A, B

    # -- solution ---------------------------------------------------------------------------
    def _reduced(
        self, s: np.ndarray, values: Mapping[str, Value] | None
    ) -> tuple[LateralTerms, StateSpaceRows, tuple[tuple[Value, Value, Value], ...]]:
        """The terms, the rows and the 3x3 matrix left of ``s I - A(s)`` after ``phi = p / s``."""
        aircraft, terms = self._resolve(s, values)
        r = StateSpaceRows.assemble(aircraft, terms)
        matrix = (
            (s - r.Yb, -(r.Yp + r.Yphi / s), -r.Yr),
            (-r.Lb, s - r.Lp, -r.Lr),
            (-r.Nb, -r.Np, s - r.Nr),
        )
        return terms, r, matrix

    def characteristic(self, s: Value) -> np.ndarray:
        """``det(s I - A(s))`` at each ``s`` (1/s^4): ``s`` times the reduced 3x3 determinant."""
        s = np.asarray(s, dtype=complex)
        return s * _first_column_cofactors(self._reduced(s, None)[2])[0]

    def response(self, s: np.ndarray, values: Mapping[str, Value] | None = None) -> np.ndarray:
        """``x / delta_a`` at ``s``: shape ``(4, ..., n)``, rows in the order of
        :data:`app.physics.channels.OUTPUTS` (``beta, p, r, phi``).

        Solves ``(s I - A(s)) x = B(s)`` by Cramer's rule on the 3x3 system left after
        substituting ``phi = p / s`` (seed eq. 10), elementwise over all frequencies.
        Raises ``SingularFrequencyError`` where the system is singular.
        """
        s = np.asarray(s)
        terms, r, matrix = self._reduced(s, values)
        (m11, m12, m13), (m21, m22, m23), (m31, m32, m33) = matrix
        det, c11, c21, c31 = _first_column_cofactors(matrix)
        _check_regular(s, det, *matrix)
        b1, b2, b3 = r.Yda, r.Lda, r.Nda
        gain = terms.input_filter / det
        beta = (c11 * b1 + c21 * b2 + c31 * b3) * gain
        p = ((m23 * m31 - m21 * m33) * b1 + (m11 * m33 - m13 * m31) * b2
             + (m13 * m21 - m11 * m23) * b3) * gain  # fmt: skip
        yaw = ((m21 * m32 - m22 * m31) * b1 + (m12 * m31 - m11 * m32) * b2
               + (m11 * m22 - m12 * m21) * b3) * gain  # fmt: skip
        states = (beta, p, yaw, p / s)
        filtered = (f * x for f, x in zip(terms.output_filter, states, strict=True))
        return np.stack(np.broadcast_arrays(*filtered))

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """``x / delta_a`` at ``s = j omega`` (omega in rad/s, > 0): shape ``(4, n)``."""
        return self.response(1j * np.asarray(omega, dtype=float))


def _first_column_cofactors(matrix: tuple) -> tuple[Value, Value, Value, Value]:
    """Determinant of a 3x3 ``matrix`` (of arrays) and the cofactors of its first column."""
    (m11, m12, m13), (m21, m22, m23), (m31, m32, m33) = matrix
    c11, c21, c31 = m22 * m33 - m23 * m32, m13 * m32 - m12 * m33, m12 * m23 - m13 * m22
    return m11 * c11 + m21 * c21 + m31 * c31, c11, c21, c31


def _check_regular(s: np.ndarray, det: np.ndarray, *rows: tuple) -> None:
    """Raise ``SingularFrequencyError`` where ``det`` vanishes relative to the rows' norms."""
    scale = np.ones(np.shape(det))
    for row in rows:
        scale = scale * np.sqrt(sum(np.abs(m) ** 2 for m in row))
    bad = ~(np.abs(det) > SINGULAR_TOLERANCE * scale)
    if np.any(bad):
        where = np.broadcast_to(s, np.shape(det))[bad]
        raise SingularFrequencyError(
            f"s I - A(s) is singular at s = {complex(where.flat[0]):.6g} rad/s: the frequency "
            "lands on a pole of the model (a mode with zero damping); move the grid off it",
            field="frequency",
        )
