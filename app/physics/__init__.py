"""The lateral model: an aircraft, the physical effects it carries, and its responses.

Units are the aircraft's (slug, ft, s, rad; or kg, m, s, rad in SI); frequencies are rad/s.

Examples
--------
The Navion of the seed paper, quasi-steady and with the paper's unsteady vertical tail:

>>> import numpy as np
>>> from app.physics import CATALOG, NAVION, LateralModel, modes
>>> quasi_steady = LateralModel(NAVION)
>>> tail = (CATALOG["unsteady_sidewash"](), CATALOG["unsteady_tail_sideforce"]())
>>> unsteady = LateralModel(NAVION, tail)
>>> response = quasi_steady.frequency_response(np.array([1.0, 4.9]))  # rad/s
>>> response.shape  # (beta, p, r, phi, ay) x (delta_a, delta_r) x frequencies
(5, 2, 2)
>>> for model in (quasi_steady, unsteady):
...     roll = next(m for m in modes(model) if m.name == "dutch_roll")
...     print(f"{roll.natural_frequency_rad_s:.2f} rad/s, zeta {roll.damping_ratio:.3f}")
4.89 rad/s, zeta 0.122
4.96 rad/s, zeta 0.084
"""

from app.physics.aircraft import NAVION, Aircraft
from app.physics.channels import INPUTS, OUTPUTS
from app.physics.effects import CATALOG, SEED_UNSTEADY, Effect
from app.physics.errors import NotRationalError, PhysicsError
from app.physics.model import LateralModel
from app.physics.modes import Mode, modes
from app.physics.simulation import Simulation, simulate
from app.physics.state_space import StateSpace, realise

__all__ = [
    "CATALOG", "INPUTS", "NAVION", "OUTPUTS", "SEED_UNSTEADY", "Aircraft", "Effect",
    "LateralModel", "Mode", "NotRationalError", "PhysicsError", "Simulation", "StateSpace",
    "modes", "realise", "simulate",
]  # fmt: skip
