"""Measurements, comparison, estimation and diagnosis: plain arrays in and out.

Records are :class:`TimeRecord` (s; rad, rad/s; ft/s^2 or m/s^2), frequency responses
:class:`FrequencyMeasurement` (rad/s). docs/estimation.md describes the methods.

Examples
--------
Compare a model with a flight, learn which effect it misses, add it, and watch the error fall.
The flight here is simulated: a Navion whose aileron lags by 0.2 s, flying a chirp with sensor
noise; the model is the Navion without the lag.

>>> from app.physics import CATALOG, NAVION, LateralModel
>>> from app.identification import (chirp, compare_model, diagnose,
...                                 estimate_frequency_response, noisy_time_histories)
>>> flown = LateralModel(NAVION, (CATALOG["actuator_lag"]({"tau": 0.2}),))
>>> aileron = chirp(0.02, (0.3, 12.0), duration=120.0, sample_rate=50.0)  # rad, 50 Hz
>>> noise = {"beta": 2e-4, "p": 1e-3, "r": 5e-4, "phi": 5e-4}  # rad, rad/s
>>> records = noisy_time_histories(flown, aileron, 50.0, noise, seed=1)
>>> measurement = estimate_frequency_response(records)
>>> model = LateralModel(NAVION)
>>> print(f"J = {compare_model(model, measurement).J:.0f}")  # over 100: a poor match
J = 684
>>> diagnosis = diagnose(model, measurement)  # every effect of the catalog, in turn
>>> diagnosis.missing_effect
'actuator_lag'
>>> improved = diagnosis.ranking[0].fit.model  # the model refitted with the effect
>>> print(f"J = {compare_model(improved, measurement).J:.1f}")
J = 1.0
"""

from app.identification.candidate import Candidate
from app.identification.compare import Comparison, compare_model
from app.identification.diagnose import Diagnosis, diagnose
from app.identification.errors import MeasurementError
from app.identification.fit import Estimate, FitResult, Prior, default_free, fit
from app.identification.input_design import InputDesign, design_inputs
from app.identification.measurement import ChannelMeasurement, FrequencyMeasurement, TimeRecord
from app.identification.mode_uncertainty import ModeUncertainty, fitted_modes
from app.identification.output_error import OutputErrorResult, fit_output_error
from app.identification.signals import chirp, multisine
from app.identification.spectra import estimate_frequency_response
from app.identification.synthesize import noisy_time_histories
from app.identification.verification import Verification, verify

__all__ = [
    "Candidate", "ChannelMeasurement", "Comparison", "Diagnosis", "Estimate", "FitResult",
    "FrequencyMeasurement", "InputDesign", "MeasurementError", "ModeUncertainty",
    "OutputErrorResult", "Prior", "TimeRecord", "Verification", "chirp", "compare_model",
    "default_free", "design_inputs", "diagnose", "estimate_frequency_response", "fit",
    "fit_output_error", "fitted_modes", "multisine", "noisy_time_histories", "verify",
]  # fmt: skip
