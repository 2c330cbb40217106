"""JSBSim chirp flights (``tests/importers/jsbsim_flights.py``) against JSBSim's linearisation.

The flight data is checked ITSELF, with an estimator independent of the service: Welch's H1 =
Pxy / Pxx (``scipy.signal.csd`` / ``welch``, Hann, ``nperseg`` = half the record, 50 % overlap)
of a single-input aileron sweep and a single-input rudder sweep (0.2-12 rad/s, 120 s, 100 Hz,
JSBSim at 1000 Hz), on the points of 0.5-8 rad/s with coherence >= 0.9, against
``frequency_response`` of the reference (JSBSim's ``FGLinearization`` of the same trim).

Two comparisons, because the Welch estimate of a sweep has a bias of its own:

1. flight vs reference: RMS over the points of the magnitude error < 0.5 dB and of the phase
   error < 3 deg. The reason for these figures: the same estimator applied to the reference's
   own, exact, noise-free response to the flight's recorded surface positions
   (``scipy.signal.lsim``) is off the reference by 0.08-0.31 dB RMS and 0.7-2.3 deg RMS (up to
   1 dB / 7 deg at single points by the Dutch roll, where the response varies faster than the
   window's resolution, 2 pi / 60 s = 0.1 rad/s, and the record's transients leak): that is the
   estimator's leakage/smoothing bias, which half-record segments keep below the limits and
   quarter-record ones do not (up to 3.1 deg RMS). Measured flight vs reference, RMS dB / deg:

   ============== ============ ============ ============ ============
   trim           p/delta_a    r/delta_r    beta/delta_r ay/delta_r
   ============== ============ ============ ============ ============
   t6texan2-cr    0.08 / 0.81  0.25 / 1.83  0.19 / 1.96  0.21 / 1.97
   t6texan2-slow  0.15 / 0.65  0.26 / 1.02  0.22 / 1.48  0.23 / 1.48
   T37-cruise     0.17 / 1.03  0.25 / 1.74  0.24 / 1.45  0.26 / 1.16
   T37-slow       0.30 / 1.89  0.15 / 2.26  0.12 / 1.91  0.21 / 2.25
   ============== ============ ============ ============ ============

   (the estimator alone, on the reference's response: 0.08-0.31 dB, 0.7-2.3 deg RMS.)

2. flight vs the reference's simulated response, both through the SAME estimator (its bias
   cancels): what is left is JSBSim's nonlinear model and its integration against the
   linearisation. RMS limits 0.15 dB and 0.75 deg, for: the nonlinearity measured below (the
   part of the response that does not scale with the input, <= 0.9 % RMS at the default
   amplitudes: 0.05 dB), the zero-order hold of the surface over each 1 ms step (half a step's
   delay: 0.23 deg at 8 rad/s) and the integrator's own phase error of the same order; measured
   0.01-0.09 dB and 0.11-0.57 deg RMS (the largest: T37 cruise, rudder).

Linearity: flights at the default amplitude A (0.1 deg aileron, 0.2 deg rudder) and A/2;
``rms(y_A - 2 y_A/2) / rms(y_A)`` is 0.03-0.35 % (aileron) and 0.10-0.88 % (rudder, T37 cruise the
largest), growing in proportion to A (a quadratic effect: 0.4-2.3 % at A = 0.25 / 0.5 deg).
Drift: the unforced flight (surfaces at trim, 120 s) moves 0.001 rad in bank and up to 0.014 rad
in heading (the trim is not quite steady; the fuel is frozen, or the t6texan2's one-sided fuel
feed rolls it 5 deg); a sweep at the default amplitudes banks 0.4-1.4 deg and sideslips
0.1-0.9 deg at most.
"""

import functools

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from scipy import signal  # noqa: E402

from app.importers.jsbsim import standard_gravity_latitude  # noqa: E402
from tests.importers.jsbsim_flights import (  # noqa: E402
    DEFAULT_AMPLITUDE_RAD,
    INPUTS,
    OUTPUTS,
    fly_sweeps,
)
from tests.importers.jsbsim_reference import frequency_response, open_aircraft  # noqa: E402

