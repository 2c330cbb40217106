"""Time records checked and pooled for an estimate: every record finite, uniformly sampled,
at one sample rate, with the same outputs; which inputs move, and in which records."""

from collections.abc import Iterable, Sequence

import numpy as np

from app.identification.errors import MeasurementError
from app.identification.measurement import TimeRecord
from app.identification.periodicity import MOVING_FRACTION
from app.physics.channels import INPUTS, OUTPUTS

MIN_SAMPLES = 16
"""Fewest samples a record may have."""


UNIFORM_TOLERANCE = 0.01
"""Largest departure of one sampling step from the record's mean step, as a fraction of it."""

MAX_SAMPLE = 1e9
"""Largest magnitude of an input or output sample an estimate takes, in the signal's unit (rad,
rad/s, ft/s^2 or m/s^2): no flight signal comes near it, and the estimate transforms the
signals in single precision (largest 3.4e38), whose squared spectral lines stay finite for
records of up to 1e9 samples of this size."""

MIN_SPAN = float(np.finfo(np.float32).tiny)
"""Smallest peak-to-peak span, in the signal's unit, of an input or output sample that moves:
the smallest normal single-precision magnitude, 1.2e-38. The estimate transforms each signal
less its mean in single precision; below this its samples underflow (to subnormals of a few
digits, then to zero), and its spectrum would be that of their rounding. Above it, every
sample is rounded within 6e-8 of the span, as a signal of any other scale."""


def check_records(records: Sequence[TimeRecord]) -> tuple[str, ...]:
    """Validate every record for an estimate (:func:`check_record`, every input and output
    sample within :data:`MAX_SAMPLE`, and every signal that moves spanning at least
    :data:`MIN_SPAN`); return the output names (the same in every record, in any column
    order), in the order of :data:`~app.physics.channels.OUTPUTS`."""
    if not records:
        raise MeasurementError("at least one record is needed", field="records")
    held = list(records[0].outputs)
    if not held:
        raise MeasurementError("the record has no output signal", field="records.0")
    for i, record in enumerate(records):
        if set(record.outputs) != set(held):
            common = [o for o in ordered_outputs(held) if o in record.outputs]
            raise MeasurementError(
                f"records.{i} has outputs {ordered_outputs(record.outputs)}, records.0 has "
                f"{ordered_outputs(held)}: the records are pooled into one estimate of every "
                "pair, so every record must hold the same outputs. Estimate the outputs they share "
                f"({common}) from all of them, with the other columns left out, and the "
                "others from the records that hold them, as a separate estimate",
                field=f"records.{i}",
            )
        check_record(record, f"records.{i}")
        for name, values in (*record.inputs.items(), *record.outputs.items()):
            values = np.asarray(values, dtype=float)
            _check_magnitude(values, record.t, f"records.{i}.{name}")
            _check_span(values, f"records.{i}.{name}")
    return tuple(ordered_outputs(held))


def _check_magnitude(values: np.ndarray, t: np.ndarray, field: str) -> None:
    """Raise at the first sample of ``values`` beyond :data:`MAX_SAMPLE` (``t``: times, s)."""
    beyond = np.abs(values) > MAX_SAMPLE
    if beyond.any():
        k = int(np.argmax(beyond))
        raise MeasurementError(
            f"sample {k} (t = {t[k]:.6g} s) is {values[k]:.6g}, out of the range an estimate "
            f"takes, +-{MAX_SAMPLE:g} (in rad, rad/s, ft/s^2 or m/s^2; its transforms are in "
            "single precision, whose range such values overflow): check the signal's unit",
            field=field,
        )


def _check_span(values: np.ndarray, field: str) -> None:
    """Raise when ``values`` move, but span less than :data:`MIN_SPAN` (their unit)."""
    span = float(np.ptp(values))
    if 0.0 < span < MIN_SPAN:
        raise MeasurementError(
            f"the samples span {span:.6g} peak to peak, below {MIN_SPAN:.3g}, the smallest "
            "normal magnitude of the single precision in which an estimate transforms them (in "
            "rad, rad/s, ft/s^2 or m/s^2): they underflow there, so their spectrum cannot be "
            "estimated; check the signal's unit",
            field=field,
        )


