// The study as one self-contained HTML file to attach to a test report: the figures as SVG
// (plotly's own export, embedded as data URLs), the tables and the verdict as the page shows
// them, and the versions of the service and of plotly.js that made them.

import { get } from "./api.js";

const FIGURES = [
  ["bode-plot", "The model's frequency responses (section 1)"],
  ["overlay-plot", "The study's measurement, the model and their residuals"],
  ["history-plot", "The error at each iteration"],
  ["verification-plot", "The latest model on the first verification record"],
];
const TABLES = ["modes-table", "fit-table", "fit-modes-table", "diagnosis-table",
  "verification-table"];

const escape = (text) => String(text).replace(/[&<>"]/g, (c) =>
  ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);

const STYLE = `body{font-family:system-ui,sans-serif;margin:2rem;max-width:80rem}
table{border-collapse:collapse;margin:1rem 0}th,td{border-bottom:1px solid #ccc;padding:.2rem .6rem;
text-align:left}caption{text-align:left;font-weight:600}figure{margin:1rem 0}img{max-width:100%}`;

// The report's HTML text, from what the page shows now.
export async function studyReport(study) {
  const { info } = await get("/openapi.json", "Reading the service's version");
  const figures = [];
  for (const [id, caption] of FIGURES) {
    const div = document.getElementById(id);
    if (!div || div.hidden || !div.data) continue;
    const size = { width: div.clientWidth || 1000, height: div.clientHeight || 600 };
    const svg = await window.Plotly.toImage(div, { format: "svg", ...size });
    figures.push(`<figure><img alt="${escape(caption)}" src="${svg}">` +
      `<figcaption>${escape(caption)}</figcaption></figure>`);
  }
  const tables = TABLES.map((id) => document.getElementById(id))
    .filter((table) => table && !table.hidden && table.tBodies[0]?.rows.length)
    .map((table) => table.outerHTML);
  const text = (id) => escape(document.getElementById(id).textContent.trim());
  const name = study.name ?? study.id.slice(0, 8);
  return `<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Study ${escape(name)}</title>
<style>${STYLE}</style></head><body>
<h1>Study “${escape(name)}”</h1>
<p>Study ${escape(study.id)}; exported ${escape(new Date().toISOString())} from ${escape(info.title)}
${escape(info.version)} with plotly.js ${escape(window.Plotly.version)}.</p>
<h2>Aircraft: ${text("model-caption")}</h2><p>${text("preset-description")}</p>
<h2>The latest model</h2><p>${text("study-summary")}</p>
<h2>Verdict</h2><p>${text("diagnosis-explanation") || "No diagnosis run."}</p>
<h2>Figures</h2>${figures.join("\n")}
<h2>Tables</h2>${tables.join("\n")}
</body></html>
`;
}

// Offer the report as a download, study-<id>.html; returns its text.
export async function downloadReport(study) {
  const html = await studyReport(study);
  const url = URL.createObjectURL(new Blob([html], { type: "text/html" }));
  const link = Object.assign(document.createElement("a"), {
    href: url, download: `study-${study.id.slice(0, 8)}.html` });
  document.body.append(link);
  link.click();
  link.remove();
  URL.revokeObjectURL(url);
  return html;
}