TRIMS = {  # as tests/importers/test_jsbsim.py: aircraft, true airspeed ft/s, altitude ft
    "t6texan2-cruise": ("t6texan2", 300.0, 5000.0),
    "t6texan2-slow": ("t6texan2", 200.0, 5000.0),
    "T37-cruise": ("T37", 400.0, 10000.0),
    "T37-slow": ("T37", 230.0, 5000.0),
}
PAIRS = (("p", "delta_a"), ("r", "delta_r"), ("beta", "delta_r"), ("ay", "delta_r"))
BAND = (0.5, 8.0)  # rad/s
MIN_COHERENCE = 0.9
DB_RMS, DEG_RMS = 0.5, 3.0  # flight vs reference (estimator bias: see the module docstring)
SAME_DB_RMS, SAME_DEG_RMS = 0.15, 0.75  # flight vs the reference's response, same estimator


@functools.cache
def _latitude_deg(altitude_ft: float) -> float:

    fdm = open_aircraft("T37")
    return standard_gravity_latitude(fdm, altitude_ft)


def _fly(name: str, inputs: tuple[str, ...], **options):
    aircraft, airspeed, altitude = TRIMS[name]
    return fly_sweeps(
        aircraft,
        airspeed_fps=airspeed,
        altitude_ft=altitude,
        latitude_deg=_latitude_deg(altitude),
        inputs=inputs,
        **options,
    )


def h1(x: np.ndarray, y: np.ndarray, fs: float, segments: int = 2):
    """Welch H1 = Pxy / Pxx and the coherence, Hann, segments of ``1 / segments`` of the
    record (half by default), 50 % overlap."""
    n = len(x) // segments
    f, Pxy = signal.csd(x, y, fs=fs, window="hann", nperseg=n)
    _, Pxx = signal.welch(x, fs=fs, window="hann", nperseg=n)
    _, C = signal.coherence(x, y, fs=fs, window="hann", nperseg=n)
    return 2 * np.pi * f, Pxy / Pxx, C


def _rms_errors(H: np.ndarray, H_ref: np.ndarray) -> tuple[float, float]:
    ratio = H / H_ref
    db = 20 * np.log10(np.abs(ratio))
    deg = np.degrees(np.angle(ratio))
    return float(np.sqrt(np.mean(db**2))), float(np.sqrt(np.mean(deg**2)))


def pair_errors(name: str, output: str, inp: str) -> dict[str, tuple[float, float] | int]:
    """RMS (dB, deg) of the flight's H1 against the reference, of the H1 of the reference's
    simulated response against the reference, and of the two H1s against each other."""
    flight = _fly(name, (inp,))
    ref = flight.reference
    j, k = OUTPUTS.index(output), INPUTS.index(inp)
    x = flight.u[k]
    fs = flight.sample_rate_hz
    w, H, C = h1(x, getattr(flight, output), fs)
    lti = signal.StateSpace(ref.A, ref.B, ref.C[j : j + 1], ref.D[j : j + 1])
    _, y_lin, _ = signal.lsim(lti, flight.u.T, flight.t)  # linear interpolation: the sweep
    _, H_lin, _ = h1(x, y_lin, fs)
    keep = (w >= BAND[0]) & (w <= BAND[1]) & (C >= MIN_COHERENCE)
    H_ref = frequency_response(ref.A, ref.B, ref.C, ref.D, w[keep])[j, k]
    return {
        "points": int(keep.sum()),
        "of": int(((w >= BAND[0]) & (w <= BAND[1])).sum()),
        "flight": _rms_errors(H[keep], H_ref),
        "estimator": _rms_errors(H_lin[keep], H_ref),
        "simulator": _rms_errors(H[keep], H_lin[keep]),
    }


@pytest.fixture(scope="module", params=list(TRIMS))
def trim(request):
    return request.param


@pytest.mark.parametrize(("output", "inp"), PAIRS, ids=[f"{o}/{i}" for o, i in PAIRS])
def test_flight_h1_matches_the_linearisation(trim, output, inp):
    e = pair_errors(trim, output, inp)
    assert e["points"] >= 0.75 * e["of"], e  # coherence >= 0.9 over most of the band
    db, deg = e["flight"]
    assert db < DB_RMS and deg < DEG_RMS, (trim, output, inp, e)