def ordered_outputs(names: Iterable[str]) -> list[str]:
    """``names`` in the order of :data:`~app.physics.channels.OUTPUTS`, any other (a surface
    taken as a response, as the closed-loop estimate takes ``delta_a``) after them in its own
    order."""
    names = list(names)
    return [o for o in OUTPUTS if o in names] + [n for n in names if n not in OUTPUTS]


def moving_inputs(records: Sequence[TimeRecord]) -> dict[str, tuple[int, ...]]:
    """The inputs that move, each with the indices of the records in which it moves.

    An input moves in a record when its standard deviation exceeds ``MOVING_FRACTION`` (1 %) of
    the larger input's: a held input then moves at most 1 % as much as the excited one. Every
    input that moves in some record is an input of the estimate (the records are pooled and
    each pair is conditioned on the other input); a held input's residual motion in a record
    enters it as measured. Raises ``MeasurementError`` when no input moves in a record.
    """
    moving: dict[str, list[int]] = {name: [] for name in INPUTS}
    for i, record in enumerate(records):
        spread = {name: float(np.std(values)) for name, values in record.inputs.items()}
        largest = max(spread.values())
        if not largest > 0:
            raise MeasurementError(
                f"records.{i}: no input moves (delta_a and delta_r are constant)",
                field=f"records.{i}.{next(iter(spread))}",
            )
        for name, s in spread.items():
            if s > MOVING_FRACTION * largest:
                moving[name].append(i)
    return {name: tuple(indices) for name, indices in moving.items() if indices}


def check_record(record: TimeRecord, where: str = "") -> None:
    """Raise ``MeasurementError`` unless ``record`` has at least ``MIN_SAMPLES`` samples, an
    input, signals as long as its time, no gap and uniform time; ``field`` is
    ``<where>.<signal>`` (``"records.0.t"``), or the signal's name when ``where`` is empty."""

    def at(name: str) -> str:
        return f"{where}.{name}" if where else name

    t = np.asarray(record.t, dtype=float)
    if t.ndim != 1 or t.size < MIN_SAMPLES:
        raise MeasurementError(
            f"a record needs at least {MIN_SAMPLES} samples, got {t.size}", field=at("t")
        )
    if not record.inputs:
        raise MeasurementError("a record needs an input: delta_a or delta_r", field=at("delta_a"))
    for name, values in (("t", t), *record.inputs.items(), *record.outputs.items()):
        values = np.asarray(values, dtype=float)
        if values.shape != t.shape:
            raise MeasurementError(
                f"{name} has {values.size} samples, t has {t.size}", field=at(name)
            )
        _check_finite(values, t, at(name))
    _check_uniform(t, at("t"))


def _check_finite(values: np.ndarray, t: np.ndarray, field: str) -> None:
    """Raise on a run of non-finite samples (a gap), naming its first and last index."""
    bad = ~np.isfinite(values)
    if not bad.any():
        return
    first = int(np.argmax(bad))
    last = first + int(np.argmax(~bad[first:])) - 1 if not bad[first:].all() else bad.size - 1
    at = f" (t = {t[first]:.6g} s)" if np.isfinite(t[first]) else ""
    raise MeasurementError(
        f"samples {first} to {last}{at} are not finite (a gap of {last - first + 1}); "
        "split the record at the gap into two records",
        field=field,
    )


def _check_uniform(t: np.ndarray, field: str) -> None:
    step = (t[-1] - t[0]) / (t.size - 1)
    if not step > 0:
        raise MeasurementError("time must increase", field=field)
    bad = np.flatnonzero(np.abs(np.diff(t) - step) > UNIFORM_TOLERANCE * step)
    if bad.size:
        k = int(bad[0]) + 1
        raise MeasurementError(
            f"time is not uniformly sampled: first bad index {k}, t[{k}] - t[{k - 1}] = "
            f"{t[k] - t[k - 1]:.6g} s against a mean step of {step:.6g} s",
            field=field,
        )


def sample_rate(records: Sequence[TimeRecord]) -> float:
    """The common sample rate, Hz; raise if records differ by more than 1 %."""
    rates = [(r.t.size - 1) / (r.t[-1] - r.t[0]) for r in records]
    for i, rate in enumerate(rates):
        if abs(rate - rates[0]) > UNIFORM_TOLERANCE * rates[0]:
            raise MeasurementError(
                f"records.{i} is sampled at {rate:.6g} Hz, records.0 at {rates[0]:.6g} Hz; "
                "resample to one rate",
                field=f"records.{i}.t",
            )
    return float(np.mean(rates))
