"""How far a model is from a measured frequency response, and where it fails.

The cost is the coherence-weighted frequency-response error of flight-test practice
(Tischler and Remple, *Aircraft and Rotorcraft System Identification*, 2nd ed., eq. 11.6)::

    J = (20 / n) sum_i W_gamma,i [ (|T_model| - |T_meas|)_dB,i^2 + 0.01745 (phase diff)_deg,i^2 ]
    W_gamma = (1.58 (1 - exp(-gamma^2)))^2

over the ``n`` points of a channel whose coherence is at least 0.6 (the others are left out:
"dropped"). The overall J is the mean of the channel Js, the usual convention when several
responses are fitted together. By the same practice, ``J <= 100`` is usually taken as an
acceptable model and ``J <= 50`` as nearly indistinguishable from the data.

Residuals are model minus measurement: magnitude in dB, phase in deg wrapped into [-180, 180),
so a measured phase given on any 360-degree branch never shows as a 360-degree error.
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy import stats

from app.identification.measurement import (
    DB_PER_NEPER,
    RELATIVE_ERROR_FLOOR,
    ChannelMeasurement,
    FrequencyMeasurement,
    check_usable,
    coherence_weight,
    random_error,
    usable,
)
from app.physics.channels import INPUTS, OUTPUTS, PAIRS, pair_name, split_pair
from app.physics.closed_loop import CLOSED_LOOP_OUTPUTS, close_loop
from app.physics.errors import PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import Mode, modes

PHASE_WEIGHT = 0.01745
"""dB^2 per deg^2 in J: 1 dB of magnitude error costs as much as 7.57 deg of phase error."""

SIGNIFICANCE = 0.01
"""Per-point probability that pure measurement noise is flagged as significant."""

MIN_RUN = 3
"""Fewest consecutive significant points that make a failing band (no single noise spikes)."""

MAX_GAP = 3
"""Failing runs separated by at most this many points are one band: where the error changes
sign inside a band, a few points near its zero crossing are within noise."""

MODE_MARGIN = 1.25
"""A band names a mode whose frequency lies in ``[start / 1.25, stop * 1.25]``."""

J_NEARLY_INDISTINGUISHABLE = 50.0
J_ACCEPTABLE = 100.0

MODE_LABELS = {
    "roll": "roll-subsidence",
    "spiral": "spiral",
    "dutch_roll": "Dutch-roll",
    "roll_spiral": "roll-spiral",
    "directional": "directional",
}


@dataclass(frozen=True)
class MaxError:
    """The point that contributes most to a channel's J.

    Attributes
    ----------
    omega : its frequency, rad/s
    magnitude_db, phase_deg : the residuals there, dB and deg (model minus measurement)
    cost : its weighted error ``W_gamma [dB^2 + 0.01745 deg^2]``
    """

    omega: float
    magnitude_db: float
    phase_deg: float
    cost: float


@dataclass(frozen=True)
class ChannelComparison:
    """One channel's comparison; every array is on the measurement's ``omega``.

    Attributes
    ----------
    channel : ``beta``, ``p``, ``r`` or ``phi``
    J : the channel's cost (dimensionless, see the module docstring)
    rms_magnitude_db, rms_phase_deg : unweighted RMS residuals over the used points, dB, deg
    max_error : the point of largest weighted error
    magnitude_db, phase_deg : residuals at every frequency, dB and deg in [-180, 180)
    used : True where the coherence is at least 0.6
    cost : weighted error per point (0 where not used)
    sigma_magnitude_db, sigma_phase_deg : the measurement's standard deviation per point
    statistic : ``(dB / sigma_dB)^2 + (deg / sigma_deg)^2`` per point (2 degrees of freedom)
    significant : used points whose statistic exceeds its critical value
    """

    channel: str
    J: float
    rms_magnitude_db: float
    rms_phase_deg: float
    max_error: MaxError
    magnitude_db: np.ndarray
    phase_deg: np.ndarray
    used: np.ndarray
    cost: np.ndarray
    sigma_magnitude_db: np.ndarray
    sigma_phase_deg: np.ndarray
    statistic: np.ndarray
    significant: np.ndarray

    @property
    def dropped_points(self) -> int:
        """Points left out for low coherence."""
        return int(np.count_nonzero(~self.used))


@dataclass(frozen=True)
class FailingBand:
    """A run of frequencies where one channel's error exceeds the measurement's noise.

    Attributes
    ----------
    channel : the channel
    start, stop : first and last frequency of the run, rad/s
    share_of_J : fraction of the overall J contributed by the band's points
    magnitude_error_db, phase_error_deg : mean residuals over the band, dB and deg (model minus
        measurement)
    magnitude_peak_db, phase_peak_deg : the residuals of largest size in the band, dB and deg
    magnitude_significant, phase_significant : whether each alone exceeds the noise in the band
    mode : name of the mode whose frequency lies in or near the band, or None
    mode_frequency : that mode's frequency, rad/s (natural frequency, or ``|eigenvalue|`` of a
        real root), or None
    description : one sentence for a person
    """

    channel: str
    start: float
    stop: float
    share_of_J: float
    magnitude_error_db: float
    phase_error_deg: float
    magnitude_peak_db: float
    phase_peak_deg: float
    magnitude_significant: bool
    phase_significant: bool
    mode: str | None
    mode_frequency: float | None
    description: str


@dataclass(frozen=True)
class Comparison:
    """A model against a measurement: J per channel and overall, failing bands, a verdict.

    Attributes
    ----------
    omega : the measurement's frequencies, rad/s
    J : overall cost, the mean of the channel Js
    rms_magnitude_db, rms_phase_deg : RMS residuals pooled over every used point, dB, deg
    channels : per channel comparison
    failing_bands : ranked by share of J, largest first
    noise_source : ``"averages"`` (coherence and the number of averages), ``"given"``
        (per-point standard deviations of the measurement), ``"residuals"`` (scale estimated
        from the residuals: averages unknown) or ``"mixed"`` when channels differ
    verdict : one sentence
    """

    omega: np.ndarray
    J: float
    rms_magnitude_db: float
    rms_phase_deg: float
    channels: dict[str, ChannelComparison]
    failing_bands: list[FailingBand]
    noise_source: str
    verdict: str

    @property
    def dropped_points(self) -> dict[str, int]:
        """Per channel, points left out for low coherence."""
        return {name: c.dropped_points for name, c in self.channels.items()}


# -- the building blocks (also used by the fit) ------------------------------------------------
def residuals(model: np.ndarray, measured: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Model minus measurement: magnitude in dB and phase in deg wrapped into [-180, 180)."""
    ratio = np.asarray(model) / np.asarray(measured)
    magnitude_db = 20.0 * np.log10(np.abs(ratio))
    phase_deg = (np.degrees(np.angle(ratio)) + 180.0) % 360.0 - 180.0
    return magnitude_db, phase_deg


