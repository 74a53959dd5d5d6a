// The map panel: the regime map of the sweep shown, its title, flags, downloads, progress bar,
// the thesis's claims on it and the reproduction report's rows of its figure (GET
// /api/report/checks?figure=...: where our map and the thesis part).

import { api, isTerminal } from "./api.js";
import { mapFigure, flagSummary } from "./map.js";
import { etaText } from "./gallery.js";
import { modelInfo, metricInfo, htmlLabel, setMarkup, unitSuffix, subscripted, plainSymbol, paramInfo as declared } from "./registry.js";
import { $, el, PLOT_CONFIG, fileName } from "./util.js";
import { catalog, view, panels, currentSpec, paramInfo, labelOf, metricLabel, saveUrl } from "./page.js";
import { spreadOf, spreadResult } from "./spread.js";
import { asConditions, clickValue, conditionsOf, isConditions } from "./conditions.js";

let clickHandler = () => {};

/** What a click on the map does (a plotly_click event). */
export function onMapClick(fn) {
  clickHandler = fn;
}

function mapOptions(result, div) {
  const spec = result.spec;
  const spread = showsSpread(result);
  return {
    spread,
    finished: view.sweep.status === "done",
    label: (name) => labelOf(spec.model, name, spec),
    unit: (name) => (paramInfo(spec.model, name, spec) || {}).unit,
    metricLabel: spread ? `range of ${metricLabel(spec.model, spec.metric)} over replicates`
      : metricLabel(spec.model, spec.metric),
    isoLabel: (name) => metricLabel(spec.model, name),
    metricUnit: (name) => (metricInfo(catalog, spec.model, name) || {}).unit || "",
    flagCodes: catalog.flag_codes,
    // The thesis's layer and our labels read the metric itself, not its spread.
    thesis: spread ? null : view.thesis,
    showThesis: view.showThesis && !spread,
    levels: view.levels,
    clicked: view.clicked,
    joint: view.joint,
    view: view.range,
    plotWidth: div.clientWidth - 130,
    plotHeight: div.clientHeight,
  };
}

/** The pointer's position of a plotly click in data units ({x, y}; a log axis's data value,
 * not its log10), or null when it has no mouse event or lies outside the plot area. */
function pointerData(gd, ev) {
  const e = ev && ev.event;
  const fl = gd._fullLayout;
  const area = gd.querySelector(".nsewdrag");
  if (!e || !fl || !fl.xaxis || !area || !Number.isFinite(e.clientX)) return null;
  const box = area.getBoundingClientRect();
  const px = e.clientX - box.left;
  const py = e.clientY - box.top;
  if (px < 0 || py < 0 || px > box.width || py > box.height) return null;
  return { x: fl.xaxis.p2c(px), y: fl.yaxis ? fl.yaxis.p2c(py) : null };
}

/** Whether the map shows its replicates' spread (max − min) instead of their median. */
function showsSpread(result) {
  return !!view.spread && !!spreadOf(result);
}

/** Draw (or redraw) the map of the sweep shown, with its overlays. */
export function drawMap() {
  const result = view.sweep && view.sweep.result;
  const div = $("map");
  if (!result) return;
  const spec = result.spec;
  $("spread-row").hidden = !spreadOf(result);
  const toggle = $("spread-toggle");
  if (!toggle.dataset.bound) {
    toggle.dataset.bound = "1";
    toggle.addEventListener("change", () => { view.spread = toggle.checked; drawMap(); });
  }
  const shown = showsSpread(result) ? spreadResult(result) : result;
  // A map of a few conditions (Fig. 7.8) on a categorical axis; clicks read back its values.
  const conds = isConditions(result) ? conditionsOf(result, catalog) : null;
  const fig = conds ? asConditions(mapFigure(shown, mapOptions(result, div)), result, conds)
    : mapFigure(shown, mapOptions(result, div));
  div.dataset.conditions = conds ? "1" : "";
  fig.layout.clickanywhere = true;
  Plotly.react(div, fig.data, fig.layout, PLOT_CONFIG);
  if (window.__firstMapMs === undefined) window.__firstMapMs = performance.now();
  if (!div.dataset.bound) {
    div.dataset.bound = "1";
    div.on("plotly_click", (ev) => {
      const shown = view.sweep && view.sweep.result;
      if (shown && isConditions(shown)) { clickHandler(clickValue(ev, conditionsOf(shown, catalog))); return; }
      // The cell under the pointer, not the point plotly picked (a regime label's square, a
      // thesis marker or a clicked-cell ring sits over cells of its own).
      const at = pointerData(div, ev);
      clickHandler(at ? { points: [at] } : ev);
    });
    div.on("plotly_relayout", onMapRelayout);
  }
  const finished = view.sweep.status === "done";
  const metric = metricInfo(catalog, spec.model, spec.metric);
  setMarkup($("map-title"), mapTitle(spec));
  div.dataset.exportTitle = mapTitle(spec);
  div.dataset.exportName = mapFileName(spec);
  $("map-flags").textContent = flagSummary(result, finished, catalog.flag_codes);
  $("map-backend").textContent = backendText(spec);
  $("level-unit").textContent = unitSuffix(result.unit || (metric && metric.unit)).trim();
  for (const fmt of ["csv", "json"]) {
    const a = $(`map-download-${fmt}`);
    a.href = `/api/sweeps/${view.sweep.id}/result?format=${fmt}`;
    a.setAttribute("download", `${mapFileName(spec)}.${fmt}`);
    a.hidden = !finished;
  }
  if (panels.conditions) panels.conditions.show(view.sweep, view.thesis);
}

