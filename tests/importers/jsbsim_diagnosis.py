"""The diagnosis on JSBSim data: the importer's model against JSBSim's own responses (issue 11).

Reusable, cached helpers for :mod:`tests.importers.test_jsbsim_diagnosis` and the report
``python -m reports.jsbsim_diagnosis``:

- :func:`imported_model`: the model built from the aircraft's data, ``import_jsbsim_aircraft``
  in the whole-airframe form (``AircraftSpec(preset=None, tail="none")``), as
  ``tests/importers/test_jsbsim.py`` builds it.
- :func:`linearisation_measurement`: JSBSim's ``FGLinearization`` of the same trim
  (:func:`~tests.importers.jsbsim_reference.jsbsim_lateral_reference`) as a noise-free
  ``FrequencyMeasurement``: all 10 pairs (both inputs, 5 outputs) at :data:`POINTS` log-spaced
  frequencies over :data:`BAND`, coherence 1, and a stated standard deviation of
  :data:`STD_FLOOR` (1 %: ``8.686 x 0.01 = 0.0869 dB`` and ``0.573 deg``) at every point.
  The floor is the project's own ``measurement.RELATIVE_ERROR_FLOOR``, the accuracy no point is
  trusted beyond (sensor calibration): the diagnosis' statistics need a scale, and with it the
  importer's model, which agrees with the linearisation within 0.1 dB and 0.5 deg over
  0.1-20 rad/s (``test_jsbsim.py``), sits within about one standard deviation everywhere.
- :func:`chirp_measurement`: the composite estimate (``estimate_frequency_response``, the
  defaults, over :data:`BAND`) of a clean 120 s aileron sweep and a clean 120 s rudder sweep of
  the trim, as ``test_jsbsim_estimate.py`` makes it (the flights are the same cached ones:
  ``fly_sweeps`` is cached in-process by its arguments). ``noise_fraction`` adds seeded
  Gaussian sensor noise to every output of both records, of that fraction of the channel's
  RMS in the clean record (the flight helpers have sensor noise, not turbulence).
- :func:`aileron_measurement`, :func:`windowed_measurement`: the clean aileron sweep alone, and
  estimates with given Hann windows (e.g. half-record, 60 s, a larger smoothing bias);
  :func:`turbulent_measurement`: sweeps flown in JSBSim's turbulence
  (:mod:`tests.importers.jsbsim_turbulence`), pairs without 3 usable points left out.
- :func:`iterate`: the user's loop "diagnose, add the named effect (with its fitted parameters:
  the candidate's refit model), refit", with its history.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass

import numpy as np

from app.identification.diagnose import Diagnosis, diagnose
from app.identification.measurement import (
    DB_PER_NEPER,
    RELATIVE_ERROR_FLOOR,
    ChannelMeasurement,
    FrequencyMeasurement,
    TimeRecord,
)
from app.identification.spectra import estimate_frequency_response
from app.physics.model import LateralModel
from tests.importers.jsbsim_flights import OUTPUTS, fly_sweeps
from tests.importers.jsbsim_reference import (
    INPUTS,
    frequency_response,
    jsbsim_lateral_reference,
    open_aircraft,
)

TRIMS = {  # as tests/importers/test_jsbsim.py: aircraft, true airspeed ft/s, altitude ft
    "t6texan2-cruise": ("t6texan2", 300.0, 5000.0),
    "t6texan2-slow": ("t6texan2", 200.0, 5000.0),
    "T37-cruise": ("T37", 400.0, 10000.0),
    "T37-slow": ("T37", 230.0, 5000.0),
}
CHIRP_TRIMS = ("t6texan2-cruise", "T37-cruise")  # one clean chirp per aircraft
BAND = (0.3, 10.0)  # rad/s
POINTS = 100
STD_FLOOR = RELATIVE_ERROR_FLOOR  # relative: 0.0869 dB, 0.573 deg
MAX_DELAY_S = 0.005
"""The one effect a JSBSim aircraft has that the model lacks: the zero-order hold of the
surfaces over each 1 ms integration step and the 10 ms recording (a delay of a few ms)."""


def channel_name(output: str, input_name: str) -> str:
    """The estimator's naming: a bare output for the aileron, ``<output>/delta_r``."""
    return output if input_name == "delta_a" else f"{output}/{input_name}"


