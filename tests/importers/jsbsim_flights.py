"""Open-loop chirp flights in JSBSim's full nonlinear 6-DOF model: independent test data.

:func:`fly_sweeps` trims an aircraft exactly as :func:`jsbsim_reference.jsbsim_lateral_reference`
does (the same ``_trim``: level, wings level, ``beta = p = r = 0``), so that JSBSim's own
linearisation of that trim is the reference of the flight, then flies open-loop surface sweeps
with the elevator and throttle held at their trim and records, at a fixed sample rate, the
lateral channels as deviations from the trim.

Recorded quantities (deviations from their value at the trim, ``t = 0``; the outputs by default
less those of the unforced flight: see ``subtract_unforced`` of :func:`fly_sweeps`)
---------------------------------------------------------------------------------------------
- ``delta_a``: ``fcs/left-aileron-pos-rad``, ``delta_r``: ``fcs/rudder-pos-rad`` (rad of
  surface, the MEASURED positions). These are exactly the quantities the reference's ``B``
  columns are per rad of: the reference divides JSBSim's ``DaCmd, DrCmd`` columns by the FCS
  gains d(surface rad)/d(command). Positive ``delta_a``: right wing down (``Cl_da > 0``);
  positive ``delta_r``: nose left (``Cn_dr < 0``).
- ``beta``: ``aero/beta-rad``; ``p, r``: ``velocities/p-rad_sec, r-rad_sec`` (rad/s, body
  axes); ``phi``: ``attitude/phi-rad``; ``ay``: ``forces/fby-total-lbs / inertia/mass-slugs``
  (ft/s^2: the total body-y force, aerodynamic + propulsive, over the mass, without gravity: the
  reference's ``ay`` row); ``psi``: ``attitude/psi-rad`` (heading, for the drift only).

The sweeps
----------
The sweep is designed in rad of surface and turned into the normalised command by the inverse
of the FCS map measured one-sided at the trim: the ``t6texan2``'s aileron ``aerosurface_scale``
has the range -20..15 (x 0.017 rad), 0.34 rad per unit command below its trim and 0.255 above it,
a kink at the trim that would otherwise put a mean and harmonics into the surface position. The
surface positions are recorded, not the design, so any FCS lag or clipping is in the data.

A logarithmic sweep (equal time per octave), ``sin(w0 T/L (exp(L t/T) - 1))`` with
``L = ln(w1/w0)``, is used rather than a linear one: over a 60-fold band a linear sweep would
spend 2 % of its time below 1.4 rad/s, where the Dutch-roll and spiral-roll dynamics are, and
its Welch estimate there would rest on a fraction of one segment. The sweep has cosine tapers at
both ends (``taper_fraction`` of the duration each, a Tukey window) so that it starts and ends
at the trim surface position without a step.

Two inputs at once: the aileron sweeps the band once, the rudder twice (at twice the rate, each
half of the duration, each half tapered): they are at one frequency at the same time only at the
tapered ends, and the input coherence (Hann, a quarter of a 120 s record, 50 % overlap) stays
below 0.45 over 0.3-10 rad/s. An up-sweep against a down-sweep would not do: they cross at the
geometric mean of the band (1.5 rad/s, the t6texan2's Dutch roll) where their coherence is 0.9.
``rudder_per_aileron=k`` instead flies ``delta_r = k delta_a`` (fully correlated: a case that
a dual-input estimator must flag). ``rudder_down=True`` flies that up-sweep against a
down-sweep all the same (issue 22: the aileron up the band, the rudder down the same band over
the same duration, each tapered and under the knee envelope): an estimator must leave out the
points near the crossing and separate the inputs elsewhere.

Designed histories
------------------
:func:`fly_design` flies a given surface history instead (e.g. the designed multisines of
``POST /v1/input-design``): rad of surface per input, sampled at the record rate, carried to
the integration grid by its band-limited periodic interpolant (or linearly: see
:class:`SurfaceHistory`), then the same trim, FCS inverse map, leveller, unforced flight and
noise. ``_fly`` takes the design's producer (:class:`Sweep` or :class:`SurfaceHistory`).

Integration
-----------
JSBSim's dt is ``1 / integration_rate_hz`` (default 1000 Hz) and every ``k``-th step is
recorded (``k = integration_rate_hz / sample_rate_hz``). The surface set for a step is held over
it (JSBSim's explicit integrators use the forces of the step's start), a zero-order hold that
lags the sampled input by dt/2: 0.23 deg at 8 rad/s at 1000 Hz, 1.9 deg at JSBSim's default
120 Hz. Every state is integrated by Adams-Bashforth 3, not JSBSim's default rectangular
Euler for the rotational rates and attitude (:data:`INTEGRATED`: the first-order scheme's
error was most of the linear part of the flights' model error). The fuel is frozen
(``propulsion/fuel_freeze``) so that the mass and CG of the reference hold: the ``t6texan2``
feeds from its left tank only, and its CG moving right rolls it ~5 deg in 120 s with no input
otherwise.

Wings-leveller
--------------
``leveller_gains=(k_phi, k_p)`` (rad of aileron per rad of ``phi``, per rad/s of ``p``) closes
a loop on the aileron: before each integration step its surface deviation from the trim is set
to ``delta_a = design - k_phi phi - k_p p`` (``phi, p`` deviations from the trim, JSBSim's state
at the step's start) through the same inverse FCS map: with ``inputs=("delta_r",)`` the design
is zero and the aileron is the leveller's alone; with both inputs the aileron sweep is added to
it. The measured aileron position is recorded as always; ``design`` holds the open-loop design.
The unforced flight is then flown with the same leveller, and with ``subtract_unforced`` its
aileron is subtracted too (superposition: the closed-loop response to the designs alone).
None (the default): open loop, as before.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np
from scipy import signal as scipy_signal

from tests.importers.jsbsim_reference import (
    COMMANDS,
    LateralReference,
    _trim,
    jsbsim_lateral_reference,
    open_aircraft,
)

INPUTS = ("delta_a", "delta_r")
OUTPUTS = ("beta", "p", "r", "phi", "ay")
CHANNELS = INPUTS + OUTPUTS + ("psi",)
PROPERTIES = {
    "delta_a": "fcs/left-aileron-pos-rad",
    "delta_r": "fcs/rudder-pos-rad",
    "beta": "aero/beta-rad",
    "p": "velocities/p-rad_sec",
    "r": "velocities/r-rad_sec",
    "phi": "attitude/phi-rad",
    "psi": "attitude/psi-rad",
}
FORCE_Y, MASS = "forces/fby-total-lbs", "inertia/mass-slugs"
ADAMS_BASHFORTH_3 = 4
INTEGRATED = ("rate/rotational", "rate/translational", "position/rotational",
              "position/translational")  # fmt: skip
"""JSBSim integrates every flight's four state groups by Adams-Bashforth 3 (its code 4), not
its default rectangular Euler for the rotational rates and attitude: a first-order scheme's
error grows with the step and, at the 1 kHz used here, shifted the Dutch roll enough that the
linearisation missed a 0.02 deg rudder sweep by 0.46 % (p; 1.63 % with a wings-leveller),
falling to 0.17 % (0.55 %) at 4 kHz. With Adams-Bashforth 2, 3 or 4 the miss is 0.14 %
(0.38 %) at 1 kHz and 4 kHz alike: what is left is not the integrator."""
GAIN_STEP = 1e-3  # normalised command: one-sided steps for the FCS map at the trim


@dataclass(frozen=True)
class Trim:
    """The trim flown from: conditions and the trim values the deviations are taken from."""

    aircraft: str
    airspeed_fps: float
    altitude_ft: float
    latitude_deg: float
    alpha0: float  # rad
    theta0: float  # rad
    values: Mapping[str, float]  # trim value of each of CHANNELS (rad, rad/s, ft/s^2)
    commands: Mapping[str, float]  # fcs/*-cmd-norm at the trim
    gains: Mapping[str, tuple[float, float]]  # surface rad per unit command (below, above trim)


@dataclass(frozen=True)
class Flight:
    """One flight, sampled at ``sample_rate_hz``: deviations from the trim (see module doc).

    ``t`` s; ``delta_a, delta_r`` rad of surface (measured); ``beta, phi, psi`` rad; ``p, r``
    rad/s; ``ay`` ft/s^2. ``design`` holds the designed surface sweeps (rad, the same grid).
    ``reference`` is JSBSim's lateral linearisation of the same trim.
    """

    t: np.ndarray
    delta_a: np.ndarray
    delta_r: np.ndarray
    beta: np.ndarray
    p: np.ndarray
    r: np.ndarray
    phi: np.ndarray
    ay: np.ndarray
    psi: np.ndarray
    design: Mapping[str, np.ndarray]
    trim: Trim
    reference: LateralReference
    inputs_flown: tuple[str, ...]
    sample_rate_hz: float
    integration_rate_hz: float
    noise_rms: Mapping[str, float] = field(default_factory=dict)
    unforced: Mapping[str, np.ndarray] = field(default_factory=dict)  # see fly_sweeps
    unforced_subtracted: bool = False

    @property
    def u(self) -> np.ndarray:
        """``(2, n)``: ``delta_a, delta_r`` (rad)."""
        return np.vstack([self.delta_a, self.delta_r])

    @property
    def y(self) -> np.ndarray:
        """``(5, n)``: ``beta, p, r, phi, ay`` in :data:`OUTPUTS` order."""
        return np.vstack([getattr(self, o) for o in OUTPUTS])


def log_sweep(t: np.ndarray, duration_s: float, band_rad_s: tuple[float, float]) -> np.ndarray:
    """``sin`` of a logarithmic sweep from ``band[0]`` at ``t = 0`` to ``band[1]`` at ``t = T``."""
    w0, w1 = band_rad_s
    L = np.log(w1 / w0)
    return np.sin(w0 * duration_s / L * np.expm1(L * t / duration_s))


def knee_envelope(
    t: np.ndarray, duration_s: float, band_rad_s: tuple[float, float], knee_rad_s: float | None
) -> np.ndarray:
    """``min(1, w(t) / knee)``, ``w(t)`` the sweep's frequency: the amplitude grows with the
    frequency below the knee, so that the bank angle (``phi = p / (j w)``) stays small there."""
    if knee_rad_s is None:
        return np.ones_like(t)
    w0, w1 = band_rad_s
    w = w0 * np.exp(np.log(w1 / w0) * t / duration_s)
    return np.minimum(1.0, w / knee_rad_s)


def taper(t: np.ndarray, duration_s: float, fraction: float) -> np.ndarray:
    """A Tukey window over ``[0, duration_s]``: cosine ramps over ``fraction`` at each end."""
    ramp = fraction * duration_s
    x = np.clip(np.minimum(t, duration_s - t) / ramp, 0.0, 1.0) if ramp > 0 else np.ones_like(t)
    return 0.5 * (1.0 - np.cos(np.pi * x))


SWEEP_BAND_RAD_S = (0.2, 12.0)
"""The sweeps' default band, rad/s."""
SWEEP_TAPER_FRACTION = 0.05
"""Default share of a sweep in each cosine taper."""
SWEEP_KNEE_RAD_S = 1.0
"""Default knee of the sweeps' amplitude schedule, rad/s."""