/** Which engine computed the map, for models whose runs name one (the spec's backend, with
 * the option's own description from GET /api/models); "" for the others. */
function backendText(spec) {
  if (!spec.backend) return "";
  const option = declared(catalog, spec.model, "backend");
  return `Computed on the ${spec.backend} backend${option ? ` (${option.description})` : ""}.`;
}

/** "Fig. 6.4B: caption — θ<sub>p2p</sub> [deg] over η<sub>a</sub> × η<sub>j</sub>" (HTML): the
 * figure's words, then the metric and axes by their symbols (never the internal names). */
function mapTitle(spec) {
  const metric = metricInfo(catalog, spec.model, spec.metric);
  const axisText = spec.axes.map((a) => htmlLabel(paramInfo(spec.model, a.name, spec), a.name, { unit: false }));
  const what = `${htmlLabel(metric, spec.metric)} over ${axisText.join(" × ")}`;
  const t = view.thesis;
  if (t && t.figure) return `${subscripted(t.figure)}: ${subscripted(t.caption)} — ${what}`;
  const m = modelInfo(catalog, spec.model);
  return `${what} (${subscripted(m ? m.description : spec.model)})`;
}

/** The map's files: "Fig7.6A_cfe_rmse_deg_over_f_hz_S_mass" (its figure, else its model, then
 * the metric over the axes). */
export function mapFileName(spec) {
  const t = view.thesis;
  const what = t && t.figure ? t.figure.replace(/\.\s*/, "") : spec.model;
  return fileName(what, spec.metric, "over", ...spec.axes.map((a) => a.name));
}

function onMapRelayout(ev) {
  const gd = $("map");
  if (ev["xaxis.autorange"] || ev["yaxis.autorange"]) {
    view.range = null;
  } else if ("xaxis.range[0]" in ev || "xaxis.range" in ev || "yaxis.range[0]" in ev) {
    const xr = gd.layout.xaxis && gd.layout.xaxis.range;
    const yr = gd.layout.yaxis && gd.layout.yaxis.range;
    if (!xr) return;
    view.range = currentSpec() && currentSpec().axes.length === 2 && yr ? [...xr, ...yr] : [...xr];
  } else {
    return;
  }
  saveUrl();
}

/** The progress bar and ETA of the sweep shown. */
export function progress(done, total, status, eta) {
  const box = $("sweep-progress");
  const bar = $("sweep-progress-bar");
  box.hidden = isTerminal(status) && status === "done";
  bar.max = Math.max(1, total || 1);
  bar.value = done || 0;
  const pct = total ? Math.round((100 * done) / total) : 0;
  const left = isTerminal(status) ? "" : etaText(eta);
  $("sweep-eta").textContent = left ? `ETA: ${left} (from the model's cost per simulated time, corrected as cells finish)`
    : isTerminal(status) ? "" : "ETA: once a cell of this model has been timed";
  $("sweep-progress-label").textContent = status === "queued" ? `Queued: ${total} cells…`
    : isTerminal(status) ? `Sweep ${status}` : `Computing: ${done} / ${total} cells (${pct}%)`;
}

