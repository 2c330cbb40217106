// The preset picker and the parameter editor: builds the ModelSpec pieces that every request
// sends (an aircraft, and the effects of the unsteady model), from GET /v1/presets and
// GET /v1/effects, with field descriptions (units) from the OpenAPI document.

import { get } from "./api.js";

export const SEED_UNSTEADY = ["unsteady_sidewash", "unsteady_tail_sideforce"];

const NON_NUMERIC = new Set(["preset", "tail", "units", "tail_moment_reference"]);

function numberInput(id, value, title) {
  const input = document.createElement("input");
  Object.assign(input, { type: "number", id, step: "any", value: String(value), title });
  return input;
}

function labelled(container, input, text) {
  const label = document.createElement("label");
  label.htmlFor = input.id;
  label.textContent = text;
  container.append(label, input);
}

// The value of a number input; text that is not a number is sent as it is, so that the
// service's 422 names the field.
function inputValue(input) {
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
    this.reset();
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
    this.reset();
  }

  // Redraw the fields with the chosen preset's values and the effects' defaults.
  reset() {
    this.renderAircraft(this.current().aircraft);
    this.renderEffects();
    this.describe();
    this.onChange();
  }

  // The caption and the description follow the aircraft in use: its name, and the fields
  // edited away from its values.
  describe() {
    const entry = this.current();
    const given = entry.aircraft;
    const edited = [...this.aircraftFields.querySelectorAll("input")]
      .filter((input) => inputValue(input) !== given[input.dataset.field])
      .map((input) => input.dataset.field);
    const models = this.hasSeedTail() ? "steady and unsteady models" : "model";
    this.caption.textContent = `${entry.name}, ${models}${edited.length ? " (edited)" : ""}`;
    this.presetDescription.textContent = edited.length
      ? `${entry.description} Edited here: ${edited.join(", ")}.`
      : entry.description;
  }

  renderAircraft(aircraft) {
    this.aircraftFields.querySelectorAll("label, input").forEach((node) => node.remove());
    Object.entries(aircraft)
      .filter(([name, value]) => !NON_NUMERIC.has(name) && value !== null) // null: the other form
      .forEach(([name, value]) => {
        const title = this.descriptions[name]?.description ?? name;
        const input = numberInput(`param-${name}`, value, title);
        input.dataset.field = name;
        input.addEventListener("change", () => {
          this.describe();
          this.onChange();
        });
        labelled(this.aircraftFields, input, name);
      });
  }

  // One group per effect of the unsteady model; inputs are bounded by the catalog's bounds.
  renderEffects() {
    this.effectFields.querySelectorAll("fieldset").forEach((node) => node.remove());
    if (!this.hasSeedTail()) return; // the seed's tail effects need the seed's tail
    SEED_UNSTEADY.map((name) => this.effect(name)).forEach((effect) => {
      const group = document.createElement("fieldset");
      group.className = "parameter-grid";
      const legend = document.createElement("legend");
      legend.textContent = effect.name;
      legend.title = effect.description;
      group.append(legend);
      effect.parameters.forEach((parameter) => {
        const bounds = `[${parameter.lower}, ${parameter.upper}]`;
        const title = `${parameter.description} (unit ${parameter.unit}; bounds ${bounds})`;
        const input = numberInput(`param-${effect.name}-${parameter.name}`, parameter.default, title);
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

  // Whether the chosen preset has the seed's separately modelled vertical tail.
  hasSeedTail() {
    return this.current().aircraft.tail === "seed";
  }

  // The effects of the seed's unsteady model, with the parameters as edited; null for an
  // aircraft without the seed's tail, which has no unsteady model.
  unsteadyEffects() {
    if (!this.hasSeedTail()) return null;
    return SEED_UNSTEADY.map((name) => {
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
