"""What a study needs beyond compare and fit: the weighted chi-square of a model as it stands.

A study's iteration 0 is the starting model unchanged, so it has no fit; its chi-square is the
same statistic a fit minimises (:mod:`app.identification.residuals`), evaluated at the model's
own values, so that the reduced chi-square of every iteration is on one scale.
"""

import numpy as np

from app.identification.jacobian import log_response
from app.identification.measurement import FrequencyMeasurement
from app.identification.residuals import WeightedData
from app.physics.model import LateralModel


def chi_square(model: LateralModel, measurement: FrequencyMeasurement) -> tuple[float, int]:
    """``chi^2 = sum r^2`` of ``model`` against ``measurement``, and the number of residuals.

    Parameters
    ----------
    model : the model, at its own parameter values
    measurement : the measured frequency response

    Returns
    -------
    chi_square : the sum of the squared weighted log-magnitude and phase residuals over the
        usable points (coherence >= 0.6), dimensionless; with the noise scale unknown (no
        averages, no standard deviations) the weights are those of one average, as in the fit
    residuals : their number, two per usable point: the degrees of freedom of a model with no
        free parameter (its reduced chi-square is ``chi_square / residuals``)
    """
    data = WeightedData.from_measurement(measurement)
    r = data.residuals(log_response(model, data.omega, {}, data.pairs))
    return float(np.sum(r**2)), data.size
