// The fitted model of an iteration: each free parameter's value, standard error, Cramer-Rao
// bound in % and insensitivity, and its change from the parent iteration; and the modes with
// their standard deviations (POST /v1/fit's `estimates` and `modes`, as a study stores them).

const number = (value, digits = 4) =>
  value === null || value === undefined ? "–" : Number(value).toPrecision(digits);

function cells(row, texts) {
  texts.forEach((text) => row.append(Object.assign(document.createElement("td"), { textContent: text })));
  return row;
}

// fit: the iteration's FitResponse (null for iteration 0); start: the parent's parameters.
export function renderFit(table, modesTable, fit, start) {
  table.hidden = modesTable.hidden = !fit;
  if (!fit) return;
  const rows = Object.entries(fit.estimates).map(([name, e]) => {
    const before = start?.[name];
    const change = before === undefined ? "–" : number(e.value - before, 3);
    return cells(document.createElement("tr"), [name, number(e.value), number(e.std, 2),
      number(e.std_percent, 2), number(e.insensitivity_percent, 2), number(before), change]);
  });
  table.tBodies[0].replaceChildren(...rows);
  const withSigma = (value, std, digits) =>
    value === null ? "–" : `${number(value, digits)}${std === null ? "" : ` ± ${number(std, 2)}`}`;
  const modeRows = fit.modes.map((m) => cells(document.createElement("tr"), [
    m.name.replace("_", " "),
    withSigma(m.natural_frequency_rad_s, m.natural_frequency_std_rad_s, 4),
    withSigma(m.damping_ratio, m.damping_ratio_std, 3),
    withSigma(m.time_constant_s, m.time_constant_std_s, 4),
  ]));
  modesTable.tBodies[0].replaceChildren(...modeRows);
}
