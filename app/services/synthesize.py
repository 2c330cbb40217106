"""``POST /v1/synthesize``: measurements made from a truth model."""

from typing import Any

import numpy as np

from app.identification.errors import MeasurementError
from app.identification.measurement import TimeRecord
from app.identification.segment_plans import plan_segments
from app.identification.synthesize import noisy_frequency_response, noisy_time_histories
from app.physics.channels import INPUTS
from app.physics.errors import PhysicsError, SingularFrequencyError
from app.physics.model import LateralModel
from app.schemas.measurement import measurement_data
from app.schemas.model import EffectsSpec
from app.schemas.synthesize import FrequencyResponseRecipe, SynthesizeRequest, TimeHistoryRecipe


def compute(request: SynthesizeRequest) -> dict[str, Any]:
    """The :class:`SynthesizeResponse` of ``request``, as plain data.

    Raises
    ------
    PhysicsError
        When the truth has no finite response on the grid (a pole on it, or overflow); its
        ``field`` names the recipe or the truth.
    """
    model = request.truth.to_model()
    try:
        if request.frequency_response is not None:
            measurement = _frequency_response(model, request.frequency_response)
        else:
            assert request.time_history is not None
            measurement = _time_history(model, request.time_history)
    except SingularFrequencyError as err:
        grid = "frequency_response.frequency" if request.frequency_response else "time_history"
        raise SingularFrequencyError(str(err), field=grid) from err
    except PhysicsError as err:
        if err.field != "model":
            raise
        raise PhysicsError(str(err), field="truth") from err  # the request's name of the model
    truth = {
        "aircraft": request.truth.aircraft.model_dump(),
        **EffectsSpec.from_model(model).model_dump(),
    }
    return {"measurement": measurement, "truth": truth}


def _frequency_response(model: LateralModel, recipe: FrequencyResponseRecipe) -> dict[str, Any]:
    coherence: np.ndarray | dict[str, np.ndarray]
    if isinstance(recipe.coherence, dict):
        coherence = {c: np.asarray(v, dtype=float) for c, v in recipe.coherence.items()}
    else:
        coherence = np.asarray(recipe.coherence, dtype=float)
    measured = noisy_frequency_response(
        model,
        recipe.frequency.omega_rad_s(),
        coherence,
        recipe.averages,
        recipe.seed,
        channels=recipe.channels,
        coherence_model=recipe.coherence_model,
    )
    return measurement_data(measured)


def _time_history(model: LateralModel, recipe: TimeHistoryRecipe) -> dict[str, Any]:
    records = noisy_time_histories(
        model,
        recipe.input.delta_a(),
        recipe.input.sample_rate_hz,
        recipe.noise.model_dump(),
        recipe.seed,
        records=recipe.records,
        channels=recipe.channels,
        surface=recipe.input.surface,
    )
    data: dict[str, Any] = {"kind": "time_history", "records": [_record_data(r) for r in records]}
    held = [name for name in INPUTS if name not in records[0].inputs]
    if held:  # the synthesis holds the surface it does not sweep at trim, and says so
        data["held"] = held
    band = [float(recipe.input.band_rad_s[0]), float(recipe.input.band_rad_s[1])]
    period = records[0].t.size / recipe.input.sample_rate_hz  # each record is one period
    for options in ({"band_rad_s": band, "period_s": period}, {"band_rad_s": band}):
        try:  # the exact transform of whole periods (2 or more), inside the excited band
            plan_segments(records, **options)
            return {**data, **options}
        except MeasurementError:
            pass
    return data  # the estimation's default band, derived from the record length


def _record_data(record: TimeRecord) -> dict[str, list[float]]:
    for name, values in record.outputs.items():
        _check_finite(np.isfinite(values), f"the {name} time history")
    outputs = {name: values.tolist() for name, values in record.outputs.items()}
    inputs = {name: values.tolist() for name, values in record.inputs.items()}
    return {"t": record.t.tolist(), **inputs, **outputs}


def _check_finite(finite: np.ndarray, what: str) -> None:
    if not np.all(finite):
        raise PhysicsError(
            f"{what} of the truth is not finite and nonzero (a channel without control power, "
            "or values that overflow double precision)",
            field="truth",
        )
