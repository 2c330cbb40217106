"""``POST /v1/models/state-space``: a model as ``A, B, C, D``, exact or fitted over a band."""

from typing import Any

from app.physics.approximation import approximate
from app.physics.errors import NotRationalError
from app.physics.state_space import realise
from app.schemas.state_space import StateSpaceRequest, state_space_data


def compute(request: StateSpaceRequest) -> dict[str, Any]:
    """The :class:`StateSpaceResponse` of ``request``, as plain data.

    Raises
    ------
    NotRationalError
        At ``band_rad_s`` when the model has no exact state space and no band is given.
    """
    model = request.model.to_model()
    try:
        system = realise(model)
        reason = "it has a delay" if system.delayed else None
    except NotRationalError as err:
        reason = str(err)
    if reason is None:
        return state_space_data(system, None)
    if request.band_rad_s is None:
        raise NotRationalError(
            f"the model has no exact state space ({reason}); give band_rad_s to fit a "
            "rational approximation over that band (lag states, and a Padé approximant of "
            "each delay), with its worst error over the band",
            field="band_rad_s",
        )
    approximation = approximate(model, request.band_rad_s, lags_per_decade=request.lags_per_decade)
    return state_space_data(approximation.system, approximation)
