"""The fitted modes of a JSBSim aircraft with their standard deviations (issue 22, item 7).

The t6texan2 at 300 ft/s, 5000 ft flies a 120 s aileron sweep and a 120 s rudder sweep
(:mod:`tests.importers.jsbsim_flights`); white noise of 5 % of each output's RMS is added,
seeded. The two records are estimated together at the defaults, the imported model is fitted
with its default free set, and its modes come with the delta-method sigma of
:mod:`app.identification.mode_uncertainty`. The truth is the modes of JSBSim's linearisation
of the same trim, which the imported model reproduces to 2e-5 (checked below to 1e-4).

Two questions, kept apart because the answers differ:

1. **Do the stated sigma cover the random error?** Records whose outputs are the imported
   model's exact response (:func:`app.physics.simulation.simulate`, first-order hold: the
   surfaces JSBSim moved every 1 ms are recorded every 10 ms, and a zero-order hold of the
   samples would delay them by 5 ms, which the fit takes into the roll time constant, 2 % and
   5.4 sigma long) to the flights' measured surfaces, with the same noise: over :data:`SEEDS`
   seeds the standardised errors of the Dutch-roll frequency and damping and the roll and
   spiral time constants have an RMS within :data:`COVERAGE` and none beyond :data:`MAX_Z`
   (measured: |z| at most 1.6, RMS 0.3-0.8).
2. **How far is the 6-DOF flight from its linearisation?** On the flights themselves the
   Dutch-roll frequency comes out 0.09-0.13 % low (1.4788-1.4791 against 1.48077 rad/s),
   4.2-5.3 of the stated sigma: the sweep bleeds airspeed through the aircraft's drag due to
   sideslip (``0.23 |beta|``) as it crosses the Dutch roll, whose frequency is proportional to
   the airspeed (:mod:`tests.importers.test_jsbsim_leveller`). On a copy without that drag the
   stated sigma cover the flights' error too (measured over the 8 seeds: standardised RMS
   0.48-0.89, |z| at most 1.64). A fit's sigma, from the noise, cannot cover the stock
   flights' model error; the test bounds it by the estimate's accuracy goal (0.15 dB,
   1 deg RMS, issue 10) carried to the modes: near the Dutch roll the phase of a second-order
   response turns by ``1 / (zeta omega_n)`` rad per rad/s, so 1 deg of phase is
   ``zeta omega_n pi / 180`` of frequency (0.0030 rad/s here, 0.20 %); the resonant peak is
   ``1 / (2 zeta)``, so 0.15 dB of magnitude is 1.7 % of the damping ratio.
"""

import math

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from app.identification.fit import default_free, fit  # noqa: E402
from app.identification.measurement import TimeRecord  # noqa: E402
from app.identification.mode_uncertainty import fitted_modes  # noqa: E402
from app.identification.spectra import estimate_frequency_response  # noqa: E402
from app.physics.channels import OUTPUTS as MODEL_OUTPUTS  # noqa: E402
from app.physics.modes import modes  # noqa: E402
from app.physics.simulation import simulate  # noqa: E402
from tests.importers.jsbsim_diagnosis import TRIMS, _conditions, imported_model  # noqa: E402
from tests.importers.jsbsim_flights import OUTPUTS, fly_sweeps  # noqa: E402
from tests.importers.jsbsim_leveller_flights import without_sideslip_drag  # noqa: E402

pytestmark = pytest.mark.slow

TRIM = "t6texan2-cruise"
NOISE_FRACTION = 0.05  # of each output's RMS
SEEDS = range(1, 9)
COVERAGE = 1.5  # the bound on a standardised RMS
MAX_Z = 3.0  # P(|z| > 3) = 0.27 % per quantity: 4 x 8 draws pass it with 99 %
GOAL_DB, GOAL_DEG = 0.15, 1.0  # the estimate's accuracy goal, RMS (issue 10)
QUANTITIES = (  # mode, quantity, its standard deviation
    ("dutch_roll", "natural_frequency_rad_s", "natural_frequency_std_rad_s"),
    ("dutch_roll", "damping_ratio", "damping_ratio_std"),
    ("roll", "time_constant_s", "time_constant_std_s"),
    ("spiral", "time_constant_s", "time_constant_std_s"),
)


