"""Time-domain verification: a model's response to a measured input against the measured
outputs, with per-output bias and drift, CIFER's Jrms and Theil's inequality coefficient.

A frequency-domain match can hide a trim offset, a sensor bias or a misfit where the sweep did
not excite the aircraft; a manoeuvre the model was not identified from shows them.
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from app.identification.errors import MeasurementError
from app.identification.measurement import TimeRecord
from app.identification.records import check_record
from app.identification.trim import Trim, input_trims
from app.physics.channels import INPUTS, OUTPUTS
from app.physics.model import LateralModel
from app.physics.simulation import Simulation, simulate

DEG_PER_RAD = 180.0 / np.pi
FT_PER_M = 1.0 / 0.3048

JRMS_GOOD, JRMS_ACCEPTABLE = 1.0, 2.0
"""CIFER's guideline: ``Jrms <= 1`` to 2 is a good time-domain match (Tischler and Remple,
ch. 15)."""

TIC_GOOD, TIC_ACCEPTABLE = 0.25, 0.3
"""Theil's inequality coefficient of a good match: at most 0.25 to 0.3 (Jategaonkar)."""


@dataclass(frozen=True)
class OutputFit:
    """The match of one output.

    Attributes
    ----------
    bias : measured minus simulated at the record's first sample, in the output's unit
    drift_per_s : linear drift of measured minus simulated, unit per s (0 when not estimated)
    residual : measured minus (simulated + bias + drift), per sample, in the output's unit
    weight : the Jrms weight of a squared residual in the output's unit (CIFER's units, or
        the user's)
    tic : Theil's inequality coefficient, ``rms(z - y) / (rms(z) + rms(y))``, 0 to 1, with
        ``y`` the simulated output plus bias and drift
    """

    bias: float
    drift_per_s: float
    residual: np.ndarray
    weight: float
    tic: float


@dataclass(frozen=True)
class Verification:
    """A model's time-domain match to one record.

    Attributes
    ----------
    simulation : the model's response to the record's inputs, from trim
    input_trim : the value taken as trim and removed from each input, rad
    trims : per recorded input, how its trim was found (:class:`~app.identification.trim.Trim`)
    outputs : per measured output, its :class:`OutputFit`
    jrms : CIFER's ``Jrms`` over the measured outputs (dimensionless)
    """

    simulation: Simulation
    input_trim: dict[str, float]
    outputs: dict[str, OutputFit]
    jrms: float
    trims: dict[str, Trim]


def cifer_weights(units: str) -> dict[str, float]:
    """CIFER's weights: residuals in deg, deg/s and ft/s^2 count alike (weight 1 each).

    ``units`` is the aircraft's unit system (``"imperial"`` or ``"si"``); the weight converts a
    squared residual in the service's unit (rad, rad/s, ft/s^2 or m/s^2) into those.
    """
    accel = 1.0 if units == "imperial" else FT_PER_M**2
    return {"beta": DEG_PER_RAD**2, "p": DEG_PER_RAD**2, "r": DEG_PER_RAD**2,
            "phi": DEG_PER_RAD**2, "ay": accel}  # fmt: skip


