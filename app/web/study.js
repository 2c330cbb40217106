// A study on the page: create it (from a CSV file, or as a challenge with a hidden effect),
// show the latest iteration against the measurement, diagnose it, add an effect and refit,
// and chart the error at every iteration. Every step is one or two calls of the public API.

import { Cancelled, get, post, request } from "./api.js";
import { clearDiagnosis, renderDiagnosis } from "./diagnosis.js";
import { renderFit } from "./fit-tables.js";
import { formatCost } from "./format.js";
import { drawStudyOverlay } from "./overlay.js";
import { drawHistory, drawVerification } from "./plots.js";

const CURVE_POINTS = 400;
const CHALLENGE_RECIPE = { frequency: { start: 0.3, stop: 30.0, points: 100 }, averages: 20 };

function modelLabel(iteration) {
  return `model ${iteration.number} (${iteration.change.label})`;
}

// Which records each channel was estimated from (time histories only), and the pairs left
// out for too little coherence, for the summary.
function recordsUsed(provenance) {
  if (!provenance) return "";
  const used = Object.entries(provenance.records_by_channel)
    .map(([channel, records]) => `${channel} from record(s) ${records.join(", ")}`);
  const dropped = Object.entries(provenance.estimation.dropped_pairs)
    .map(([channel, reason]) => `${channel} (${reason})`);
  const left = dropped.length ? ` Left out: ${dropped.join("; ")}.` : "";
  return ` Estimated from the time histories: ${used.join("; ")}.${left}`;
}

export class StudyView {
  // el: the page's elements by role; editor: the ModelEditor (aircraft and catalog); state:
  // where the answers are kept; run(action): how the page runs a user's action.
  constructor(el, editor, state, run) {
    Object.assign(this, { el, editor, state, run });
  }

  // The starting model: the editor's aircraft plus the effects ticked for the study.
  startingModel() {
    const ticked = [...this.el.startEffects.querySelectorAll("input:checked")];
    return { aircraft: this.editor.aircraft(), effects: ticked.map((box) => ({ name: box.value })) };
  }

  // CSV upload: POST /v1/studies/upload stores the file(s) as ingested (time histories stay
  // time histories) with the starting model.
  // From CSV files: the measurement's, and records held out of the fit to verify it on.
  async createFromCsv(files, averages, verification = []) {
    const form = new FormData();
    form.append("model", JSON.stringify(this.startingModel()));
    form.append("name", [...files].map((file) => file.name).join(", "));
    [...files].forEach((file) => form.append("measurement", file));
    [...verification].forEach((file) => form.append("verification", file));
    if (averages !== "") form.append("averages", averages);
    await this.show(await request("POST", "/v1/studies/upload", form, "Creating the study"));
  }

  // A challenge: data from the starting model plus one hidden effect (the one chosen, or one
  // drawn from the catalog), with measurement noise.
  async createChallenge(effect, coherence, seed) {
    const model = this.startingModel();
    const hidden = effect || this.randomEffect(model);
    const body = {
      name: `challenge, hidden effect ${effect ? "chosen" : "drawn at random"}`,
      truth: { aircraft: model.aircraft, effects: [...model.effects, { name: hidden }] },
      model,
      frequency_response: { ...CHALLENGE_RECIPE, coherence, seed },
    };
    return this.show(await post("/v1/studies/synthetic", body, "Making the challenge's data"));
  }

  // An effect not in the model, not replacing a term the model already replaces, buildable
  // from its defaults (no required settings), and with a parameter whose default is not zero
  // (an effect at zero strength would hide nothing).
  randomEffect(model) {
    const present = model.effects.map((e) => this.editor.effect(e.name));
    const replaced = new Set(present.map((e) => e.replaces).filter(Boolean));
    const pool = this.editor.effects.filter(
      (e) =>
        !present.includes(e) &&
        !e.required_settings.length &&
        !(e.replaces && replaced.has(e.replaces)) &&
        e.parameters.some((p) => p.default !== 0),
    );
    if (!pool.length) throw new Error("no effect of the catalog is left to hide in this model");
    return pool[Math.floor(Math.random() * pool.length)].name;
  }

  async open(id) {
    await this.show(await get(`/v1/studies/${id}`, "Loading the study"));
  }

