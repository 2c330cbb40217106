"""A measurement in a request: a measured frequency response, or time histories from which the
service estimates one (``kind`` tells which).

Validation builds the identification layer's :class:`FrequencyMeasurement` (estimating it from
time histories), so that every bad input, including those only the estimation can find (a gap,
non-uniform time, a band the records cannot resolve), is a 422 located at the field.
"""

import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    model_validator,
)

from app.config import get_settings
from app.identification.closed_loop import estimate_closed_loop
from app.identification.errors import MeasurementError
from app.identification.held import check_recorded, held_statements
from app.identification.measurement import (
    ChannelMeasurement,
    FrequencyMeasurement,
    TimeRecord,
    check_grid,
    check_usable,
)
from app.identification.segment_plans import OVERLAP
from app.identification.spectra import estimate_frequency_response
from app.physics.channels import OUTPUTS, channel_name, pair_name, split_pair
from app.schemas.aircraft import Finite, Integer, Positive, Real
from app.schemas.channels import AnswerChannel, Channel, InputName
from app.schemas.errors import Location, invalid
from app.schemas.feedback import ClosedLoopOut, FeedbackRequest, closed_loop_data

MAX_BINS = 10_000
"""Most log bins an estimate may ask for: a thousand per decade over a decade, finer than any
plot resolves; the grid's edges are allocated before any line is binned."""

MAX_WINDOWS = 10
"""Most window lengths a composite estimate may combine (CIFER combines up to five)."""

MAX_MAGNITUDE_DB = 2000.0
"""Largest |magnitude| of a measured response accepted, dB (|x / delta_a| within 1e+-100): far
beyond any aircraft's, and far enough inside a double's range (1e+-308) that the residuals,
costs and their squares stay finite."""

SAMPLE_SPACING_S = (1e-6, 1e3)
"""Range of a time history's mean sample spacing accepted, s (1 MHz to one sample in 17 min):
beyond it the frequencies' squares over- or underflow in the binning."""

MAX_PHASE_DEG = 1e12
"""Largest phase magnitude accepted, deg: at 1e12 deg a double still resolves 1e-4 deg."""

CoherencePoint = Annotated[Real, Field(ge=0, le=1, allow_inf_nan=False)]
Sample = Real | None
"""A time sample; null (or NaN) marks a missing one, which the estimation refuses as a gap."""

EXAMPLE_FREQUENCY_RESPONSE: dict[str, Any] = {
    "kind": "frequency_response",
    "omega_rad_s": [1.0, 4.0, 5.0],
    "channels": {
        "r": {
            "magnitude_db": [1.7, 7.7, 11.4],
            "phase_deg": [-53.5, -84.2, -159.9],
            "coherence": [0.95, 0.97, 0.98],
        }
    },
    "averages": 20,
}


def _location(field: str | None) -> Location:
    """``"records.0.t"`` -> ``("records", 0, "t")``."""
    return tuple(int(part) if part.isdigit() else part for part in (field or "").split(".") if part)


def located(title: str, err: MeasurementError) -> ValidationError:
    """The ``ValidationError`` of a ``MeasurementError``, at its field and with its value."""
    return invalid(title, [(_location(err.field), str(err), err.value)])


# -- frequency responses -------------------------------------------------------------------------
def _coherence_points(values: Any) -> Any:
    """A coherence list with NaN as null (unknown), checked as a whole: one error for the field
    when any value is not a number, one at the first value outside [0, 1] (not one per point).
    Anything but a list is left to pydantic's own (single) error."""
    if not isinstance(values, list | tuple):
        return values
    points: list[float | None] = []
    bad: list[int] = []
    for i, value in enumerate(values):
        if value is None:
            points.append(None)
            continue
        try:
            if isinstance(value, bool) or not isinstance(value, int | float | str):
                raise TypeError
            number = float(value)
        except OverflowError:  # an integer beyond double precision: a number, far outside [0, 1]
            number = math.inf if value > 0 else -math.inf
        except (TypeError, ValueError):
            bad.append(i)
            continue
        points.append(None if math.isnan(number) else number)
    n = len(values)
    if bad:
        message = (
            f"must be numbers in [0, 1], or null or NaN where unknown: {len(bad)} of {n} values "
            f"are not numbers, the first at index {bad[0]} ({values[bad[0]]!r:.40})"
        )
        raise invalid("MeasuredChannel", [((), message, None)])
    outside = [i for i, x in enumerate(points) if x is not None and not 0.0 <= x <= 1.0]
    if outside:
        message = (
            "Input should be greater than or equal to 0 and less than or equal to 1 (a "
            f"magnitude-squared coherence): {len(outside)} of {n} values are outside [0, 1], "
            "the first here"
        )
        raise invalid("MeasuredChannel", [((outside[0],), message, points[outside[0]])])
    return points


