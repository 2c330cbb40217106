"""The body and the answer of ``POST /v1/models/state-space``: a model as ``A, B, C, D``."""

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.physics.approximation import Approximation
from app.physics.channels import INPUTS, OUTPUTS, UNITS
from app.physics.state_space import StateSpace
from app.schemas.aircraft import Positive, Real
from app.schemas.errors import invalid
from app.schemas.frequency_response import Eigenvalue
from app.schemas.model import ModelSpec

UNSTEADY_EXAMPLE: dict[str, Any] = {
    "aircraft": {"preset": "navion"},
    "effects": [{"name": "unsteady_sidewash"}, {"name": "unsteady_tail_sideforce"}],
}


class StateSpaceRequest(BaseModel):
    """A model to export; a band when it is not rational (to fit an approximation over)."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "model": {
                        "aircraft": {"preset": "navion"},
                        "effects": [{"name": "actuator_lag"}],
                    }
                },
                {"model": UNSTEADY_EXAMPLE, "band_rad_s": [0.1, 30.0]},
            ]
        },
    )

    model: ModelSpec = Field(description="The model, as POST /v1/fit takes it.")
    band_rad_s: tuple[Positive, Positive] | None = Field(
        None,
        description="Lowest and highest frequency, rad/s, over which to fit a rational "
        "approximation of a model that has none exactly (an effect not rational in s, a delay, "
        "or derivatives that depend on frequency); ignored for a model exported exactly.",
    )
    lags_per_decade: Real = Field(
        2.0,
        ge=0.5,
        le=8.0,
        description="Lag rates per decade of the approximation, over the band and a decade "
        "above it: more lags, more states and a smaller error.",
    )

    @model_validator(mode="after")
    def _check(self) -> "StateSpaceRequest":
        if self.band_rad_s is not None and not self.band_rad_s[0] < self.band_rad_s[1]:
            message = "the band's lower frequency must be below its upper one"
            raise invalid("StateSpaceRequest", [(("band_rad_s",), message, self.band_rad_s)])
        return self


class ApproximationOut(BaseModel):
    """How a rational approximation was made and how far it is from the model over its band."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"band_rad_s": [0.1, 30.0], "worst_magnitude_db": 0.11, "worst_phase_deg": 0.37,
                 "lag_states": 8, "pade_order": {}, "spurious_poles": []}
            ]
        }
    )  # fmt: skip

    band_rad_s: tuple[float, float] = Field(description="The band of the fit, rad/s.")
    worst_magnitude_db: float = Field(
        description="Largest |20 log10 |T_fit / T|| over the band, dB, at points within 60 dB "
        "of each pair's peak."
    )
    worst_phase_deg: float = Field(
        description="Largest |arg(T_fit / T)| over the band, deg, at the same points."
    )
    lag_states: int = Field(description="States added by the fitted lags (named *_lag_k).")
    pade_order: dict[str, int] = Field(
        description="Per delayed channel, the order of the Padé approximant of its delay."
    )
    spurious_poles: list[Eigenvalue] = Field(
        description="Poles of the fit growing faster than any mode of the model (upper "
        "half-plane members); empty when none. A fit with some should be redone with another "
        "band or number of lags."
    )


class StateSpaceResponse(BaseModel):
    """``x' = A x + B u``, ``y = C x + D u``: ``control.ss(A, B, C, D)`` takes it as is."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "A": [[-0.0781, 0.1616, -0.8198, 0.1341], [-23.8388, -9.6228, 2.1602, 0.0],
                          [27.5366, -0.3118, -0.7016, 0.0], [0.0, 1.0, 0.0, 0.0]],
                    "B": [[0.0, 0.0], [43.489, 0.0], [-0.4484, 0.0], [0.0, 0.0]],
                    "C": [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0],
                          [0.0, 0.0, 0.0, 1.0], [-18.7407, 38.7837, 43.2397, 0.0]],
                    "D": [[0.0, 0.0]] * 5,
                    "states": ["beta", "p", "r", "phi"],
                    "inputs": list(INPUTS),
                    "outputs": list(OUTPUTS),
                    "units": {"t": "s", "delta_a": "rad", "p": "rad/s"},
                    "exact": True,
                    "approximation": None,
                }
            ]
        }
    )  # fmt: skip

    A: list[list[float]] = Field(description="State matrix, 1/s (n x n).")
    B: list[list[float]] = Field(description="Input matrix (n x 2).")
    C: list[list[float]] = Field(description="Output matrix (5 x n).")
    D: list[list[float]] = Field(description="Feedthrough matrix (5 x 2).")
    states: list[str] = Field(
        description="State names: beta, p, r, phi (rad, rad/s), then filter and lag states."
    )
    inputs: list[str] = Field(description="Input names, the columns of B and D (rad).")
    outputs: list[str] = Field(description="Output names, the rows of C and D.")
    units: dict[str, str] = Field(description="Unit of each input and output; time in s.")
    exact: bool = Field(description="Whether the state space is the model exactly.")
    approximation: ApproximationOut | None = Field(
        description="The approximation's band and worst error; null when exact."
    )


def state_space_data(system: StateSpace, approximation: Approximation | None) -> dict[str, Any]:
    """The :class:`StateSpaceResponse` of a state space, as plain data."""
    data: dict[str, Any] = {name: getattr(system, name).tolist() for name in ("A", "B", "C", "D")}
    data.update(
        states=list(system.states), inputs=list(INPUTS), outputs=list(OUTPUTS),
        units={"t": "s", **{c: UNITS[c] for c in (*INPUTS, *OUTPUTS)}},
        exact=approximation is None, approximation=None,
    )  # fmt: skip
    if approximation is not None:
        a = approximation
        data["approximation"] = {
            "band_rad_s": list(a.band_rad_s), "worst_magnitude_db": a.worst_magnitude_db,
            "worst_phase_deg": a.worst_phase_deg, "lag_states": a.lag_states,
            "pade_order": a.pade_order,
            "spurious_poles": [{"real": p.real, "imag": p.imag} for p in a.spurious_poles],
        }  # fmt: skip
    return data
