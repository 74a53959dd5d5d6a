// Clicked cells of the map: a computed cell's stored metrics show at once (GET
// .../cells/{index}/metrics: nothing runs); each is simulated as a single run and drawn in the
// trajectory panel (and the body path panel, and the 3D view where its model records replays),
// a costly model's computed cell only when asked (its Simulate button).

import { cellIndexAt, cellAt } from "./map.js";
import { trajectoryFigure, PALETTE } from "./trajectories.js";
import { pathFigures, hasPath } from "./body_path.js";
import { modelInfo, metricInfo, replayOption, setMarkup, htmlLabel, unitSuffix, escapeHtml } from "./registry.js";
import { $, el, PLOT_CONFIG, SMALL_PLOT_CONFIG, showProblems, simulateCell } from "./util.js";
import { api } from "./api.js";
import { catalog, view, panels, currentSpec, shortLabel, saveUrl } from "./page.js";
import { drawMap, mapFileName } from "./map_panel.js";
import { etaText } from "./gallery.js";

const REPLAY_FPS = 30; // frame rate of the replays recorded for clicked cells of models with replays

let pendingPoints = []; // clicked cells to restore once the map's axes are known

/** Cells (flat indices) to click once the map's result is there (a shared URL's). */
export function setPendingPoints(indices) {
  pendingPoints = [...indices];
}

/** A click on the map: simulate the cell under it (once). */
export function onMapClick(ev) {
  const result = view.sweep && view.sweep.result;
  if (!result) return;
  let x, y;
  if (ev.points && ev.points.length) {
    x = ev.points[0].x;
    y = ev.points[0].y;
  } else if (ev.xvals && ev.xvals.length) {
    x = ev.xvals[0];
    y = ev.yvals && ev.yvals[0];
  }
  if (!Number.isFinite(x)) return;
  const index = cellIndexAt(result, x, y);
  if (view.clicked.some((c) => c.index === index)) return;
  addClicked(index);
}

export function restorePendingPoints() {
  if (!pendingPoints.length || !view.sweep.result) return;
  const pts = pendingPoints;
  pendingPoints = [];
  for (const index of pts) addClicked(index);
}

function nextColour() {
  const used = new Set(view.clicked.map((c) => c.color));
  return PALETTE.find((c) => !used.has(c)) || PALETTE[view.clicked.length % PALETTE.length];
}

/** The options a clicked cell's run takes: a model with replays records one only when asked
 * (its replay option is null by default). */
function runOptions(model) {
  const replay = replayOption(modelInfo(catalog, model));
  return replay ? { [replay.name]: REPLAY_FPS } : null;
}

/** A finished run in the 3D view: a run with a replay plays at once (its panels follow it),
 * and the page scrolls to it unless its cell was cleared meanwhile (another map shown: the
 * reader has moved on, and the scroll would pull the new map away under the pointer). */
function showInViewer(request, job, done, entry) {
  const viewer = panels.viewer;
  if (!viewer) return;
  viewer.noteRun(done);
  viewer.useCell(request);
  if (done.result && done.result.has_replay) {
    viewer.refreshRuns();
    viewer.replay(job.id, { play: true, reveal: () => view.clicked.includes(entry) });
  }
}

async function addClicked(index) {
  const result = view.sweep.result;
  const sweepId = view.sweep.id;
  const cell = cellAt(result, index);
  const model = result.spec.model;
  const entry = { index, color: nextColour(), params: cell.params, label: shortLabel(model, cell.params, result.spec),
                  status: "pending", result: null, stored: null, sweepId, model };
  view.clicked.push(entry);
  drawMap();
  saveUrl();
  setTrajStatus();
  try {
    const stored = await api(`/api/sweeps/${sweepId}/cells/${index}/metrics`);
    if (stored.computed) entry.stored = stored;
  } catch (err) {
    showProblems("traj-errors", err);
  }
  drawCellMetrics();
  const m = modelInfo(catalog, model);
  if (entry.stored && m && m.costly) { // its metrics are there; its run (trajectory, replay) when asked
    entry.status = "stored";
    setTrajStatus();
    drawCellMetrics();
    return;
  }
  await simulateClicked(entry);
}