def _flights(aircraft: str | None = None):
    """The aileron and the rudder sweep of ``aircraft`` (the stock aircraft, or a copy's path)."""
    aircraft = aircraft or TRIMS[TRIM][0]
    return [
        fly_sweeps(aircraft, inputs=i, **_conditions(TRIM)) for i in (("delta_a",), ("delta_r",))
    ]


def _truth() -> dict[tuple[str, str], float]:
    """The modes of JSBSim's linearisation, from its lateral block's eigenvalues."""
    lam = np.linalg.eigvals(_flights()[0].reference.A)
    dutch = lam[np.argmax(lam.imag)]
    real = sorted(lam[np.abs(lam.imag) < 1e-9].real)
    return {
        ("dutch_roll", "natural_frequency_rad_s"): float(abs(dutch)),
        ("dutch_roll", "damping_ratio"): float(-dutch.real / abs(dutch)),
        ("roll", "time_constant_s"): float(-1.0 / real[0]),
        ("spiral", "time_constant_s"): float(-1.0 / real[-1]),
    }


def _fitted(seed: int, linear: bool, aircraft: str | None = None):
    """The fitted modes of the noisy records of the flights (``linear``: outputs simulated)."""
    model = imported_model(TRIM)
    rng = np.random.default_rng(seed)
    records = []
    for flight in _flights(aircraft):
        if linear:
            u = np.vstack([flight.delta_a, flight.delta_r])
            simulated = simulate(model, float(flight.t[1] - flight.t[0]), u, hold="foh")
            clean = {o: simulated.outputs[MODEL_OUTPUTS.index(o)] for o in OUTPUTS}
        else:
            clean = {o: np.asarray(getattr(flight, o)) for o in OUTPUTS}
        noisy = {
            o: y + NOISE_FRACTION * np.sqrt(np.mean(y**2)) * rng.standard_normal(y.size)
            for o, y in clean.items()
        }
        records.append(TimeRecord(flight.t, flight.delta_a, noisy, delta_r=flight.delta_r))
    measurement = estimate_frequency_response(records)
    result = fit(model, measurement, default_free(model, measurement.channels))
    return {u.mode.name: u for u in fitted_modes(result)}


def _z(found, truth) -> dict[tuple[str, str], float]:
    return {
        (mode, q): (getattr(found[mode].mode, q) - truth[(mode, q)]) / getattr(found[mode], s)
        for mode, q, s in QUANTITIES
    }


def test_the_imported_model_has_the_linearisations_modes():
    truth = _truth()
    for mode in modes(imported_model(TRIM)):
        for name, q, _ in QUANTITIES:
            if name == mode.name:
                assert getattr(mode, q) == pytest.approx(truth[(name, q)], rel=1e-4)


def test_the_stated_mode_sigma_cover_the_random_error_of_the_flights_inputs():
    truth = _truth()
    z = np.array([list(_z(_fitted(seed, linear=True), truth).values()) for seed in SEEDS])
    assert np.all(np.isfinite(z))
    rms = np.sqrt(np.mean(z**2, axis=0))
    assert np.all(rms <= COVERAGE), dict(zip(QUANTITIES, rms, strict=True))
    assert np.max(np.abs(z)) <= MAX_Z


def test_without_the_sideslip_drag_the_stated_mode_sigma_cover_the_flights_error():
    """The stock flights' Dutch roll is 4-5 sigma slow because the sweep bleeds airspeed
    through the drag due to sideslip (module docstring); a copy without it is covered."""
    truth = _truth()
    copy = without_sideslip_drag()
    z = np.array([list(_z(_fitted(s, linear=False, aircraft=copy), truth).values()) for s in SEEDS])
    rms = np.sqrt(np.mean(z**2, axis=0))
    assert np.all(rms <= COVERAGE), dict(zip(QUANTITIES, rms, strict=True))
    assert np.max(np.abs(z)) <= MAX_Z


def test_the_flights_modes_are_within_the_estimates_accuracy_goal_of_the_linearisation():
    truth = _truth()
    frequency = truth[("dutch_roll", "natural_frequency_rad_s")]
    damping = truth[("dutch_roll", "damping_ratio")]
    frequency_goal = damping * frequency * math.radians(GOAL_DEG)  # rad/s
    damping_goal = damping * (10 ** (GOAL_DB / 20.0) - 1.0)
    for seed in SEEDS[:3]:
        dutch = _fitted(seed, linear=False)["dutch_roll"].mode
        assert abs(dutch.natural_frequency_rad_s - frequency) <= frequency_goal
        assert abs(dutch.damping_ratio - damping) <= damping_goal