class MeasuredChannel(BaseModel):
    """One channel's measured ``x / delta_a`` at every frequency, in the order of omega: either
    ``magnitude_db`` and ``phase_deg`` (on any 360-degree branch) or ``real`` and ``imag``."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"magnitude_db": [11.4, 15.1], "phase_deg": [-160.0, -175.0]},
                {"real": [0.19], "imag": [-0.67], "coherence": [0.93]},
            ]
        },
    )

    magnitude_db: (
        list[Annotated[Finite, Field(ge=-MAX_MAGNITUDE_DB, le=MAX_MAGNITUDE_DB)]] | None
    ) = Field(None, description=f"20 log10 |x / delta_a|, dB, within +-{MAX_MAGNITUDE_DB:g} dB.")
    phase_deg: list[Annotated[Finite, Field(ge=-MAX_PHASE_DEG, le=MAX_PHASE_DEG)]] | None = Field(
        None,
        description="Phase, deg, wrapped or unwrapped (any 360-degree branch), within "
        f"+-{MAX_PHASE_DEG:g} deg (beyond, a double no longer resolves a degree).",
    )
    real: list[Finite] | None = Field(
        None,
        description="Real part of x / delta_a (rad/rad, or (rad/s)/rad for p and r); with imag, "
        f"a magnitude within +-{MAX_MAGNITUDE_DB:g} dB.",
    )
    imag: list[Finite] | None = Field(None, description="Imaginary part, in the unit of real.")
    coherence: Annotated[list[CoherencePoint | None] | None, BeforeValidator(_coherence_points)] = (
        Field(
            None,
            description="Magnitude-squared coherence in [0, 1] (as scipy.signal.coherence returns "
            "it). Unknown is 1, as if not measured: the whole list null, or a point null or NaN "
            "(the answers then give 1 there). Points below 0.6 are left out of the comparison. A "
            "list with a value that is not a number is one 422 at the field.",
        )
    )
    std_magnitude_db: list[Positive] | None = Field(
        None,
        description="Standard deviation of each magnitude, dB; with std_phase_deg it replaces "
        "the random error that the coherence and averages imply.",
    )
    std_phase_deg: list[Positive] | None = Field(
        None, description="Standard deviation of each phase, deg."
    )

    @model_validator(mode="after")
    def _one_form(self) -> "MeasuredChannel":
        polar = self.magnitude_db is not None or self.phase_deg is not None
        cartesian = self.real is not None or self.imag is not None
        if polar == cartesian:
            message = "give magnitude_db and phase_deg, or real and imag (one pair)"
            raise invalid("MeasuredChannel", [((), message, None)])
        pair = ("magnitude_db", "phase_deg") if polar else ("real", "imag")
        stds = ("std_magnitude_db", "std_phase_deg")
        for group in (pair, stds):
            given = [name for name in group if getattr(self, name) is not None]
            if len(given) == 1:
                missing = next(name for name in group if name not in given)
                message = f"required with {given[0]}"
                raise invalid("MeasuredChannel", [((missing,), message, None)])
        self._check_cartesian_magnitude()
        return self

    def _check_cartesian_magnitude(self) -> None:
        """422 at the first real part whose magnitude with its imag lies beyond
        :data:`MAX_MAGNITUDE_DB` (an overflowing 1e308 + 1e308j, or an underflowing 1e-200)."""
        if self.real is None or self.imag is None or len(self.real) != len(self.imag):
            return  # the lengths are checked against omega later, with the grid
        limit = 10.0 ** (MAX_MAGNITUDE_DB / 20.0)
        magnitude = np.hypot(np.asarray(self.real), np.asarray(self.imag))
        outside = (magnitude > limit) | ((magnitude < 1.0 / limit) & (magnitude > 0.0))
        if outside.any():
            i = int(np.argmax(outside))
            message = (
                f"|real + j imag| = {magnitude[i]:.3g} is outside 1e+-{MAX_MAGNITUDE_DB / 20:g} "
                f"(+-{MAX_MAGNITUDE_DB:g} dB), beyond any measured response"
            )
            raise invalid("MeasuredChannel", [(("real", i), message, self.real[i])])

    def arrays(self) -> dict[str, list[float]]:
        """The lists given, by name."""
        return {name: v for name, v in self.model_dump(exclude_none=True).items()}

    def response(self) -> np.ndarray:
        """Complex ``x / delta_a``."""
        if self.real is not None and self.imag is not None:
            return np.asarray(np.asarray(self.real) + 1j * np.asarray(self.imag))
        assert self.magnitude_db is not None and self.phase_deg is not None
        return np.asarray(
            10.0 ** (np.asarray(self.magnitude_db) / 20.0) * np.exp(1j * np.radians(self.phase_deg))
        )


class FrequencyResponseMeasurement(BaseModel):
    """A measured frequency response: any subset of the four channels on one grid."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [EXAMPLE_FREQUENCY_RESPONSE]},
    )

    kind: Literal["frequency_response"] = Field(description="A measured frequency response.")
    omega_rad_s: list[Positive] = Field(
        description="Frequencies, rad/s, positive and strictly increasing; at most "
        "MAX_FREQUENCY_POINTS (default 20000)."
    )
    channels: dict[Channel, MeasuredChannel] = Field(
        min_length=1,
        description="Per channel, its measured response; any subset of the pairs. A channel "
        "is '<output>/<input>' (outputs beta rad, p rad/s, r rad/s, phi rad, ay ft/s^2 or "
        "m/s^2; inputs delta_a, delta_r, or the short da, dr), e.g. 'beta/delta_a' or "
        "'ay/dr'; a bare output ('beta') is its aileron response. Answers spell the inputs out.",
    )
    averages: Real | None = Field(
        None,
        ge=1,
        allow_inf_nan=False,
        description="Number of independent averages behind each estimate (n_d >= 1 of the H1 "
        "random error); null: unknown, the noise scale is then estimated from the residuals.",
    )
    _measurement: FrequencyMeasurement = PrivateAttr()

    @model_validator(mode="after")
    def _build(self) -> "FrequencyResponseMeasurement":
        _check_distinct_pairs(list(self.channels))
        omega = np.asarray(self.omega_rad_s, dtype=float)
        _check_points(omega)
        try:
            check_grid(omega)  # first: a bad grid is named before any channel's lengths
            channels: dict[str, ChannelMeasurement] = {
                channel_name(name): _channel(name, ch, omega.size)
                for name, ch in self.channels.items()
            }
            self._measurement = FrequencyMeasurement(omega, channels, averages=self.averages)
            check_usable(self._measurement)
        except MeasurementError as err:
            raise located("FrequencyResponseMeasurement", err) from err
        return self

    def to_measurement(self) -> FrequencyMeasurement:
        """The identification layer's measurement."""
        return self._measurement


