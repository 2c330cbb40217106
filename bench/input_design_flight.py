"""Input design flown in JSBSim (issue 22, item 8): the designed manoeuvre and a chirp of the
same duration and peak, each flown in JSBSim's nonlinear 6-DOF t6texan2 (open loop, and with a
wings-leveller on the aileron), the realised scatter of the targeted derivatives beside the
design's predicted Cramer-Rao bounds.

One clean flight per manoeuvre (flights cost seconds, noise costs nothing): each excitation is
flown periodically from the trim, the design's lead-in (``InputDesign.lead_in``) and then the
record (the periodic steady state the bounds assume), and :data:`RUNS` records are made of it
by adding
new white noise of :data:`NOISE` to the outputs. Each is fitted as the design's Fisher
information assumes: maximum likelihood on the record's DFT bins with white output noise
(:func:`bench.input_design.fit_record`), the other derivatives held at the imported model's
values, the inputs the surfaces' recorded positions.
"""

from dataclasses import dataclass
from functools import cache

import numpy as np

from app.identification.input_design import (
    InputDesign,
    design_inputs,
    information,
    predicted_std,
)
from app.physics.channels import INPUTS, OUTPUTS
from bench.input_design import fit_record, scatter
from harness.report import Row
from tests.importers.jsbsim_diagnosis import TRIMS, _conditions, imported_model
from tests.importers.jsbsim_flights import fly_design

TRIM = "t6texan2-cruise"
FREE = ("Cl_p", "Cn_r", "Cn_beta", "Cl_beta", "Cn_dr", "Cl_da")
"""The targeted derivatives: roll and yaw damping, the two sideslip derivatives (Dutch roll
and spiral) and the two primary control powers; the other derivatives are held."""

NOISE = {"beta": 0.0017, "p": 0.0017, "r": 0.0017, "phi": 0.0017}
"""0.1 deg, 0.1 deg/s: the T-37 benchmark's sensor noise (rad, rad/s)."""

AMPLITUDE = {"delta_a": 0.005, "delta_r": 0.005}
"""0.29 deg of surface (rad): small enough that no limit binds (the design then peaks at
|phi| 0.11 rad, |beta| 0.03 rad, linear ground for the 6-DOF flight) so that the design and
the chirp fly the same peak, as the comparison needs."""

LIMITS = {"beta": 0.1, "p": 0.5, "r": 0.3, "phi": 0.3}
"""rad, rad/s: the T-37 benchmark's, which these amplitudes keep well within."""

DURATION_S, SAMPLE_RATE_HZ = 30.0, 25.0
BAND = (0.5, 12.0)
"""rad/s: from a third of the t6texan2's Dutch-roll frequency (1.5 rad/s) up past its roll
mode; below 0.5 rad/s the aileron's power goes into bank angle (``phi = p / (j omega)``)."""

LEVELLER = (0.5, 0.2)
"""``k_phi`` rad/rad, ``k_p`` rad/(rad/s): the leveller of ``jsbsim_leveller_flights``."""

RUNS, SEED = 200, 22
"""200 records: the sample standard deviation then has a relative error of
``1 / sqrt(2 (RUNS - 1)) = 5 %``, small beside the factor 1.5 tested."""

RATIO_GOAL = 1.5


RUDDER_FREE = ("Cl_p", "Cn_r", "Cn_beta", "Cl_beta", "Cn_dr")
"""The targeted derivatives a rudder alone determines: the leveller case's design and fit.
``Cl_da`` is held there: the leveller's aileron is ``-k_phi phi - k_p p``, so ``Cl_da``
enters as a combination of ``Cl_p`` and the bank response and is nearly confounded with
``Cl_p`` and ``Cl_beta`` (see :func:`design_rows`)."""


