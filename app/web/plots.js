// Figures drawn with plotly.js (served by the service from the plotly Python package): a grid
// with one column per channel and one row per quantity, and the error-history chart.

export const CHANNELS = ["beta", "p", "r", "phi"];

const CHANNEL_TITLES = {
  beta: "β / δa (rad/rad)",
  p: "p / δa ((rad/s)/rad)",
  r: "r / δa ((rad/s)/rad)",
  phi: "φ / δa (rad/rad)",
};

export const COLORS = {
  steady: "#1f77b4",
  unsteady: "#d62728",
  measurement: "#222222",
  model: "#2ca02c",
  band: "rgba(214, 39, 40, 0.12)",
};

const CONFIG = { responsive: true, displaylogo: false };

// Axis names of cell (row, column) of a grid with CHANNELS.length columns: "x", "x2", ...
function axisIndex(row, column) {
  return row * CHANNELS.length + column + 1;
}

function axisSuffix(row, column) {
  const index = axisIndex(row, column);
  return index === 1 ? "" : String(index);
}

// One row per quantity ({title, log}); x is omega (rad/s, log) in every cell.
function gridLayout(rows, height) {
  const layout = {
    height,
    grid: { rows: rows.length, columns: CHANNELS.length, pattern: "independent" },
    margin: { l: 60, r: 20, t: 40, b: 90 },
    legend: { orientation: "h", x: 0, y: 0, yref: "container", yanchor: "bottom" },
    annotations: [],
    hovermode: "closest",
  };
  rows.forEach((row, r) => {
    CHANNELS.forEach((channel, c) => {
      const suffix = axisSuffix(r, c);
      const last = r === rows.length - 1;
      const xaxis = { type: "log" };
      if (last) xaxis.title = { text: "ω, rad/s" };
      if (suffix) xaxis.matches = "x";
      layout[`xaxis${suffix}`] = xaxis;
      layout[`yaxis${suffix}`] = c === 0 ? { title: { text: row.title } } : {};
    });
  });
  CHANNELS.forEach((channel, c) => {
    layout.annotations.push({
      text: CHANNEL_TITLES[channel],
      showarrow: false,
      xref: `x${axisSuffix(0, c)} domain`,
      yref: `y${axisSuffix(0, c)} domain`,
      x: 0.5,
      y: 1.12,
    });
  });
  return layout;
}

// A trace of one series in cell (row, column); style: {name, color, dash, markers}.
function cellTrace(omega, values, row, column, style) {
  const suffix = axisSuffix(row, column);
  const trace = {
    x: omega,
    y: values,
    xaxis: `x${suffix}`,
    yaxis: `y${suffix}`,
    name: style.name,
    legendgroup: style.name,
    showlegend: row === 0 && column === 0,
  };
  if (style.markers) {
    return { ...trace, mode: "markers", marker: { color: style.color, size: 4 } };
  }
  return { ...trace, mode: "lines", line: { color: style.color, dash: style.dash ?? "solid" } };
}

// rows: [{key, title}], series: [{omega, channels: {beta: {<key>: [...]}}, style}].
function gridTraces(rows, series) {
  const traces = [];
  series.forEach(({ omega, channels, style }) => {
    rows.forEach((row, r) => {
      CHANNELS.forEach((channel, c) => {
        const values = channels[channel]?.[row.key];
        if (values) traces.push(cellTrace(omega, values, r, c, style));
      });
    });
  });
  return traces;
}

// Shaded frequency bands, [{channel, omega_low, omega_high}], over every row of the channel.
function bandShapes(bands, rowCount) {
  const shapes = [];
  bands.forEach((band) => {
    const c = CHANNELS.indexOf(band.channel);
    for (let r = 0; r < rowCount && c >= 0; r += 1) {
      const suffix = axisSuffix(r, c);
      shapes.push({
        type: "rect",
        xref: `x${suffix}`,
        yref: `y${suffix} domain`,
        x0: band.omega_low,
        x1: band.omega_high,
        y0: 0,
        y1: 1,
        fillcolor: COLORS.band,
        line: { width: 0 },
        layer: "below",
      });
    }
  });
  return shapes;
}

const BODE_ROWS = [
  { key: "magnitude_db", title: "Magnitude, dB" },
  { key: "phase_deg", title: "Phase, deg" },
];

// POST /v1/frequency-response answer -> magnitude and phase of every model, per channel.
export function drawBode(element, answer) {
  const palette = [COLORS.steady, COLORS.unsteady, COLORS.model];
  const series = Object.entries(answer.responses).map(([name, channels], i) => ({
    omega: answer.omega_rad_s,
    channels,
    style: { name, color: palette[i % palette.length], dash: i === 0 ? "solid" : "dash" },
  }));
  window.Plotly.react(element, gridTraces(BODE_ROWS, series), gridLayout(BODE_ROWS, 520), CONFIG);
}

// series as for gridTraces; bands as for bandShapes; rows include the residuals.
export function drawOverlay(element, rows, series, bands) {
  const layout = gridLayout(rows, 180 * rows.length + 90);
  layout.shapes = bandShapes(bands, rows.length);
  window.Plotly.react(element, gridTraces(rows, series), layout, CONFIG);
}

// points: [{iteration, cost, label}] -> J per iteration, markers on a line.
export function drawHistory(element, points) {
  const trace = {
    x: points.map((point) => point.iteration),
    y: points.map((point) => point.cost),
    text: points.map((point) => point.label),
    mode: "lines+markers+text",
    textposition: "top right",
    name: "J",
    line: { color: COLORS.model },
    marker: { size: 9 },
  };
  const layout = {
    height: 320,
    margin: { l: 70, r: 20, t: 20, b: 50 },
    xaxis: { title: { text: "Iteration" }, dtick: 1 },
    yaxis: { title: { text: "Cost J" }, type: "log" },
  };
  window.Plotly.react(element, [trace], layout, CONFIG);
}
