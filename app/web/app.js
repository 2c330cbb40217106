// The dashboard's entry point: wires the model editor, the study and the figures to the page.
// window.dashboard holds the last answers of the service, for people and tests to inspect.

import { ApiError, onBusy, post } from "./api.js";
import { ModelEditor } from "./model-editor.js";
import { drawBode } from "./plots.js";

const $ = (id) => document.getElementById(id);

const FREQUENCY = { start: 0.1, stop: 100.0, points: 400, spacing: "log" };

export const dashboard = { bode: null, bodeDrawn: 0, errors: 0 };
window.dashboard = dashboard;

function showProgress(labels) {
  $("progress").hidden = labels.length === 0;
  $("progress-label").textContent = labels.length ? `${labels.join(", ")}…` : "";
  document.body.setAttribute("aria-busy", labels.length ? "true" : "false");
}

export function showError(error) {
  dashboard.errors += 1;
  const refused = error instanceof ApiError;
  $("error-title").textContent = refused
    ? `The service refused the request (HTTP ${error.status})`
    : "The page failed";
  $("error-message").textContent = refused ? error.message : String(error);
  $("error-box").hidden = false;
  if (error instanceof ApiError) editor.markInvalid(error.detail);
}

function clearError() {
  $("error-box").hidden = true;
  editor.markInvalid([]);
}

function modeCells(model, mode) {
  const number = (value, digits) => (value === null ? "–" : value.toFixed(digits));
  const { real, imag } = mode.eigenvalue;
  const root = imag ? `${real.toFixed(4)} ± ${Math.abs(imag).toFixed(4)}j` : real.toFixed(4);
  return [model, mode.name.replace("_", " "), root, number(mode.natural_frequency_rad_s, 3),
    number(mode.damping_ratio, 4), number(mode.time_constant_s, 3)];
}

function renderModes(modes) {
  const rows = Object.entries(modes).flatMap(([model, list]) =>
    list.map((mode) => {
      const row = document.createElement("tr");
      modeCells(model, mode).forEach((text) => {
        const cell = document.createElement("td");
        cell.textContent = text;
        row.append(cell);
      });
      return row;
    }),
  );
  $("modes-table").tBodies[0].replaceChildren(...rows);
}

let bodeRequest = 0;

// Steady (no effects) and unsteady (the seed's two tail effects, as edited) models; an answer
// that arrives after a newer request was sent is dropped.
async function redrawBode() {
  const request = ++bodeRequest;
  const body = {
    aircraft: editor.aircraft(),
    models: { steady: { effects: [] }, unsteady: { effects: editor.unsteadyEffects() } },
    frequency: FREQUENCY,
  };
  try {
    const answer = await post("/v1/frequency-response", body, "Computing the Bode plots");
    if (request !== bodeRequest) return;
    clearError();
    dashboard.bode = answer;
    drawBode($("bode-plot"), answer);
    dashboard.bodeDrawn += 1;
    renderModes(answer.modes);
  } catch (error) {
    showError(error);
  }
}

const editor = new ModelEditor({
  presetSelect: $("preset-select"),
  presetDescription: $("preset-description"),
  aircraftFields: $("aircraft-editor"),
  effectFields: $("effect-editor"),
  onChange: redrawBode,
});
dashboard.editor = editor;

onBusy(showProgress);
$("error-dismiss").addEventListener("click", clearError);
$("reset-parameters").addEventListener("click", () => editor.reset());
editor.load().catch(showError);