@dataclass(frozen=True)
class Flown:
    """One excitation flown and fitted (parameter units throughout).

    ``u``: ``(2, N)`` recorded surfaces of the record (rad); ``predicted``: the Cramer-Rao
    bound from the information of ``u`` at the model's values; ``realised``: the std of the
    fits over :data:`RUNS` noisy records; ``bias``: the fit of the clean record (no noise)
    minus the model's value: the lateral model's error against the 6-DOF flight.
    """

    u: np.ndarray
    predicted: dict[str, float]
    realised: dict[str, float]
    bias: dict[str, float]


@cache
def t6_design(inputs: tuple[str, ...] = INPUTS, names: tuple[str, ...] = FREE) -> InputDesign:
    """The design of ``inputs`` for ``names``, imported t6texan2 at cruise (module constants)."""
    return design_inputs(
        imported_model(TRIM), names, inputs, duration=DURATION_S, sample_rate=SAMPLE_RATE_HZ,
        amplitude=AMPLITUDE, band=BAND, limits=LIMITS, noise_std=NOISE,
    )  # fmt: skip


def fly(
    u: np.ndarray, leveller: tuple[float, float] | None, lead_in: int
) -> tuple[np.ndarray, np.ndarray]:
    """Fly one period ``u`` (``(2, N)`` rad) ``lead_in + 1`` times in JSBSim; the last
    period's recorded surfaces ``(2, N)`` (rad) and outputs ``(5, N)`` (:data:`OUTPUTS`
    units; deviations from the trim, the unforced flight subtracted)."""
    n = u.shape[1]
    tiled = {s: np.tile(u[i], lead_in + 1) for i, s in enumerate(INPUTS) if np.any(u[i])}
    flight = fly_design(
        TRIMS[TRIM][0], tiled, sample_rate_hz=SAMPLE_RATE_HZ, leveller_gains=leveller,
        **_conditions(TRIM),
    )  # fmt: skip
    record = slice(lead_in * n, (lead_in + 1) * n)
    surfaces = np.vstack([getattr(flight, s)[record] for s in INPUTS])
    outputs = np.vstack([getattr(flight, o)[record] for o in OUTPUTS])
    return surfaces, outputs


def clean_bias(
    surfaces: np.ndarray, outputs: np.ndarray, names: tuple[str, ...]
) -> dict[str, float]:
    """The fit of a noise-free record (``surfaces`` rad, ``outputs`` as :func:`fly`) minus the
    imported model's values (parameter units)."""
    model = imported_model(TRIM)
    theta = np.array([model.parameter_values()[p] for p in names])
    channels = [c for c in OUTPUTS if c in NOISE]
    sigma = np.array([NOISE[c] for c in channels])
    rows = [OUTPUTS.index(c) for c in channels]
    clean = fit_record(model, names, surfaces, outputs[rows], SAMPLE_RATE_HZ, channels, sigma)
    return dict(zip(names, (clean - theta).tolist(), strict=True))


@cache
def flown(
    excitation: str, leveller: tuple[float, float] | None = None, names: tuple[str, ...] = FREE
) -> Flown:
    """Fly ``excitation`` (``"design"`` or ``"chirp"`` of :func:`t6_design`: both surfaces
    open loop, the rudder's alone with ``leveller``), predict the bounds of ``names`` from the
    surfaces that moved, realise them by fits."""
    model = imported_model(TRIM)
    design = t6_design(("delta_r",), RUDDER_FREE) if leveller else t6_design()
    lead_in = design.lead_in.periods
    surfaces, outputs = fly(getattr(design, excitation).inputs, leveller, lead_in)
    theta = np.array([model.parameter_values()[p] for p in names])
    channels = [c for c in OUTPUTS if c in NOISE]
    M = information(model, names, theta, surfaces, SAMPLE_RATE_HZ, NOISE, channels)
    predicted = predicted_std(names, M)
    realised = scatter(model, names, surfaces, outputs, SAMPLE_RATE_HZ, NOISE, RUNS, SEED)
    bias = clean_bias(surfaces, outputs, names)
    return Flown(surfaces, predicted, realised, bias)  # type: ignore[arg-type]