/** Run a clicked cell (its trajectory, and its replay where its model records one). */
async function simulateClicked(entry) {
  const { sweepId, index, model } = entry;
  entry.status = "pending";
  setTrajStatus();
  drawCellMetrics();
  try {
    const { request, job, done } = await simulateCell(sweepId, index, {
      options: runOptions(model),
      onJob: (j) => { entry.simId = j.id; entry.job = j; setTrajStatus(); },
      onUpdate: (j) => { entry.job = j; setTrajStatus(); } });
    if (!view.clicked.includes(entry)) return; // cleared meanwhile
    entry.result = done.result;
    entry.status = "done";
    drawTrajectories();
    showInViewer(request, job, done, entry);
  } catch (err) {
    entry.status = "failed";
    showProblems("traj-errors", err);
  }
  setTrajStatus();
  drawCellMetrics();
}

export function setTrajStatus() {
  const pending = view.clicked.filter((c) => c.status === "pending").length;
  const stored = view.clicked.filter((c) => c.status === "stored").length;
  const n = view.clicked.length - stored;
  $("traj-status").textContent = !view.clicked.length ? "Click a point on the map."
    : pending ? `Simulating ${pending} of ${n} clicked cell${n > 1 ? "s" : ""}…${queueText()}`
    : !n ? `${stored} clicked cell${stored > 1 ? "s" : ""}: stored metrics below (Simulate runs one).`
    : `${n} trajectory${n > 1 ? "ies" : ""}.`.replace("trajectoryies", "trajectories");
}

/** The clicked cells' stored metrics, one line each, under the trajectory status: "1: f=1.2,
 * S=3.0 · CFe RMSE = 12.3 deg · …", with a Simulate button on a cell not yet run. Built
 * after #traj-status on first use (its own list, so the page's layout stays as it is). */
export function drawCellMetrics() {
  let list = $("cell-metrics");
  if (!list) {
    list = el("ul", { id: "cell-metrics", class: "hint", "aria-live": "polite" });
    $("traj-status").after(list);
  }
  const rows = view.clicked.filter((c) => c.stored);
  list.hidden = !rows.length;
  list.replaceChildren(...rows.map((c) => {
    const li = el("li", { "data-index": String(c.index) });
    const parts = [`${view.clicked.indexOf(c) + 1}: ${c.label}`];
    for (const [name, mv] of Object.entries(c.stored.metrics)) {
      const info = metricInfo(catalog, c.model, name);
      if (!info) continue; // counts such as MuJoCo's warnings: not a metric of the model
      const value = mv.value === null ? "undefined" : Number(mv.value).toPrecision(3);
      parts.push(`${htmlLabel(info, name, { unit: false })} = ${value}`
        + escapeHtml((mv.value === null ? "" : unitSuffix(info.unit)) + (mv.flag && mv.flag !== "ok" ? ` (${mv.flag})` : "")));
    }
    const text = el("span");
    setMarkup(text, parts.join(" · "));
    li.append(text);
    if (c.status === "stored") {
      const button = el("button", { type: "button", class: "cell-simulate" }, "Simulate");
      button.addEventListener("click", () => simulateClicked(c));
      li.append(" ", button);
    }
    return li;
  }));
}

/** Where the pending clicked cells' runs stand (the API's `progress.position` and `eta_s`):
 * " queued, 2 tasks ahead · 3 s left", or "" when none is known. */
function queueText() {
  const jobs = view.clicked.filter((c) => c.status === "pending" && c.job).map((c) => c.job);
  const queued = jobs.filter((j) => j.status === "queued" && j.progress && Number.isInteger(j.progress.position));
  const etas = jobs.map((j) => j.progress && j.progress.eta_s).filter((e) => Number.isFinite(e));
  const ahead = queued.length ? Math.min(...queued.map((j) => j.progress.position)) : null;
  const parts = [];
  if (ahead !== null) parts.push(ahead ? `queued, ${ahead} task${ahead > 1 ? "s" : ""} ahead` : "queued, next");
  if (etas.length) parts.push(etaText(Math.max(...etas)));
  return parts.length ? ` ${parts.join(" · ")}` : "";
}

