"""The model's inputs, outputs and input/output pairs, named once for the whole service.

Inputs are control-surface deflections in rad; outputs are the perturbation states in body
axes at the trim and the lateral specific force (``docs/model.md``). A frequency-response
channel is a pair named ``"<output>/<input>"``, e.g. ``"beta/delta_a"`` or ``"ay/delta_r"``.
Every channel list of the service (the model's rows, the CSV columns, the request schemas, the
dashboard through ``GET /v1/channels``) is read from here. ``OUTPUTS`` and ``INPUTS`` are the
order of the axes of :meth:`LateralModel.response <app.physics.model.LateralModel.response>`.
"""

INPUTS = ("delta_a", "delta_r")
"""Aileron and rudder deflection, rad (positive as the aircraft's ``Cl_da``, ``Cn_dr`` say)."""

OUTPUTS = ("beta", "p", "r", "phi", "ay")
"""Sideslip (rad), roll and yaw rate (rad/s), bank angle (rad), lateral specific force
(ft/s^2, m/s^2 in SI)."""

STATES = OUTPUTS[:4]
"""The state vector ``x = [beta, p, r, phi]``."""

UNITS = {
    "beta": "rad", "p": "rad/s", "r": "rad/s", "phi": "rad", "ay": "ft/s^2 (m/s^2 in SI)",
    "delta_a": "rad", "delta_r": "rad",
}  # fmt: skip
"""Unit of each channel's signal (a response ``output / input`` is in ``unit / rad``)."""

DESCRIPTIONS = {
    "beta": "Sideslip angle",
    "p": "Roll rate (body axes)",
    "r": "Yaw rate (body axes)",
    "phi": "Bank angle",
    "ay": "Lateral specific force (body axes, at the accelerometer)",
    "delta_a": "Aileron deflection",
    "delta_r": "Rudder deflection",
}
"""What each channel is, in a few words for people."""

PAIRS = tuple(f"{output}/{input_}" for output in OUTPUTS for input_ in INPUTS)
"""Every ``"<output>/<input>"`` pair, output-major: the order of
``response(s).reshape(10, ...)``."""

SHORT_INPUTS = {"da": "delta_a", "dr": "delta_r"}
"""Short input names accepted in pair names (``"r/dr"``)."""

FEEDBACK_PAIR = "delta_a/delta_r"
"""The aileron's response to the rudder: a channel of a closed-loop estimate only (a loop
closed on the aileron, :mod:`app.physics.closed_loop`), never of the open-loop model."""

CHANNEL_PATTERN = f"^({'|'.join(OUTPUTS)})(/({'|'.join((*INPUTS, *SHORT_INPUTS))}))?$"
"""A regular expression of every open-loop channel name :func:`pair_name` accepts."""

ANSWER_CHANNEL_PATTERN = f"{CHANNEL_PATTERN}|^delta_a/(delta_r|dr)$"
"""The same, with :data:`FEEDBACK_PAIR`: the channels an answer may name."""

DEFAULT_INPUT = "delta_a"
"""The input of a bare output name: ``"beta"`` is ``"beta/delta_a"`` (the seed's only input)."""


def pair_name(name: str) -> str:
    """The canonical pair of a channel name: ``"beta"`` -> ``"beta/delta_a"``, ``"r/dr"`` ->
    ``"r/delta_r"``, ``"delta_a/dr"`` -> :data:`FEEDBACK_PAIR` (a closed-loop estimate's; it is
    in no :data:`PAIRS`). Raises ``ValueError`` naming the accepted forms for anything else."""
    output, slash, input_ = name.partition("/")
    input_ = SHORT_INPUTS.get(input_, input_) if slash else DEFAULT_INPUT
    if f"{output}/{input_}" == FEEDBACK_PAIR:
        return FEEDBACK_PAIR
    if output not in OUTPUTS or input_ not in INPUTS:
        raise ValueError(
            f"unknown channel {name!r}: expected <output>/<input> with output one of "
            f"{OUTPUTS} and input one of {INPUTS} (or da, dr), or a bare output (its aileron "
            "response)"
        )
    return f"{output}/{input_}"


def channel_name(name: str) -> str:
    """The spelling of a channel in answers: a bare output stays bare (its aileron response),
    a pair gets its input's full name (``"r/dr"`` -> ``"r/delta_r"``, ``"beta/da"`` ->
    ``"beta/delta_a"``). Raises ``ValueError`` as :func:`pair_name` does."""
    pair = pair_name(name)
    return name if "/" not in name else pair


def split_pair(pair: str) -> tuple[str, str]:
    """``"ay/delta_r"`` -> ``("ay", "delta_r")`` (canonical pair names only)."""
    output, _, input_ = pair.partition("/")
    return output, input_