/** The thesis's layer of the sweep shown (claims, and our regime labels once it is done). */
export async function loadThesis(id) {
  try {
    const t = await api(`/api/sweeps/${id}/thesis`);
    if (!view.sweep || view.sweep.id !== id) return;
    view.thesis = t;
    renderClaims();
    drawMap();
    loadReport(id, t.figure);
  } catch { /* a map without its layer is still a map */ }
}

/** The report's rows of `figure` ("Fig. 7.6A") beside the map of sweep `id`. */
async function loadReport(id, figure) {
  let rows = null;
  let problem = "";
  if (figure && /^Figs?\.\s*\d+\.\d+[A-Z]?$/.test(figure)) {
    try {
      rows = await api(`/api/report/checks?figure=${encodeURIComponent(figure)}`);
    } catch (err) {
      problem = (err.problems || []).map((p) => p.reason).join("; ") || String(err.message || err);
    }
  }
  if (!view.sweep || view.sweep.id !== id) return;
  renderReport(figure, rows, problem);
}

const VERDICT_CLASS = { reproduced: "ok", "partly reproduced": "partly", "not reproduced": "no", "n/a": "na" };

/** One check as a list item: its verdict, the thesis's words (once for a run of checks on the
 * same sentence), where it stands, what we checked, the thesis's value and ours. */
function reportItem(c, sameQuote) {
  const li = el("li", { class: `report-check verdict-${VERDICT_CLASS[c.verdict] || "na"}` });
  li.append(el("strong", { class: "check-verdict" }, c.verdict), " ");
  li.append(sameQuote ? el("span", { class: "check-quote hint" }, "(the same sentence)")
    : el("q", { class: "check-quote" }, plainSymbol(c.quote)));
  // The report writes symbols in its notation ("η_a"); the page writes them as text ("ηₐ").
  li.append(el("span", { class: "hint" }, ` (${c.section}) checked: ${plainSymbol(c.claim)}.`), el("br"));
  li.append("Thesis: ", el("span", { class: "check-thesis" }, plainSymbol(c.thesis)), " · Ours: ",
            el("span", { class: "check-ours" }, plainSymbol(c.ours)));
  return li;
}

/** The report's rows of the figure shown (built after the claims list on first use): the
 * claim in the thesis's words, the thesis's value, ours and the verdict; a line saying why
 * when the report's data is not there. */
export function renderReport(figure, body, problem = "") {
  let box = $("report-rows");
  if (!box) {
    box = el("details", { id: "report-rows", open: "" });
    box.append(el("summary", {}, "Where our map and the thesis part (the reproduction report)"),
               el("p", { class: "hint", id: "report-note" }), el("ul", { class: "claims report-checks" }));
    $("thesis-details").after(box);
  }
  const checks = (body && body.checks) || [];
  box.hidden = !figure;
  box.querySelector("ul").replaceChildren(...checks.map((c, k) => reportItem(c, k > 0 && checks[k - 1].quote === c.quote)));
  box.querySelector("#report-note").textContent = problem ? `The report's rows are not available: ${problem}`
    : !checks.length ? `The reproduction report has no check of ${figure}.`
    : `${checks.length} check${checks.length > 1 ? "s" : ""} of ${figure} in docs/reproduction.md (generated ` +
      `${body.generated}, code digest ${body.digest}${body.small ? ", a reduced run" : ""}).`;
}

function claimItem(c) {
  const li = document.createElement("li");
  const b = document.createElement("strong");
  b.textContent = `Thesis: ${c.label}`;
  const q = document.createElement("q");
  q.textContent = c.quote;
  const sec = document.createElement("span");
  sec.className = "hint";
  sec.textContent = ` (${c.section})`;
  li.append(b, " ", q, sec);
  if (c.note) {
    const note = document.createElement("em");
    note.className = "claim-note";
    note.textContent = ` ${c.note}`;
    li.append(note);
  }
  return li;
}

/** The list of the thesis's claims on the map shown, each with its quoted sentence. */
export function renderClaims() {
  const t = view.thesis;
  const claims = (t && t.claims) || [];
  $("thesis-claims").replaceChildren(...claims.map(claimItem));
  const regimes = t && t.regimes;
  $("thesis-none").hidden = claims.length > 0;
  if (!t && $("report-rows")) $("report-rows").hidden = true; // another map: its rows come with its layer
  $("regime-criterion").textContent = regimes && regimes.labels.length
    ? `Our regime labels (${regimes.labels.map((r) => r.name).join(", ")}) are read off our map: ${regimes.criterion}.` : "";
}