def verify(
    model: LateralModel,
    record: TimeRecord,
    *,
    hold: str = "zoh",
    drift: bool = False,
    remove_input_trim: bool = True,
    trim: Mapping[str, float] | None = None,
    weights: Mapping[str, float] | None = None,
) -> Verification:
    """Simulate ``model`` with the record's inputs and compare with its measured outputs.

    Parameters
    ----------
    model : the model to verify
    record : a uniformly sampled manoeuvre with at least one measured output
    hold : the input hold of the simulation (``"zoh"`` or ``"foh"``)
    drift : also estimate a linear drift per output
    remove_input_trim : simulate each input's deflection from its trim (the aircraft at
        trim at the first sample): the one ``trim`` states, else the mean of the quiet
        stretch before the excitation, else the record's mean
        (:func:`~app.identification.trim.input_trim`); false: the inputs as given
    trim : per input, its stated trim, rad
    weights : per output, the weight of a squared residual in the output's unit; the outputs
        not given keep their :func:`cifer_weights` of the model's aircraft

    Returns
    -------
    Verification

    Notes
    -----
    Per output ``o``, ``z_o(t) - y_o(t) = b_o + d_o (t - t_0) + e_o(t)``: the bias ``b_o``
    (and drift ``d_o``) by linear least squares. ``Jrms = sqrt(sum_o w_o mean_t(e_o^2) /
    n_o)`` (Tischler and Remple eq. 15.3 with a diagonal weighting; CIFER's ``W``: 1 per deg,
    deg/s, ft/s^2, so that ``Jrms`` reads as an rms error in those units). ``TIC_o =
    rms(e_o) / (rms(z_o) + rms(y_o + b_o + d_o (t - t_0)))`` (Theil; 0: a perfect match).

    References
    ----------
    .. [1] M. B. Tischler and R. K. Remple, *Aircraft and Rotorcraft System Identification*,
       2nd ed., AIAA, 2012, ch. 15 (time-domain verification, Jrms).
    .. [2] R. V. Jategaonkar, *Flight Vehicle System Identification*, 2nd ed., AIAA, 2015,
       sec. 11 (model validation, Theil's inequality coefficient).

    Examples
    --------
    The Navion's model against a noisy doublet of itself, in the time domain:

    >>> import numpy as np
    >>> from app.physics import NAVION, LateralModel, simulate
    >>> from app.identification import TimeRecord, verify
    >>> model, t = LateralModel(NAVION), np.arange(0.0, 20.0, 0.02)  # s
    >>> aileron = 0.02 * (((t > 2) & (t < 3)) * 1.0 - ((t >= 3) & (t < 4)))  # rad
    >>> clean = simulate(model, 0.02, np.vstack([aileron, 0.0 * t])).outputs
    >>> rng = np.random.default_rng(0)
    >>> outputs = {c: y + 1e-3 * rng.standard_normal(t.size)
    ...            for c, y in zip(("p", "phi"), clean[[1, 3]])}
    >>> check = verify(model, TimeRecord(t, aileron, outputs))
    >>> check.jrms < 0.1  # CIFER's Jrms: under 1-2 is a good match
    True
    """
    check_record(record)
    if not record.outputs:
        raise MeasurementError("the record needs a measured output to verify against",
                               field="beta")  # fmt: skip
    t = np.asarray(record.t, dtype=float)
    trims = input_trims(t, record.inputs, trim, remove=remove_input_trim)
    levels = np.array([[trims[name].value if name in trims else 0.0] for name in INPUTS])
    simulation = simulate(model, record.step, record.input_array() - levels, hold=hold)
    weights = {**cifer_weights(model.aircraft.units), **(weights or {})}
    basis = np.stack([np.ones_like(t), t - t[0]], axis=1)[:, : 2 if drift else 1]
    fits = {
        name: _fit(np.asarray(z, dtype=float), simulation.outputs[OUTPUTS.index(name)], basis,
                   weights[name])
        for name, z in record.outputs.items()
    }  # fmt: skip
    with np.errstate(over="ignore", invalid="ignore"):  # refused below
        jrms = float(np.sqrt(np.mean([f.weight * np.mean(f.residual**2) for f in fits.values()])))
    for name, f in fits.items():
        if not (math.isfinite(jrms) and math.isfinite(f.tic) and math.isfinite(f.bias)):
            raise MeasurementError(
                f"the match of {name} overflows double precision (its samples reach "
                f"{np.max(np.abs(record.outputs[name])):.3g} in its unit): give physical "
                "values",
                field=f"record.{name}",
            )
    removed = {name: found.value for name, found in trims.items()}
    return Verification(simulation, removed, fits, jrms, trims)


def _fit(
    measured: np.ndarray, simulated: np.ndarray, basis: np.ndarray, weight: float
) -> OutputFit:
    """Bias (and drift) of ``measured - simulated`` by least squares, and what is left."""
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused by verify
        coefficients = np.linalg.lstsq(basis, measured - simulated, rcond=None)[0]
        model = simulated + basis @ coefficients
        residual = measured - model
        denominator = _rms(measured) + _rms(model)
        tic = _rms(residual) / denominator if denominator > 0 else 0.0
    drift = float(coefficients[1]) if coefficients.size > 1 else 0.0
    return OutputFit(float(coefficients[0]), drift, residual, float(weight), float(tic))


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2)))


def verdict(verification: Verification) -> str:
    """The match in words against the guidelines (``Jrms`` and each output's TIC)."""
    j = verification.jrms
    level = "good" if j <= JRMS_GOOD else "acceptable" if j <= JRMS_ACCEPTABLE else "poor"
    words = [f"Jrms = {j:.3g}: {level} (CIFER's guideline: Jrms <= 1 to 2)"]
    poor = {n: f.tic for n, f in verification.outputs.items() if f.tic > TIC_ACCEPTABLE}
    fair = {n: f.tic for n, f in verification.outputs.items() if TIC_GOOD < f.tic <= TIC_ACCEPTABLE}
    if not poor and not fair:
        words.append(f"every output's Theil coefficient is at most {TIC_GOOD} (good)")
    if fair:
        words.append("Theil coefficient between 0.25 and 0.3 (acceptable) for "
                     + ", ".join(f"{n} ({v:.2f})" for n, v in fair.items()))  # fmt: skip
    if poor:
        words.append("Theil coefficient above 0.3 (poor) for "
                     + ", ".join(f"{n} ({v:.2f})" for n, v in poor.items()))  # fmt: skip
    return "; ".join(words) + "."
