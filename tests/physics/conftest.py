"""Independent references for the physics tests: the seed's numbers and equations, typed again.

Nothing here calls the app's assembly: the numbers are MODEL.md's (seed Table 1 and text) and
the state-space matrices are written out from seed eqs. 5-13, so the tests compare two
implementations of the same reading of the seed.
"""

from collections.abc import Callable, Mapping

import numpy as np
import pytest

from app.physics.aircraft import NAVION
from app.physics.effects import CATALOG, SEED_UNSTEADY
from app.physics.model import LateralModel
from tests.reference import NAVION_NUMBERS

SeedStateSpace = Callable[..., tuple[np.ndarray, np.ndarray]]


def _seed_state_space(
    n: Mapping[str, float], g: float, tail_reference: str = "wing_chord"
) -> tuple[np.ndarray, np.ndarray]:
    """Steady ``A`` (4x4) and ``B`` (4,) of seed eqs. 5-13, state ``[beta, p, r, phi]``.

    The tail sees ``beta - sigma = (1 - dsigma/dbeta) beta`` (eqs. 1-4 at steady state); its
    moments use ``tail_reference`` as reference length (eqs. 5-6 print the mean chord).
    """
    hb = n["span"] / (2.0 * n["V"])  # s: rates non-dimensional by bw / 2V
    cy_v = n["Cy_beta_v"] * (1.0 - n["dsigma_dbeta"])  # (Cy)_v per rad of beta
    ratio = n["tail_area"] / n["wing_area"]
    l_ref = n[tail_reference]
    # rows: d(coefficient)/d[beta, p, r, phi], eqs. 5, 6, 11-13
    cy = np.array([ratio * cy_v, n["Cy_p"] * hb, n["Cy_r"] * hb, 0.0])
    cl = np.array([n["Cl_beta_wf"] + ratio * n["Zv"] / l_ref * cy_v, n["Cl_p"] * hb,
                   n["Cl_r"] * hb, 0.0])  # fmt: skip
    cn = np.array([n["Cn_beta_wf"] - ratio * n["lv"] / l_ref * cy_v, n["Cn_p"] * hb,
                   n["Cn_r"] * hb, 0.0])  # fmt: skip
    # dynamic-pressure factors of eqs. 7-9
    k_y = n["rho"] * n["V"] * n["wing_area"] / (2.0 * n["mass"])
    k_l = n["rho"] * n["V"] ** 2 * n["wing_area"] * n["span"] / (2.0 * n["Ix"])
    k_n = n["rho"] * n["V"] ** 2 * n["wing_area"] * n["span"] / (2.0 * n["Iz"])
    kinematics = np.array([0.0, 0.0, -1.0, g / n["V"]])  # eq. 7: (g/V) phi - r
    A = np.vstack([kinematics + k_y * cy, k_l * cl, k_n * cn, [0.0, 1.0, 0.0, 0.0]])
    B = np.array([0.0, k_l * n["Cl_da"], k_n * n["Cn_da"], 0.0])
    return A, B


@pytest.fixture
def seed_state_space() -> SeedStateSpace:
    """``(numbers, g, tail_reference="wing_chord") -> (A, B)`` written from seed eqs. 5-13."""
    return _seed_state_space


@pytest.fixture
def navion_numbers() -> dict[str, float]:
    """MODEL.md's Navion numbers, typed independently of the app's preset."""
    return dict(NAVION_NUMBERS)


@pytest.fixture(scope="session")
def steady() -> LateralModel:
    """The seed's steady model: the Navion with no effects."""
    return LateralModel(NAVION)


@pytest.fixture(scope="session")
def unsteady() -> LateralModel:
    """The seed's unsteady model: the Navion with the two seed effects, seed parameters."""
    return LateralModel(NAVION, tuple(CATALOG[name]() for name in SEED_UNSTEADY))
