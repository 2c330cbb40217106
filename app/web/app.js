// The dashboard's entry point: wires the model editor, the study and the figures to the page.
// window.dashboard holds the last answers of the service, for people and tests to inspect.

import { ApiError, Cancelled, apiKey, cancelAll, get, onBusy, post, setApiKey } from "./api.js";
import { formatCost } from "./format.js";
import { ModelEditor } from "./model-editor.js";
import { renderModes } from "./modes-table.js";
import { drawBode, loadChannels } from "./plots.js";
import { downloadReport } from "./report.js";
import { StudyView } from "./study.js";

const $ = (id) => document.getElementById(id);

const FREQUENCY = { start: 0.1, stop: 100.0, points: 400, spacing: "log" };

// progress: every label the progress line has shown, in order.
export const dashboard = { bode: null, bodeDrawn: 0, errors: 0, progress: [] };
window.dashboard = dashboard;

// The progress line: what is in flight, the stages done of a streamed request, and Cancel
// while a request the service can stop is in flight.
function showProgress(tasks) {
  const labels = tasks.map((task) => task.label);
  const busy = labels.length > 0;
  $("progress").hidden = !busy;
  $("progress-label").textContent = busy ? `${labels.join(", ")}…` : "";
  const staged = tasks.find((task) => task.total !== null);
  $("progress-bar").hidden = !staged;
  if (staged) Object.assign($("progress-bar"), { max: staged.total, value: staged.done });
  $("cancel-button").hidden = !tasks.some((task) => task.cancel);
  labels.filter((label) => !dashboard.progress.includes(label)).forEach((label) => {
    dashboard.progress.push(label);
  });
  document.body.setAttribute("aria-busy", busy ? "true" : "false");
}

function showError(error) {
  dashboard.errors += 1;
  const refused = error instanceof ApiError;
  $("error-title").textContent = refused
    ? `The service refused the request (HTTP ${error.status})`
    : "The page failed";
  $("error-message").textContent = refused ? error.message : String(error);
  $("error-box").hidden = false;
  if (refused) editor.markInvalid(error.detail);
}

function clearError() {
  $("error-box").hidden = true;
  editor.markInvalid([]);
}

// Run an action of a button or form; one at a time: while one runs the buttons are shown
// disabled (body[data-acting]) and a click on one does nothing; its error is shown. Work the
// page does by itself (the Bode plots redrawn after an edit) disables nothing: the edit's
// change event fires as the pointer leaves the field for a button, and that click must land.
let running = false;
async function act(action) {
  if (running) return;
  running = true;
  document.body.dataset.acting = "true";
  clearError();
  try {
    await action();
  } catch (error) {
    if (!(error instanceof Cancelled)) showError(error);
  } finally {
    running = false;
    delete document.body.dataset.acting;
  }
}

let bodeRequest = 0;

// Steady (no effects) and unsteady (the seed's two tail effects, as edited; none for an
// aircraft without the seed's tail) models; an answer that arrives after a newer request was
// sent is dropped.
async function redrawBode() {
  const request = ++bodeRequest;
  const steady = { effects: [] };
  const unsteady = editor.unsteadyEffects();
  const body = {
    aircraft: editor.aircraft(),
    models: unsteady === null ? { steady } : { steady, unsteady: { effects: unsteady } },
    frequency: FREQUENCY,
  };
  try {
    const answer = await post("/v1/frequency-response", body, "Computing the Bode plots");
    if (request !== bodeRequest) return;
    clearError();
    dashboard.bode = answer;
    drawBode($("bode-plot"), answer);
    dashboard.bodeDrawn += 1;
    renderModes($("modes-table"), answer.modes);
  } catch (error) {
    showError(error);
  }
}

// The catalog as a checklist (starting model) and as options (hidden effect).
function renderCatalog(effects) {
  const boxes = effects.flatMap((effect) => {
    const box = Object.assign(document.createElement("input"), {
      type: "checkbox",
      id: `start-${effect.name}`,
      value: effect.name,
      title: effect.description,
    });
    const label = Object.assign(document.createElement("label"), { htmlFor: box.id });
    label.append(box, ` ${effect.name}`);
    return [label];
  });
  $("start-effects").append(...boxes);
  $("challenge-effect").append(...effects.map((e) => new Option(e.name, e.name)));
}

async function loadStudyList() {
  const { studies } = await get("/v1/studies?limit=50", "Listing the stored studies");
  const options = studies.map((s) => {
    const when = new Date(s.created_at).toLocaleString();
    const text = `${s.name ?? s.id.slice(0, 8)} (${when}; J ${formatCost(s.latest.J)})`;
    return new Option(text, s.id);
  });
  $("study-picker").replaceChildren(...options);
  $("open-button").disabled = options.length === 0;
}

const editor = new ModelEditor({
  presetSelect: $("preset-select"),
  presetDescription: $("preset-description"),
  caption: $("model-caption"),
  aircraftFields: $("aircraft-editor"),
  effectFields: $("effect-editor"),
  onChange: redrawBode,
});

const study = new StudyView(
  {
    startEffects: $("start-effects"),
    summary: $("study-summary"),
    overlay: $("overlay-plot"),
    history: $("history-plot"),
    verificationTable: $("verification-table"),
    verificationPlot: $("verification-plot"),
    diagnosisTable: $("diagnosis-table"),
    fitTable: $("fit-table"),
    fitModes: $("fit-modes-table"),
    diagnosisExplanation: $("diagnosis-explanation"),
    revealOutput: $("reveal-output"),
    diagnose: $("diagnose-button"),
    addEffect: $("add-effect-button"),
    refit: $("refit-button"),
    reveal: $("reveal-button"),
    report: $("report-button"),
  },
  editor,
  dashboard,
  act,
);
Object.assign(dashboard, { editor, study });

