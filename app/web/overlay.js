// The measurement-versus-model figure of a study: measured points, the model's curves (the
// latest iteration's and the one before it), and the residuals of POST /v1/compare, with the
// failing bands shaded.

import { COLORS, drawOverlay } from "./plots.js";

const ROWS = [
  { key: "magnitude_db", title: "Magnitude, dB" },
  { key: "phase_deg", title: "Phase, deg" },
  { key: "residual_db", title: "Residual, dB" },
  { key: "residual_deg", title: "Residual, deg" },
];

// Linear interpolation in log(omega) of ys on the increasing grid xs.
function interpolate(xs, ys, x) {
  let i = xs.findIndex((value) => value >= x);
  if (i <= 0) return ys[Math.max(i, 0)];
  const t = (Math.log(x) - Math.log(xs[i - 1])) / (Math.log(xs[i]) - Math.log(xs[i - 1]));
  return ys[i - 1] + t * (ys[i] - ys[i - 1]);
}

// A measured phase may be on any 360-degree branch: draw each point on the model's branch.
function alignedPhase(omega, phases, curveOmega, curvePhase) {
  return phases.map((phase, i) => {
    const model = interpolate(curveOmega, curvePhase, omega[i]);
    return phase + 360 * Math.round((model - phase) / 360);
  });
}

function measuredSeries(measurement, curve) {
  const channels = {};
  Object.entries(measurement.channels).forEach(([name, channel]) => {
    const modelPhase = curve.channels[name].phase_deg;
    channels[name] = {
      magnitude_db: channel.magnitude_db,
      phase_deg: alignedPhase(measurement.omega_rad_s, channel.phase_deg, curve.omega, modelPhase),
    };
  });
  const style = { name: "measurement", color: COLORS.measurement, markers: true };
  return { omega: measurement.omega_rad_s, channels, style };
}

function residualSeries(comparison) {
  const channels = {};
  let omega = [];
  Object.entries(comparison.channels).forEach(([name, channel]) => {
    omega = channel.residuals.omega_rad_s;
    channels[name] = {
      residual_db: channel.residuals.magnitude_db,
      residual_deg: channel.residuals.phase_deg,
    };
  });
  const style = { name: "residual (model − measurement)", color: COLORS.model, markers: true };
  return { omega, channels, style };
}

// Two-sigma noise of the measurement, around zero on the residual rows.
function noiseSeries(comparison, sign) {
  const channels = {};
  let omega = [];
  Object.entries(comparison.channels).forEach(([name, channel]) => {
    const r = channel.residuals;
    omega = r.omega_rad_s;
    channels[name] = {
      residual_db: r.sigma_magnitude_db.map((s) => 2 * sign * s),
      residual_deg: r.sigma_phase_deg.map((s) => 2 * sign * s),
    };
  });
  return { omega, channels, style: { name: "±2σ noise", color: "#999999", dash: "dot" } };
}

// curves: [{label, omega, channels, latest}] from POST /v1/frequency-response, latest last.
export function drawStudyOverlay(element, measurement, curves, comparison) {
  const latest = curves[curves.length - 1];
  const lines = curves.map((curve) => ({
    omega: curve.omega,
    channels: curve.channels,
    style: {
      name: curve.label,
      color: curve === latest ? COLORS.model : COLORS.steady,
      dash: curve === latest ? "solid" : "dash",
    },
  }));
  const series = [
    measuredSeries(measurement, latest),
    ...lines,
    residualSeries(comparison),
    noiseSeries(comparison, 1),
    noiseSeries(comparison, -1),
  ];
  const measured = new Set(Object.keys(measurement.channels));
  const bands = comparison.failing_bands.filter((band) => measured.has(band.channel));
  drawOverlay(element, ROWS, series, bands);
}