def point_cost(
    magnitude_db: np.ndarray, phase_deg: np.ndarray, coherence: np.ndarray
) -> np.ndarray:
    """Weighted error of each point, ``W_gamma [dB^2 + 0.01745 deg^2]``, 0 where not usable."""
    cost = coherence_weight(coherence) * (magnitude_db**2 + PHASE_WEIGHT * phase_deg**2)
    return np.where(usable(coherence), cost, 0.0)


def channel_cost(point_costs: np.ndarray, coherence: np.ndarray) -> float:
    """``J = (20 / n) sum(point costs)`` over the ``n`` usable points."""
    return float(20.0 * np.sum(point_costs) / np.count_nonzero(usable(coherence)))


def cost(model_response: Mapping[str, np.ndarray], measurement: FrequencyMeasurement) -> float:
    """Overall J only (the mean of the channel Js): the cheap path for a fit's cost function."""
    per_channel = []
    for name, ch in measurement.channels.items():
        points = point_cost(*residuals(model_response[name], ch.response), ch.coherence)
        per_channel.append(channel_cost(points, ch.coherence))
    return float(np.mean(per_channel))


# -- the comparison ------------------------------------------------------------------------------
def compare(
    model_response: Mapping[str, np.ndarray],
    measurement: FrequencyMeasurement,
    modes: Sequence[Mode] | None = None,
) -> Comparison:
    """Compare a model's response with a measurement.

    Parameters
    ----------
    model_response : channel -> complex ``x / delta_a`` of the model at ``measurement.omega``
        (rad/rad or (rad/s)/rad); must hold every channel of the measurement
    measurement : the measured frequency response
    modes : the model's modes (``app.physics.modes.modes``), to name the mode near a failing
        band; None: bands name no mode

    Returns
    -------
    Comparison

    Raises
    ------
    MeasurementError
        if a channel keeps fewer than 3 points of coherence >= 0.6

    Notes
    -----
    Noise model. Each measured point has a standard deviation, in decreasing precedence:
    the measurement's own ``std_magnitude_db`` / ``std_phase_deg``; else the H1 random error
    ``eps`` from the coherence and ``averages`` (Bendat and Piersol, *Random Data*, eq. 9.90:
    ``sigma_dB = 8.686 eps``, ``sigma_phase = eps`` rad), floored at 1 %; else, with
    ``averages`` unknown, ``eps`` for one average times a scale ``k`` estimated robustly from
    the residuals of all such channels: ``k^2 = median(statistic) / (2 ln 2)``, the median of a
    chi-square variable with 2 degrees of freedom being ``2 ln 2``. A median is unmoved by a
    misfit confined to less than half the points; a misfit spread evenly over every frequency,
    though, is then indistinguishable from noise.

    Failing bands. Per point the statistic ``(dB / sigma_dB)^2 + (deg / sigma_deg)^2`` is
    chi-square with 2 degrees of freedom under "the model is right" (magnitude and phase errors
    of an H1 estimate are independent, each of standard deviation ``eps``); with an estimated
    scale it is ``2 F(2, nu)``, ``nu = 2 N`` for the ``N`` points behind the scale. A point is
    significant above the 99 % quantile; a failing band is a run of at least 3 consecutive used
    points that are all significant, so pure noise makes one with probability about
    ``N 0.01^3`` (0.1 % for 4 channels of 200 points); runs of one channel separated by at
    most 3 points are joined into one band. Within a band, the magnitude (phase)
    error alone is called significant when ``sum (dB / sigma_dB)^2`` over its ``m`` points
    exceeds the 99 % quantile of chi-square with ``m`` degrees of freedom (``m F(m, nu)``).
    """
    check_usable(measurement)
    raw = {
        name: (*residuals(_model_channel(model_response, name, ch), ch.response), ch.coherence)
        for name, ch in measurement.channels.items()
    }
    noise, source = _noise(measurement, raw)
    channels = {
        name: _channel(name, measurement.omega, *raw[name], *noise[name])
        for name in measurement.channels
    }
    J = float(np.mean([c.J for c in channels.values()]))
    bands = _failing_bands(measurement.omega, channels, noise, J, modes or ())
    return Comparison(
        omega=measurement.omega,
        J=J,
        rms_magnitude_db=_rms(np.concatenate([c.magnitude_db[c.used] for c in channels.values()])),
        rms_phase_deg=_rms(np.concatenate([c.phase_deg[c.used] for c in channels.values()])),
        channels=channels,
        failing_bands=bands,
        noise_source=source,
        verdict=_verdict(J, bands, source),
    )


