"""The lateral modes (roll, spiral, Dutch roll) of a model: roots of ``det(s I - A(s)) = 0``."""

from dataclasses import dataclass

import numpy as np

from app.physics.effects.base import Effect
from app.physics.effects.tabulated_indicial import (
    SETTLED_TOLERANCE,
    TabulatedIndicial,
    settled_table,
    step_transform,
    transform_error_bound,
)
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel

NEWTON_TOLERANCE = 1e-12  # relative step size at which the root refinement stops
NEWTON_MAX_STEPS = 60

ROOT_RESOLUTION = 1e-6
"""Largest uncertainty of a root of a model with a tabulated indicial response, relative to
``|s|``, at which the mode is still reported as converged (:func:`_table_doubt`).

Six significant figures: beyond the four docs/model.md quotes and the two or three to which a
damping ratio is used, and a thousand times the precision a settled table is taken to have
(``SETTLED_TOLERANCE``, 1e-9), so that a root passes unless leaving the frequency axis
amplifies the table's error some thousandfold."""

UNSETTLED_AMPLIFICATION = 10.0
"""Largest amplification of a table's error at a root, against the frequency axis at the same
``|s|`` (:func:`~app.physics.effects.tabulated_indicial.transform_error_bound` there and
here), at which the root of a table that has not settled to ``SETTLED_TOLERANCE`` by its end
is still reported as converged.

Such a table's precision is unknown (noise in its tail, or a response cut while still
moving): its root is trusted only as far as its frequency response is, within an order of
magnitude, the factor by which a decade of error changes the verdict on a model fit."""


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
    converged : False when the root refinement of a non-rational model did not converge, or
        converged to a root that the model's data do not determine
    reason : why ``converged`` is False, else None
    """

    name: str
    eigenvalue: complex
    natural_frequency_rad_s: float | None
    damping_ratio: float | None
    time_constant_s: float | None
    converged: bool = True
    reason: str | None = None

    @classmethod
    def from_root(
        cls, name: str, root: complex, converged: bool = True, reason: str | None = None
    ) -> "Mode":
        """Fill the derived fields from the root ``root`` (1/s)."""
        if root.imag > 0:
            wn = abs(root)
            return cls(
                name, complex(root), float(wn), float(-root.real / wn), None, converged, reason
            )
        root = complex(root.real, 0.0)
        time_constant = float(-1.0 / root.real) if root.real else None
        return cls(name, root, None, None, time_constant, converged, reason)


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

    A tabulated indicial response defines its transform on the frequency axis; off it, where
    a damped mode lies, the transform weighs the table's late samples by ``exp(|Re s| t)``.
    The search therefore uses the table with its settled tail replaced by its last value
    (:func:`~app.physics.effects.tabulated_indicial.settled_table`: the round-off of a
    settled response is no aerodynamics), and a root that the table's precision still leaves
    uncertain by more than ``ROOT_RESOLUTION`` of ``|s|`` is reported as not converged, with
    the reason (:func:`_table_doubt`).

    Examples
    --------
    >>> from app.physics import NAVION, LateralModel, modes
    >>> for mode in modes(LateralModel(NAVION)):
    ...     print(mode.name, f"{mode.eigenvalue:.3f}")
    dutch_roll -0.595+4.856j
    roll -9.238+0.000j
    spiral 0.026+0.000j
    """
    steady = LateralModel(model.aircraft)
    named = classify(np.linalg.eigvals(steady.state_space(0j)[0]))
    dynamic = tuple(e for e in model.effects if e.changes_dynamics)
    if not dynamic:
        return [Mode.from_root(name, root) for name, root in named]
    search = LateralModel(model.aircraft, tuple(_for_root_search(e) for e in dynamic))
    roots, converged = _refine(search, [r for _, r in named])
    found = []
    for (name, _), root, ok in zip(named, roots, converged, strict=True):
        reason = _table_doubt(search, complex(root)) if ok else (
            f"Newton's iteration on det(s I - A(s)) did not settle within {NEWTON_MAX_STEPS} "
            "steps"
        )  # fmt: skip
        found.append(Mode.from_root(name, complex(root), reason is None, reason))
    return found


def _for_root_search(effect: Effect) -> Effect:
    """The effect as the root search evaluates it: a table with its settled tail replaced by
    its last value (:func:`~app.physics.effects.tabulated_indicial.settled_table`)."""
    if not isinstance(effect, TabulatedIndicial):
        return effect
    time_s, value = settled_table(effect.time_s, effect.value)
    if time_s.size == effect.time_s.size and np.array_equal(value, effect.value):
        return effect
    return TabulatedIndicial(
        effect.values, replaces_term=effect.replaces, time_s=time_s, value=value
    )


