"""A model as an ordinary state-space system ``x' = A x + B u``, ``y = C x + D u``.

The airframe (the model without its channel filters) is constant when no effect makes its
terms depend on ``s``: ``A``, ``B``, ``C``, ``D`` of :meth:`LateralModel.state_space
<app.physics.model.LateralModel.state_space>`. The channel filters (actuators on the inputs,
sensors on the outputs, :class:`~app.physics.effects.ChannelFilter`) are rational apart from
their delays and go in series with it: ``y = F_out(s) T_airframe(s) F_in(s) u``. The delays are
kept apart, per input and per output, since no finite state space holds them.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import signal
from scipy.linalg import block_diag

from app.physics.channels import INPUTS, OUTPUTS, STATES
from app.physics.effects import ChannelFilter, Effect
from app.physics.errors import NotRationalError, PhysicsError
from app.physics.model import LateralModel

CONSTANCY_POINTS = (10.0j, 3.0 + 7.0j, -2.0 + 0.5j)
"""Laplace variables, rad/s, at which an airframe's ``A, B, C, D`` must be the straight line
through their values at ``s = 0`` and ``s = 1`` for the airframe to count as affine in ``s``
(constant, or with derivatives in ``beta'``)."""

MODAL_CONDITION = 1e8
"""Largest condition number of ``A``'s eigenvectors for which :meth:`StateSpace.response`
goes through the eigenvalues."""

CONSTANCY_TOLERANCE = 1e-12
"""Largest departure from that line, relative to the terms at ``s = 0``, still counted as
none."""


@dataclass(frozen=True)
class StateSpace:
    """A state-space system with input and output delays, python-control's layout.

    Attributes
    ----------
    A, B, C, D : real arrays ``(n, n)``, ``(n, 2)``, ``(5, n)``, ``(5, 2)``; inputs
        ``delta_a, delta_r`` (rad), outputs ``beta, p, r, phi, ay``
        (:data:`~app.physics.channels.OUTPUTS`), time in s
    states : the state names: ``beta, p, r, phi``, then each channel filter's, as
        ``"<channel>_filter_<k>"``
    input_delay_s, output_delay_s : transport delay of each input and each output, s
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    input_delay_s: tuple[float, ...] = (0.0,) * len(INPUTS)
    output_delay_s: tuple[float, ...] = (0.0,) * len(OUTPUTS)

    @property
    def delayed(self) -> bool:
        """Whether any input or output has a delay."""
        return any(self.input_delay_s) or any(self.output_delay_s)

    def response(self, s: np.ndarray) -> np.ndarray:
        """``y / u`` at ``s`` (1-D, rad/s), delays included: shape ``(5, 2, n)``, as
        :meth:`LateralModel.response <app.physics.model.LateralModel.response>`.

        Through the eigenvalues ``A = V diag(lambda) V^-1`` when ``V`` is well conditioned
        (below ``MODAL_CONDITION``): ``C V diag(1 / (s - lambda)) V^-1 B + D``; otherwise by
        solving ``(s I - A) x = B`` at each ``s``.
        """
        s = np.asarray(s, dtype=complex).reshape(-1)
        eigenvalues, vectors = np.linalg.eig(self.A)
        if not vectors.size or np.linalg.cond(vectors) < MODAL_CONDITION:
            left = self.C @ vectors
            right = np.linalg.solve(vectors, self.B) if vectors.size else self.B[:0]
            poles = 1.0 / (s[None, :] - eigenvalues[:, None])  # (states, n)
            residues = left[:, :, None] * right[None]  # (outputs, states, inputs)
            transfer: np.ndarray = (
                np.tensordot(residues, poles, axes=([1], [0])) + self.D[..., None]
            )
        else:
            n = self.A.shape[0]
            resolvent = s[:, None, None] * np.eye(n) - self.A
            x = np.linalg.solve(resolvent, np.broadcast_to(self.B, (s.size, *self.B.shape)))
            transfer = np.moveaxis(self.C @ x + self.D, 0, -1)
        if not self.delayed:
            return transfer
        delay = np.add.outer(np.asarray(self.output_delay_s), np.asarray(self.input_delay_s))
        return np.asarray(transfer * np.exp(-delay[..., None] * s))


def realise(model: LateralModel) -> StateSpace:
    """The exact state space of ``model``.

    The airframe's ``A, B, C, D`` may be constant, or ``A`` and ``C`` affine in ``s``
    (derivatives in ``beta'``: ``A(s) = A0 + s A1``): then ``(I - A1) x' = A0 x + B u`` and
    ``y = C0 x + C1 x' + D u`` give an ordinary state space.

    Raises
    ------
    NotRationalError
        When an effect makes the airframe's terms depend on ``s`` otherwise (``field`` names
        the first such effect): those effects have no exact finite realisation here.

    Examples
    --------
    >>> import numpy as np
    >>> from app.physics import NAVION, LateralModel, realise
    >>> system = realise(LateralModel(NAVION))
    >>> system.A.shape, system.B.shape  # states beta, p, r, phi; inputs delta_a, delta_r
    ((4, 4), (4, 2))
    >>> np.round(np.sort_complex(np.linalg.eigvals(system.A)), 3)
    array([-9.238+0.j   , -0.595-4.856j, -0.595+4.856j,  0.026+0.j   ])
    """
    airframe, filters = split_filters(model)
    terms = _affine(airframe)
    if terms is None:
        culprit = next(
            (e.name for e in airframe.effects
             if _affine(LateralModel(airframe.aircraft, (e,))) is None),
            None,
        )  # fmt: skip
        if culprit is None:  # the aircraft alone: its values overflow or vanish in the terms
            raise PhysicsError(
                "the aircraft's values give a state space that is not finite (values that "
                "overflow or vanish in double precision): check their magnitudes",
                field="model.aircraft",
            )
        raise NotRationalError(
            f"effect {culprit!r} makes the airframe's terms depend on frequency: a state "
            "space is exact only for effects that add constant terms or derivatives in "
            "beta', and for channel filters (actuator_lag, sideslip_vane_lag, time_delay, "
            "custom_transfer on an input or an output)",
            field=culprit,
        )
    (A0, A1), (B, _), (C0, C1), (D, _) = terms
    solve = np.linalg.inv(np.eye(A0.shape[0]) - A1)
    A, B = solve @ A0, solve @ B
    return in_series((A, B, C0 + C1 @ A, D + C1 @ B), filters)


def high_frequency(model: LateralModel, s_high: float) -> StateSpace:
    """A state space of ``model`` with the airframe's terms at ``s = j s_high`` (real part).

    For an airframe whose terms tend to a limit as ``s -> infinity`` (the seed's unsteady
    terms, lags), this is that limit to ``O(1 / s_high)``; for one with terms growing with
    ``s`` (derivatives in ``beta'``) it is the constant part. The channel filters are exact.
    The simulation subtracts its response from the model's so that what is left decays fast
    with frequency.
    """
    airframe, filters = split_filters(model)
    return in_series(tuple(m.real for m in _matrices(airframe, 1j * s_high)), filters)


def split_filters(model: LateralModel) -> tuple[LateralModel, dict[str, list[ChannelFilter]]]:
    """The airframe (``model`` without its channel-filter effects) and the filters, by
    channel (``"input:delta_a"`` ...)."""
    kept: list[Effect] = []
    filters: dict[str, list[ChannelFilter]] = {}
    for effect in model.effects:
        terms = effect.channel_filters()
        if not terms:
            kept.append(effect)
        for term in terms:
            filters.setdefault(term.channel, []).append(term)
    return LateralModel(model.aircraft, tuple(kept)), filters


def in_series(
    airframe: tuple[np.ndarray, ...],
    filters: dict[str, list[ChannelFilter]],
    *,
    states: tuple[str, ...] = STATES,
) -> StateSpace:
    """The airframe's ``A, B, C, D`` (states named ``states``) with the input filters before
    it and the output filters after it; each channel's filters multiplied into one transfer
    function, realised in controllable canonical form (``scipy.signal.tf2ss``)."""
    A, B, C, D = airframe
    inputs = [_realise_channel(f"input:{i}", filters) for i in INPUTS]
    outputs = [_realise_channel(f"output:{o}", filters) for o in OUTPUTS]
    a_in, b_in, c_in, d_in = _block_diagonal([r[:4] for r in inputs])
    a_out, b_out, c_out, d_out = _block_diagonal([r[:4] for r in outputs])
    n, m, k = A.shape[0], a_in.shape[0], a_out.shape[0]
    # u -> input filters -> airframe -> output filters; states [airframe, inputs, outputs].
    c_core = np.hstack([C, D @ c_in])
    d_core = D @ d_in
    A_total = np.zeros((n + m + k, n + m + k))
    A_total[:n, :n], A_total[:n, n : n + m] = A, B @ c_in
    A_total[n : n + m, n : n + m] = a_in
    A_total[n + m :, : n + m], A_total[n + m :, n + m :] = b_out @ c_core, a_out
    B_total = np.vstack([B @ d_in, b_in, b_out @ d_core])
    C_total = np.hstack([d_out @ c_core, c_out])
    names = (
        *states,
        *(name for r in inputs for name in r[5]),
        *(name for r in outputs for name in r[5]),
    )
    return StateSpace(
        A_total, B_total, C_total, d_out @ d_core, names,
        tuple(r[4] for r in inputs), tuple(r[4] for r in outputs),
    )  # fmt: skip


def _realise_channel(
    channel: str, filters: dict[str, list[ChannelFilter]]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float, tuple[str, ...]]:
    """``A, B, C, D``, the delay and the state names of one channel's filters in series."""
    numerator: np.ndarray = np.ones(1)
    denominator: np.ndarray = np.ones(1)
    delay = 0.0
    for term in filters.get(channel, []):
        numerator = np.polymul(numerator, term.numerator)
        denominator = np.polymul(denominator, term.denominator)
        delay += term.delay_s
    denominator = np.trim_zeros(denominator, "f")  # a zero time constant: no state
    numerator = np.trim_zeros(numerator, "f")
    if denominator.size == 1:
        gain = np.array([[numerator[-1] / denominator[0] if numerator.size else 0.0]])
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), gain, delay, ()
    a, b, c, d = signal.tf2ss(numerator, denominator)
    name = channel.partition(":")[2]
    return a, b, c, d, delay, tuple(f"{name}_filter_{k + 1}" for k in range(a.shape[0]))


def _block_diagonal(blocks: Sequence[tuple[np.ndarray, ...]]) -> tuple[np.ndarray, ...]:
    """``A, B, C, D`` of independent SISO systems side by side."""
    return tuple(block_diag(*(block[i] for block in blocks)) for i in range(4))


def _matrices(model: LateralModel, s: complex) -> tuple[np.ndarray, ...]:
    with np.errstate(invalid="ignore", divide="ignore"):  # NaN at a singular s says "varies"
        return tuple(np.asarray(m) for m in model.state_space(s))


def _affine(airframe: LateralModel) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """``(M0, M1)`` of each of the airframe's ``A, B, C, D`` when ``M(s) = M0 + s M1`` at
    every :data:`CONSTANCY_POINTS` (``M1`` zero for ``B`` and ``D``), else None. A term
    singular at 0, such as the seed's ``Ei``, is NaN there: not affine."""
    at_zero, at_one = _matrices(airframe, 0.0), _matrices(airframe, 1.0)
    slopes = [m1 - m0 for m0, m1 in zip(at_zero, at_one, strict=True)]
    for s in CONSTANCY_POINTS:
        for m, m0, m1 in zip(_matrices(airframe, s), at_zero, slopes, strict=True):
            scale = max(float(np.max(np.abs(m0), initial=0.0)), 1.0)
            if not np.all(np.abs(m - m0 - s * m1) <= CONSTANCY_TOLERANCE * scale):
                return None
    for k in (1, 3):  # a control term growing with s has no proper state space
        if np.any(np.abs(slopes[k]) > CONSTANCY_TOLERANCE * max(np.max(np.abs(at_zero[k])), 1.0)):
            return None
    return [(m0.real, m1.real) for m0, m1 in zip(at_zero, slopes, strict=True)]