def compare_model(model: LateralModel, measurement: FrequencyMeasurement) -> Comparison:
    """:func:`compare` of ``model``'s own response, naming the model's modes near failing bands.

    Raises
    ------
    PhysicsError
        (``field="model"``) where the model's response has no finite magnitude in dB (see
        :func:`measured_pairs`); ``SingularFrequencyError`` where a measured frequency lands
        on a pole.

    Examples
    --------
    The Navion's model against a Navion whose aileron lags by 0.2 s:

    >>> from app.physics import CATALOG, NAVION, LateralModel
    >>> from app.identification import chirp, compare_model, estimate_frequency_response
    >>> from app.identification import noisy_time_histories
    >>> lagging = LateralModel(NAVION, (CATALOG["actuator_lag"]({"tau": 0.2}),))
    >>> aileron = chirp(0.02, (0.3, 12.0), duration=120.0, sample_rate=50.0)
    >>> noise = {"beta": 2e-4, "p": 1e-3, "r": 5e-4, "phi": 5e-4}
    >>> records = noisy_time_histories(lagging, aileron, 50.0, noise, seed=1)
    >>> comparison = compare_model(LateralModel(NAVION), estimate_frequency_response(records))
    >>> comparison.J > 100  # CIFER's acceptance limit: the model misses the data
    True
    >>> comparison.failing_bands[0].mode  # the mode nearest the worst band
    'roll'
    """
    return compare(measured_pairs(model, measurement), measurement, modes(model))