def sweep_design(
    inputs: tuple[str, ...],
    t: np.ndarray,
    *,
    duration_s: float,
    amplitude_rad: tuple[float, float],
    band_rad_s: tuple[float, float] = SWEEP_BAND_RAD_S,
    taper_fraction: float = SWEEP_TAPER_FRACTION,
    knee_rad_s: float | None = SWEEP_KNEE_RAD_S,
    rudder_per_aileron: float | None = None,
    rudder_down: bool = False,
) -> dict[str, np.ndarray]:
    """The designed surface deflections (rad) of ``delta_a, delta_r`` at times ``t`` (s).

    ``rudder_down`` (both inputs only): the rudder sweeps the band once, down from ``band[1]``
    to ``band[0]`` rad/s over ``duration_s``, while the aileron sweeps it up.
    """
    once = amplitude_rad[0] * log_sweep(t, duration_s, band_rad_s)
    once *= taper(t, duration_s, taper_fraction)
    once *= knee_envelope(t, duration_s, band_rad_s, knee_rad_s)
    zero = np.zeros_like(t)
    if inputs == ("delta_a",):
        return {"delta_a": once, "delta_r": zero}
    if inputs == ("delta_r",):
        return {"delta_a": zero, "delta_r": once * (amplitude_rad[1] / amplitude_rad[0])}
    if inputs != ("delta_a", "delta_r"):
        raise ValueError(f"inputs={inputs!r}: ('delta_a',), ('delta_r',) or both")
    if rudder_per_aileron is not None:
        return {"delta_a": once, "delta_r": rudder_per_aileron * once}
    if rudder_down:
        down = (band_rad_s[1], band_rad_s[0])
        rudder = amplitude_rad[1] * log_sweep(t, duration_s, down)
        rudder *= taper(t, duration_s, taper_fraction)
        rudder *= knee_envelope(t, duration_s, down, knee_rad_s)
        return {"delta_a": once, "delta_r": rudder}
    half = duration_s / 2.0
    th = np.mod(t, half)
    th[t >= duration_s] = half  # the last sample ends the second sweep
    twice = amplitude_rad[1] * log_sweep(th, half, band_rad_s) * taper(th, half, taper_fraction)
    twice *= knee_envelope(th, half, band_rad_s, knee_rad_s)
    return {"delta_a": once, "delta_r": twice}