function onSubmit(formId, action) {
  $(formId).addEventListener("submit", (event) => {
    event.preventDefault();
    act(async () => {
      await action();
      await loadStudyList();
    });
  });
}

onBusy(showProgress);
$("api-key").value = apiKey();
$("api-key").addEventListener("change", (event) => {
  setApiKey(event.target.value.trim());
  act(loadStudyList);
});
$("error-dismiss").addEventListener("click", clearError);
$("cancel-button").addEventListener("click", cancelAll);
$("reset-parameters").addEventListener("click", () => editor.reset());
onSubmit("upload-form", () => study.createFromCsv($("csv-file").files, $("csv-averages").value,
  $("verification-file").files));
onSubmit("challenge-form", () => {
  const seed = $("challenge-seed").value;
  const coherence = Number($("challenge-coherence").value);
  return study.createChallenge($("challenge-effect").value, coherence,
    seed === "" ? Math.floor(Math.random() * 1e9) : Number(seed));
});
onSubmit("open-form", () => study.open($("study-picker").value));
// Each step changes the study's latest J: the list of stored studies shows it.
const step = (action) => () => act(async () => {
  await action();
  await loadStudyList();
});
$("diagnose-button").addEventListener("click", step(() => study.diagnose()));
$("add-effect-button").addEventListener("click", step(() => study.addSuggested()));
$("refit-button").addEventListener("click", step(() => study.refit()));
$("reveal-button").addEventListener("click", () => act(() => study.reveal()));
$("report-button").addEventListener("click", () => act(async () => {
  dashboard.report = await downloadReport(dashboard.study);
}));

// The JSBSim aircraft the server can import; without the extra the form says how to get it.
async function loadJsbsimCatalog() {
  try {
    const { aircraft, version } = await get("/v1/aircraft/jsbsim", "Listing JSBSim's aircraft");
    $("jsbsim-aircraft").replaceChildren(...aircraft.map((name) => new Option(name, name)));
    $("jsbsim-aircraft").value = aircraft.includes("t6texan2") ? "t6texan2" : aircraft[0];
    $("import-note").textContent = `JSBSim ${version}: ${aircraft.length} aircraft.`;
  } catch (error) {
    if (!(error instanceof ApiError) || error.status !== 501) throw error;
    $("import-button").disabled = true;
    $("import-note").textContent = `${error.message} (make serve installs it).`;
  }
}

// The point masses of the aircraft last imported, one field each, for the next import.
function showPayload(payload) {
  const fields = Object.entries(payload).flatMap(([name, weight], i) => {
    const input = Object.assign(document.createElement("input"), {
      type: "number", step: "any", min: "0", id: `jsbsim-payload-${i}`, value: weight,
    });
    input.dataset.pointMass = name;
    const label = Object.assign(document.createElement("label"), {
      htmlFor: input.id, textContent: name,
    });
    return [label, input];
  });
  const box = $("jsbsim-payload");
  box.replaceChildren(box.querySelector("legend"), ...fields);
  box.hidden = fields.length === 0;
}

const describeLoading = ({ weight_lbs, cg_in, tanks, payload_lbs }) => {
  const fuel = tanks.reduce((sum, t) => sum + t.contents_lbs, 0);
  const capacity = tanks.reduce((sum, t) => sum + t.capacity_lbs, 0);
  const masses = Object.entries(payload_lbs).map(([n, w]) => `${n} ${w.toFixed(0)} lbs`);
  return `Weight ${weight_lbs.toFixed(0)} lbs, CG x ${cg_in.x.toFixed(1)} in` +
    (tanks.length ? `; fuel ${fuel.toFixed(0)} of ${capacity.toFixed(0)} lbs` : "; no fuel tank") +
    (masses.length ? `; point masses ${masses.join(", ")}` : "") + ".";
};

$("jsbsim-aircraft").addEventListener("change", () => showPayload({}));

$("import-form").addEventListener("submit", (event) => {
  event.preventDefault();
  act(async () => {
    const fuel = $("jsbsim-fuel").value;
    const payload = Object.fromEntries([...$("jsbsim-payload").querySelectorAll("input")]
      .map((input) => [input.dataset.pointMass, Number(input.value)]));
    const body = {
      aircraft: $("jsbsim-aircraft").value,
      airspeed_fps: Number($("jsbsim-airspeed").value),
      altitude_ft: Number($("jsbsim-altitude").value),
      flaps_norm: Number($("jsbsim-flaps").value),
      gear_down: $("jsbsim-gear").checked,
      fuel_fraction: fuel === "" ? null : Number(fuel),
      payload_lbs: payload,
    };
    const answer = await post("/v1/aircraft/jsbsim", body, "Trimming the aircraft in JSBSim");
    dashboard.imported = answer;
    showPayload(answer.loading.payload_lbs);
    $("import-note").textContent = describeLoading(answer.loading);
    const gear = body.gear_down ? ", gear down" : "";
    const flaps = body.flaps_norm ? `, flaps ${body.flaps_norm}` : "";
    const weight = `, ${answer.loading.weight_lbs.toFixed(0)} lbs`;
    const name = `JSBSim ${body.aircraft} at ${body.airspeed_fps} ft/s, ${body.altitude_ft} ft` +
      `${flaps}${gear}${weight}`;
    await editor.useAircraft(name, answer.description, answer.aircraft);
  });
});

// The page's own start: not a user's action, so it disables no button while it runs.
(async () => {
  try {
    await loadChannels();
    await editor.load();
    renderCatalog(editor.effects);
    await loadJsbsimCatalog();
    await loadStudyList();
  } catch (error) {
    showError(error);
  }
})();
