// Figures drawn with plotly.js (served by the service from the plotly Python package): a grid
// with one column per channel and one row per quantity, and the error-history chart.

import { get } from "./api.js";
import { formatCost } from "./format.js";

// Every channel a figure may show, in column order (the aileron's outputs, then the rudder's),
// named as the API names them ("beta" for the aileron's, "beta/delta_r"), with its title;
// loadChannels() fills them from GET /v1/channels before anything is drawn. Each figure shows
// the columns its data hold (COLUMNS).
let ORDER = [];
let CHANNEL_TITLES = {};
let COLUMNS = [];

const SYMBOLS = { beta: "β", phi: "φ", delta_a: "δa", delta_r: "δr" };

// A channel's unit in the page's units (the aircraft fields are imperial): GET /v1/channels
// gives both for ay, "ft/s^2 (m/s^2 in SI)".
export function imperialUnit(unit) {
  return unit.replace(/ \([^()]* in SI\)$/, "");
}

// "β / δa<br>(rad/rad)", "p / δa<br>((rad/s)/rad)": the response's name over its unit, on two
// lines so that ten columns' titles do not run into each other.
function responseTitle(output, input) {
  const symbol = (channel) => SYMBOLS[channel.name] ?? channel.name;
  const own = imperialUnit(output.unit);
  const unit = own.includes("/") ? `(${own})` : own;
  return `${symbol(output)} / ${symbol(input)}<br>(${unit}/${imperialUnit(input.unit)})`;
}

export async function loadChannels() {
  const { outputs, inputs } = await get("/v1/channels", "Loading the channels");
  const name = (output, input) => (input === inputs[0] ? output.name : `${output.name}/${input.name}`);
  ORDER = inputs.flatMap((input) => outputs.map((output) => name(output, input)));
  CHANNEL_TITLES = Object.fromEntries(
    inputs.flatMap((input) =>
      outputs.map((output) => [name(output, input), responseTitle(output, input)]),
    ),
  );
}

// The columns of a figure: the channels any of its series holds, in ORDER (a short input
// name such as "r/dr" is spelled out by the API before it gets here).
function useColumns(series) {
  COLUMNS = ORDER.filter((channel) => series.some(({ channels }) => channels[channel]));
}

export const COLORS = {
  steady: "#1f77b4",
  unsteady: "#d62728",
  measurement: "#222222",
  model: "#2ca02c",
  band: "rgba(214, 39, 40, 0.12)",
};

const CONFIG = { responsive: true, displaylogo: false };

// Ticks of a log frequency axis, rad/s: plotly's default labels 0.5 and 20 as "5" and "2".
const LOG_TICKS = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000];

// Axis names of cell (row, column) of a grid with COLUMNS.length columns: "x", "x2", ...
function axisIndex(row, column) {
  return row * COLUMNS.length + column + 1;
}

function axisSuffix(row, column) {
  const index = axisIndex(row, column);
  return index === 1 ? "" : String(index);
}

// One row per quantity ({title, log}); x is omega (rad/s, log) in every cell.
function gridLayout(rows, height) {
  const layout = {
    height,
    grid: { rows: rows.length, columns: COLUMNS.length, pattern: "independent" },
    margin: { l: 60, r: 20, t: 60, b: 90 },
    legend: { orientation: "h", x: 0, y: 0, yref: "container", yanchor: "bottom" },
    annotations: [],
    hovermode: "closest",
  };
  rows.forEach((row, r) => {
    COLUMNS.forEach((channel, c) => {
      const suffix = axisSuffix(r, c);
      const last = r === rows.length - 1;
      const xaxis = { type: "log", tickvals: LOG_TICKS, ticktext: LOG_TICKS.map(String) };
      if (last) xaxis.title = { text: "ω, rad/s" };
      if (suffix) xaxis.matches = "x";
      layout[`xaxis${suffix}`] = xaxis;
      layout[`yaxis${suffix}`] = c === 0 ? { title: { text: row.title } } : {};
    });
  });
  COLUMNS.forEach((channel, c) => {
    layout.annotations.push({
      text: CHANNEL_TITLES[channel],
      showarrow: false,
      xref: `x${axisSuffix(0, c)} domain`,
      yref: `y${axisSuffix(0, c)} domain`,
      x: 0.5,
      y: 1.02,
      yanchor: "bottom",
      font: { size: 11 },
    });
  });
  return layout;
}

// A trace of one series in cell (row, column); style: {name, color, dash, markers}.
function cellTrace(omega, values, row, column, style, showlegend) {
  const suffix = axisSuffix(row, column);
  const trace = {
    x: omega,
    y: values,
    xaxis: `x${suffix}`,
    yaxis: `y${suffix}`,
    name: style.name,
    legendgroup: style.name,
    showlegend,
  };
  if (style.markers) {
    return { ...trace, mode: "markers", marker: { color: style.color, size: 4 } };
  }
  return { ...trace, mode: "lines", line: { color: style.color, dash: style.dash ?? "solid" } };
}