@functools.cache
def latitude_deg(altitude_ft: float) -> float:
    """Where JSBSim's effective gravity is the model's 32.174 ft/s^2 (as the other tests)."""

    from app.importers.jsbsim import standard_gravity_latitude

    fdm = open_aircraft("T37")
    return standard_gravity_latitude(fdm, altitude_ft)


def flight_conditions(airspeed_fps: float, altitude_ft: float) -> dict[str, float]:
    """The importer's and the flights' test point: true airspeed (ft/s), altitude (ft), and the
    latitude of JSBSim's standard gravity there (deg)."""
    return {
        "airspeed_fps": airspeed_fps,
        "altitude_ft": altitude_ft,
        "latitude_deg": latitude_deg(altitude_ft),
    }


@functools.cache
def model_of(aircraft: str, airspeed_fps: float, altitude_ft: float) -> LateralModel:
    """The service's model of a JSBSim aircraft from its data (whole-airframe form, JSBSim's
    full trim at that test point)."""
    from app.importers.jsbsim import aircraft_fields, import_jsbsim_aircraft
    from app.schemas.aircraft import AircraftSpec

    ac = import_jsbsim_aircraft(aircraft, **flight_conditions(airspeed_fps, altitude_ft))
    fields = aircraft_fields(ac)
    return LateralModel(AircraftSpec(preset=None, tail="none", **fields).to_aircraft())


def _conditions(trim: str) -> dict[str, float]:
    return flight_conditions(*TRIMS[trim][1:])


def imported_model(trim: str) -> LateralModel:
    """The model of :data:`TRIMS` ``[trim]`` (:func:`model_of`)."""
    return model_of(*TRIMS[trim])


def reference(trim: str):
    return jsbsim_lateral_reference(TRIMS[trim][0], **_conditions(trim))


@functools.cache
def linearisation_measurement(trim: str) -> FrequencyMeasurement:
    """JSBSim's linearisation as a noise-free measurement with a stated 1 % standard deviation
    (see the module docstring), 10 pairs x :data:`POINTS` points over :data:`BAND`."""
    ref = reference(trim)
    omega = np.logspace(math.log10(BAND[0]), math.log10(BAND[1]), POINTS)
    H = frequency_response(ref.A, ref.B, ref.C, ref.D, omega)
    n = len(omega)
    std_db = np.full(n, DB_PER_NEPER * STD_FLOOR)
    std_deg = np.full(n, math.degrees(STD_FLOOR))
    channels = {
        channel_name(o, i): ChannelMeasurement(
            H[j, k].copy(), np.ones(n), std_magnitude_db=std_db, std_phase_deg=std_deg
        )
        for j, o in enumerate(OUTPUTS)
        for k, i in enumerate(INPUTS)
    }
    return FrequencyMeasurement(omega, channels)


def flights(trim: str, noise_fraction: float = 0.0, seed: int = 0):
    """The trim's aileron and rudder sweeps (the cached clean flights of the other tests);
    with ``noise_fraction``, seeded sensor noise on every output (see the module docstring)."""
    out = []
    for k, inputs in enumerate((("delta_a",), ("delta_r",))):
        clean = fly_sweeps(TRIMS[trim][0], inputs=inputs, **_conditions(trim))
        if not noise_fraction:
            out.append(clean)
            continue
        rms = {o: noise_fraction * float(np.sqrt(np.mean(getattr(clean, o) ** 2))) for o in OUTPUTS}
        out.append(
            fly_sweeps(
                TRIMS[trim][0], inputs=inputs, noise_rms=rms, seed=seed + k, **_conditions(trim)
            )
        )
    return out


@functools.cache
def chirp_measurement(
    trim: str, noise_fraction: float = 0.0, seed: int = 0
) -> FrequencyMeasurement:
    """The composite estimate of the trim's two sweeps over :data:`BAND` (the defaults)."""
    return estimate_frequency_response(
        _records(flights(trim, noise_fraction, seed)), band_rad_s=BAND
    )


def _records(flights_) -> list[TimeRecord]:
    out = []
    for flight in flights_:
        outputs = {o: getattr(flight, o) for o in OUTPUTS}
        out.append(TimeRecord(flight.t, flight.delta_a, outputs, delta_r=flight.delta_r))
    return out