def _check_distinct_pairs(names: list[str]) -> None:
    """422 at the second of two names of one pair (``"beta"`` and ``"beta/delta_a"``)."""
    seen: dict[str, str] = {}
    for name in names:
        pair = pair_name(name)
        if pair in seen:
            message = f"{name!r} and {seen[pair]!r} are the same pair {pair!r}; give it once"
            raise invalid("FrequencyResponseMeasurement", [(("channels", name), message, name)])
        seen[pair] = name


def _check_points(omega: np.ndarray) -> None:
    limit = get_settings().max_frequency_points
    if omega.size > limit:
        message = f"at most {limit} frequencies (MAX_FREQUENCY_POINTS), got {omega.size}"
        raise invalid("FrequencyResponseMeasurement", [(("omega_rad_s",), message, omega.size)])


def _channel(name: str, channel: MeasuredChannel, n: int) -> ChannelMeasurement:
    """One channel, built once each of its lists has a value per frequency (the measurement
    checks the values; it sees only the complex response, which the body gives as two lists).

    Raises
    ------
    MeasurementError
        at ``channels.<name>.<list>[.<index>]``
    """
    for key, values in channel.arrays().items():
        if len(values) != n:
            message = f"has {len(values)} values, omega_rad_s has {n}"
            raise invalid(
                "FrequencyResponseMeasurement", [(("channels", name, key), message, None)]
            )

    def optional(values: list[float] | None) -> np.ndarray | None:
        return None if values is None else np.asarray(values, dtype=float)

    coherence = np.ones(n)  # unknown: 1, as not measured (ChannelMeasurement)
    if channel.coherence is not None:
        points = np.array([np.nan if c is None else c for c in channel.coherence], dtype=float)
        coherence = np.where(np.isnan(points), 1.0, points)
    try:
        return ChannelMeasurement(
            response=channel.response(),
            coherence=coherence,
            std_magnitude_db=optional(channel.std_magnitude_db),
            std_phase_deg=optional(channel.std_phase_deg),
        )
    except MeasurementError as err:
        given = "real" if channel.real is not None else "magnitude_db"
        field = (err.field or "").replace("response", given, 1)
        raise MeasurementError(str(err), field=f"channels.{name}.{field}", value=err.value) from err