/** The time unit's symbol of the runs (GET /api/models `time_unit_symbol` of their model). */
function timeSymbolOf(runs) {
  const m = runs.length ? modelInfo(catalog, runs[0].result.model) : null;
  return m ? m.time_unit_symbol : (runs.length ? runs[0].result.time_unit : "");
}

/** The trajectory panel: the clicked cells' runs and the compared ones. */
export function drawTrajectories() {
  const runs = view.clicked.filter((c) => c.result).map((c, k) => ({
    label: `${view.clicked.indexOf(c) + 1}: ${c.label}`, color: c.color, result: c.result, k,
  })).concat(panels.compare ? panels.compare.runs() : []);
  const div = $("traj");
  drawPaths(runs);
  if (!runs.length) {
    Plotly.purge(div);
    div.replaceChildren();
    return;
  }
  // A multi-joint body draws the joint type its map's metric is about (e.g. a FeTi amplitude,
  // Fig. 7.3), named in the metric's symbol or description; otherwise the figure's default.
  const spec = currentSpec();
  const metric = spec && metricInfo(catalog, spec.model, spec.metric);
  const model = modelInfo(catalog, runs[0].result.model);
  const names = (model && model.part_names) || {};
  const fig = trajectoryFigure(runs, { joint: jointOfMetric(metric, runs), timeSymbol: timeSymbolOf(runs),
                                       partName: (n) => names[n] || n.replace(/_/g, " ") });
  div.dataset.exportTitle = `Trajectories: ${runs.map((r) => r.label).join("; ")}`;
  div.dataset.exportName = spec ? `${mapFileName(spec)}_trajectories` : "trajectories";
  Plotly.react(div, fig.data, fig.layout, PLOT_CONFIG);
}

/** The body path panel (top and side view) of the runs whose result carries a `path`; hidden
 * when none does (a single joint's runs). */
function drawPaths(runs) {
  const panel = $("path-panel");
  const withPath = runs.filter((r) => hasPath(r.result));
  if (!withPath.length) {
    panel.hidden = true;
    for (const id of ["path-xy", "path-xz"]) Plotly.purge($(id));
    return;
  }
  panel.hidden = false; // shown first: plotly sizes a plot by its visible container
  const figs = pathFigures(withPath);
  const spec = currentSpec();
  for (const [id, view] of [["path-xy", "top view"], ["path-xz", "side view"]]) {
    $(id).dataset.exportTitle = `Body path, ${view}: ${withPath.map((r) => r.label).join("; ")}`;
    $(id).dataset.exportName = `${spec ? mapFileName(spec) : "runs"}_path_${view.replace(" ", "_")}`;
  }
  Plotly.react($("path-xy"), figs.xy.data, figs.xy.layout, SMALL_PLOT_CONFIG);
  Plotly.react($("path-xz"), figs.xz.data, figs.xz.layout, SMALL_PLOT_CONFIG);
}

/** The joint type ("ThC", "CFe", "FeTi", ... from the results' joint names "L1_FeTi") that
 * `metric`'s symbol or description names, or undefined. */
function jointOfMetric(metric, runs) {
  if (!metric) return undefined;
  const types = new Set();
  for (const r of runs) for (const n of r.result.joint_names || []) types.add(n.split("_").slice(1).join("_"));
  const words = `${metric.symbol || ""} ${metric.description || ""}`;
  return [...types].find((t) => t && new RegExp(`(^|[^A-Za-z])${t}([^A-Za-z]|$)`).test(words));
}

/** Forget the clicked cells (a new map, or the Clear button). */
export function clearTrajectories() {
  view.clicked = [];
  showProblems("traj-errors", null);
  drawCellMetrics();
  drawTrajectories();
  drawMap();
  setTrajStatus();
  saveUrl();
}
