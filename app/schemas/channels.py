"""The channels in requests and answers, read from :mod:`app.physics.channels`, and the answer
of ``GET /v1/channels``."""

from typing import TYPE_CHECKING, Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, WithJsonSchema

from app.physics.channels import (
    ANSWER_CHANNEL_PATTERN,
    CHANNEL_PATTERN,
    DESCRIPTIONS,
    FEEDBACK_PAIR,
    INPUTS,
    OUTPUTS,
    UNITS,
    pair_name,
)

if TYPE_CHECKING:  # mypy takes no Literal of a variable; pydantic reads the names at runtime
    Output = str
    InputName = str
else:
    Output = Literal[OUTPUTS]
    InputName = Literal[INPUTS]
"""An output's (an input's) name: the JSON schema's enum, and a 422 naming the allowed ones."""


def _channel(name: str) -> str:
    if pair_name(name) == FEEDBACK_PAIR:  # pair_name raises ValueError naming the forms
        raise ValueError(
            f"{name!r} is the aileron's response to the rudder, which only a closed-loop "
            'estimate holds (a time_history measurement with conditioning "closed_loop")'
        )
    return name


def _answer_channel(name: str) -> str:
    pair_name(name)
    return name


Channel = Annotated[
    str,
    AfterValidator(_channel),
    WithJsonSchema({"type": "string", "pattern": CHANNEL_PATTERN}),
]
"""A frequency-response channel: ``<output>/<input>`` (``"ay/delta_r"``, short ``"ay/dr"``) or
a bare output, its aileron response (``"beta"``)."""

AnswerChannel = Annotated[
    str,
    AfterValidator(_answer_channel),
    WithJsonSchema({"type": "string", "pattern": ANSWER_CHANNEL_PATTERN}),
]
"""A channel of an answer: a :data:`Channel`, or ``"delta_a/delta_r"``, the aileron's response
to the rudder of a closed-loop estimate (``conditioning: "closed_loop"``)."""


class ChannelOut(BaseModel):
    """One input or output of the model."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"name": "r", "unit": "rad/s", "description": "Yaw rate"}]}
    )

    name: str = Field(description="Its name in requests, answers and CSV files.")
    unit: str = Field(description="Unit of its signal; a response is in output unit per rad.")
    description: str = Field(description="What it is.")

    @classmethod
    def named(cls, name: str) -> "ChannelOut":
        """The channel ``name`` of :mod:`app.physics.channels`."""
        return cls(name=name, unit=UNITS[name], description=DESCRIPTIONS[name])


class Channels(BaseModel):
    """The model's outputs and inputs, in the order of every answer."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "outputs": [{"name": "beta", "unit": "rad", "description": "Sideslip angle"}],
                    "inputs": [
                        {"name": "delta_a", "unit": "rad", "description": "Aileron deflection"}
                    ],
                }
            ]
        }
    )

    outputs: list[ChannelOut] = Field(description="Outputs, in state order.")
    inputs: list[ChannelOut] = Field(description="Inputs (controls).")

    @classmethod
    def of_model(cls) -> "Channels":
        """Every channel of the model."""
        return cls(
            outputs=[ChannelOut.named(n) for n in OUTPUTS],
            inputs=[ChannelOut.named(n) for n in INPUTS],
        )
