"""Issue 22's acceptance on JSBSim data, the frequency-domain half: two chirps flown at once.

The record (:func:`tests.importers.jsbsim_flights.fly_sweeps`, ``rudder_down=True``): the
``t6texan2`` at its ``t6texan2-cruise`` trim (300 ft/s, 5000 ft), 150 s at 100 Hz, an aileron
sweep 0.1 -> 12 rad/s up and a rudder sweep 12 -> 0.1 rad/s down at the same time
(logarithmic, 5 % cosine tapers, the default knee at 1 rad/s, the default 0.1 deg / 0.2 deg),
with the wings-leveller ``delta_a += -0.5 phi - 0.2 p`` on the aileron. Seeded white noise of
1 % of each output's RMS (the synthetic twin of this record,
``tests/identification/test_two_inputs_at_once.py``, has "about a hundredth of each output's
standard deviation") and, as ``tests/importers/jsbsim_leveller_flights.py``, 0.2 % of the
rudder amplitude on both measured surfaces.

It is estimated by :func:`app.identification.spectra.estimate_frequency_response` at its
defaults (the user's) and compared, as ``test_jsbsim_estimate.py`` compares, with JSBSim's
linearisation of the same trim on every pair's points of coherence >= 0.9.

Measured (``PYTHONPATH=. .venv/bin/python -m pytest -m slow
tests/importers/test_jsbsim_two_chirps.py``; per pair: points compared of 36, RMS dB, RMS deg,
standardized RMS):

====================  ====  =====  =====  ====
pair                  n     dB     deg    z
====================  ====  =====  =====  ====
beta                   3    0.258  2.02   0.47
ay                     5    0.435  1.59   0.70
p                     33    0.036  0.54   0.67
r                     26    0.069  0.70   0.49
phi                   31    0.057  1.05   1.18
beta/delta_r          31    0.141  1.45   0.83
p/delta_r             31    0.145  0.54   0.45
r/delta_r             33    0.052  0.67   0.85
phi/delta_r           10    0.117  0.38   0.17
ay/delta_r            31    0.130  1.24   0.68
====================  ====  =====  =====  ====

The points up to 1.94 rad/s are left out as inseparable (0.39-1.94 rad/s: the sweeps cross at
``sqrt(0.1 * 12) = 1.1`` rad/s, and the longest Hann window, 32.4 s, resolves no finer than its
main lobe there). The aileron's ``beta`` and ``ay``, 10 dB under the rudder's, keep few points:
at 5 % noise (the leveller report's) they keep none at coherence >= 0.9. The record's whole
transform is not among the windows: the aileron sweep ends at 12 rad/s (tapered) and ``p``
still follows it over the record's last 2 % (16 % of its RMS about a line, against the 10 % of
``end_matching.REST_LEVEL``), so the state has not settled. The same surfaces flown from trim to
trim are tested below through python-control.
"""

import pytest

pytest.importorskip("jsbsim")

import control  # noqa: E402
import numpy as np  # noqa: E402

from app.identification.end_matching import settled  # noqa: E402
from app.identification.errors import MeasurementError  # noqa: E402
from app.identification.measurement import TimeRecord  # noqa: E402
from app.identification.spectra import estimate_frequency_response  # noqa: E402
from tests.importers.jsbsim_diagnosis import TRIMS, _conditions  # noqa: E402
from tests.importers.jsbsim_flights import INPUTS, OUTPUTS, fly_sweeps  # noqa: E402
from tests.importers.jsbsim_reference import frequency_response  # noqa: E402

pytestmark = pytest.mark.slow

TRIM = "t6texan2-cruise"
BAND = (0.1, 12.0)  # rad/s, the sweeps' (the aileron's up, the rudder's down)
DURATION_S = 150.0
LEVELLER = (0.5, 0.2)  # k_phi rad/rad, k_p rad/(rad/s): the leveller report's
NOISE_FRACTION = 0.01  # of each output's RMS (see the module docstring)
SURFACE_NOISE_FRACTION = 0.002  # of the rudder amplitude, rad: the leveller report's
SEED = 1
MIN_COHERENCE = 0.9
"""The points compared (the issue's acceptance)."""
DB_LIMIT, DEG_LIMIT = 0.6, 4.0
"""Largest RMS magnitude (dB) and phase (deg) error of a pair over its compared points (the
issue's acceptance)."""
COVERAGE = 1.5
"""Largest standardized RMS of a pair's errors over their stated standard deviations (the
issue's acceptance)."""
MIN_COMPARED = 3
"""Fewest compared points a pair must keep: an RMS over fewer says nothing (as the estimator's
own rule for a usable pair)."""
QUIET_S = 5.0
"""Trim before and after the sweeps of the padded record (as the synthetic twin's)."""
CORRELATED = 0.5
"""``delta_r = 0.5 delta_a``: the rudder following the aileron (the synthetic twin's case)."""