def _table_doubt(model: LateralModel, root: complex) -> str | None:
    """Why the tables of ``model`` do not determine its root ``root``, or None when they do.

    Each sample of a table is taken as known to ``SETTLED_TOLERANCE`` of the table's largest
    value; :func:`~app.physics.effects.tabulated_indicial.transform_error_bound` bounds the
    transform's error ``dT`` at the root, and the root moves by at most
    ``|d char / d ln k| |dT / T| / |d char / d s|`` (``char = det(s I - A(s))``; the table's
    scale ``k`` multiplies its term, so ``d ln k`` is a relative change of the term). The root
    is doubted when that exceeds ``ROOT_RESOLUTION |s|``.
    """
    shift = 0.0
    amplification = 0.0
    effects = model.effects
    point = np.array([root])
    axis = np.array([1j * abs(root)])
    h = 1e-6 * max(abs(root), 1e-3)
    with np.errstate(all="ignore"):
        char, above, below = model.characteristic(np.array([root, root + h, root - h]))
    slope = abs((above - below) / (2 * h))
    for i, table in enumerate(effects):
        if not isinstance(table, TabulatedIndicial) or not table.values["k"]:
            continue
        k = table.values["k"]
        transform = abs(step_transform(point, table.time_s, table.value)[0])
        bound = transform_error_bound(point, table.time_s, table.value)[0]
        step = 1e-6  # relative change of k for the secant d char / d ln k
        lower = table.with_values({"k": k * (1.0 - step)})
        moved = LateralModel(model.aircraft, (*effects[:i], lower, *effects[i + 1 :]))
        with np.errstate(all="ignore"):
            by_k = abs(char - moved.characteristic(point)[0]) / step
            table_shift = by_k * bound / transform / slope
        shift += float(table_shift) if np.isfinite(table_shift) else np.inf
        if table.value[-2] != table.value[-1]:  # not settled by its end (settled_table)
            on_axis = transform_error_bound(axis, table.time_s, table.value)[0]
            amplification = max(amplification, float(bound / on_axis))
    if shift <= ROOT_RESOLUTION * abs(root) and amplification <= UNSETTLED_AMPLIFICATION:
        return None
    where = f"the root at {root.real:.4g}{root.imag:+.4g}j 1/s"
    table_end = max(e.time_s[-1] for e in effects if isinstance(e, TabulatedIndicial))
    growth = f"exp({abs(min(root.real, 0.0)) * table_end:.3g})"
    if amplification > UNSETTLED_AMPLIFICATION:
        return (
            f"{where} is not determined by the tabulated indicial response: the table has "
            f"not settled to {SETTLED_TOLERANCE:g} of its last value by its end at "
            f"{table_end:.4g} s, and off the frequency axis the root weighs its error "
            f"{amplification:.3g} times more than the frequency response does (up to "
            f"{growth}); a table that settles (or ends once settled) determines it"
        )
    return (
        f"{where} is uncertain by {shift:.2g} 1/s: off the frequency axis the tabulated "
        f"indicial response, unsettled until {table_end:.4g} s (within {SETTLED_TOLERANCE:g} "
        f"of its last value), weighs its precision by up to {growth}; a table that settles "
        "earlier determines it"
    )


def _refine(model: LateralModel, starts: list[complex]) -> tuple[np.ndarray, np.ndarray]:
    """Newton's method on ``det(s I - A(s))`` from each start: the roots and which converged."""
    s = np.array(starts, dtype=complex)
    active = np.ones(s.size, dtype=bool)
    converged = np.zeros(s.size, dtype=bool)
    for _ in range(NEWTON_MAX_STEPS):
        h = 1e-6 * np.maximum(np.abs(s), 1e-3)
        with np.errstate(all="ignore"):  # an overflow is a non-finite step: that root stops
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

LINE_FREQUENCIES = (1e-6, 1e5, 4000)
"""Lowest and highest frequency, rad/s, and number of points of the line up which
:func:`_roots_right_of` counts roots: 364 points per decade, geometrically spaced. The highest
is raised, at the same density, past the model's roots (:func:`_line_frequencies`)."""

LINE_LIMIT = 1e80
"""Highest frequency, rad/s, of that line: past 1.3e77 ``s^4`` overflows double precision, so a
model whose roots may lie beyond has a determinant that is not finite there, and is refused."""