def _fcs_map(
    aircraft: str, airspeed_fps: float, altitude_ft: float, latitude_deg: float
) -> dict[str, tuple[float, float]]:
    """Surface rad per unit command below and above the trim command, one-sided.

    In a second FDM trimmed alike: ``run_ic`` after ``do_trim`` restarts from the IC, which
    JSBSim's trim does not update (alpha back to 0), so the flight's FDM must not run it.
    """

    fdm = open_aircraft(aircraft)
    _trim(fdm, airspeed_fps, altitude_ft, latitude_deg)
    gains = {}
    for name, (command, position) in zip(INPUTS, COMMANDS, strict=True):
        c0 = fdm[command]
        fdm.run_ic()
        s0 = fdm[position]
        slopes = []
        for sign in (-1.0, 1.0):
            fdm[command] = c0 + sign * GAIN_STEP
            fdm.run_ic()
            slopes.append((fdm[position] - s0) / (sign * GAIN_STEP))
        fdm[command] = c0
        fdm.run_ic()
        gains[name] = (slopes[0], slopes[1])
    return gains


def _command(surface: float, c0: float, gains: tuple[float, float]) -> float:
    return c0 + surface / (gains[1] if surface >= 0.0 else gains[0])


@dataclass(frozen=True)
class Sweep:
    """The producer of :func:`fly_sweeps`' design: :func:`sweep_design` with these arguments
    (``band_rad_s, knee_rad_s`` rad/s, ``duration_s`` s, ``amplitude_rad`` rad)."""

    inputs: tuple[str, ...]
    duration_s: float
    band_rad_s: tuple[float, float]
    amplitude_rad: tuple[float, float]
    taper_fraction: float
    knee_rad_s: float | None
    rudder_per_aileron: float | None
    rudder_down: bool = False

    def __call__(self, t: np.ndarray) -> dict[str, np.ndarray]:
        return sweep_design(
            self.inputs,
            t,
            duration_s=self.duration_s,
            band_rad_s=self.band_rad_s,
            amplitude_rad=self.amplitude_rad,
            taper_fraction=self.taper_fraction,
            knee_rad_s=self.knee_rad_s,
            rudder_per_aileron=self.rudder_per_aileron,
            rudder_down=self.rudder_down,
        )