# -- time histories ------------------------------------------------------------------------------
class MeasuredRecord(BaseModel):
    """One manoeuvre, uniformly sampled: time, the inputs (aileron, rudder or both), and any of
    the outputs."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"t": [0.0, 0.02, 0.04], "delta_a": [0.0, 0.01, 0.02], "p": [0.0, 0.001, 0.004]}
            ]
        },
    )

    t: list[Sample] = Field(
        description="Sample times, s, uniformly spaced, between "
        f"{SAMPLE_SPACING_S[0]:g} and {SAMPLE_SPACING_S[1]:g} s apart."
    )
    delta_a: list[Sample] | None = Field(None, description="Aileron deflection, rad.")
    delta_r: list[Sample] | None = Field(
        None,
        description="Rudder deflection, rad. Both inputs may move at once: each pair is then "
        "conditioned on the other input. A column a record lacks is estimated as held at trim; "
        "compared with a model whose aircraft has control derivatives of it, only when the "
        "measurement's held names it.",
    )
    beta: list[Sample] | None = Field(None, description="Sideslip, rad.")
    p: list[Sample] | None = Field(None, description="Roll rate, rad/s.")
    r: list[Sample] | None = Field(None, description="Yaw rate, rad/s.")
    phi: list[Sample] | None = Field(None, description="Bank angle, rad.")
    ay: list[Sample] | None = Field(
        None, description="Lateral specific force (accelerometer), ft/s^2 (m/s^2 in SI)."
    )

    @model_validator(mode="after")
    def _check_spacing(self) -> "MeasuredRecord":
        """422 at ``t`` when the mean spacing of its ends lies outside
        :data:`SAMPLE_SPACING_S` (uniformity and gaps are the estimation's to check)."""
        first, last = (self.t[0], self.t[-1]) if len(self.t) >= 2 else (None, None)
        if first is None or last is None or not math.isfinite(last - first):
            return self
        spacing = (last - first) / (len(self.t) - 1)
        low, high = SAMPLE_SPACING_S
        if not low <= abs(spacing) <= high:
            message = (
                f"samples {spacing:.3g} s apart on average; the spacing must lie between "
                f"{low:g} and {high:g} s"
            )
            raise invalid("MeasuredRecord", [(("t",), message, None)])
        return self

    def to_record(self) -> TimeRecord:
        """The identification layer's record (null samples as NaN)."""
        present = [c for c in OUTPUTS if getattr(self, c) is not None]
        outputs = {c: _floats(getattr(self, c)) for c in present}

        def optional(values: list[Sample] | None) -> np.ndarray | None:
            return None if values is None else _floats(values)

        return TimeRecord(
            _floats(self.t), optional(self.delta_a), outputs, delta_r=optional(self.delta_r)
        )


def _floats(values: list[Sample] | None) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values or []], dtype=float)