@functools.cache
def aileron_measurement(trim: str, windows_s: tuple[float, ...] | None = None):
    """The estimate of the clean aileron sweep alone (5 pairs of ``delta_a``) over
    :data:`BAND`; ``windows_s`` None: the composite default, else those Hann windows."""
    records = _records(flights(trim)[:1])
    return estimate_frequency_response(records, band_rad_s=BAND, windows_s=windows_s)


@functools.cache
def windowed_measurement(trim: str, windows_s: tuple[float, ...]) -> FrequencyMeasurement:
    """The estimate of the two clean sweeps with the given Hann windows only (s)."""
    return estimate_frequency_response(
        _records(flights(trim)), band_rad_s=BAND, windows_s=windows_s
    )


@functools.cache
def turbulent_measurement(trim: str, severity: int = 1, seed: int = 1) -> FrequencyMeasurement:
    """The composite estimate of an aileron and a rudder sweep flown in JSBSim's MIL-F-8785C
    turbulence of ``severity`` (:mod:`tests.importers.jsbsim_turbulence`: sweeps 4 times the
    default amplitudes; at 10000 ft "light", severity 1, is nearly calm), less the pairs that
    keep fewer than 3 points of coherence >= 0.6 (``estimation.dropped_pairs``)."""
    from tests.importers.jsbsim_turbulence import fly_turbulent

    c = _conditions(trim)
    flown = [
        fly_turbulent(
            TRIMS[trim][0],
            c["airspeed_fps"],
            c["altitude_ft"],
            c["latitude_deg"],
            inputs,
            severity=severity,
            seed=seed + k,
        )
        for k, inputs in enumerate((("delta_a",), ("delta_r",)))
    ]
    return estimate_frequency_response(_records(flown), band_rad_s=BAND)


@dataclass(frozen=True)
class Step:
    """One diagnosis of :func:`iterate`.

    ``effect``: the effect it named (None: nothing), with ``parameters`` its fitted values;
    ``J, reduced_chi_square``: the baseline fit of the model as it stood; ``J_after,
    reduced_chi_square_after``: the named candidate's refit (None when nothing was named);
    ``seconds``: the diagnosis' wall time.
    """

    effect: str | None
    parameters: dict[str, float]
    J: float
    reduced_chi_square: float
    J_after: float | None
    reduced_chi_square_after: float | None
    seconds: float
    diagnosis: Diagnosis


def iterate(
    model: LateralModel, measurement: FrequencyMeasurement, max_steps: int = 4
) -> list[Step]:
    """Diagnose, add the named effect with its fitted parameters (the candidate's refit model),
    diagnose again, until nothing is named or ``max_steps`` effects were added.

    Returns every diagnosis made, in order; the last names nothing unless ``max_steps`` ran out.
    """
    history: list[Step] = []
    for _ in range(max_steps + 1):
        start = time.perf_counter()
        d = diagnose(model, measurement)
        seconds = time.perf_counter() - start
        named = next((c for c in d.ranking if c.effect == d.missing_effect), None)
        history.append(
            Step(
                effect=d.missing_effect,
                parameters={k: e.value for k, e in named.parameters.items()} if named else {},
                J=d.baseline_comparison.J,
                reduced_chi_square=d.baseline.reduced_chi_square_after,
                J_after=named.comparison.J if named else None,
                reduced_chi_square_after=named.fit.reduced_chi_square_after if named else None,
                seconds=seconds,
                diagnosis=d,
            )
        )
        if named is None or len(history) > max_steps:
            break
        model = named.fit.model
    return history


def named_effects(history: list[Step]) -> list[tuple[str, dict[str, float]]]:
    """The effects the loop added, each with its fitted parameters."""
    return [(s.effect, s.parameters) for s in history if s.effect is not None]


def lacking(history: list[Step]) -> list[tuple[str, dict[str, float]]]:
    """The added effects a JSBSim aircraft lacks: all but a delay of at most
    :data:`MAX_DELAY_S` (the sample-and-hold of its integration)."""
    return [
        (name, params)
        for name, params in named_effects(history)
        if not (name == "time_delay" and params.get("time_delay.tau", 1.0) <= MAX_DELAY_S)
    ]