def _flight(**options):
    """The record of the module docstring (``options`` change the design), clean and noisy."""
    kwargs = dict(
        inputs=INPUTS,
        band_rad_s=BAND,
        duration_s=DURATION_S,
        leveller_gains=LEVELLER,
        **_conditions(TRIM),
        **options,
    )
    clean = fly_sweeps(TRIMS[TRIM][0], **kwargs)
    rms = {o: NOISE_FRACTION * float(np.sqrt(np.mean(getattr(clean, o) ** 2))) for o in OUTPUTS}
    surface = SURFACE_NOISE_FRACTION * float(np.max(np.abs(clean.design["delta_r"])))
    rms |= {"delta_a": surface, "delta_r": surface}
    return clean, fly_sweeps(TRIMS[TRIM][0], noise_rms=rms, seed=SEED, **kwargs)


def _record(flight) -> TimeRecord:
    outputs = {o: np.array(getattr(flight, o)) for o in OUTPUTS}
    return TimeRecord(
        np.array(flight.t), np.array(flight.delta_a), outputs, delta_r=np.array(flight.delta_r)
    )


@pytest.fixture(scope="module")
def two_chirps():
    return _flight(rudder_down=True)


def _compared(measurement, H: np.ndarray) -> dict[str, tuple[int, float, float, float]]:
    """Per pair: (points compared, RMS dB, RMS deg, standardized RMS) against ``H`` (``(5, 2,
    n)`` on the measurement's grid) on the points of coherence >= 0.9."""
    out = {}
    for name, channel in measurement.channels.items():
        output, _, input_name = name.partition("/")
        truth = H[OUTPUTS.index(output), INPUTS.index(input_name or "delta_a")]
        high = channel.coherence >= MIN_COHERENCE
        ratio = channel.response[high] / truth[high]
        db, deg = 20 * np.log10(np.abs(ratio)), np.degrees(np.angle(ratio))
        z = np.concatenate([db / channel.std_magnitude_db[high], deg / channel.std_phase_deg[high]])
        rms = [float(np.sqrt(np.mean(x**2))) if x.size else float("nan") for x in (db, deg, z)]
        out[name] = (int(high.sum()), *rms)
    return out


@pytest.fixture(scope="module")
def differences(two_chirps):
    """The estimate of the record against JSBSim's linearisation (:func:`_compared`)."""
    _, noisy = two_chirps
    measurement = estimate_frequency_response([_record(noisy)])
    ref = noisy.reference
    return _compared(measurement, frequency_response(ref.A, ref.B, ref.C, ref.D, measurement.omega))


def test_the_flown_aileron_is_the_design_plus_the_leveller(two_chirps):
    """Without the unforced flight subtracted, the measured aileron is ``design - 0.5 phi -
    0.2 p`` of the state one 1 ms integration step earlier (the leveller acts on the step's
    start). Corrected for that step to first order, what remains is the curvature over it,
    ``(w dt)^2 / 2 = 7e-5`` at 12 rad/s: a bound of 1e-3 of the aileron's peak fails when
    either the design or the leveller is left out (each is tenths of it)."""
    clean, _ = two_chirps
    raw = fly_sweeps(
        TRIMS[TRIM][0],
        inputs=INPUTS,
        band_rad_s=BAND,
        duration_s=DURATION_S,
        leveller_gains=LEVELLER,
        rudder_down=True,
        subtract_unforced=False,
        **_conditions(TRIM),
    )
    dt = 1.0 / raw.integration_rate_hz
    phi = raw.phi - dt * np.gradient(raw.phi, raw.t)
    p = raw.p - dt * np.gradient(raw.p, raw.t)
    flown = raw.design["delta_a"] - LEVELLER[0] * phi - LEVELLER[1] * p
    peak = np.max(np.abs(raw.delta_a))
    assert np.max(np.abs(raw.delta_a - flown)) < 1e-3 * peak
    leveller = np.max(np.abs(raw.delta_a - raw.design["delta_a"]))
    assert leveller > 0.1 * peak and np.max(np.abs(raw.design["delta_a"])) > 0.1 * peak
    np.testing.assert_array_equal(clean.design["delta_r"], raw.design["delta_r"])