ROOT_BOUND_MARGIN = 10.0
"""The line is followed to this many times :func:`_root_bound`: the phase of each root's factor
``s - r`` (either side of the line) then turns within ``2 atan(1 / 9)``, 0.22 rad, of its whole
half turn, the four roots' within 0.9 rad, and the count (of whole turns) rounds right. A root
beyond the line's end would turn it by nothing, and leave the count half a turn off."""


def fastest_growth(model: LateralModel) -> float:
    """An upper bound, within ``GROWTH_RESOLUTION``, of the real parts of all roots of
    ``det(s I - A(s)) = 0``, 1/s (at least 0).

    The refined modes may miss a root (an effect can make the model diverge far from every
    mode of the steady aircraft), so the bound is checked by the argument principle: the
    number of roots right of the line ``Re s = x`` is ``-1 / (2 pi)`` times the change of
    ``arg[det(s I - A(s)) / (s + 10)^4]`` up that line (the ratio tends to a constant far
    from the origin: the line is followed past every root, :func:`_line_frequencies`). When
    some are, the line is moved right, doubling, then bisected.

    Raises
    ------
    PhysicsError
        At ``model`` when a root lies right of ``Re s = MAX_GROWTH``, or when the determinant
        overflows on the line (:func:`_roots_right_of`).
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
                f"lies right of Re s = {high:.6g} 1/s, a divergence too fast to simulate (its "
                "response overflows double precision within a second); check the magnitudes "
                "of the aircraft's values and of the effects' parameters",
                field="model",
            )
        low, high = high, 2.0 * high + 1.0
    while high - low > GROWTH_RESOLUTION:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if _roots_right_of(model, middle) > 0 else (low, middle)
    return high


def _roots_right_of(model: LateralModel, x: float) -> int:
    """The number of roots of ``det(s I - A(s))`` with ``Re s > x`` (1/s; see
    :func:`fastest_growth`); raise ``PhysicsError`` at ``model`` when the determinant is not
    finite on that line (values of extreme magnitude), which leaves its phase undefined."""
    omega = _line_frequencies(model, x)
    s = x + 1j * np.concatenate([-omega[::-1], [0.0], omega])
    with np.errstate(all="ignore"):
        ratio = model.characteristic(s) / (s + 10.0) ** 4
    if not np.all(np.isfinite(ratio)):
        raise PhysicsError(
            f"det(s I - A(s)) overflows double precision on the line Re s = {x:.6g} 1/s, where "
            "the model's growth is sought: check the magnitudes of the aircraft's values and of "
            "the effects' parameters",
            field="model",
        )
    phase = np.unwrap(np.angle(ratio))
    return int(round(-(phase[-1] - phase[0]) / (2.0 * np.pi)))


def _line_frequencies(model: LateralModel, x: float) -> np.ndarray:
    """The frequencies, rad/s, of the line ``Re s = x`` (1/s) up which :func:`_roots_right_of`
    follows the phase: :data:`LINE_FREQUENCIES`, extended at the same density to
    :data:`ROOT_BOUND_MARGIN` times :func:`_root_bound` when that lies higher (at most to
    :data:`LINE_LIMIT`)."""
    low, high, count = LINE_FREQUENCIES
    bound = ROOT_BOUND_MARGIN * _root_bound(model, x + 1j * np.geomspace(low, high, count))
    top = min(bound, LINE_LIMIT) if bound > high else high
    points = count * (np.log(top) - np.log(low)) / (np.log(high) - np.log(low))
    return np.geomspace(low, top, int(np.ceil(points)))


def _root_bound(model: LateralModel, s: np.ndarray) -> float:
    """A bound, 1/s, on the modulus of the roots of ``det(s I - A(s))``: the largest row sum
    of ``|A(s)|`` over ``s`` (1/s, samples of a line).

    A root is an eigenvalue of ``A`` at itself, so its modulus is at most that matrix's
    infinity norm there. The steady aircraft's ``A`` is constant, and the bound strict; an
    effect's terms (lags, delays, indicial responses that settle) are bounded and settle to
    their high-frequency limits within the frequencies sampled, so the line's largest holds
    them too wherever the steady terms put a root far out. A roll damping of +1e10 puts the
    roll root near +2e11/s, far beyond :data:`LINE_FREQUENCIES` alone.
    """
    with np.errstate(all="ignore"):  # an overflow: the determinant's, refused by the caller
        return float(np.max(np.sum(np.abs(model.state_space(s)[0]), axis=-1)))