NO_CONTROL_POWER = (
    "the aircraft has no control power in {input}: give its control derivatives (a first guess "
    "is enough to fit from)"
)


def inputs_without_control_power(
    model: LateralModel, measurement: FrequencyMeasurement
) -> list[str]:
    """The measured inputs to which the model's every response is zero (no control
    derivative of the aircraft and no effect adding one: the Navion's rudder), in
    :data:`INPUTS` order."""
    measured = {split_pair(pair_name(name))[1] for name in measurement.channels}
    with np.errstate(over="ignore", invalid="ignore"):
        response = model.frequency_response(measurement.omega[:1])
    return [
        name for name in INPUTS if name in measured and not np.any(response[:, INPUTS.index(name)])
    ]


def measured_pairs(model: LateralModel, measurement: FrequencyMeasurement) -> dict[str, np.ndarray]:
    """The model's response at ``measurement.omega`` for each measured channel, by its name.

    A closed-loop estimate (``estimation.closed_loop``) meets the model with its aileron loop
    closed by the estimate's feedback (:func:`app.physics.closed_loop.close_loop`): its
    channels are the closed loop's responses to the rudder.

    Raises ``PhysicsError`` (``field="model"``) where a measured pair's response has no finite
    magnitude in dB: an input without control power (a rudder channel on an aircraft with no
    rudder data), or values that overflow.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        response = model.frequency_response(measurement.omega)
    flat = response.reshape(len(PAIRS), -1)
    loop = None if measurement.estimation is None else measurement.estimation.closed_loop
    if loop is None:
        pairs = {name: flat[PAIRS.index(pair_name(name))] for name in measurement.channels}
    else:
        with np.errstate(over="ignore", invalid="ignore"):
            closed = close_loop(response, loop.feedback)
        pairs = {
            name: closed[CLOSED_LOOP_OUTPUTS.index(split_pair(pair_name(name))[0])]
            for name in measurement.channels
        }
    for name, values in pairs.items():
        bad = ~(np.isfinite(values) & (values != 0))
        if not bad.any():
            continue
        i = int(np.argmax(bad))
        output, input_ = split_pair(pair_name(name))
        hint = (
            NO_CONTROL_POWER.format(input=input_)
            if not np.any(flat[[PAIRS.index(f"{o}/{input_}") for o in OUTPUTS]])
            else "values that overflow"
        )
        raise PhysicsError(
            f"the model's {output}/{input_} response at omega = {measurement.omega[i]:.6g} "
            f"rad/s is {values[i]}, which has no finite magnitude in dB ({hint})",
            field="model",
        )
    return pairs


def _model_channel(
    model_response: Mapping[str, np.ndarray], name: str, ch: ChannelMeasurement
) -> np.ndarray:
    if name not in model_response:
        raise ValueError(f"the model response lacks the measured channel {name!r}")
    response = np.asarray(model_response[name])
    if response.shape != ch.response.shape:
        raise ValueError(
            f"model response {name!r} has shape {response.shape}, the measurement "
            f"{ch.response.shape}"
        )
    return response


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2)))


# -- noise ---------------------------------------------------------------------------------------
# Per channel: (sigma_dB, sigma_deg, nu); nu None means a known scale (chi-square tests).
ChannelNoise = tuple[np.ndarray, np.ndarray, float | None]


def _noise(
    measurement: FrequencyMeasurement, raw: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]]
) -> tuple[dict[str, ChannelNoise], str]:
    """Standard deviation of every point, and where it came from (see :func:`compare`)."""
    shapes = {name: _sigmas(ch, measurement.averages) for name, ch in measurement.channels.items()}
    sources = {_source(ch, measurement.averages) for ch in measurement.channels.values()}
    scaled = [
        n
        for n, ch in measurement.channels.items()
        if _source(ch, measurement.averages) == "residuals"
    ]
    k, nu = _residual_scale({n: (*shapes[n], *raw[n]) for n in scaled})
    floor_db, floor_deg = DB_PER_NEPER * RELATIVE_ERROR_FLOOR, np.degrees(RELATIVE_ERROR_FLOOR)
    noise = {}
    for name, (sigma_db, sigma_deg) in shapes.items():
        if name in scaled:  # the 1 % floor holds after scaling too
            sigma_db, sigma_deg = (
                np.maximum(k * sigma_db, floor_db),
                np.maximum(k * sigma_deg, floor_deg),
            )
        noise[name] = (sigma_db, sigma_deg, nu if name in scaled else None)
    return noise, sources.pop() if len(sources) == 1 else "mixed"


def _source(ch: ChannelMeasurement, averages: float | None) -> str:
    if ch.std_magnitude_db is not None and ch.std_phase_deg is not None:
        return "given"
    return "residuals" if averages is None else "averages"


def _sigmas(ch: ChannelMeasurement, averages: float | None) -> tuple[np.ndarray, np.ndarray]:
    """sigma_dB and sigma_deg per point: the given ones, else from the H1 random error."""
    eps = random_error(ch.coherence, averages)
    sigma_db = DB_PER_NEPER * eps if ch.std_magnitude_db is None else ch.std_magnitude_db
    sigma_deg = np.degrees(eps) if ch.std_phase_deg is None else ch.std_phase_deg
    return np.asarray(sigma_db, dtype=float), np.asarray(sigma_deg, dtype=float)


def _residual_scale(parts: Mapping[str, tuple[np.ndarray, ...]]) -> tuple[float, float | None]:
    """Robust scale ``k`` of the one-average noise shape, and the degrees of freedom behind it.

    ``parts``: channel -> (sigma_dB shape, sigma_deg shape, dB residuals, deg residuals,
    coherence).
    """
    if not parts:
        return 1.0, None
    q = np.concatenate([
        ((db / s_db) ** 2 + (deg / s_deg) ** 2)[usable(coh)]
        for s_db, s_deg, db, deg, coh in parts.values()
    ])  # fmt: skip
    k = np.sqrt(np.median(q) / (2.0 * np.log(2.0)))
    return float(k), 2.0 * q.size


def _critical(dof: int, nu: float | None) -> float:
    """99 % point of a sum of ``dof`` squared standard normals (``dof F(dof, nu)`` if scaled)."""
    if nu is None:
        return float(stats.chi2.ppf(1.0 - SIGNIFICANCE, dof))
    return float(dof * stats.f.ppf(1.0 - SIGNIFICANCE, dof, nu))


# -- per channel ---------------------------------------------------------------------------------
def _channel(
    name: str,
    omega: np.ndarray,
    magnitude_db: np.ndarray,
    phase_deg: np.ndarray,
    coherence: np.ndarray,
    sigma_db: np.ndarray,
    sigma_deg: np.ndarray,
    nu: float | None,
) -> ChannelComparison:
    used = usable(coherence)
    costs = point_cost(magnitude_db, phase_deg, coherence)
    statistic = (magnitude_db / sigma_db) ** 2 + (phase_deg / sigma_deg) ** 2
    worst = int(np.argmax(np.where(used, costs, -1.0)))
    return ChannelComparison(
        channel=name,
        J=channel_cost(costs, coherence),
        rms_magnitude_db=_rms(magnitude_db[used]),
        rms_phase_deg=_rms(phase_deg[used]),
        max_error=MaxError(
            float(omega[worst]),
            float(magnitude_db[worst]),
            float(phase_deg[worst]),
            float(costs[worst]),
        ),
        magnitude_db=magnitude_db,
        phase_deg=phase_deg,
        used=used,
        cost=costs,
        sigma_magnitude_db=sigma_db,
        sigma_phase_deg=sigma_deg,
        statistic=statistic,
        significant=used & (statistic > _critical(2, nu)),
    )


# -- failing bands -------------------------------------------------------------------------------
def _runs(flags: np.ndarray, min_length: int, max_gap: int) -> list[tuple[int, int]]:
    """``(first, last)`` index of each run of True in ``flags`` at least ``min_length`` long,
    runs separated by at most ``max_gap`` False entries joined into one."""
    edges = np.diff(np.concatenate([[0], flags.astype(int), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    runs: list[tuple[int, int]] = []
    for a, b in zip(starts, stops, strict=True):
        if b - a + 1 < min_length:
            continue
        if runs and a - runs[-1][1] - 1 <= max_gap:
            runs[-1] = (runs[-1][0], int(b))
        else:
            runs.append((int(a), int(b)))
    return runs


def _failing_bands(
    omega: np.ndarray,
    channels: Mapping[str, ChannelComparison],
    noise: Mapping[str, ChannelNoise],
    J: float,
    modes: Sequence[Mode],
) -> list[FailingBand]:
    bands = []
    for name, c in channels.items():
        index = np.flatnonzero(c.used)  # runs are counted over used points only
        for first, last in _runs(c.significant[index], MIN_RUN, MAX_GAP):
            points = index[first : last + 1]
            bands.append(_band(omega, c, points, noise[name][2], J, len(channels), modes))
    return sorted(bands, key=lambda b: b.share_of_J, reverse=True)


def _band(
    omega: np.ndarray,
    c: ChannelComparison,
    points: np.ndarray,
    nu: float | None,
    J: float,
    n_channels: int,
    modes: Sequence[Mode],
) -> FailingBand:
    m = points.size
    contribution = 20.0 * c.cost[points].sum() / np.count_nonzero(c.used) / n_channels
    start, stop = float(omega[points[0]]), float(omega[points[-1]])
    worst = float(omega[points[np.argmax(c.cost[points])]])
    mode = _nearby_mode(start, stop, worst, modes)
    band = FailingBand(
        channel=c.channel,
        start=start,
        stop=stop,
        share_of_J=float(contribution / J) if J > 0 else 0.0,
        magnitude_error_db=float(np.mean(c.magnitude_db[points])),
        phase_error_deg=float(np.mean(c.phase_deg[points])),
        magnitude_peak_db=_peak(c.magnitude_db[points]),
        phase_peak_deg=_peak(c.phase_deg[points]),
        magnitude_significant=bool(
            np.sum((c.magnitude_db[points] / c.sigma_magnitude_db[points]) ** 2) > _critical(m, nu)
        ),
        phase_significant=bool(
            np.sum((c.phase_deg[points] / c.sigma_phase_deg[points]) ** 2) > _critical(m, nu)
        ),
        mode=mode.name if mode else None,
        mode_frequency=_mode_frequency(mode) if mode else None,
        description="",
    )
    return replace(band, description=describe(band))


def _mode_frequency(mode: Mode) -> float:
    """Natural frequency of an oscillatory mode, ``|eigenvalue|`` of a real root, rad/s."""
    if mode.natural_frequency_rad_s is not None:
        return mode.natural_frequency_rad_s
    return abs(mode.eigenvalue)


def _nearby_mode(start: float, stop: float, worst: float, modes: Sequence[Mode]) -> Mode | None:
    """The mode whose frequency is in ``[start / 1.25, stop * 1.25]``, nearest (on a log scale)
    the band's point of largest weighted error ``worst`` (rad/s) when several are."""
    near = [m for m in modes if start / MODE_MARGIN <= _mode_frequency(m) <= stop * MODE_MARGIN]
    return min(near, key=lambda m: abs(np.log(_mode_frequency(m) / worst)), default=None)


