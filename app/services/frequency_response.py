"""``POST /v1/frequency-response``: Bode data and modes of one aircraft under several models."""

from collections.abc import Collection
from typing import Any

import numpy as np

from app.physics.aircraft import TAIL_FIELDS
from app.physics.channels import DEFAULT_INPUT, INPUTS, OUTPUTS
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.errors import PhysicsError
from app.physics.fin import FinShare
from app.physics.model import LateralModel
from app.physics.modes import modes
from app.schemas.aircraft import AircraftSpec
from app.schemas.frequency_response import FrequencyResponseRequest, mode_data
from app.schemas.model import EffectsSpec


def compute(request: FrequencyResponseRequest) -> dict[str, Any]:
    """The :class:`FrequencyResponse` of ``request``, as plain data (lists, floats, None).

    Raises
    ------
    PhysicsError
        When a frequency lands on a pole (``field="frequency"``) or a result is not finite.
    """
    omega = request.frequency.omega_rad_s()
    models = request.to_models()
    return {
        "omega_rad_s": omega.tolist(),
        **evaluate(models, omega, request.pairs),
        "fin": fin_data(request.aircraft),
        "resolved": resolved(request),
    }


def fin_data(spec: AircraftSpec) -> dict[str, Any]:
    """The :class:`FinOut` of an aircraft: the fin's share, what was assumed, what is missing,
    and which of the seed's unsteady effects can act."""
    aircraft = spec.to_aircraft()
    share = None if aircraft.has_seed_tail else FinShare.of(aircraft)
    reasons = {name: CATALOG[name]().why_inapplicable(aircraft) for name in SEED_UNSTEADY}
    acting = [name for name, why in reasons.items() if why is None]
    unsteady = "; ".join(
        ([f"{' and '.join(acting)} can act"] if acting else [])
        + [f"{name} cannot: {why}" for name, why in reasons.items() if why is not None]
    )
    return {
        "share": None if share is None else share.__dict__,
        "assumed": spec.assumed,
        "missing": aircraft.fin_missing(tuple(n for n in TAIL_FIELDS if n != "dsigma_dbeta")),
        "unsteady": unsteady,
    }


def evaluate(
    models: dict[str, LateralModel], omega: np.ndarray, pairs: Collection[str] | None = None
) -> dict[str, Any]:
    """The ``responses`` (of ``pairs`` only, when given) and ``modes`` of every model at
    ``omega`` (rad/s).

    Raises
    ------
    PhysicsError
        When a frequency lands on a pole, a result is not finite or the inputs overflow.
    """
    try:
        with np.errstate(over="raise", invalid="raise"):
            return {
                "responses": {
                    name: _only(bode(name, m, omega), pairs) for name, m in models.items()
                },
                "modes": {
                    name: [mode_data(name, x) for x in modes(m)] for name, m in models.items()
                },
            }
    except ArithmeticError as err:  # OverflowError of Python floats, FloatingPointError of numpy
        raise PhysicsError(
            f"the inputs overflow double precision ({err}): check the magnitudes of the aircraft "
            "values and of the frequencies",
            field="aircraft",
        ) from err


def _only(responses: dict[str, Any], pairs: Collection[str] | None) -> dict[str, Any]:
    """``responses`` restricted to ``pairs`` (all of them when None); a pair of an input
    without control power is absent either way (:func:`bode`)."""
    return responses if pairs is None else {k: v for k, v in responses.items() if k in pairs}


def resolved(request: FrequencyResponseRequest) -> dict[str, Any]:
    """The request fully resolved: every aircraft value, every effect with all parameters."""
    return {
        "aircraft": request.aircraft.model_dump(),
        "models": {
            name: EffectsSpec.from_model(m).model_dump() for name, m in request.to_models().items()
        },
        "frequency": request.frequency.resolved(),
    }


def bode(name: str, model: LateralModel, omega: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
    """Per input/output pair: magnitude (dB), unwrapped phase (deg), real and imaginary parts.

    Pairs are named as measurements name them: a bare output for the aileron response,
    ``"<output>/delta_r"`` for the rudder's. An input without control power (no derivative of
    the aircraft's, such as the Navion's rudder) is left out: its responses are zero.
    """
    response = model.frequency_response(omega)
    with np.errstate(divide="ignore", invalid="ignore"):
        magnitude_db = 20.0 * np.log10(np.abs(response))
    inputs = [k for k in range(len(INPUTS)) if np.any(response[:, k])]
    if not inputs:
        raise PhysicsError(
            f"model {name!r}: every response is zero, so none has a finite magnitude in dB: the "
            "aircraft has no control derivatives (Cy_da ... Cn_dr are all 0)",
            field=f"models.{name}",
        )
    finite = np.isfinite(magnitude_db[:, inputs]) & np.isfinite(response[:, inputs])
    if not finite.all():
        o, k, i = np.argwhere(~finite)[0]
        raise PhysicsError(
            f"model {name!r}: the {OUTPUTS[o]}/{INPUTS[inputs[k]]} response at omega = "
            f"{omega[i]:.6g} rad/s is {response[o, inputs[k], i]}, which has no finite "
            "magnitude in dB (inputs that overflow double precision)",
            field=f"models.{name}",
        )
    phase_deg = np.degrees(np.unwrap(np.angle(response), axis=-1))
    # C-contiguous float arrays, which FastJSONResponse (orjson) writes without a list per row
    real, imag = np.ascontiguousarray(response.real), np.ascontiguousarray(response.imag)
    return {
        (output if INPUTS[k] == DEFAULT_INPUT else f"{output}/{INPUTS[k]}"): {
            "magnitude_db": magnitude_db[o, k],
            "phase_deg": phase_deg[o, k],
            "real": real[o, k],
            "imag": imag[o, k],
        }
        for k in inputs
        for o, output in enumerate(OUTPUTS)
    }