def design_rows() -> list[Row]:
    """The t6texan2 imported from its JSBSim data (whole-airframe form, cruise: 300 ft/s,
    5000 ft), 6 targeted derivatives (Cl_p, Cn_r, Cn_beta, Cl_beta, Cn_dr, Cl_da; the rest
    held), both surfaces at 0.005 rad peak (no response limit binds, so the designed
    multisines and the linear chirp fly the same peak), 30 s at 25 Hz, band 0.5-12 rad/s,
    noise 0.0017 rad (rad/s) on beta, p, r, phi. Each manoeuvre is flown periodically from the
    trim in JSBSim's 6-DOF model (1000 Hz; the surfaces carried by their band-limited
    interpolant, the FCS inverted at the trim, the unforced flight subtracted): 3 lead-in
    periods (3 time constants of the 25 s spiral mode), then the record. Realised: the std of
    200 frequency-domain maximum-likelihood fits to that record with new noise (seed 22), the
    inputs the recorded surfaces. Open loop, the prediction is the design's own Cramer-Rao
    bound. With a wings-leveller (0.5 rad/rad, 0.2 rad/(rad/s) on the aileron) the rudder
    alone is designed, for the 5 derivatives it determines (Cl_da held), and the prediction
    is the same bound computed from the surfaces that moved (the rudder flown, the leveller's
    aileron): the sensor noise is added after the flight, so it does not pass through the
    loop and the recorded aileron is a known, noise-free input. Goals: realised / predicted
    within 1/1.5..1.5 for every derivative, and the design's realised std below the chirp's
    for every derivative. Context: the clean record's fit minus the imported value, in
    predicted std (the lateral model's error against the 6-DOF flight: relative to the value
    it halves with the amplitude, so it is the flight's nonlinearity; the imported model fits
    JSBSim's own linearisation's periodic response to 0.0 std), the same after one lead-in
    period (the spiral's transient left in the record), and the leveller flights fitted for
    Cl_da too."""
    rows = []
    cases = (("open loop", None, FREE), ("leveller", LEVELLER, RUDDER_FREE))
    for case, leveller, names in cases:
        design = t6_design(("delta_r",), RUDDER_FREE) if leveller else t6_design()
        flights = {e: flown(e, leveller, names) for e in ("design", "chirp")}
        for label, f in flights.items():
            own = getattr(design, label).std if leveller is None else f.predicted
            ratios = [f.realised[p] / own[p] for p in names]  # type: ignore[operator]
            within = all(1 / RATIO_GOAL <= r <= RATIO_GOAL for r in ratios)
            rows.append(Row(f"{case}, {label}: realised / predicted std, smallest",
                            min(ratios), "x"))  # fmt: skip
            rows.append(Row(f"{case}, {label}: realised / predicted std, largest", max(ratios),
                            "x", f"within 1/{RATIO_GOAL}..{RATIO_GOAL}", within))  # fmt: skip
            z = max(abs(f.bias[p]) / f.predicted[p] for p in names)
            rows.append(Row(f"{case}, {label}: clean fit - imported, largest", z, "std"))
            if leveller is None:  # what one lead-in period leaves of the spiral's transient
                short = clean_bias(*fly(getattr(design, label).inputs, None, 1), names)
                z = max(abs(short[p]) / f.predicted[p] for p in names)
                rows.append(Row(f"{case}, {label}: the same, one lead-in period", z, "std"))
        gains = [flights["chirp"].realised[p] / flights["design"].realised[p] for p in names]
        rows.append(Row(f"{case}: chirp / design realised std, smallest", min(gains), "x",
                        "> 1", min(gains) > 1))  # fmt: skip
        rows.append(Row(f"{case}: chirp / design realised std, largest", max(gains), "x"))
    for label in ("design", "chirp"):  # Cl_da free too: confounded through the leveller
        f = flown(label, LEVELLER, FREE)
        ratios = [f.realised[p] / f.predicted[p] for p in FREE]
        rows.append(Row(f"leveller, {label}, Cl_da free too: realised / predicted, largest",
                        max(ratios), "x"))  # fmt: skip
    return rows
