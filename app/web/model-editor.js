// The preset picker and the parameter editor: builds the ModelSpec pieces that every request
// sends (an aircraft, and the effects of the unsteady model), from GET /v1/presets and
// GET /v1/effects, with field descriptions (units) from the OpenAPI document. The unsteady
// model holds the seed's tail effects that can act on the aircraft in use, as
// POST /v1/effects/applicability says: any aircraft whose fin is given.

import { get, post } from "./api.js";

export const SEED_UNSTEADY = ["unsteady_sidewash", "unsteady_tail_sideforce"];

const NON_NUMERIC = new Set(["preset", "tail", "units", "tail_moment_reference"]);

// A whole airframe's fin (docs/model.md (F1)): shown even when not given (blank, sent as
// null), so that the user can give the unsteady tail what it needs.
const FIN_FIELDS = ["tail_area", "lv", "Zv", "tail_chord", "wing_chord", "Cy_beta_v",
  "dsigma_dbeta", "tail_span", "tail_sweep"];

function numberInput(id, value, title) {
  const input = document.createElement("input");
  Object.assign(input, { type: "number", id, step: "any", value: String(value ?? ""), title });
  return input;
}

function labelled(container, input, text) {
  const label = document.createElement("label");
  label.htmlFor = input.id;
  label.textContent = text;
  container.append(label, input);
}

// The value of a number input; text that is not a number is sent as it is, so that the
// service's 422 names the field; a blank optional field is null (not given).
function inputValue(input) {
  if (input.dataset.optional && input.value.trim() === "") return null;
  const number = Number(input.value);
  return input.value.trim() !== "" && Number.isFinite(number) ? number : input.value;
}

export class ModelEditor {
  constructor({ presetSelect, presetDescription, caption, aircraftFields, effectFields, onChange }) {
    Object.assign(this, { presetSelect, presetDescription, caption, aircraftFields, effectFields });
    this.onChange = onChange;
    this.presets = [];
    this.effects = [];
    this.descriptions = {};
    this.inapplicable = {}; // seed tail effect -> why it cannot act on the aircraft in use
  }

  async load() {
    const [presets, effects, openapi] = await Promise.all([
      get("/v1/presets", "Loading presets"),
      get("/v1/effects", "Loading the effect catalog"),
      get("/openapi.json", "Loading field descriptions"),
    ]);
    Object.assign(this, { presets: presets.map((p) => ({ ...p, preset: p.name })), effects });
    this.descriptions = openapi.components?.schemas?.AircraftSpec?.properties ?? {};
    this.presetSelect.replaceChildren(
      ...presets.map((preset) => new Option(preset.name, preset.name)),
    );
    this.presetSelect.addEventListener("change", () => this.reset());
    await this.reset();
  }

  effect(name) {
    return this.effects.find((effect) => effect.name === name);
  }

  // The chosen entry: a preset of GET /v1/presets, or an aircraft imported here.
  current() {
    return this.presets.find((p) => p.name === this.presetSelect.value);
  }

  // An aircraft (an AircraftSpec: of POST /v1/aircraft/jsbsim, or a study's model), added to
  // the choices as `name` and chosen; a spec on a preset is that preset's values with its own.
  useAircraft(name, description, spec) {
    const base = spec.preset ? this.presets.find((p) => p.name === spec.preset)?.aircraft : {};
    const given = Object.fromEntries(Object.entries(spec).filter(([, v]) => v !== null));
    const aircraft = { ...base, ...given };
    this.presets = this.presets.filter((p) => p.name !== name);
    this.presets.push({ name, description, aircraft, preset: spec.preset ?? null });
    [...this.presetSelect.options].filter((o) => o.value === name).forEach((o) => o.remove());
    this.presetSelect.append(new Option(name, name));
    this.presetSelect.value = name;
    return this.reset();
  }

  // Redraw the fields with the chosen preset's values and the effects' defaults.
  async reset() {
    this.renderAircraft(this.current().aircraft);
    this.effectFields.querySelectorAll("fieldset").forEach((node) => node.remove());
    await this.aircraftChanged();
  }

  // The unsteady effects that apply to the aircraft as edited, then the caption and the plots.
  async aircraftChanged() {
    await this.renderEffects();
    this.describe();
    this.onChange();
  }

  // The caption and the description follow the aircraft in use: its name, and the fields
  // edited away from its values.
  describe() {
    const entry = this.current();
    const given = entry.aircraft;
    const edited = [...this.aircraftFields.querySelectorAll("input")]
      .filter((input) => inputValue(input) !== (given[input.dataset.field] ?? null))
      .map((input) => input.dataset.field);
    const models = this.unsteadyNames().length ? "steady and unsteady models" : "model";
    this.caption.textContent = `${entry.name}, ${models}${edited.length ? " (edited)" : ""}`;
    this.presetDescription.textContent = edited.length
      ? `${entry.description} Edited here: ${edited.join(", ")}.`
      : entry.description;
  }

