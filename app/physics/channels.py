"""The model's inputs and outputs, named once for the whole service.

Every channel list of the service (the model's rows, the CSV columns, the request schemas, the
dashboard through ``GET /v1/channels``) is read from here, so that adding an output or an input
is a change of this module. Order matters: ``OUTPUTS`` is the order of the rows of
:meth:`LateralModel.frequency_response <app.physics.model.LateralModel.frequency_response>`
(the state order of seed eqs. 7-10).
"""

OUTPUTS = ("beta", "p", "r", "phi")
"""Output channels, in state order: sideslip ``beta`` (rad), roll rate ``p`` (rad/s), yaw rate
``r`` (rad/s) and bank angle ``phi`` (rad); a frequency response is per rad of input."""

INPUTS = ("delta_a",)
"""Input channels: the aileron deflection ``delta_a`` (rad)."""

UNITS = {"beta": "rad", "p": "rad/s", "r": "rad/s", "phi": "rad", "delta_a": "rad"}
"""Unit of each channel's signal (a response ``output / input`` is in ``unit / rad``)."""

DESCRIPTIONS = {
    "beta": "Sideslip angle",
    "p": "Roll rate (body axes)",
    "r": "Yaw rate (body axes)",
    "phi": "Bank angle",
    "delta_a": "Aileron deflection",
}
"""What each channel is, in a few words for people."""
