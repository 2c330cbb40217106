// The diagnosis of a study's latest model, as a table: every candidate effect, best first,
// with its test, its BIC, whether it can be told from the free parameters, and its J after the
// refit; and the verdict in words.

import { formatCost, formatP } from "./format.js";

const FINDING_LABELS = {
  missing: "missing",
  not_replicated: "not replicated",
  minor: "minor",
  not_determined: "not determined",
  aliased: "cannot tell from the free parameters",
  implausible: "implausible",
  not_significant: "not significant",
};

const COLUMNS = [
  ["Effect", (c) => c.effect],
  ["Finding", (c) => FINDING_LABELS[c.finding]],
  ["χ²ν after refit", (c) => formatCost(c.after.reduced_chi_square)],
  ["J after refit", (c) => formatCost(c.after.J)],
  ["Largest change", (c) => `${c.magnitude_change_db.toFixed(2)} dB, ${c.phase_change_deg.toFixed(1)}°`],
  ["Δχ²", (c) => c.delta_chi_square.toFixed(1)],
  ["Test", (c) => `${c.statistic}, p = ${formatP(c.p_value)}`],
  ["ΔBIC", (c) => c.delta_bic.toFixed(1)],
  ["Identifiable", (c) => (c.identifiable ? "yes" : `no (${c.aliases.join(", ")})`)],
  ["Plausible", (c) => (c.plausible ? "yes" : "no")],
];

function cell(tag, text) {
  const node = document.createElement(tag);
  node.textContent = text;
  return node;
}

function headerRow() {
  const row = document.createElement("tr");
  COLUMNS.forEach(([title]) => {
    const th = cell("th", title);
    th.scope = "col";
    row.append(th);
  });
  row.append(cell("th", ""));
  return row;
}

// One row per candidate; onAdd(effect) is called by the row's "Add" button.
function candidateRow(candidate, suggested, onAdd) {
  const row = document.createElement("tr");
  row.dataset.effect = candidate.effect;
  row.title = candidate.explanation;
  row.dataset.finding = candidate.finding;
  if (candidate.effect === suggested) row.className = "suggested";
  COLUMNS.forEach(([, value]) => row.append(cell("td", value(candidate))));
  const button = cell("button", "Add");
  Object.assign(button, { type: "button", className: "secondary add-candidate" });
  button.setAttribute("aria-label", `Add ${candidate.effect} and refit`);
  button.addEventListener("click", () => onAdd(candidate.effect));
  const action = document.createElement("td");
  action.append(button);
  row.append(action);
  return row;
}

// diagnosis: the answer of the study's diagnose endpoint (DiagnoseResponse's fields).
export function renderDiagnosis(table, explanation, diagnosis, onAdd) {
  const suggested = diagnosis.verdict.missing_effect;
  table.tHead.replaceChildren(headerRow());
  table.tBodies[0].replaceChildren(
    ...diagnosis.ranking.map((candidate) => candidateRow(candidate, suggested, onAdd)),
  );
  const untried = diagnosis.untried.length
    ? ` Not tried (time limit): ${diagnosis.untried.join(", ")}.`
    : "";
  explanation.textContent = diagnosis.verdict.explanation + untried;
  explanation.dataset.kind = diagnosis.verdict.kind;
  table.hidden = false;
}

export function clearDiagnosis(table, explanation) {
  table.hidden = true;
  table.tHead.replaceChildren();
  table.tBodies[0].replaceChildren();
  explanation.textContent = "";
}