  // A study shown is the page's workspace: section 1 takes its latest model's aircraft, and
  // the starting-model checklist its effects.
  async show(study) {
    Object.assign(this.state, { study, diagnosis: null, previous: null });
    const model = this.latest().model;
    await this.editor.useAircraft(`study “${study.name ?? study.id.slice(0, 8)}”, ${modelLabel(this.latest())}`,
      `The aircraft of ${modelLabel(this.latest())} of study ${study.id.slice(0, 8)}…` +
      (model.aircraft.preset ? ` (preset ${model.aircraft.preset} with its values).` : "."),
      model.aircraft);
    const effects = new Set(model.effects.map((e) => e.name));
    this.el.startEffects.querySelectorAll("input").forEach((box) => {
      box.checked = effects.has(box.value);
    });
    clearDiagnosis(this.el.diagnosisTable, this.el.diagnosisExplanation);
    this.el.revealOutput.hidden = true;
    await this.refresh();
  }

  latest() {
    const { iterations } = this.state.study;
    return iterations[iterations.length - 1];
  }

  // Redraw everything that depends on the latest iteration (and the one before it, when this
  // page made the latest).
  async refresh() {
    const { study } = this.state;
    const latest = this.latest();
    this.summarise(study, latest);
    const parent = study.iterations.find((it) => it.number === latest.parent);
    renderFit(this.el.fitTable, this.el.fitModes, latest.fit, parent?.parameters);
    this.el.diagnose.disabled = false;
    this.el.refit.disabled = false;
    this.el.reveal.disabled = !study.challenge;
    this.el.report.disabled = false;
    this.el.addEffect.disabled = true;
    await Promise.all(
      [this.drawOverlay(latest), this.drawHistory(), this.drawVerification(latest)]);
  }

  summarise(study, latest) {
    const kind = study.challenge ? "challenge (hidden truth)" : "measurement";
    const bands = latest.failing_bands.length;
    this.el.summary.textContent =
      `Study ${study.id.slice(0, 8)}… “${study.name ?? "unnamed"}”, a ${kind}: ` +
      `${study.iterations.length} iteration(s); ${modelLabel(latest)} has J = ` +
      `${formatCost(latest.costs.J)} and ${bands} failing band(s).` +
      recordsUsed(study.provenance);
  }

  async drawOverlay(latest) {
    const measurement = this.state.study.frequency_response;
    const shown = [this.state.previous, latest].filter(Boolean);
    const omega = measurement.omega_rad_s;
    const frequency = { start: omega[0], stop: omega[omega.length - 1], points: CURVE_POINTS };
    // One request per model: each iteration has its own fitted aircraft.
    const responses = shown.map((it) =>
      post("/v1/frequency-response",
        { aircraft: it.model.aircraft, models: { [modelLabel(it)]: { effects: it.model.effects } },
          frequency },
        "Computing the model's response"));
    const [comparison, ...curves] = await Promise.all([
      post("/v1/compare", { model: latest.model, measurement }, "Comparing with the measurement"),
      ...responses,
    ]);
    this.state.comparison = comparison;
    const drawn = shown.map((it, k) => ({
      label: modelLabel(it),
      omega: curves[k].omega_rad_s,
      channels: curves[k].responses[modelLabel(it)],
    }));
    drawStudyOverlay(this.el.overlay, measurement, drawn, comparison);
  }

  async drawHistory() {
    const history = await get(`/v1/studies/${this.state.study.id}/history`, "Loading the history");
    this.state.history = history.points;
    const points = history.points.map((p) => (
      { iteration: p.number, chi2: p.chi_square, reduced: p.reduced_chi_square, J: p.J,
        label: p.label }));
    drawHistory(this.el.history, points);
    this.listVerification(history.points);
  }

  // Jrms (worst Theil coefficient) of each iteration on each verification record, beside its
  // chi-square; hidden for a study without records.
  listVerification(points) {
    const table = this.el.verificationTable;
    const count = this.state.study.verification?.length ?? 0;
    table.hidden = count === 0;
    if (!count) return;
    const records = [...Array(count).keys()].map(
      (i) => `<th scope="col">record ${i}: Jrms (worst TIC)</th>`);
    table.tHead.innerHTML =
      `<tr><th scope="col">iteration</th><th scope="col">χ²</th>${records.join("")}</tr>`;
    const rows = points.map((p) => {
      const row = document.createElement("tr");
      const cells = [`${p.number} (${p.label})`, formatCost(p.chi_square),
        ...p.verification.map((m) =>
          `${formatCost(m.jrms)} (${m.worst_output} ${m.worst_tic.toFixed(2)})`)];
      cells.forEach((text) => row.appendChild(Object.assign(document.createElement("td"), {
        textContent: text })));
      return row;
    });
    table.tBodies[0].replaceChildren(...rows);
  }

