"""The figures of :mod:`tests.importers.test_jsbsim_flights`' docstring, per trim and pair: the
estimate's errors against JSBSim's linearisation, and each input's nonlinearity:
``python -m reports.jsbsim_flights``."""

import numpy as np

from tests.importers.jsbsim_flights import INPUTS
from tests.importers.test_jsbsim_flights import PAIRS, TRIMS, _nonlinearity, pair_errors

if __name__ == "__main__":
    for name in TRIMS:
        for o, i in PAIRS:
            e = pair_errors(name, o, i)
            print(name, f"{o}/{i}", {k: np.round(v, 3) for k, v in e.items()})
        for i in INPUTS:
            nl = _nonlinearity(name, i)
            print(name, i, "nonlinearity %", {k: round(100 * v, 3) for k, v in nl.items()})
