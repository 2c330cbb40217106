"""Inputs a record lacks: refused where a model needs them, unless the request states that the
surface was held at trim.

A record without a ``delta_a`` column is estimated as if the aileron sat at trim (zero
deflection from it) throughout. That is right for a rudder sweep flown with the stick fixed,
and badly wrong for one flown with a wings-leveller on the aileron: the rudder's "response" is
then the closed loop's, and a fit of the open-loop derivatives to it is biased (a JSBSim rudder
sweep without its leveller's column gave Cl_p -35 % at 5.6 sigma, issue 22). So the service
takes a missing input as held only when the request says so (``held``), and says it did.
"""

from collections.abc import Collection, Iterable, Mapping, Sequence

from app.identification.errors import MeasurementError
from app.identification.measurement import FrequencyMeasurement, TimeRecord
from app.physics.channels import INPUTS


def unrecorded_inputs(records: Sequence[TimeRecord]) -> dict[str, tuple[int, ...]]:
    """Input -> the indices of the records without its column (inputs every record holds are
    left out)."""
    lacking = {
        name: tuple(i for i, record in enumerate(records) if name not in record.inputs)
        for name in INPUTS
    }
    return {name: indices for name, indices in lacking.items() if indices}


def check_held_names(held: Collection[str], unrecorded: Mapping[str, Sequence[int]]) -> None:
    """Raise ``MeasurementError`` at ``held`` when it names an input every record holds (it
    would state an assumption the estimate does not make)."""
    for name in held:
        if name not in unrecorded:
            raise MeasurementError(
                f"{name} is in held but every record has its column (it is taken as "
                "measured): held names inputs a record lacks",
                field="held",
                value=name,
            )


def check_recorded(measurement: FrequencyMeasurement, controlled: Iterable[str]) -> None:
    """Raise ``MeasurementError`` at ``records.<i>.<input>`` for the first input the model
    responds to (``controlled``: it has a non-zero control derivative) that record ``i`` lacks
    and the request did not state as held. A measured frequency response has no records: its
    pairs are what it is."""
    estimation = measurement.estimation
    if estimation is None:
        return
    for name in controlled:
        missing = estimation.unrecorded.get(name, ())
        if missing and name not in estimation.held:
            where = ", ".join(str(i) for i in missing)
            raise MeasurementError(
                f"record(s) {where} have no {name} column, and the aircraft has control "
                f"derivatives of {name}: a surface not recorded may have moved (a "
                f"wings-leveller, a yaw damper), which would bias every pair. Record it, or "
                f'state that it was held at trim throughout with held: ["{name}"]',
                field=f"records.{missing[0]}.{name}",
            )


def held_statements(measurement: FrequencyMeasurement) -> dict[str, str]:
    """Input -> what the estimate assumed of it where a record lacks its column, in words: held
    at trim, as the request stated or (when it did not) for this estimate only. A closed-loop
    estimate's aileron is the loop's: ``delta_a`` says which feedback closes the model's loop
    (``estimation.closed_loop.statement``). Empty for a measured frequency response, or when
    every record holds both inputs in an open-loop estimate."""
    estimation = measurement.estimation
    if estimation is None:
        return {}
    statements = {}
    if estimation.closed_loop is not None:
        statements["delta_a"] = estimation.closed_loop.statement
    for name, indices in estimation.unrecorded.items():
        head = f"not recorded in record(s) {', '.join(str(i) for i in indices)}: held at trim"
        statements[name] = (
            f"{head} (zero deflection from trim) throughout, as the request states (held)"
            if name in estimation.held
            else f"{head} in this estimate, not stated (held): a comparison, fit or diagnosis "
            f"with an aircraft that has control derivatives of {name} refuses it"
        )
    return statements