# -- words ---------------------------------------------------------------------------------------
def _number(x: float) -> str:
    """Two significant digits, without exponent notation (3.2, 0.026, 12, 150)."""
    x = float(x)
    return f"{x:.0f}" if abs(x) >= 10 else f"{x:.2g}"


def _peak(values: np.ndarray) -> float:
    """The entry of largest size, with its sign."""
    return float(values[np.argmax(np.abs(values))])


def _error_words(what: str, mean: float, peak: float, unit: str) -> str:
    """ "phase 8 deg too low" when the error keeps one sign (``|mean| >= |peak| / 2``), else
    "phase off by up to 5.5 deg (changing sign)"."""
    if abs(mean) >= 0.5 * abs(peak):
        return f"{what} {_number(abs(mean))} {unit} too {'high' if mean > 0 else 'low'}"
    return f"{what} off by up to {_number(abs(peak))} {unit} (changing sign)"


def describe(band: FailingBand) -> str:
    """One sentence: "r/delta_a: phase 8 deg too low between 3.2 and 7.5 rad/s, around the
    Dutch-roll frequency (4.9 rad/s); magnitude within noise" (the errors are the model's)."""
    magnitude = _error_words("magnitude", band.magnitude_error_db, band.magnitude_peak_db, "dB")
    phase = _error_words("phase", band.phase_error_deg, band.phase_peak_deg, "deg")
    where = f"between {_number(band.start)} and {_number(band.stop)} rad/s"
    if band.mode is not None and band.mode_frequency is not None:
        label = MODE_LABELS.get(band.mode, band.mode)
        where += f", around the {label} frequency ({_number(band.mode_frequency)} rad/s)"
    head = f"{pair_name(band.channel)}: "
    if band.magnitude_significant and not band.phase_significant:
        return f"{head}{magnitude} {where}; phase within noise"
    if band.phase_significant and not band.magnitude_significant:
        return f"{head}{phase} {where}; magnitude within noise"
    tail = "" if band.magnitude_significant else "; each within noise alone, not together"
    return f"{head}{magnitude} and {phase} {where}{tail}"


def _quality(J: float) -> str:
    if J <= J_NEARLY_INDISTINGUISHABLE:
        return f"J = {J:.3g}, nearly indistinguishable by the usual criterion (J <= 50)"
    if J <= J_ACCEPTABLE:
        return f"J = {J:.3g}, acceptable by the usual criterion (J <= 100)"
    return f"J = {J:.3g}, above the usual acceptance limit of 100"


def _verdict(J: float, bands: Sequence[FailingBand], source: str) -> str:
    if not bands:
        verdict = (
            f"The model matches the measurement within its noise (no failing band); {_quality(J)}."
        )
        if source in ("residuals", "mixed"):
            verdict += (
                " The noise scale was estimated from the residuals (no averages given), so a "
                "misfit spread evenly over all frequencies would pass as noise."
            )
        return verdict
    top = bands[0]
    count = f"{len(bands)} band" + ("s" if len(bands) > 1 else "")
    return (
        f"The model departs from the measurement beyond its noise in {count}; the largest "
        f"({top.share_of_J:.0%} of J): {top.description}. {_quality(J)}."
    )