INTERPOLATIONS = ("periodic", "linear")


@dataclass(frozen=True)
class SurfaceHistory:
    """The producer of :func:`fly_design`'s design: a given surface history (rad of surface,
    ``delta_a, delta_r``, sample ``i`` at ``t = i / sample_rate_hz``, Hz), carried to JSBSim's
    integration grid by ``interpolation``:

    - ``"periodic"``: the band-limited (trigonometric) interpolant of the samples, one period
      being the whole history (``scipy.signal.resample``). It is the continuous input that
      :func:`app.identification.synthesize.periodic_response` and the input design's Fisher
      information assume (``Y_k = T(j omega_k) U_k`` on the record's DFT bins), exact for a
      multisine whose harmonics lie below Nyquist. A zero-order hold at the record rate would
      instead delay the input by half a sample (20 ms at 25 Hz: 9 deg of phase at 8 rad/s) and
      droop it by ``sinc(f / f_s)``, an input error the design does not model.
    - ``"linear"``: straight lines between the samples (for a history that is not one period
      of a periodic signal, where the periodic interpolant would ring at the wrap).

    The arrays are kept as tuples so that the flight can be cached by its design.
    """

    delta_a: tuple[float, ...]
    delta_r: tuple[float, ...]
    sample_rate_hz: float
    interpolation: str = "periodic"

    @classmethod
    def of(
        cls, surfaces: Mapping[str, np.ndarray], sample_rate_hz: float, interpolation: str
    ) -> SurfaceHistory:
        """From ``input -> samples`` (rad); a surface not given is held at its trim."""
        unknown = set(surfaces) - set(INPUTS)
        if unknown or not surfaces:
            raise ValueError(f"surfaces: give some of {INPUTS}, not {sorted(unknown)}")
        if interpolation not in INTERPOLATIONS:
            raise ValueError(f"interpolation={interpolation!r}: one of {INTERPOLATIONS}")
        n = {np.size(v) for v in surfaces.values()}
        if len(n) != 1 or min(n) < 2:
            raise ValueError("surfaces: equal lengths of at least 2 samples")
        zero = np.zeros(n.pop())
        a, r = (np.asarray(surfaces.get(i, zero), dtype=float) for i in INPUTS)
        return cls(tuple(a.tolist()), tuple(r.tolist()), float(sample_rate_hz), interpolation)

    @property
    def duration_s(self) -> float:
        """``N / sample_rate_hz``: the periodic history's period (s)."""
        return len(self.delta_a) / self.sample_rate_hz

    @property
    def inputs(self) -> tuple[str, ...]:
        """The surfaces that move."""
        return tuple(i for i in INPUTS if np.any(getattr(self, i)))

    def __call__(self, t: np.ndarray) -> dict[str, np.ndarray]:
        out = {}
        for name in INPUTS:
            u = np.asarray(getattr(self, name))
            grid = np.arange(u.size) / self.sample_rate_hz
            if self.interpolation == "linear":
                out[name] = np.interp(t, grid, u)
                continue
            k = round(1.0 / ((t[1] - t[0]) * self.sample_rate_hz))  # integration steps/sample
            if not np.allclose(t, np.arange(t.size) / (k * self.sample_rate_hz), atol=1e-9):
                raise ValueError("periodic interpolation: t must be k-fold the sample grid")
            fine = scipy_signal.resample(u, u.size * k)  # period N / f_s, k points per sample
            out[name] = fine[np.arange(t.size) % fine.size]
        return out


