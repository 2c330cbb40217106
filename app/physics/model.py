"""A lateral model: an aircraft plus a list of physical effects, solved at many frequencies.

The state is ``x = [beta, p, r, phi]`` (rad, rad/s, rad/s, rad) in body axes at the trim, the
inputs ``u = [delta_a, delta_r]`` (rad), the outputs the states and the lateral specific force
``ay``; the equations are those of docs/model.md (the seed's eqs. 7-10 with trim kinematics and
the product of inertia), each effect adding to or replacing some of the terms.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import cast

import numpy as np

from app.physics.aircraft import Aircraft, Value, nonzero
from app.physics.effects import Effect
from app.physics.errors import EffectConflictError, ParameterError, SingularFrequencyError
from app.physics.terms import LateralTerms

SINGULAR_TOLERANCE = 1e-13
"""``|det| / (product of row norms)`` below which ``s I - A`` counts as singular."""

CONTROLS = ("da", "dr")
"""The derivative suffixes of the inputs ``delta_a``, ``delta_r``."""

Row3 = tuple[Value, Value, Value]
Matrix3 = tuple[Row3, Row3, Row3]
"""A 3x3 matrix as its rows, each entry a value or an array over frequency."""


@dataclass(frozen=True)
class StateSpaceRows:
    """Dimensional coefficients of the lateral equations at each frequency (docs/model.md).

    ``beta' = Yb beta + (Yp + sin a0) p + (Yr - cos a0) r + (g cos t0 / V) phi + Yu . u``,
    ``p' = Lb beta + Lp p + Lr r + Lu . u``, ``r' = Nb beta + Np p + Nr r + Nu . u`` (primed
    by ``Ixz``), ``phi' = p + tan(t0) r``, with ``u`` the filtered inputs. ``Y*`` are the
    aerodynamic side force per ``m V``: 1/s for ``beta`` and the rates, 1/s per rad for the
    controls; the moment rows 1/s^2 for sideslip and controls, 1/s for the rates. ``Yu``,
    ``Lu``, ``Nu`` hold one entry per input.
    """

    Yb: Value
    Yp: Value
    Yr: Value
    Yu: tuple[Value, ...]
    Lb: Value
    Lp: Value
    Lr: Value
    Lu: tuple[Value, ...]
    Nb: Value
    Np: Value
    Nr: Value
    Nu: tuple[Value, ...]

    @classmethod
    def assemble(cls, aircraft: Aircraft, terms: LateralTerms) -> "StateSpaceRows":
        """docs/model.md (E2)-(E3), (M1): ``Ix p' - Ixz r' = L`` and ``Iz r' - Ixz p' = N``."""
        a = aircraft
        c = terms.total_derivatives(a)
        half_span_time = a.span / (2.0 * a.V)  # s: rates are non-dimensional by b / 2V
        side = a.rho * a.V * a.wing_area / (2.0 * a.mass)  # 1/s
        moment = 0.5 * a.rho * a.V**2 * a.wing_area * a.span  # lb ft per unit coefficient
        variables = ("beta", "p", "r", *CONTROLS)
        L = {k: moment / a.Ix * c[f"Cl_{k}"] for k in variables}
        N = {k: moment / a.Iz * c[f"Cn_{k}"] for k in variables}
        ixz = terms.Ixz
        if nonzero(ixz):
            det = 1.0 - ixz**2 / (a.Ix * a.Iz)
            L, N = (
                {k: (L[k] + ixz / a.Ix * N[k]) / det for k in L},
                {k: (N[k] + ixz / a.Iz * L[k]) / det for k in N},
            )
        return cls(
            Yb=side * c["Cy_beta"], Yp=side * c["Cy_p"] * half_span_time,
            Yr=side * c["Cy_r"] * half_span_time, Yu=tuple(side * c[f"Cy_{k}"] for k in CONTROLS),
            Lb=L["beta"], Lp=L["p"] * half_span_time, Lr=L["r"] * half_span_time,
            Lu=tuple(L[k] for k in CONTROLS),
            Nb=N["beta"], Np=N["p"] * half_span_time, Nr=N["r"] * half_span_time,
            Nu=tuple(N[k] for k in CONTROLS),
        )  # fmt: skip


@dataclass(frozen=True)
class Kinematics:
    """The trim's kinematic coefficients of the sideslip and bank equations (docs/model.md).

    ``sin_alpha``, ``cos_alpha`` of the trim angle of attack; ``gravity_term = g cos(theta0) /
    V`` (1/s); ``tan_theta`` of the trim pitch attitude.
    """

    sin_alpha: Value
    cos_alpha: Value
    gravity_term: Value
    tan_theta: Value

    @classmethod
    def of(cls, a: Aircraft) -> "Kinematics":
        """The kinematics of the aircraft's trim."""
        return cls(
            np.sin(a.alpha0), np.cos(a.alpha0), a.gravity * np.cos(a.theta0) / a.V,
            np.tan(a.theta0),
        )  # fmt: skip


