"""Measurements as the identification layer sees them: a frequency response with its random
error, and the time histories of a manoeuvre."""

from dataclasses import dataclass, field
from typing import cast

import numpy as np

from app.identification.errors import MeasurementError
from app.physics.closed_loop import Feedback

DB_PER_NEPER = 20.0 / np.log(10.0)  # dB per unit of ln|H|: 8.686


@dataclass(frozen=True)
class ChannelMeasurement:
    """One channel of a measured frequency response (per rad of aileron).

    Attributes
    ----------
    response : complex ``x / delta_a`` at each frequency (rad/rad or (rad/s)/rad)
    coherence : magnitude-squared coherence, in [0, 1] (1 when not measured)
    std_magnitude_db, std_phase_deg : per-point standard deviations given by the user, dB and
        deg, overriding the coherence-based random error; None when not given
    """

    response: np.ndarray
    coherence: np.ndarray
    std_magnitude_db: np.ndarray | None = None
    std_phase_deg: np.ndarray | None = None

    def __post_init__(self) -> None:
        """Refuse arrays of other lengths than the response, a response without a finite
        magnitude in dB, a coherence outside [0, 1] and standard deviations that are not
        finite and positive. ``MeasurementError.field`` names the attribute and the index."""
        response = np.asarray(self.response)
        if response.ndim != 1:
            raise MeasurementError(
                f"the response must be 1-D (one value per frequency), got shape {response.shape}",
                field="response",
            )
        for name in ("coherence", "std_magnitude_db", "std_phase_deg"):
            values = getattr(self, name)
            if values is not None and np.shape(values) != response.shape:
                raise MeasurementError(
                    f"has {np.size(values)} values, the response has {response.size}", field=name
                )
        _check_where(
            np.isfinite(response) & (response != 0),
            "the response {} has no finite magnitude in dB", response, "response", echo=False,
        )  # fmt: skip
        coherence = np.asarray(self.coherence, dtype=float)
        _check_where((coherence >= 0) & (coherence <= 1), "coherence {} is not in [0, 1]",
                     coherence, "coherence")  # fmt: skip
        for name in ("std_magnitude_db", "std_phase_deg"):
            if (std := getattr(self, name)) is not None:
                std = np.asarray(std, dtype=float)
                _check_where(np.isfinite(std) & (std > 0), "{} is not finite and positive",
                             std, name)  # fmt: skip


@dataclass(frozen=True)
class FeedbackFit:
    """The aileron feedback ``delta_a = -(k_beta beta + k_p p + k_r r + k_phi phi)`` fitted to
    time histories by least squares (:func:`app.identification.feedback.identify_feedback`).

    Attributes
    ----------
    feedback : the fitted gains (rad per rad, rad per rad/s); a state not regressed on is 0
    std : per gain of ``regressors`` (``"k_phi"`` ...), its standard error, the gain's unit,
        corrected for residuals correlated along time
    regressors : the states regressed on, in state order
    r_squared : fraction of the aileron's variance about its record means the feedback
        explains, 0 to 1
    residual_rms_rad : RMS of what the feedback leaves of the aileron, rad
    samples : samples regressed on, over all records
    variance_inflation : per gain, the ratio of its corrected variance to the white-residual
        one (1 for white residuals)
    collinearity : per gain, its regressor's variance inflation factor ``1 / (1 - R_j^2)``,
        ``R_j^2`` the fraction of that state explained by the other regressors (1: unrelated)
    left_out : states recorded but not regressed on by the default selection, each moving
        with those kept (variance inflation factor above 10)
    """

    feedback: Feedback
    std: dict[str, float]
    regressors: tuple[str, ...]
    r_squared: float
    residual_rms_rad: float
    samples: int
    variance_inflation: dict[str, float]
    collinearity: dict[str, float]
    left_out: tuple[str, ...] = ()


@dataclass(frozen=True)
class ClosedLoop:
    """The loop a closed-loop estimate's model is closed by.

    Attributes
    ----------
    feedback : the gains that close the model's aileron loop wherever the measurement meets a
        model (compare, fit)
    source : ``"identified"`` (``fit``'s gains) or ``"stated"`` (the request's)
    fit : the feedback identified from the records (also when the gains are stated: the two
        can be set side by side); None when a record lacks what it needs
    statement : the loop in words, with its fit
    """

    feedback: Feedback
    source: str
    fit: FeedbackFit | None
    statement: str


