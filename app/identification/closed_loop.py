"""The responses a closed-loop record determines: a rudder sweep flown with a feedback on the
aileron (a wings-leveller) estimated with the rudder as its only input.

Such a record moves the aileron as a filtered copy of the rudder's effect, so the open-loop
two-input estimate cannot separate them (:func:`~app.identification.spectra.
estimate_frequency_response` refuses it as too correlated). What it does determine is each
output's response to the rudder with the loop closed, and the aileron's own, ``delta_a /
delta_r``: the single-input estimate with the aileron taken for an output. A model meets them
with its aileron loop closed by the feedback (:mod:`app.physics.closed_loop`), identified from
the records (:func:`~app.identification.feedback.identify_feedback`) or stated.
"""

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from app.identification.errors import MeasurementError
from app.identification.feedback import describe_fit, identify_feedback
from app.identification.measurement import (
    ClosedLoop,
    FeedbackFit,
    FrequencyMeasurement,
    TimeRecord,
)
from app.identification.spectra import estimate_frequency_response
from app.physics.channels import STATES
from app.physics.closed_loop import FEEDBACK_INPUT, REFERENCE_INPUT, Feedback


def estimate_closed_loop(
    records: Sequence[TimeRecord],
    *,
    feedback: Feedback | None = None,
    **options: Any,
) -> FrequencyMeasurement:
    """The closed loop's responses to the rudder, ``delta_a / delta_r`` among them.

    Parameters
    ----------
    records : manoeuvres holding ``delta_a`` and ``delta_r`` (rad), the rudder moving in each
    feedback : the gains the loop was flown with (rad per rad, rad per rad/s), to close the
        model's loop by; None: those identified from the records
    **options : the estimate's options (``band_rad_s``, ``points``, ``windows_s``,
        ``overlap``, ``period_s``, ``nperseg``) as
        :func:`~app.identification.spectra.estimate_frequency_response` takes them

    Returns
    -------
    FrequencyMeasurement
        channels ``"<output>/delta_r"`` and ``"delta_a/delta_r"``, each the ratio to the
        rudder alone (``G_ry / G_rr``), which a loop closed on the aileron makes the whole
        response; ``estimation.conditioning`` is ``"closed_loop"`` and
        ``estimation.closed_loop`` holds the feedback, where it came from, its fit and a
        statement

    Raises
    ------
    MeasurementError
        at ``records.<i>.delta_a`` / ``records.<i>.delta_r`` for a record without the
        column, or whose rudder does not move; as the estimate and the feedback's fit raise
    """
    for i, record in enumerate(records):
        for name in (FEEDBACK_INPUT, REFERENCE_INPUT):
            if name not in record.inputs:
                raise MeasurementError(
                    f"records.{i} has no {name} column: a closed-loop estimate needs the "
                    f"rudder (its input) and the aileron (the loop's response) in every record",
                    field=f"records.{i}.{name}",
                )
    swapped = [
        TimeRecord(
            r.t,
            None,
            {**r.outputs, FEEDBACK_INPUT: r.inputs[FEEDBACK_INPUT]},
            delta_r=r.inputs[REFERENCE_INPUT],
        )  # fmt: skip
        for r in records
    ]
    measured = estimate_frequency_response(swapped, conditioning="single_input", **options)
    estimation = measured.estimation
    assert estimation is not None
    for i in range(len(records)):
        if i not in estimation.sources.get(REFERENCE_INPUT, ()):
            raise MeasurementError(
                f"records.{i}: the rudder does not move; a closed-loop estimate is of the "
                "responses to the rudder",
                field=f"records.{i}.{REFERENCE_INPUT}",
            )
    fit = _fit_or_none(records, stated=feedback is not None)
    loop = _closed_loop(feedback, fit, len(records))
    return replace(
        measured,
        estimation=replace(estimation, conditioning="closed_loop", unrecorded={}, closed_loop=loop),
    )


def _fit_or_none(records: Sequence[TimeRecord], *, stated: bool) -> FeedbackFit | None:
    """The feedback fitted to the records; None when stated gains make it optional and the
    records lack what it needs (no state recorded, states that move together)."""
    try:
        return identify_feedback(records)
    except MeasurementError:
        if stated:
            return None
        raise


def _closed_loop(stated: Feedback | None, fit: FeedbackFit | None, records: int) -> ClosedLoop:
    identified = "" if fit is None else f"identified: {describe_fit(fit, records)}"
    if stated is None:
        assert fit is not None
        return ClosedLoop(fit.feedback, "identified", fit, f"The model's loop is closed by the "
                          f"feedback {identified}")  # fmt: skip
    gains = " + ".join(f"{stated.gains[f'k_{n}']:.4g} {n}" for n in STATES)
    return ClosedLoop(
        stated,
        "stated",
        fit,
        f"The model's loop is closed by the stated feedback delta_a = -({gains}) rad"
        + (f"; the records' {identified}" if fit else ""),
    )