class TimeHistoryMeasurement(BaseModel):
    """Measured time histories; the service estimates the frequency responses of every pair
    (conditioned on the other input where both move, composite Hann windows of 80 % overlap or
    the exact transform of whole periods, pooled over the records) and their partial
    coherences on a log-spaced grid."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "time_history",
                    "records": [
                        {
                            "t": [0.0, 0.02, 0.04],
                            "delta_a": [0.0, 0.01, 0.02],
                            "p": [0.0, 0.001, 0.004],
                        }
                    ],
                    "band_rad_s": [0.5, 15.0],
                    "points": 60,
                }
            ]
        },
    )

    kind: Literal["time_history"] = Field(description="Measured time histories.")
    records: list[MeasuredRecord] = Field(
        min_length=1,
        description="Records (manoeuvres), all at one sample rate and with the same outputs; at "
        "most MAX_RECORDS (default 100), MAX_TIME_SAMPLES (default 2000000) samples in all.",
    )
    band_rad_s: tuple[Positive, Positive] | None = Field(
        None,
        description="Band of the estimate, rad/s; null: from two cycles per segment to a fifth "
        "of the sample rate (2 pi 0.2 fs). It must lie between one cycle of the longest record "
        "and Nyquist, and the records must hold at least 4 segments of two cycles of its low "
        "edge.",
    )
    points: Integer | None = Field(
        None,
        ge=3,
        le=MAX_BINS,
        description="Number of log-spaced bins in the band (default 100, at most 10000); bins "
        "finer than the spectral resolution hold no line and are left out.",
    )
    period_s: Positive | None = Field(
        None,
        description="Period of a periodic input flown to its steady state, s (a whole number of "
        "samples): each record's last whole periods are transformed exactly (no window, no "
        "leakage) at the harmonics of 1/period_s; null: detected when every record's inputs "
        "repeat to within 20 % noise over at least two periods (without windows_s), else "
        "composite Hann windows.",
    )
    windows_s: list[Positive] | None = Field(
        None,
        min_length=1,
        max_length=MAX_WINDOWS,
        description="Lengths of the Hann windows combined per frequency by their random error, "
        "s; null: five, log-spaced from the longest whose segments are worth 8 independent "
        "ones (at least two cycles of the band's low edge) to 20 cycles of the band's top. One "
        "length: a "
        "single-window estimate.",
    )
    overlap: Real = Field(
        OVERLAP,
        ge=0.0,
        le=0.9,
        description="Fraction of a Hann segment shared with the next (default 0.8: the "
        "squared windows then sum to a constant, so a sweep weighs alike wherever it falls).",
    )
    conditioning: Literal["multi_input", "single_input", "closed_loop"] = Field(
        "multi_input",
        description="multi_input: each pair conditioned on the other input (H = Gxx^-1 Gxy over "
        "the inputs' cross-spectral matrix), right when both move at once; single_input: each "
        "input's ratio G_iy/G_ii alone, biased when both move (for comparison); closed_loop: "
        "a rudder sweep flown with a feedback on the aileron (a wings-leveller), whose inputs "
        "cannot be separated: the rudder the only input, the closed loop's responses to it "
        "(each output per rad of rudder, and delta_a/delta_r, rad/rad), compared with the "
        "model's loop closed by feedback. Every record needs both delta_a and delta_r.",
        examples=["closed_loop"],
    )
    feedback: FeedbackRequest = None
    held: list[InputName] = Field(
        default_factory=list,
        description="Inputs held at trim (zero deflection from trim) throughout every record "
        'that lacks their column, as flown: e.g. ["delta_a"] for a rudder sweep flown with '
        "the stick fixed. Without it, a record lacking an input the model's aircraft has "
        "control derivatives of (Cy_da, Cl_da, Cn_da; Cy_dr, Cl_dr, Cn_dr) is a 422 at the "
        "record wherever the measurement meets a model (compare, fit, diagnose, studies): a "
        "surface not recorded may have moved (a wings-leveller), which biases every pair. Each "
        "name must be lacking in some record. The answer states it (estimation.assumed).",
        examples=[["delta_a"]],
    )
    _measurement: FrequencyMeasurement = PrivateAttr()

    @model_validator(mode="after")
    def _build(self) -> "TimeHistoryMeasurement":
        check_size(self.records)
        if self.feedback is not None and self.conditioning != "closed_loop":
            message = (
                'feedback closes a closed-loop estimate\'s model: give conditioning "closed_loop"'
            )
            raise invalid("TimeHistoryMeasurement", [(("feedback",), message, None)])
        if self.held and self.conditioning == "closed_loop":
            message = "a closed-loop estimate needs both surfaces in every record: none is held"
            raise invalid("TimeHistoryMeasurement", [(("held",), message, self.held)])
        try:
            self._measurement = self.estimate([r.to_record() for r in self.records])
        except MeasurementError as err:
            raise located("TimeHistoryMeasurement", err) from err
        return self

    def to_measurement(self) -> FrequencyMeasurement:
        """The estimated frequency response."""
        return self._measurement

    def estimate(self, records: list[TimeRecord]) -> FrequencyMeasurement:
        """The frequency response of ``records`` (any of this measurement's, or others) with this
        measurement's options (band, points, windows, overlap, conditioning, held inputs)."""
        band = None if self.band_rad_s is None else (self.band_rad_s[0], self.band_rad_s[1])
        if self.conditioning == "closed_loop":
            stated = None if isinstance(self.feedback, str | None) else self.feedback.to_feedback()
            return estimate_closed_loop(
                records, feedback=stated, band_rad_s=band, points=self.points,
                period_s=self.period_s, windows_s=self.windows_s, overlap=self.overlap,
            )  # fmt: skip
        return estimate_frequency_response(
            records, band_rad_s=band, points=self.points, period_s=self.period_s,
            windows_s=self.windows_s, overlap=self.overlap, conditioning=self.conditioning,
            held=self.held,
        )  # fmt: skip


def check_size(records: list[MeasuredRecord], title: str = "TimeHistoryMeasurement") -> None:
    """422 at ``records`` beyond ``MAX_RECORDS`` records or ``MAX_TIME_SAMPLES`` samples."""
    settings = get_settings()
    samples = sum(len(r.t) for r in records)
    if len(records) > settings.max_records:
        message = f"at most {settings.max_records} records (MAX_RECORDS), got {len(records)}"
        raise invalid(title, [(("records",), message, len(records))])
    if samples > settings.max_time_samples:
        message = (
            f"at most {settings.max_time_samples} samples in all records (MAX_TIME_SAMPLES), got "
            f"{samples}"
        )
        raise invalid(title, [(("records",), message, samples)])


Measurement = Annotated[
    FrequencyResponseMeasurement | TimeHistoryMeasurement,
    Field(
        discriminator="kind",
        description="A measured frequency response, or time histories to estimate one from.",
    ),
]


def check_inputs_recorded(
    title: str,
    measurement: "FrequencyResponseMeasurement | TimeHistoryMeasurement",
    controlled: tuple[str, ...],
    at: Location = ("measurement",),
) -> None:
    """422 at ``<at>.records.<i>.<input>`` when record ``i`` lacks an input of ``controlled``
    (those the model's aircraft has control derivatives of) that ``held`` does not name
    (:func:`app.identification.held.check_recorded`)."""
    try:
        check_recorded(measurement.to_measurement(), controlled)
    except MeasurementError as err:
        raise invalid(title, [((*at, *_location(err.field)), str(err), err.value)]) from err


def check_open_loop(
    title: str,
    measurement: "FrequencyResponseMeasurement | TimeHistoryMeasurement",
    at: Location = ("measurement",),
) -> None:
    """422 at ``<at>.conditioning`` for a closed-loop estimate where a model is fitted to it
    (fit, diagnose, studies): its frequency-domain fit is not implemented."""
    if getattr(measurement, "conditioning", None) == "closed_loop":
        message = (
            "a closed-loop estimate (conditioning closed_loop) can be compared with a model "
            "closed by its feedback (POST /v1/compare), not fitted in the frequency domain: "
            "fit its records with POST /v1/fit/time-domain (output error, the measured "
            "surfaces driving the model)"
        )
        raise invalid(title, [((*at, "conditioning"), message, "closed_loop")])


def measurement_data(measured: FrequencyMeasurement) -> dict[str, Any]:
    """A measurement as the JSON of a ``frequency_response`` measurement: magnitude (dB), phase
    unwrapped along frequency (deg), coherence, standard deviations when known, averages."""
    channels = {}
    for name, ch in measured.channels.items():
        channels[name] = {
            "magnitude_db": (20.0 * np.log10(np.abs(ch.response))).tolist(),
            "phase_deg": np.degrees(np.unwrap(np.angle(ch.response))).tolist(),
            "coherence": ch.coherence.tolist(),
        }
        if ch.std_magnitude_db is not None and ch.std_phase_deg is not None:
            channels[name]["std_magnitude_db"] = ch.std_magnitude_db.tolist()
            channels[name]["std_phase_deg"] = ch.std_phase_deg.tolist()
    return {
        "kind": "frequency_response",
        "omega_rad_s": measured.omega.tolist(),
        "channels": channels,
        "averages": measured.averages,
    }


EXAMPLE_ESTIMATION: dict[str, Any] = {
    "conditioning": "multi_input",
    "inputs": ["delta_a", "delta_r"],
    "records_by_input": {"delta_a": [0, 2], "delta_r": [1, 2]},
    "windows_s": [24.0, 12.0, 6.0],
    "period_s": None,
    "period_detected": False,
    "omega_rad_s": [1.0, 4.0, 5.0],
    "multiple_coherence": {"r": [0.95, 0.97, 0.98], "ay": [0.9, 0.93, 0.95]},
    "input_coherence": [0.02, 0.1, 0.05],
    "inseparable_omega_rad_s": [],
    "band_rad_s": [0.39, 12.3],
    "excited_band_rad_s": [0.042, 12.3],
    "dropped_pairs": {
        "ay": "0 of 3 points with coherence >= 0.6: ay not excited by delta_a in this band"
    },
    "assumed": {
        "delta_a": "not recorded in record(s) 1: held at trim (zero deflection from trim) "
        "throughout, as the request states (held)"
    },
}


class Estimation(BaseModel):
    """How the frequency response was estimated."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE_ESTIMATION]})

    conditioning: Literal["multi_input", "single_input", "closed_loop"] = Field(
        description="multi_input: each pair conditioned on the other input; single_input: each "
        "input's ratio alone; closed_loop: the rudder the only input, the aileron a response "
        "(a loop closed on it)."
    )
    inputs: list[str] = Field(description="The inputs that move in some record.")
    records_by_input: dict[str, list[int]] = Field(
        description="Per input, the indices of the records in which it moves: the records its "
        "pairs are estimated from."
    )
    windows_s: list[float] = Field(
        description="Window lengths combined, s, longest first (the period, when periodic)."
    )
    period_s: float | None = Field(description="Period transformed exactly, s; null: Hann windows.")
    period_detected: bool = Field(description="True when period_s was found in the inputs.")
    omega_rad_s: list[float] = Field(description="The grid of the estimate, rad/s.")
    multiple_coherence: dict[str, list[float]] = Field(
        description="Per output, the fraction of its power the inputs explain, per frequency."
    )
    input_coherence: list[float] | None = Field(
        description="Coherence between the two inputs per frequency; null with one input."
    )
    inseparable_omega_rad_s: list[float] = Field(
        description="Frequencies left out, rad/s: the inputs were so correlated there "
        "(coherence > 0.9 in every window) that their responses cannot be separated."
    )
    band_rad_s: list[float] = Field(
        min_length=2,
        max_length=2,
        description="[low, high] of the estimate's grid, rad/s: the band given, or by default "
        "from two cycles of the longest window (the first harmonic of a period) to a fifth of "
        "the sample rate, narrowed to excited_band_rad_s.",
        examples=[[0.39, 12.3]],
    )
    excited_band_rad_s: list[float] = Field(
        min_length=2,
        max_length=2,
        description="[low, high] the inputs excite, rad/s: the band where every moving "
        "input's power per unit of log frequency (its periodogram summed over the records in "
        "bins of 1/20 decade) is at least 1e-3 of its peak bin's (30 dB below). A point's "
        "random error grows as 1/sqrt(power per log frequency): beyond, it is 32 times the best "
        "point's; a tapered sweep crosses that within 12 % of its end frequency.",
        examples=[[0.042, 12.3]],
    )
    dropped_pairs: dict[AnswerChannel, str] = Field(
        default_factory=dict,
        description="Pairs left out of the estimate, by channel name (a bare output for the "
        "aileron's), each with why: it keeps fewer than 3 points of partial coherence >= 0.6 "
        "over the grid (the fraction, 0 to 1, of the output's power at a frequency that its "
        "input explains beyond the other input), so its output does not respond to its input in "
        "the band, or too weakly for the noise (ay to an aileron without side force). The other "
        "pairs are estimated as usual; empty when every pair is kept.",
    )
    closed_loop: ClosedLoopOut | None = Field(
        None,
        description='With conditioning "closed_loop": the feedback the model\'s loop is closed '
        "by, where it came from, the records' fit of it and a statement; null otherwise.",
    )
    assumed: dict[str, str] = Field(
        default_factory=dict,
        description="Per input a record lacks, what the estimate assumed of it (held at trim: "
        "zero deflection from trim, rad) and whether the request stated it (held); empty "
        "when every record holds both inputs.",
    )


def estimation_data(measured: FrequencyMeasurement) -> dict[str, Any] | None:
    """The :class:`Estimation` of an estimated measurement, as plain data."""
    e = measured.estimation
    if e is None:
        return None
    return {
        "conditioning": e.conditioning,
        "inputs": list(e.inputs),
        "records_by_input": {name: list(indices) for name, indices in e.sources.items()},
        "windows_s": list(e.windows_s),
        "period_s": e.period_s,
        "period_detected": e.period_detected,
        "omega_rad_s": measured.omega.tolist(),
        "multiple_coherence": {k: v.tolist() for k, v in e.multiple_coherence.items()},
        "input_coherence": None if e.input_coherence is None else e.input_coherence.tolist(),
        "inseparable_omega_rad_s": e.inseparable_omega.tolist(),
        "band_rad_s": [float(b) for b in e.band],
        "excited_band_rad_s": [float(b) for b in e.excited_band],
        "dropped_pairs": dict(e.dropped_pairs),
        "closed_loop": closed_loop_data(e.closed_loop),
        "assumed": held_statements(measured),
    }


EXAMPLE_PROVENANCE: dict[str, Any] = {
    "records_by_channel": {"r": [0, 2], "r/delta_r": [1, 2], "ay/delta_r": [1, 2]},
    "estimation": EXAMPLE_ESTIMATION,
}


class Provenance(BaseModel):
    """Which records made which estimate, and how: the provenance of a frequency response
    estimated from time histories."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [EXAMPLE_PROVENANCE]})

    records_by_channel: dict[AnswerChannel, list[int]] = Field(
        description="Per channel (pair) of the estimate, the indices of the records it was "
        "estimated from: those in which its input moves (estimation.records_by_input)."
    )
    estimation: Estimation = Field(
        description="How the estimate was made, as POST /v1/measurements/estimate answers it."
    )


def provenance_data(measured: FrequencyMeasurement) -> dict[str, Any] | None:
    """The :class:`Provenance` of an estimated measurement, as plain data; None for one
    measured as given (a frequency response)."""
    e = measured.estimation
    estimation = estimation_data(measured)
    if e is None or estimation is None:
        return None
    records = {name: list(e.sources[split_pair(pair_name(name))[1]]) for name in measured.channels}
    return {"records_by_channel": records, "estimation": estimation}


EXAMPLE_TIME_HISTORY: dict[str, Any] = {
    "kind": "time_history",
    "records": [{"t": [0.0, 0.02, 0.04], "delta_a": [0.0, 0.01, 0.02], "p": [0.0, 0.001, 0.004]}],
    "band_rad_s": [0.5, 15.0],
}
EXAMPLE_ESTIMATE_REQUESTS: dict[str, Any] = {
    "wrapped": {
        "summary": "The time histories in the wrapper of /v1/compare and /v1/fit",
        "value": {"measurement": EXAMPLE_TIME_HISTORY},
    },
    "bare": {"summary": "The time histories themselves", "value": EXAMPLE_TIME_HISTORY},
}


def _either_form(schema: dict[str, Any]) -> None:
    """The estimate body's JSON schema: the wrapper object, or the time history itself."""
    keys = ("type", "properties", "required")
    wrapper: dict[str, Any] = {key: schema.pop(key) for key in keys if key in schema}
    wrapper["additionalProperties"] = schema.pop("additionalProperties", False)
    wrapper["title"] = "Wrapped"
    ref = wrapper["properties"]["measurement"]["$ref"]
    schema["anyOf"] = [wrapper, {"$ref": ref, "description": "The time history itself."}]
    schema["examples"] = [example["value"] for example in EXAMPLE_ESTIMATE_REQUESTS.values()]


class EstimateRequest(BaseModel):
    """The body of POST /v1/measurements/estimate: ``{"measurement": <time history>}``, the
    wrapper of /v1/compare and /v1/fit, or the time history itself (``{"kind":
    "time_history", ...}``). A 422 is located as the body was given: ``measurement.records...``
    in the wrapper, ``records...`` in a bare time history."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra=_either_form,
    )

    measurement: TimeHistoryMeasurement = Field(
        description="The time histories to estimate the frequency responses from."
    )

    @model_validator(mode="before")
    @classmethod
    def _wrap(cls, data: Any) -> Any:
        """A bare time history (an object with ``kind`` or without ``measurement``) is
        validated as it is, its errors located in the body itself."""
        if isinstance(data, dict) and ("kind" in data or "measurement" not in data):
            return {"measurement": TimeHistoryMeasurement.model_validate(data)}
        return data


class EstimateResponse(BaseModel):
    """The frequency response estimated from time histories, ready to POST to /v1/compare."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "measurement": EXAMPLE_FREQUENCY_RESPONSE,
                    "dropped_points": {"r": 0},
                    "estimation": EXAMPLE_ESTIMATION,
                }
            ]
        }
    )

    measurement: FrequencyResponseMeasurement = Field(
        description="H1 estimate per channel with its coherence and per-point standard "
        "deviations (from each point's equivalent number of averages); averages is the smallest. "
        "The pairs of estimation.dropped_pairs are not among the channels."
    )
    dropped_points: dict[str, int] = Field(
        description="Per channel, points of coherence below 0.6 (kept, but left out of every "
        "comparison and fit)."
    )
    estimation: Estimation = Field(description="How the estimate was made.")