  renderAircraft(aircraft) {
    this.aircraftFields.querySelectorAll("label, input").forEach((node) => node.remove());
    const fin = aircraft.tail === "none" ? FIN_FIELDS : [];
    const shown = Object.entries(aircraft)
      .filter(([name, value]) => !NON_NUMERIC.has(name) && (value !== null || fin.includes(name)));
    const blank = fin.filter((name) => !(name in aircraft)).map((name) => [name, null]);
    [...shown, ...blank].forEach(([name, value]) => {
      const title = this.descriptions[name]?.description ?? name;
      const input = numberInput(`param-${name}`, value, title);
      input.dataset.field = name;
      if (fin.includes(name)) Object.assign(input, { placeholder: "not given" });
      if (fin.includes(name)) input.dataset.optional = "true";
      input.addEventListener("change", () => this.aircraftChanged());
      labelled(this.aircraftFields, input, name);
    });
  }

  // One group per seed tail effect that can act on the aircraft as edited (the service says
  // which), its inputs bounded by the catalog's bounds and keeping their edited values; a note
  // says what the others need.
  async renderEffects() {
    try {
      const answers = await post("/v1/effects/applicability", { aircraft: this.aircraft() },
        "Checking which tail effects apply");
      this.inapplicable = Object.fromEntries(answers.filter((a) => !a.applies)
        .map((a) => [a.name, a.reason]));
    } catch {
      // An aircraft the service refuses: the plots' own request shows its 422.
      this.inapplicable = Object.fromEntries(SEED_UNSTEADY.map((n) => [n, "see the error"]));
    }
    const edited = Object.fromEntries([...this.effectFields.querySelectorAll("input")]
      .map((input) => [input.id, input.value]));
    this.effectFields.querySelectorAll("fieldset, .tail-note").forEach((node) => node.remove());
    const missing = SEED_UNSTEADY.filter((name) => name in this.inapplicable);
    if (missing.length) {
      const note = Object.assign(document.createElement("p"), { className: "hint tail-note" });
      note.textContent = missing.map((n) => `No ${n}: ${this.inapplicable[n]}.`).join(" ");
      this.effectFields.append(note);
    }
    this.unsteadyNames().map((name) => this.effect(name)).forEach((effect) => {
      const group = document.createElement("fieldset");
      group.className = "parameter-grid";
      const legend = document.createElement("legend");
      legend.textContent = effect.name;
      legend.title = effect.description;
      group.append(legend);
      effect.parameters.forEach((parameter) => {
        const bounds = `[${parameter.lower}, ${parameter.upper}]`;
        const title = `${parameter.description} (unit ${parameter.unit}; bounds ${bounds})`;
        const id = `param-${effect.name}-${parameter.name}`;
        const input = numberInput(id, edited[id] ?? parameter.default, title);
        Object.assign(input, { min: parameter.lower, max: parameter.upper });
        Object.assign(input.dataset, {
          field: `${effect.name}.${parameter.name}`,
          effect: effect.name,
          parameter: parameter.name,
        });
        input.addEventListener("change", () => this.onChange());
        labelled(group, input, parameter.name);
      });
      this.effectFields.append(group);
    });
  }

  // AircraftSpec: the preset (none for an imported aircraft, which brings its form) plus every
  // field as edited.
  aircraft() {
    const entry = this.current();
    const spec = entry.preset
      ? { preset: entry.preset }
      : { ...Object.fromEntries(Object.entries(entry.aircraft).filter(([k]) => NON_NUMERIC.has(k))),
          preset: null };
    this.aircraftFields.querySelectorAll("input").forEach((input) => {
      spec[input.dataset.field] = inputValue(input);
    });
    return spec;
  }

  // The seed's tail effects that can act on the aircraft as edited.
  unsteadyNames() {
    return SEED_UNSTEADY.filter((name) => !(name in this.inapplicable));
  }

  // The effects of the unsteady model, with the parameters as edited; null for an aircraft
  // none of whose tail effects can act (no fin given), which has no unsteady model.
  unsteadyEffects() {
    const names = this.unsteadyNames();
    if (!names.length) return null;
    return names.map((name) => {
      const params = {};
      this.effectFields.querySelectorAll(`input[data-effect="${name}"]`).forEach((input) => {
        params[input.dataset.parameter] = inputValue(input);
      });
      return { name, params };
    });
  }

  // Mark the inputs named by a 422's detail (loc like ["aircraft", "Cn_r"]) as invalid.
  markInvalid(detail) {
    const inputs = [...document.querySelectorAll("input[data-field]")];
    inputs.forEach((input) => input.removeAttribute("aria-invalid"));
    if (!Array.isArray(detail)) return;
    detail.forEach((item) => {
      const loc = (item.loc ?? []).map(String);
      inputs
        .filter((input) => loc.includes(input.dataset.field) || loc.includes(input.dataset.parameter))
        .forEach((input) => input.setAttribute("aria-invalid", "true"));
    });
  }
}