def test_the_rudder_sweeps_down_while_the_aileron_sweeps_up(two_chirps):
    """The designs' zero crossings per half of the record: a logarithmic sweep's phase over
    ``[t0, t1]`` is ``w0 T / L (e^(L t1 / T) - e^(L t0 / T))``, ``L = ln(w1 / w0)``: 31 rad in
    the first half going up (10 crossings), 341 rad in the second (108); the rudder going down
    has them the other way round. The count is that phase over pi to within 2 (an end's
    crossing counted or not)."""
    clean, _ = two_chirps
    t, half = clean.t, DURATION_S / 2.0
    L = np.log(BAND[1] / BAND[0])
    phase = BAND[0] * DURATION_S / L * np.array([np.exp(L / 2) - 1, np.exp(L) - np.exp(L / 2)])

    def crossings(signal):
        sign = np.signbit(signal[1:-1])  # the ends are at the trim, 0
        at = t[1:-2][np.diff(sign) != 0]
        return np.array([np.sum(at < half), np.sum(at >= half)])

    assert np.all(np.abs(crossings(clean.design["delta_a"]) - phase / np.pi) <= 2)
    assert np.all(np.abs(crossings(clean.design["delta_r"]) - phase[::-1] / np.pi) <= 2)


def test_every_pair_is_estimated_from_the_two_chirps_at_once(differences):
    assert len(differences) == 10, sorted(differences)
    for name, (compared, *_) in differences.items():
        assert compared >= MIN_COMPARED, (name, differences[name])


def test_every_pair_meets_the_accuracy_asked(differences):
    for name, (_, db, deg, _) in differences.items():
        assert db <= DB_LIMIT and deg <= DEG_LIMIT, (name, differences[name])


def test_the_stated_standard_deviations_cover_the_differences(differences):
    for name, (*_, standardized) in differences.items():
        assert standardized <= COVERAGE, (name, differences[name])


def test_the_same_surfaces_from_trim_to_trim_keep_no_point_by_the_crossing(two_chirps):
    """The flown surfaces with 5 s of trim before and after, the outputs the linearisation's
    through python-control (zero-order hold at 100 Hz), 1 % noise: the state settles at the
    ends, so the whole record is the composite's longest window, whose bins at low frequency
    lie between the lines of the half-record window that vetoes inseparable ones. Before
    that veto covered the bins between its lines, a point at 1.30 rad/s (the crossing at 1.1,
    the Dutch roll at 1.48) was kept at coherence >= 0.9: beta 61 deg RMS off (standardized
    RMS 15.9), r 21 deg, ay 50 deg. Now the stated errors cover every pair's against the
    exact response of the same discrete system (standardized RMS 0.15-0.92, at most 1.5), and
    every pair but one is within 0.6 dB and 4 deg RMS; the aileron's ``ay``, 5 points, is
    0.61 dB off at a stated 0.6-0.7 dB (its standardized RMS 0.92): the noise of a weak pair,
    which this test, of the crossing's points, does not bound."""
    clean, _ = two_chirps
    ref = clean.reference
    quiet = np.zeros(round(QUIET_S * clean.sample_rate_hz))
    u = np.vstack([np.concatenate([quiet, getattr(clean, i), quiet]) for i in INPUTS])
    t = np.arange(u.shape[1]) / clean.sample_rate_hz
    sampled = control.c2d(control.ss(ref.A, ref.B, ref.C, ref.D), t[1], "zoh")
    y = control.forced_response(sampled, T=t, U=u).outputs
    rng = np.random.default_rng(SEED)
    y = y + NOISE_FRACTION * np.std(y, axis=1, keepdims=True) * rng.standard_normal(y.shape)
    record = TimeRecord(t, u[0], dict(zip(OUTPUTS, y, strict=True)), delta_r=u[1])
    assert settled([record])

    measurement = estimate_frequency_response([record])

    exact = control.frequency_response(sampled, measurement.omega).complex
    differences = _compared(measurement, exact)
    assert len(differences) == 10, sorted(differences)
    for name, (compared, *_, standardized) in differences.items():
        assert compared >= MIN_COMPARED, (name, differences[name])
        assert standardized <= COVERAGE, (name, differences[name])


def test_a_rudder_that_follows_the_aileron_is_still_refused():
    """``delta_r = 0.5 delta_a`` of the same design (the leveller on the aileron: both surfaces
    are then linear in one design, coherent but for the noise): too correlated to separate."""
    _, noisy = _flight(rudder_per_aileron=CORRELATED)
    with pytest.raises(MeasurementError, match="too correlated") as raised:
        estimate_frequency_response([_record(noisy)])
    assert raised.value.field == "records"