// rows: [{key, title}], series: [{omega, channels: {beta: {<key>: [...]}}, style}]; one
// legend entry per series name.
function gridTraces(rows, series) {
  const traces = [];
  series.forEach(({ omega, channels, style }) => {
    rows.forEach((row, r) => {
      COLUMNS.forEach((channel, c) => {
        const values = channels[channel]?.[row.key];
        if (!values) return;
        const first = !traces.some((trace) => trace.legendgroup === style.name);
        traces.push(cellTrace(omega, values, r, c, style, first));
      });
    });
  });
  return traces;
}

// Shaded frequency bands, [{channel, start_rad_s, stop_rad_s}], over every row of the channel.
function bandShapes(bands, rowCount) {
  const shapes = [];
  bands.forEach((band) => {
    const c = COLUMNS.indexOf(band.channel);
    for (let r = 0; r < rowCount && c >= 0; r += 1) {
      const suffix = axisSuffix(r, c);
      shapes.push({
        type: "rect",
        xref: `x${suffix}`,
        yref: `y${suffix} domain`,
        x0: band.start_rad_s,
        x1: band.stop_rad_s,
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
  useColumns(series);
  window.Plotly.react(element, gridTraces(BODE_ROWS, series), gridLayout(BODE_ROWS, 520), CONFIG);
}

// series as for gridTraces; bands as for bandShapes; rows include the residuals.
export function drawOverlay(element, rows, series, bands) {
  useColumns(series);
  const layout = gridLayout(rows, 180 * rows.length + 90);
  layout.shapes = bandShapes(bands, rows.length);
  window.Plotly.react(element, gridTraces(rows, series), layout, CONFIG);
}

// points: [{iteration, cost, label}] -> J per iteration, markers on a line.
// points: [{iteration, cost, chi2, label}]: J per iteration on a log scale, each point labelled
// with its change and its reduced chi-square (about 1 when the model is within the noise).
export function drawHistory(element, points) {
  const trace = {
    x: points.map((point) => point.iteration),
    y: points.map((point) => point.chi2),
    text: points.map((point) => point.label),
    customdata: points.map((point) => [formatCost(point.reduced), formatCost(point.J)]),
    texttemplate: "%{text}<br>χ²ν = %{customdata[0]}",
    hovertemplate:
      "iteration %{x}: %{text}<br>chi-square = %{y:.4g}<br>reduced chi-square = " +
      "%{customdata[0]}<br>J = %{customdata[1]} (CIFER, coherence-weighted)<extra></extra>",
    mode: "lines+markers+text",
    textposition: "top center",
    cliponaxis: false,
    name: "chi-square",
    line: { color: COLORS.model },
    marker: { size: 9 },
  };
  const last = Math.max(1, points.length - 1);
  const layout = {
    height: 320,
    margin: { l: 70, r: 30, t: 30, b: 50 },
    xaxis: { title: { text: "Iteration" }, dtick: 1, range: [-0.4, last + 0.4] },
    yaxis: { title: { text: "The fit's chi-square (log scale)" }, type: "log" },
    showlegend: false,
  };
  window.Plotly.react(element, [trace], layout, CONFIG);
}

// record: a measured record (t, inputs, outputs); answer: POST /v1/verify's for it. Per measured
// output, one row: measured (solid) and simulated plus its estimated bias (dashed), against t.
export function drawVerification(element, record, answer, label) {
  const names = Object.keys(answer.outputs);
  const traces = [];
  names.forEach((name, k) => {
    const axis = k === 0 ? "" : String(k + 1);
    const match = answer.outputs[name];
    const simulated = answer.simulation.record[name].map((y) => y + match.bias);
    const common = { x: record.t, xaxis: `x${axis}`, yaxis: `y${axis}`, mode: "lines" };
    traces.push({ ...common, y: record[name], name: `${name} measured`,
                  line: { color: COLORS.measurement } });
    traces.push({ ...common, y: simulated, name: `${name} ${label}`,
                  line: { color: COLORS.model, dash: "dash" } });
  });
  const layout = {
    height: 150 * names.length + 80,
    margin: { l: 70, r: 30, t: 40, b: 50 },
    grid: { rows: names.length, columns: 1, pattern: "independent" },
    title: { text: `Jrms = ${formatCost(answer.jrms)}`, font: { size: 13 } },
    showlegend: true,
  };
  names.forEach((name, k) => {
    const axis = k === 0 ? "" : String(k + 1);
    const unit = answer.outputs[name].unit;
    layout[`yaxis${axis}`] = { title: { text: `${SYMBOLS[name] ?? name} (${unit})` } };
    layout[`xaxis${axis}`] = k === names.length - 1 ? { title: { text: "t (s)" } } : {};
  });
  window.Plotly.react(element, traces, layout, CONFIG);
}