@lru_cache(maxsize=32)
def _fly(
    aircraft: str,
    airspeed_fps: float,
    altitude_ft: float,
    latitude_deg: float,
    producer: Sweep | SurfaceHistory,
    duration_s: float,
    sample_rate_hz: float,
    integration_rate_hz: float,
    leveller_gains: tuple[float, float] | None = None,
) -> Flight:
    """Trim, fly ``producer``'s design (surface rad at JSBSim's integration times), record."""

    k = round(integration_rate_hz / sample_rate_hz)
    if k < 1 or abs(k * sample_rate_hz - integration_rate_hz) > 1e-9 * integration_rate_hz:
        raise ValueError(
            f"integration_rate_hz={integration_rate_hz} must be a multiple of "
            f"sample_rate_hz={sample_rate_hz}"
        )
    dt = 1.0 / integration_rate_hz
    reference = jsbsim_lateral_reference(
        aircraft, airspeed_fps=airspeed_fps, altitude_ft=altitude_ft, latitude_deg=latitude_deg
    )
    fdm = open_aircraft(aircraft)
    _trim(fdm, airspeed_fps, altitude_ft, latitude_deg)  # at JSBSim's default dt, as the reference
    alpha0, theta0 = fdm["aero/alpha-rad"], fdm["attitude/theta-rad"]
    if abs(alpha0 - reference.alpha0) > 1e-9 or abs(theta0 - reference.theta0) > 1e-9:
        raise RuntimeError("the flight's trim is not the reference's")
    fdm["propulsion/fuel_freeze"] = 1  # mass and CG of the reference's trim
    fdm.set_dt(dt)
    for name in INTEGRATED:
        fdm[f"simulation/integrator/{name}"] = ADAMS_BASHFORTH_3
    gains = _fcs_map(aircraft, airspeed_fps, altitude_ft, latitude_deg)
    commands0 = {name: fdm[c] for name, (c, _) in zip(INPUTS, COMMANDS, strict=True)}
    props = [PROPERTIES[c] for c in CHANNELS if c != "ay"]

    def read() -> list[float]:
        row = [fdm[p] for p in props]
        row.insert(CHANNELS.index("ay"), fdm[FORCE_Y] / fdm[MASS])
        return row

    n_steps = round(duration_s * integration_rate_hz)
    t_fine = np.arange(n_steps + 1) * dt
    design = producer(t_fine)
    cmd_a = [_command(s, commands0["delta_a"], gains["delta_a"]) for s in design["delta_a"]]
    cmd_r = [_command(s, commands0["delta_r"], gains["delta_r"]) for s in design["delta_r"]]
    (ca, _), (cr, _) = COMMANDS
    rows = [read()]  # t = 0: the trim
    phi0, p0 = fdm[PROPERTIES["phi"]], fdm[PROPERTIES["p"]]
    for i in range(1, n_steps + 1):
        if leveller_gains is None:
            fdm[ca] = cmd_a[i]
        else:  # the wings-leveller, on the state at the step's start
            k_phi, k_p = leveller_gains
            surface = -k_phi * (fdm[PROPERTIES["phi"]] - phi0) - k_p * (fdm[PROPERTIES["p"]] - p0)
            fdm[ca] = _command(
                design["delta_a"][i] + surface, commands0["delta_a"], gains["delta_a"]
            )
        fdm[cr] = cmd_r[i]
        fdm.run()  # states at t_i, then the FCS and forces at t_i with the new command
        if i % k == 0:
            rows.append(read())
    if abs(fdm["simulation/sim-time-sec"] - n_steps * dt) > 0.5 * dt:
        raise RuntimeError(f"JSBSim's time {fdm['simulation/sim-time-sec']} != {n_steps * dt}")
    data = np.asarray(rows)
    j = CHANNELS.index("psi")
    data[:, j] = np.unwrap(data[:, j])  # psi is in [0, 2 pi)
    values = dict(zip(CHANNELS, data[0].tolist(), strict=True))
    data = data - data[0]
    arrays = {c: data[:, j] for j, c in enumerate(CHANNELS)}
    t = np.arange(len(rows)) / sample_rate_hz
    sampled = {name: design[name][::k].copy() for name in INPUTS}
    for a in (t, *arrays.values(), *sampled.values()):
        a.flags.writeable = False
    trim = Trim(
        aircraft,
        airspeed_fps,
        altitude_ft,
        latitude_deg,
        float(alpha0),
        float(theta0),
        values,
        commands0,
        gains,
    )
    return Flight(
        t=t,
        **arrays,
        design=sampled,
        trim=trim,
        reference=reference,
        inputs_flown=producer.inputs,
        sample_rate_hz=float(sample_rate_hz),
        integration_rate_hz=float(integration_rate_hz),
    )