@dataclass(frozen=True)
class LateralModel:
    """An aircraft plus physical effects; immutable.

    Parameters are named as the aircraft's derivatives (``"Cn_r"``; the seed form's
    ``"Cn_beta_wf"``) or ``"<effect>.<param>"`` (``"unsteady_sidewash.F"``).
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
            reason = effect.why_inapplicable(self.aircraft)
            if reason:
                raise EffectConflictError(
                    f"effect {effect.name!r} cannot act on this aircraft: {reason}",
                    field=effect.name,
                )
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
        a = self.aircraft
        values = {name: float(a.derivative(name)) for name in a.derivative_names}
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

    def _split(
        self, values: Mapping[str, Value]
    ) -> tuple[dict[str, Value], dict[str, dict[str, Value]]]:
        aircraft_values: dict[str, Value] = {}
        effect_values: dict[str, dict[str, Value]] = {}
        effects = {e.name: e for e in self.effects}
        derivatives = self.aircraft.derivative_names
        for name, value in values.items():
            effect_name, _, param = name.rpartition(".")
            if not effect_name and name in derivatives:
                aircraft_values[name] = value
            elif effect_name in effects and param in effects[effect_name].values:
                effect_values.setdefault(effect_name, {})[param] = value
            else:
                raise ParameterError(
                    f"unknown parameter {name!r}: expected an aircraft derivative "
                    f"{derivatives} or <effect>.<param> of an effect in the model",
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
        aircraft = (
            self.aircraft.with_values(**aircraft_values) if aircraft_values else self.aircraft
        )
        terms = LateralTerms.quasi_steady(aircraft, s)
        for effect in self.effects:
            effect.apply(terms, aircraft, {**effect.values, **effect_values.get(effect.name, {})})
        return aircraft, terms

    def state_space(self, s: Value) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``A(s)``, ``B(s)``, ``C(s)``, ``D(s)``: shapes ``(..., 4, 4)``, ``(..., 4, 2)``,
        ``(..., 5, 4)``, ``(..., 5, 2)``; states ``beta, p, r, phi``, inputs ``delta_a,
        delta_r``, outputs ``beta, p, r, phi, ay`` (docs/model.md). Sensor filters are not
        included. With no effects these are constant: the steady model as an ordinary
        state-space system."""
        aircraft, t = self._resolve(np.asarray(s, dtype=complex), None)
        r = StateSpaceRows.assemble(aircraft, t)
        k = Kinematics.of(aircraft)
        z = np.zeros(np.broadcast_shapes(np.shape(s), np.shape(r.Yb), np.shape(r.Lb)))

        def row(*entries: Value) -> np.ndarray:
            return np.stack([z + e for e in entries], -1)

        A = np.stack([
            row(r.Yb, r.Yp + k.sin_alpha, r.Yr - k.cos_alpha, k.gravity_term),
            row(r.Lb, r.Lp, r.Lr, 0.0), row(r.Nb, r.Np, r.Nr, 0.0), row(0.0, 1.0, k.tan_theta, 0.0),
        ], -2)  # fmt: skip
        gains = [z + f for f in t.input_filter]
        B = np.stack([row(*(u * g for u, g in zip(rows, gains, strict=True)))
                      for rows in (r.Yu, r.Lu, r.Nu, (0.0, 0.0))], -2)  # fmt: skip
        # ay = V (aerodynamic part of beta') + x_s r' - z_s p': docs/model.md eq. (O1).
        a = aircraft
        ay_state = (
            a.V * row(r.Yb, r.Yp, r.Yr, 0.0) + a.sensor_x * A[..., 2, :] - a.sensor_z * A[..., 1, :]
        )
        ay_input = a.V * B[..., 0, :] + a.sensor_x * B[..., 2, :] - a.sensor_z * B[..., 1, :]
        C = np.concatenate([np.broadcast_to(np.eye(4), A.shape), ay_state[..., None, :]], -2)
        D = np.concatenate([np.zeros_like(B), ay_input[..., None, :]], -2)
        return A, B, C, D

    # -- solution ---------------------------------------------------------------------------
    def _reduced(
        self, s: np.ndarray, values: Mapping[str, Value] | None
    ) -> tuple[Aircraft, LateralTerms, StateSpaceRows, Kinematics, Matrix3]:
        """The 3x3 matrix left of ``s I - A(s)`` after ``phi = (p + tan(t0) r) / s``."""
        aircraft, terms = self._resolve(s, values)
        r = StateSpaceRows.assemble(aircraft, terms)
        k = Kinematics.of(aircraft)
        matrix = (
            (s - r.Yb, -(r.Yp + k.sin_alpha + k.gravity_term / s),
             -(r.Yr - k.cos_alpha + k.gravity_term * k.tan_theta / s)),
            (-r.Lb, s - r.Lp, -r.Lr),
            (-r.Nb, -r.Np, s - r.Nr),
        )  # fmt: skip
        return aircraft, terms, r, k, matrix

    def characteristic(self, s: Value) -> np.ndarray:
        """``det(s I - A(s))`` at each ``s`` (1/s^4): ``s`` times the reduced 3x3 determinant."""
        s = np.asarray(s, dtype=complex)
        # cast, not np.asarray: a scalar s gives a numpy scalar, returned as such
        return cast(np.ndarray, s * _determinant(self._reduced(s, None)[4]))

    def response(self, s: np.ndarray, values: Mapping[str, Value] | None = None) -> np.ndarray:
        """``y / u`` at ``s``: shape ``(5, 2, ..., n)``, outputs ``beta, p, r, phi, ay`` by inputs
        ``delta_a, delta_r`` (python-control's order), sensor and input filters included.

        Solves ``(s I - A(s)) x = B(s)`` by Cramer's rule on the 3x3 system left after
        substituting ``phi = (p + tan(t0) r) / s``, elementwise over all frequencies; ``ay``
        from the sideslip equation (docs/model.md eq. (O1)). Raises ``SingularFrequencyError``
        where the system is singular.
        """
        s = np.asarray(s)
        aircraft, terms, r, k, matrix = self._reduced(s, values)
        adjugate = _adjugate(matrix)
        det = matrix[0][0] * adjugate[0][0] + matrix[0][1] * adjugate[1][0]
        det = det + matrix[0][2] * adjugate[2][0]
        _check_regular(s, det, *matrix)
        columns = []
        for i, gain in enumerate(terms.input_filter):
            b = (r.Yu[i], r.Lu[i], r.Nu[i])
            scale = gain / det
            beta, p, yaw = (
                (adjugate[m][0] * b[0] + adjugate[m][1] * b[1] + adjugate[m][2] * b[2]) * scale
                for m in range(3)
            )
            phi = (p + k.tan_theta * yaw) / s
            kinematic = k.sin_alpha * p - k.cos_alpha * yaw + k.gravity_term * phi
            ay = (aircraft.V * (s * beta - kinematic)
                  + s * (aircraft.sensor_x * yaw - aircraft.sensor_z * p))  # fmt: skip
            columns.append((beta, p, yaw, phi, ay))
        shape = np.broadcast_shapes(
            *(np.shape(x) for column in columns for x in column),
            *(np.shape(sensor) for sensor in terms.output_filter),
        )
        out = np.empty((len(terms.output_filter), len(columns), *shape), dtype=complex)
        for i, column in enumerate(columns):
            for o, values in enumerate(column):
                out[o, i] = values
        for o, sensor in enumerate(terms.output_filter):
            if not (isinstance(sensor, float) and sensor == 1.0):  # a sensor effect's filter
                out[o] *= sensor
        return out

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """``y / u`` at ``s = j omega`` (omega in rad/s, > 0): shape ``(5, 2, n)``."""
        return self.response(1j * np.asarray(omega, dtype=float))


def _adjugate(matrix: Matrix3) -> list[list[Value]]:
    """The adjugate of a 3x3 ``matrix`` (of arrays): ``adj[i][j]`` is cofactor ``(j, i)``."""
    (m11, m12, m13), (m21, m22, m23), (m31, m32, m33) = matrix
    return [
        [m22 * m33 - m23 * m32, m13 * m32 - m12 * m33, m12 * m23 - m13 * m22],
        [m23 * m31 - m21 * m33, m11 * m33 - m13 * m31, m13 * m21 - m11 * m23],
        [m21 * m32 - m22 * m31, m12 * m31 - m11 * m32, m11 * m22 - m12 * m21],
    ]


def _determinant(matrix: Matrix3) -> Value:
    """Determinant of a 3x3 ``matrix`` (of arrays), expanded along its first column."""
    (m11, m12, m13), (m21, m22, m23), (m31, m32, m33) = matrix
    return (m11 * (m22 * m33 - m23 * m32) + m21 * (m13 * m32 - m12 * m33)
            + m31 * (m12 * m23 - m13 * m22))  # fmt: skip


def _check_regular(s: np.ndarray, det: np.ndarray, *rows: Row3) -> None:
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