@dataclass(frozen=True)
class Estimation:
    """How a frequency response was estimated from time histories.

    Attributes
    ----------
    conditioning : ``"multi_input"`` (each pair conditioned on the other input),
        ``"single_input"`` (each input's ratio alone) or ``"closed_loop"`` (the rudder the only
        input, the aileron one of the responses: a loop closed on the aileron)
    inputs : the inputs of the estimate, those that move in some record
    sources : input -> indices of the records in which it moves (the records its pairs are
        estimated from)
    windows_s : the window lengths combined, s, longest first (one: the period, when periodic)
    period_s : the period of a periodic input transformed exactly, s; None: Hann windows
    multiple_coherence : output -> fraction of its power the inputs explain, per frequency
    input_coherence : coherence between the two inputs per frequency; None for one input
    inseparable_omega : frequencies left out because the inputs were too correlated there to
        separate their responses, rad/s
    band : ``(low, high)`` of the estimate's grid, rad/s: given, or the default band (the
        longest window's reach to a fifth of the sample rate, narrowed to ``excited_band``)
    excited_band : ``(low, high)`` the inputs excite, rad/s: where each input's power per log
        frequency is within a thousandth of its peak
        (:func:`~app.identification.excitation.excited_band`), whatever band was given
    period_detected : True when ``period_s`` was detected from the records, not given
    dropped_pairs : channel name (``"ay"``, the aileron's, ``"ay/delta_r"``) -> why its pair is
        left out of the channels: it keeps fewer than 3 points of (partial) coherence >= 0.6
    unrecorded : input -> indices of the records without its column (estimated as held at
        trim there); inputs every record holds are left out
    held : the inputs the request states were held at trim where a record lacks them
    closed_loop : for ``conditioning="closed_loop"``, the loop its responses are closed by;
        None otherwise
    """

    conditioning: str
    inputs: tuple[str, ...]
    sources: dict[str, tuple[int, ...]]
    windows_s: tuple[float, ...]
    period_s: float | None
    multiple_coherence: dict[str, np.ndarray]
    input_coherence: np.ndarray | None
    inseparable_omega: np.ndarray
    band: tuple[float, float]
    excited_band: tuple[float, float]
    period_detected: bool = False
    dropped_pairs: dict[str, str] = field(default_factory=dict)
    unrecorded: dict[str, tuple[int, ...]] = field(default_factory=dict)
    held: tuple[str, ...] = ()
    closed_loop: ClosedLoop | None = None


@dataclass(frozen=True)
class FrequencyMeasurement:
    """A measured frequency response on one grid.

    Attributes
    ----------
    omega : frequencies, rad/s, strictly increasing
    channels : channel name (``beta``, ``p``, ``r``, ``phi``) -> its data
    averages : number of independent averages behind each estimate (``n_d`` of the random-error
        formula); None when unknown, in which case the noise scale must be estimated from the
        residuals (and significance tests use F rather than chi-square)
    dropped_points : per channel, points removed for low coherence during estimation
    estimation : how it was estimated from time histories; None when measured as given
    """

    omega: np.ndarray
    channels: dict[str, ChannelMeasurement]
    averages: float | None = None
    dropped_points: dict[str, int] = field(default_factory=dict)
    estimation: Estimation | None = None

    def __post_init__(self) -> None:
        """Refuse a grid that is not strictly increasing positive frequencies (:func:`check_grid`)
        and channels of another length; a channel checks its own values when it is built."""
        omega = np.asarray(self.omega)
        check_grid(omega)
        for name, channel in self.channels.items():
            if np.shape(channel.response) != omega.shape:
                raise MeasurementError(
                    f"has {np.size(channel.response)} values, omega_rad_s has {omega.size}",
                    field=f"channels.{name}.response",
                )


def check_grid(omega: np.ndarray) -> None:
    """Raise ``MeasurementError`` unless ``omega`` (rad/s) is 1-D, finite, positive and strictly
    increasing; ``field`` is ``omega_rad_s.<index>`` of the first bad frequency."""
    if omega.ndim != 1:
        raise MeasurementError(f"omega must be 1-D, got shape {omega.shape}", field="omega_rad_s")
    _check_where(np.isfinite(omega) & (omega > 0), "{} rad/s is not finite and positive", omega,
                 "omega_rad_s")  # fmt: skip
    rising = np.diff(omega) > 0
    if not rising.all():
        i = int(np.argmin(rising)) + 1
        raise MeasurementError(
            f"must be strictly increasing: {omega[i - 1]} precedes it",
            field=f"omega_rad_s.{i}",
            value=float(omega[i]),
        )


def _check_where(
    good: np.ndarray, message: str, values: np.ndarray, field: str, *, echo: bool = True
) -> None:
    """Raise ``MeasurementError`` at ``field.<i>``, the first ``i`` not ``good``; ``message``
    takes the value there, and the error carries it unless ``echo`` is false (a complex value
    has no JSON)."""
    if not good.all():
        i = int(np.argmin(good))
        value = float(values[i]) if echo else None
        raise MeasurementError(message.format(values[i]), field=f"{field}.{i}", value=value)


@dataclass(frozen=True)
class TimeRecord:
    """One manoeuvre, uniformly sampled.

    Attributes
    ----------
    t : sample times, s, uniformly spaced
    delta_a : aileron input, rad; None when not recorded
    outputs : output -> measured signal (beta rad, p and r rad/s, phi rad, ay ft/s^2 or
        m/s^2); NaN marks a missing sample, which the estimation
        (:mod:`app.identification.spectra`) refuses as a gap
    delta_r : rudder input, rad; None when not recorded
    """

    t: np.ndarray
    delta_a: np.ndarray | None
    outputs: dict[str, np.ndarray]
    delta_r: np.ndarray | None = None

    @property
    def inputs(self) -> dict[str, np.ndarray]:
        """The recorded inputs, by name (``delta_a``, ``delta_r``)."""
        given = {"delta_a": self.delta_a, "delta_r": self.delta_r}
        return {name: values for name, values in given.items() if values is not None}

    @property
    def step(self) -> float:
        """The mean sample interval, s."""
        return float((self.t[-1] - self.t[0]) / (np.size(self.t) - 1))

    def input_array(self) -> np.ndarray:
        """``(2, n)``: ``delta_a``, ``delta_r``, rad; an input not recorded is zero (trim)."""
        zero = np.zeros(np.shape(self.t))
        return np.stack([zero if values is None else np.asarray(values, dtype=float)
                         for values in (self.delta_a, self.delta_r)])  # fmt: skip