DEFAULT_AMPLITUDE_RAD = (float(np.radians(0.1)), float(np.radians(0.2)))


def fly_sweeps(
    aircraft: str,
    *,
    airspeed_fps: float,
    altitude_ft: float,
    latitude_deg: float,
    inputs: tuple[str, ...] = ("delta_a",),
    band_rad_s: tuple[float, float] = SWEEP_BAND_RAD_S,
    duration_s: float = 120.0,
    sample_rate_hz: float = 100.0,
    integration_rate_hz: float = 1000.0,
    amplitude_rad: float | tuple[float, float] = DEFAULT_AMPLITUDE_RAD,
    taper_fraction: float = SWEEP_TAPER_FRACTION,
    knee_rad_s: float | None = SWEEP_KNEE_RAD_S,
    rudder_per_aileron: float | None = None,
    subtract_unforced: bool = True,
    noise_rms: Mapping[str, float] | None = None,
    seed: int = 0,
    leveller_gains: tuple[float, float] | None = None,
    rudder_down: bool = False,
) -> Flight:
    """Trim ``aircraft`` as the reference does, fly surface sweeps, record (see module doc).

    ``inputs``: ``("delta_a",)``, ``("delta_r",)`` (one sweep, the other surface at its trim) or
    ``("delta_a", "delta_r")`` (the aileron sweeps once, the rudder twice; with
    ``rudder_down=True`` the rudder sweeps the band once down while the aileron sweeps it up;
    or, with ``rudder_per_aileron=k``, ``delta_r = k delta_a``). ``amplitude_rad``: surface
    amplitude (rad) of ``delta_a, delta_r`` (one number: both). ``noise_rms``: seeded Gaussian
    noise of the given RMS added to channels by name (``delta_a, delta_r, beta, p, r, phi, ay``,
    units as recorded).
    ``knee_rad_s``: below it the sweep's amplitude is ``amplitude * w(t) / knee`` (None: flat).

    ``subtract_unforced``: the outputs are the deviations from the same trim flown for the same
    time with the surfaces held at their trim (``Flight.unforced``, deviations from the trim),
    which JSBSim's trim leaves not quite steady (its ``tLongitudinal`` leaves ``vdot`` of
    0.02-0.05 ft/s^2 and the Earth's rotation turns the trim slowly: ``phi`` 0.001 rad, ``psi``
    up to 0.014 rad over 120 s): that drift does not scale with the input, and is removed so.
    Clean flights are cached in-process; the noise is added to a copy.
    ``leveller_gains=(k_phi, k_p)``: the wings-leveller of the module doc (None: open loop),
    added to the aileron's design (zero unless ``delta_a`` is in ``inputs``).
    """
    leveller = None if leveller_gains is None else tuple(float(g) for g in leveller_gains)
    if np.ndim(amplitude_rad) == 0:
        amplitude_rad = (float(amplitude_rad), float(amplitude_rad))
    sweep = Sweep(
        tuple(inputs),
        float(duration_s),
        (float(band_rad_s[0]), float(band_rad_s[1])),
        (float(amplitude_rad[0]), float(amplitude_rad[1])),
        float(taper_fraction),
        None if knee_rad_s is None else float(knee_rad_s),
        None if rudder_per_aileron is None else float(rudder_per_aileron),
        bool(rudder_down),
    )
    flight = _fly(
        aircraft,
        float(airspeed_fps),
        float(altitude_ft),
        float(latitude_deg),
        sweep,
        float(duration_s),
        float(sample_rate_hz),
        float(integration_rate_hz),
        leveller,
    )
    return _finish(flight, float(duration_s), leveller, subtract_unforced, noise_rms, seed)