@pytest.mark.parametrize(("output", "inp"), PAIRS, ids=[f"{o}/{i}" for o, i in PAIRS])
def test_flight_h1_matches_the_linear_response_through_the_same_estimator(trim, output, inp):
    db, deg = pair_errors(trim, output, inp)["simulator"]
    assert db < SAME_DB_RMS and deg < SAME_DEG_RMS, (trim, output, inp, db, deg)


def _nonlinearity(name: str, inp: str) -> dict[str, float]:
    """``rms(y_A - 2 y_{A/2}) / rms(y_A)`` per output."""
    full = _fly(name, (inp,))
    half = _fly(name, (inp,), amplitude_rad=tuple(a / 2 for a in DEFAULT_AMPLITUDE_RAD))
    out = {}
    for o in OUTPUTS:
        y, y2 = getattr(full, o), getattr(half, o)
        out[o] = float(np.sqrt(np.mean((y - 2 * y2) ** 2)) / np.sqrt(np.mean(y**2)))
    return out


@pytest.mark.parametrize("inp", INPUTS)
def test_response_scales_with_the_amplitude(trim, inp):
    worst = max(_nonlinearity(trim, inp).values())
    assert worst < 0.01, (trim, inp, worst)  # 1 %: 0.09 dB at most


def test_the_aircraft_stays_near_the_trim(trim):
    for inp in INPUTS:
        flight = _fly(trim, (inp,))
        assert np.degrees(np.abs(flight.phi).max()) < 3.0, (inp, np.degrees(flight.phi).max())
        assert np.degrees(np.abs(flight.beta).max()) < 2.0
    drift = flight.unforced
    assert np.abs(drift["phi"]).max() < 0.005 and np.abs(drift["psi"]).max() < 0.03
    assert np.abs(drift["beta"]).max() < 0.001


def test_recorded_surfaces_are_the_design_and_the_other_surface_holds():
    flight = _fly("t6texan2-cruise", ("delta_a",))  # its aileron's FCS map has a kink at trim
    assert flight.trim.gains["delta_a"][0] == pytest.approx(20 * 0.017)
    assert flight.trim.gains["delta_a"][1] == pytest.approx(15 * 0.017)
    np.testing.assert_allclose(flight.delta_a, flight.design["delta_a"], atol=1e-12)
    assert np.all(flight.delta_r == 0.0)
    assert np.abs(flight.delta_a).max() == pytest.approx(DEFAULT_AMPLITUDE_RAD[0], rel=1e-3)
    assert flight.t[1] - flight.t[0] == pytest.approx(0.01) and flight.t[-1] == 120.0


def test_two_input_sweeps_are_not_correlated_and_the_coordinated_one_is():
    """The aileron sweeps once, the rudder twice: their coherence (quarter-record segments, 7
    averages: with 3, two unrelated signals already show ~1/3) is at most 0.44 (at 6.3 rad/s,
    which the aileron passes at 101 s and the rudder's second sweep at 110 s, in one segment),
    its median over 0.5-8 rad/s 0.007, on every trim (the design does not depend on it)."""
    both = _fly("T37-cruise", INPUTS)
    w, _, C = h1(both.delta_a, both.delta_r, both.sample_rate_hz, segments=4)
    band = (w >= BAND[0]) & (w <= BAND[1])
    assert C[band].max() < 0.5, C[band].max()
    assert np.median(C[band]) < 0.1
    coordinated = _fly("T37-cruise", INPUTS, rudder_per_aileron=0.5)
    np.testing.assert_allclose(coordinated.delta_r, 0.5 * coordinated.delta_a, atol=1e-12)


def test_noise_is_seeded_per_channel():
    clean = _fly("T37-cruise", ("delta_r",))
    a = _fly("T37-cruise", ("delta_r",), noise_rms={"r": 1e-3, "delta_r": 1e-4}, seed=3)
    b = _fly("T37-cruise", ("delta_r",), noise_rms={"r": 1e-3, "delta_r": 1e-4}, seed=3)
    np.testing.assert_array_equal(a.r, b.r)
    assert np.std(a.r - clean.r) == pytest.approx(1e-3, rel=0.05)
    assert np.std(a.delta_r - clean.delta_r) == pytest.approx(1e-4, rel=0.05)
    np.testing.assert_array_equal(a.p, clean.p)