def h1_relative_error(coherence: np.ndarray, averages: float | None) -> np.ndarray:
    """Normalised random error of an H1 frequency-response estimate.

    ``eps = sqrt(1 - gamma^2) / (|gamma| sqrt(2 n_d))`` (Bendat and Piersol, Random Data,
    eq. 9.90): the standard deviation of ``ln|H|`` and of the phase in rad. With ``averages``
    None, ``n_d = 1`` gives the shape only, to be scaled by an estimated noise factor.
    Coherence 1 gives 0: callers floor it (a perfect estimate has no random error).
    """
    gamma2 = np.clip(np.asarray(coherence, dtype=float), 1e-12, 1.0)
    n_d = 1.0 if averages is None else float(averages)
    # cast, not np.asarray: a scalar coherence gives a numpy scalar, returned as such
    return cast(np.ndarray, np.sqrt((1.0 - gamma2) / gamma2) / np.sqrt(2.0 * n_d))


# -- which points count: the coherence rules ------------------------------------------------
COHERENCE_THRESHOLD = 0.6
"""Points with a smaller magnitude-squared coherence are left out of J, of the fit and of
every test."""

MIN_USABLE_POINTS = 3
"""Fewest points with coherence >= 0.6 a channel must keep to be compared or fitted."""

RELATIVE_ERROR_FLOOR = 0.01
"""No point is trusted better than 1 % (0.087 dB, 0.57 deg): sensor calibration and bias
errors remain when the coherence is 1 and the random error formula gives zero."""


def usable(coherence: np.ndarray) -> np.ndarray:
    """True where the magnitude-squared coherence is at least 0.6 (the point enters J)."""
    return np.asarray(coherence) >= COHERENCE_THRESHOLD


def usable_shortfall(coherence: np.ndarray) -> str | None:
    """``"<kept> of <n> points with coherence >= 0.6"`` when a channel keeps fewer than 3
    usable points (a NaN coherence is not usable); None when it keeps enough."""
    kept = int(np.count_nonzero(usable(coherence)))
    if kept >= MIN_USABLE_POINTS:
        return None
    return f"{kept} of {np.size(coherence)} points with coherence >= {COHERENCE_THRESHOLD}"


def check_usable(
    measurement: FrequencyMeasurement, field: str = "channels.{channel}.coherence"
) -> None:
    """Raise ``MeasurementError`` unless every channel keeps at least 3 points of coherence
    >= 0.6; ``field`` is the error's location, ``{channel}`` standing for the channel's name."""
    if not measurement.channels:
        raise MeasurementError("the measurement has no channel", field="channels")
    for name, ch in measurement.channels.items():
        check_usable_channel(name, ch.coherence, field.format(channel=name))


def check_usable_channel(name: str, coherence: np.ndarray, field: str) -> None:
    """Raise ``MeasurementError`` (at ``field``) unless channel ``name`` keeps at least 3
    points of coherence >= 0.6 (a NaN coherence is not usable)."""
    if (shortfall := usable_shortfall(coherence)) is not None:
        raise MeasurementError(
            f"channel {name!r} has {shortfall}; at least {MIN_USABLE_POINTS} are needed (drop the "
            "channel, or excite it more strongly in this band)",
            field=field,
        )


def coherence_weight(coherence: np.ndarray) -> np.ndarray:
    """``W_gamma = (1.58 (1 - exp(-gamma^2)))^2``: about 1 at coherence 1, 0.41 at 0.6."""
    # cast, not np.asarray: a scalar coherence gives a numpy scalar, returned as such
    return cast(np.ndarray, (1.58 * (1.0 - np.exp(-np.asarray(coherence, dtype=float)))) ** 2)


def random_error(coherence: np.ndarray, averages: float | np.ndarray | None) -> np.ndarray:
    """Relative random error ``eps`` of an H1 estimate (``h1_relative_error``), floored at 1 %.

    ``eps`` is the standard deviation of ``ln|H|`` (``8.686 eps`` dB) and of the phase (``eps``
    rad). ``averages`` may differ per point; None gives the shape for one average, to be scaled.
    """
    n_d = 1.0 if averages is None else np.asarray(averages, dtype=float)
    # cast, not np.asarray: a scalar coherence gives a numpy scalar, returned as such
    return cast(
        np.ndarray,
        np.maximum(h1_relative_error(coherence, None) / np.sqrt(n_d), RELATIVE_ERROR_FLOOR),
    )