def fly_design(
    aircraft: str,
    surfaces: Mapping[str, np.ndarray],
    *,
    airspeed_fps: float,
    altitude_ft: float,
    latitude_deg: float,
    sample_rate_hz: float,
    interpolation: str = "periodic",
    integration_rate_hz: float = 1000.0,
    subtract_unforced: bool = True,
    noise_rms: Mapping[str, float] | None = None,
    seed: int = 0,
    leveller_gains: tuple[float, float] | None = None,
) -> Flight:
    """Trim ``aircraft`` as :func:`fly_sweeps` does and fly a given surface history.

    ``surfaces``: ``delta_a`` and/or ``delta_r`` (rad of surface from the trim, a surface not
    given held at its trim), sample ``i`` at ``t = i / sample_rate_hz`` (Hz), flown for
    ``N / sample_rate_hz`` s and recorded at ``sample_rate_hz`` (``N + 1`` samples, the last
    at ``t = N / sample_rate_hz``); ``interpolation`` carries it to the integration grid
    (:class:`SurfaceHistory`). Everything else as :func:`fly_sweeps`: the FCS inverse map, the
    leveller (added to the aileron's history), the unforced flight subtracted, the
    seeded noise, the in-process cache of clean flights.
    """
    leveller = None if leveller_gains is None else tuple(float(g) for g in leveller_gains)
    history = SurfaceHistory.of(surfaces, sample_rate_hz, interpolation)
    flight = _fly(
        aircraft,
        float(airspeed_fps),
        float(altitude_ft),
        float(latitude_deg),
        history,
        history.duration_s,
        float(sample_rate_hz),
        float(integration_rate_hz),
        leveller,
    )
    return _finish(flight, history.duration_s, leveller, subtract_unforced, noise_rms, seed)


