"""The lateral modes (roll, spiral, Dutch roll) of a model: roots of ``det(s I - A(s)) = 0``."""

from dataclasses import dataclass

import numpy as np

from app.physics.errors import PhysicsError
from app.physics.model import LateralModel

NEWTON_TOLERANCE = 1e-12  # relative step size at which the root refinement stops
NEWTON_MAX_STEPS = 60


@dataclass(frozen=True)
class Mode:
    """One lateral mode.

    Attributes
    ----------
    name : ``"roll"``, ``"spiral"``, ``"dutch_roll"``; ``"roll_spiral"`` when the two real
        roots have merged into an oscillatory pair; ``"directional"`` for each of the two real
        roots a Dutch roll splits into
    eigenvalue : the root, 1/s (upper half-plane member of a complex pair)
    natural_frequency_rad_s, damping_ratio : of an oscillatory mode, else None
    time_constant_s : ``-1 / Re(eigenvalue)`` of a real root, s (negative: divergent), else None
    converged : False when the root refinement of a non-rational model did not converge
    """

    name: str
    eigenvalue: complex
    natural_frequency_rad_s: float | None
    damping_ratio: float | None
    time_constant_s: float | None
    converged: bool = True

    @classmethod
    def from_root(cls, name: str, root: complex, converged: bool = True) -> "Mode":
        """Fill the derived fields from the root ``root`` (1/s)."""
        if root.imag > 0:
            wn = abs(root)
            return cls(name, complex(root), float(wn), float(-root.real / wn), None, converged)
        root = complex(root.real, 0.0)
        time_constant = float(-1.0 / root.real) if root.real else None
        return cls(name, root, None, None, time_constant, converged)


def classify(eigenvalues: np.ndarray) -> list[tuple[str, complex]]:
    """Name the four eigenvalues of the lateral ``A``: roll, spiral and Dutch roll.

    The oscillatory pair is the Dutch roll; of the real roots the fastest is the roll
    subsidence and the slowest the spiral. When two pairs are complex, the one of higher
    frequency is the Dutch roll and the other a coupled roll-spiral oscillation. When all four
    roots are real, the Dutch roll has split into two real ``"directional"`` roots (a
    subsidence and, when positive, a directional divergence): the two between the roll and the
    spiral. Every root is named; none is dropped.
    """
    eigenvalues = np.asarray(eigenvalues, dtype=complex)
    pairs = sorted((z for z in eigenvalues if z.imag > 1e-9), key=abs)
    reals = sorted((z for z in eigenvalues if abs(z.imag) <= 1e-9), key=lambda z: abs(z.real))
    named: list[tuple[str, complex]] = []
    if len(pairs) == 2:
        named.append(("roll_spiral", pairs[0]))
    if pairs:
        named.append(("dutch_roll", pairs[-1]))
    if len(reals) >= 2:
        named += [("roll", reals[-1]), ("spiral", reals[0])]
    named += [("directional", z) for z in reals[1:-1]]
    return named


def modes(model: LateralModel) -> list[Mode]:
    """The model's modes.

    For the quasi-steady aircraft these are the eigenvalues of ``A``. With effects, each mode
    of the quasi-steady aircraft is followed to the nearby root of ``det(s I - A(s)) = 0`` by
    a complex Newton iteration (all modes at once, derivative by central difference), which
    shows how the effects move it. Effects acting only on the input or the sensors move no mode.
    """
    steady = LateralModel(model.aircraft)
    named = classify(np.linalg.eigvals(steady.state_space(0j)[0]))
    dynamic = tuple(e for e in model.effects if e.changes_dynamics)
    if not dynamic:
        return [Mode.from_root(name, root) for name, root in named]
    roots, converged = _refine(LateralModel(model.aircraft, dynamic), [r for _, r in named])
    return [
        Mode.from_root(name, complex(root), bool(ok))
        for (name, _), root, ok in zip(named, roots, converged, strict=True)
    ]


def _refine(model: LateralModel, starts: list[complex]) -> tuple[np.ndarray, np.ndarray]:
    """Newton's method on ``det(s I - A(s))`` from each start: the roots and which converged."""
    s = np.array(starts, dtype=complex)
    active = np.ones(s.size, dtype=bool)
    converged = np.zeros(s.size, dtype=bool)
    for _ in range(NEWTON_MAX_STEPS):
        h = 1e-6 * np.maximum(np.abs(s), 1e-3)
        f, above, below = model.characteristic(np.stack([s, s + h, s - h])).reshape(3, -1)
        step = f / ((above - below) / (2 * h))
        active &= np.isfinite(step)
        s = np.where(active, s - step, s)
        done = active & (np.abs(step) <= NEWTON_TOLERANCE * np.maximum(np.abs(s), 1e-3))
        converged |= done
        active &= ~done
        if not active.any():
            break
    return s, converged


GROWTH_RESOLUTION = 1e-3
"""Rate, 1/s, to which :func:`fastest_growth` locates a root the modes missed."""

MAX_GROWTH = 1e3
"""Fastest growth, 1/s, :func:`fastest_growth` looks for."""


def fastest_growth(model: LateralModel) -> float:
    """An upper bound, within ``GROWTH_RESOLUTION``, of the real parts of all roots of
    ``det(s I - A(s)) = 0``, 1/s (at least 0).

    The refined modes may miss a root (an effect can make the model diverge far from every
    mode of the steady aircraft), so the bound is checked by the argument principle: the
    number of roots right of the line ``Re s = x`` is ``-1 / (2 pi)`` times the change of
    ``arg[det(s I - A(s)) / (s + 10)^4]`` up that line (the ratio tends to a constant far
    from the origin). When some are, the line is moved right, doubling, then bisected.
    """
    growth = max((m.eigenvalue.real for m in modes(model) if m.converged), default=0.0)
    low = max(growth, 0.0) + GROWTH_RESOLUTION
    if _roots_right_of(model, low) == 0:
        return low
    high = 2.0 * low + 1.0
    while _roots_right_of(model, high) > 0:
        if high > MAX_GROWTH:
            raise PhysicsError(
                f"the model grows faster than {MAX_GROWTH:g}/s: a root of det(s I - A(s)) "
                "lies far right of its modes",
                field="model",
            )
        low, high = high, 2.0 * high + 1.0
    while high - low > GROWTH_RESOLUTION:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if _roots_right_of(model, middle) > 0 else (low, middle)
    return high


def _roots_right_of(model: LateralModel, x: float) -> int:
    """The number of roots of ``det(s I - A(s))`` with ``Re s > x`` (see :func:`fastest_growth`)."""
    omega = np.geomspace(1e-6, 1e5, 4000)
    s = x + 1j * np.concatenate([-omega[::-1], [0.0], omega])
    with np.errstate(all="ignore"):
        ratio = model.characteristic(s) / (s + 10.0) ** 4
    phase = np.unwrap(np.angle(ratio))
    return round(-(phase[-1] - phase[0]) / (2.0 * np.pi))