  // The latest model against the first verification record (POST /v1/verify): measured and
  // simulated time histories overlaid; hidden for a study without records.
  async drawVerification(latest) {
    const [record] = this.state.study.verification ?? [];
    this.el.verificationPlot.hidden = !record;
    if (!record) return;
    const answer = await post("/v1/verify", { model: latest.model, record },
      "Simulating the latest model on the verification record");
    this.state.verification = answer;
    drawVerification(this.el.verificationPlot, record, answer, modelLabel(latest));
  }

  // Diagnose the latest iteration; the service stores the diagnosis on it.
  // It streams its stages; cancelled, it stores nothing and the page says so.
  async diagnose() {
    const { study } = this.state;
    let iteration;
    try {
      iteration = await post(`/v1/studies/${study.id}/diagnose`, {},
        "Running the diagnosis (a refit per candidate effect)", { streamed: true });
    } catch (error) {
      if (!(error instanceof Cancelled)) throw error;
      this.el.diagnosisExplanation.textContent =
        "Diagnosis cancelled: the service stops it at its next stage and stores nothing " +
        "(a diagnosis that had already finished stays stored).";
      return;
    }
    study.iterations[study.iterations.length - 1] = iteration;
    const answer = iteration.diagnosis;
    this.state.diagnosis = answer;
    renderDiagnosis(this.el.diagnosisTable, this.el.diagnosisExplanation, answer, (effect) =>
      this.run(() => this.addEffectNamed(effect)),
    );
    const suggestion = suggestedEffect(answer.verdict);
    this.el.addEffect.disabled = !suggestion;
    this.el.addEffect.textContent = suggestion ? `Add this effect: ${suggestion.label}` :
      "Add this effect";
  }

  addSuggested() {
    const { effect, label } = suggestedEffect(this.state.diagnosis.verdict);
    return this.iterate({ add_effects: [effect] }, `Adding ${label} and refitting`);
  }

  addEffectNamed(effect) {
    return this.iterate({ add_effects: [effect] }, `Adding ${effect} and refitting`);
  }

  refit() {
    return this.iterate({}, "Refitting the model");
  }

  // POST an iteration (the change), then show it beside the iteration before it.
  async iterate(change, label) {
    const { study } = this.state;
    const iteration = await post(`/v1/studies/${study.id}/iterations`, change, label);
    const previous = this.latest();
    this.state.previous = previous;
    study.iterations.push(iteration);
    this.state.diagnosis = null;
    clearDiagnosis(this.el.diagnosisTable, this.el.diagnosisExplanation);
    this.el.addEffect.disabled = true;
    this.el.addEffect.textContent = "Add this effect";
    this.el.diagnosisExplanation.textContent =
      `${modelLabel(iteration)}: the fit's chi-square went from ` +
      `${formatCost(previous.costs.chi_square)} to ${formatCost(iteration.costs.chi_square)} ` +
      `(reduced ${formatCost(iteration.costs.reduced_chi_square)}; J ` +
      `${formatCost(previous.costs.J)} to ${formatCost(iteration.costs.J)}; fit ` +
      `${iteration.fit.status}). Run the diagnosis again to check the new model.`;
    await this.refresh();
  }

  async reveal() {
    const answer = await post(`/v1/studies/${this.state.study.id}/reveal`, {}, "Revealing");
    this.state.reveal = answer;
    const names = (effects) => effects.map((e) => e.name ?? e).join(", ") || "none";
    const lines = [
      `Truth: the starting aircraft with ${names(answer.truth.model.effects)}`,
      `Missing from model ${answer.latest_iteration}: ${names(answer.missing_effects)}`,
      `Extra in the model: ${names(answer.extra_effects)}`,
      "Parameter          truth       model",
      ...Object.entries(answer.parameters).map(
        ([name, v]) =>
          `${name.padEnd(18)} ${v.truth.toPrecision(4).padStart(10)}  ${v.model.toPrecision(4)}`,
      ),
    ];
    this.el.revealOutput.textContent = lines.join("\n");
    this.el.revealOutput.hidden = false;
  }
}

// What the verdict offers to add: the missing effect by name, or, for misfit outside the
// catalog, the proposed custom_transfer on the channel where it sits; null when neither.
function suggestedEffect(verdict) {
  const named = verdict.missing_effect;
  if (named) return { effect: named, label: named };
  const proposal = verdict.findings.find((f) => f.kind === "out_of_catalog" && f.proposal);
  if (!proposal) return null;
  const effect = proposal.proposal;
  return { effect, label: `${effect.name} on ${effect.settings.target}` };
}