def _finish(
    flight: Flight,
    duration_s: float,
    leveller: tuple[float, ...] | None,
    subtract_unforced: bool,
    noise_rms: Mapping[str, float] | None,
    seed: int,
) -> Flight:
    """The unforced flight (surfaces at trim, the same time, rates and leveller) attached and
    by ``subtract_unforced`` subtracted, then ``noise_rms`` of seeded noise added."""
    unforced = _fly(
        flight.trim.aircraft,
        flight.trim.airspeed_fps,
        flight.trim.altitude_ft,
        flight.trim.latitude_deg,
        Sweep(("delta_a",), duration_s, (0.2, 12.0), (0.0, 0.0), 0.05, None, None),
        duration_s,
        flight.sample_rate_hz,
        flight.integration_rate_hz,
        leveller,  # type: ignore[arg-type]
    )
    closed = ("delta_a",) if leveller else ()  # the leveller's aileron of the unforced flight
    drift = {c: getattr(unforced, c) for c in closed + OUTPUTS + ("psi",)}
    flight = replace(flight, unforced=drift)
    if subtract_unforced:
        minus = {c: getattr(flight, c) - drift[c] for c in drift}
        for a in minus.values():
            a.flags.writeable = False
        flight = replace(flight, **minus, unforced_subtracted=True)
    if not noise_rms:
        return flight
    unknown = set(noise_rms) - set(INPUTS + OUTPUTS)
    if unknown:
        raise ValueError(f"noise_rms: unknown channels {sorted(unknown)}")
    rng = np.random.default_rng(seed)
    noisy = {}
    for name in INPUTS + OUTPUTS:  # a fixed order: one seed, the same noise per channel
        clean = getattr(flight, name)
        e = rng.standard_normal(clean.shape)
        noisy[name] = clean + noise_rms.get(name, 0.0) * e
    return replace(flight, **noisy, noise_rms=dict(noise_rms))
