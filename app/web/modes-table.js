// The lateral modes of each model: eigenvalue, natural frequency, damping, time constant.

function modeCells(model, mode) {
  const number = (value, digits) => (value === null ? "–" : value.toFixed(digits));
  const { real, imag } = mode.eigenvalue;
  const root = imag ? `${real.toFixed(4)} ± ${Math.abs(imag).toFixed(4)}j` : real.toFixed(4);
  return [model, mode.name.replace("_", " "), root, number(mode.natural_frequency_rad_s, 3),
    number(mode.damping_ratio, 4), number(mode.time_constant_s, 3)];
}

// modes: per model, the lateral modes of POST /v1/frequency-response, one row each.
export function renderModes(table, modes) {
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
  table.tBodies[0].replaceChildren(...rows);
}
