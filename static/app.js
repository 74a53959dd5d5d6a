// The dashboard: regime maps (presets or custom sweeps), the trajectories of clicked cells,
// "place my joint", and the 3D viewer. State that a URL can share lives in `view` and is
// written to the hash after every change.

import { api, ApiError, waitForJob, watchSweep, isTerminal } from "./js/api.js";
import { readState, writeState } from "./js/url_state.js";
import { mapFigure, cellIndexAt, cellAt, flagSummary } from "./js/map.js";
import { trajectoryFigure, PALETTE } from "./js/trajectories.js";
import { pathFigures, hasPath } from "./js/body_path.js";
import { CustomSweepForm, fillPresets } from "./js/sweep_form.js";
import { ViewerPanel } from "./js/viewer.js";
import { Gallery, etaText } from "./js/gallery.js";
import { ComparePanel, sourceKey } from "./js/compare.js";
import { modelInfo, paramInfo as registryParam, metricInfo, htmlLabel, textLabel, unitSuffix,
         replayOption, subscripted } from "./js/registry.js";

const $ = (id) => document.getElementById(id);
const PLOT_CONFIG = { displaylogo: false, responsive: true, modeBarButtonsToRemove: ["lasso2d", "select2d"] };
const RESULT_REFRESH_MS = 700; // how often a running sweep's partial grid is re-read
const REPLAY_FPS = 30; // frame rate of the replays recorded for clicked cells of models with replays

const catalog = { models: {}, stimuli: [], protocols: [], presets: [] };
// What the page shows; everything here but `sweep`'s job details goes into the URL.
const view = {
  source: null, // {preset, count} | {spec}
  sweep: null, // {id, status, result, done, total}
  clicked: [], // [{index, color, label, params, simId, result, status}]
  levels: [],
  joint: null, // {x, y, text}
  range: null, // map zoom [x0, x1, y0, y1]
  thesis: null, // GET /api/sweeps/ID/thesis of the map shown
  showThesis: true, // the thesis's layer is drawn
  ownSweep: null, // id of the sweep this page started (not joined): cancelled when another starts
};
let stopWatching = () => {};
let pendingPoints = []; // clicked cells to restore once the map's axes are known
let viewer = null;
let gallery = null;
let compare = null;
// The maps drawn on this page this visit, oldest first: [{source, spec}] (spec: the server's,
// with its defaults filled in), offered for a comparison over the same grid.
const drawn = [];

/** Remember a finished map (once per source; a source drawn again moves to the end). */
function rememberDrawn(source, spec) {
  const key = sourceKey(source);
  const at = drawn.findIndex((d) => sourceKey(d.source) === key);
  if (at >= 0) drawn.splice(at, 1);
  drawn.push({ source, spec });
  if (compare) compare.refresh();
}

// ---------- small helpers ----------

function showProblems(listId, err) {
  const ul = $(listId);
  ul.replaceChildren();
  if (!err) { ul.hidden = true; return; }
  const problems = err instanceof ApiError ? err.problems
    : err && err.reason ? [err] : [{ field: "", reason: String((err && err.message) || err) }];
  for (const p of problems) {
    const li = document.createElement("li");
    if (p.field) {
      const b = document.createElement("strong");
      b.textContent = p.field;
      li.append(b, `: ${p.reason}`);
    } else {
      li.textContent = p.reason;
    }
    ul.append(li);
  }
  ul.hidden = false;
}

function setStatus(text) {
  $("page-status").textContent = text;
}

/** The declaration of parameter `name` of the map's model (or of its stimulus). */
function paramInfo(model, name, spec = null) {
  return registryParam(catalog, model, name, spec && spec.stimulus ? spec.stimulus.kind : null);
}

/** An axis label like "η<sub>a</sub>" or "κ<sub>pass</sub> [mN mm/rad]". */
function labelOf(model, name, spec = null) {
  return htmlLabel(paramInfo(model, name, spec), name);
}

function shortLabel(model, params, spec = null) {
  return Object.entries(params).map(([k, v]) =>
    `${htmlLabel(paramInfo(model, k, spec), k, { unit: false })}=${Number(v).toPrecision(3)}`).join(", ");
}

function saveUrl() {
  const s = view.source || {};
  writeState({
    preset: s.preset || null,
    count: s.count || null,
    spec: s.spec || null,
    pts: view.clicked.map((c) => c.index),
    levels: view.levels,
    view: view.range,
    run: viewer ? viewer.selected : null,
    thesis: view.showThesis,
    cmp: compare ? compare.urlState() : null,
  });
}

// ---------- the map ----------

function currentSpec() {
  return view.sweep && view.sweep.result ? view.sweep.result.spec : null;
}

function drawMap() {
  const result = view.sweep && view.sweep.result;
  const div = $("map");
  if (!result) return;
  const spec = result.spec;
  const metric = metricInfo(catalog, spec.model, spec.metric);
  const fig = mapFigure(result, {
    finished: view.sweep.status === "done",
    label: (name) => labelOf(spec.model, name, spec),
    metricLabel: htmlLabel(metric, spec.metric, { unit: false }),
    isoLabel: (name) => htmlLabel(metricInfo(catalog, spec.model, name), name, { unit: false }),
    thesis: view.thesis,
    showThesis: view.showThesis,
    levels: view.levels,
    clicked: view.clicked,
    joint: view.joint,
    view: view.range,
    plotWidth: div.clientWidth - 130,
  });
  fig.layout.clickanywhere = true;
  Plotly.react(div, fig.data, fig.layout, PLOT_CONFIG);
  if (window.__firstMapMs === undefined) window.__firstMapMs = performance.now();
  if (!div.dataset.bound) {
    div.dataset.bound = "1";
    div.on("plotly_click", onMapClick);
    div.on("plotly_relayout", onMapRelayout);
  }
  $("map-title").innerHTML = mapTitle(spec);
  $("map-flags").textContent = flagSummary(result, view.sweep.status === "done");
  $("level-unit").textContent = unitSuffix(result.unit || (metric && metric.unit)).trim();
  for (const fmt of ["csv", "json"]) {
    const a = $(`map-download-${fmt}`);
    a.href = `/api/sweeps/${view.sweep.id}/result?format=${fmt}`;
    a.setAttribute("download", `sweep-${view.sweep.id}.${fmt}`);
    a.hidden = view.sweep.status !== "done";
  }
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

function progress(done, total, status, eta) {
  const box = $("sweep-progress");
  const bar = $("sweep-progress-bar");
  box.hidden = isTerminal(status) && status === "done";
  bar.max = Math.max(1, total || 1);
  bar.value = done || 0;
  const pct = total ? Math.round((100 * done) / total) : 0;
  const left = isTerminal(status) ? "" : etaText(eta);
  $("sweep-eta").textContent = left ? `ETA: ${left} (from the measured time per cell)`
    : isTerminal(status) ? "" : "ETA: once the first cells have been timed";
  $("sweep-progress-label").textContent = status === "queued" ? `Queued: ${total} cells…`
    : isTerminal(status) ? `Sweep ${status}` : `Computing: ${done} / ${total} cells (${pct}%)`;
}

/** The thesis's layer of the sweep shown (claims, and our regime labels once it is done). */
async function loadThesis(id) {
  try {
    const t = await api(`/api/sweeps/${id}/thesis`);
    if (!view.sweep || view.sweep.id !== id) return;
    view.thesis = t;
    renderClaims();
    drawMap();
  } catch { /* a map without its layer is still a map */ }
}

/** The list of the thesis's claims on the map shown, each with its quoted sentence. */
function renderClaims() {
  const ul = $("thesis-claims");
  ul.replaceChildren();
  const t = view.thesis;
  const claims = (t && t.claims) || [];
  for (const c of claims) {
    const li = document.createElement("li");
    const b = document.createElement("strong");
    b.textContent = `Thesis: ${c.label}`;
    const q = document.createElement("q");
    q.textContent = c.quote;
    const sec = document.createElement("span");
    sec.className = "hint";
    sec.textContent = ` (${c.section})`;
    li.append(b, " ", q, sec);
    ul.append(li);
  }
  const regimes = t && t.regimes;
  $("thesis-none").hidden = claims.length > 0;
  $("regime-criterion").textContent = regimes && regimes.labels.length
    ? `Our regime labels (${regimes.labels.map((r) => r.name).join(", ")}) are read off our map: ${regimes.criterion}.` : "";
}

/** Cancel the sweep this page started last, if it still runs (the workers are not left busy). */
async function cancelOwnSweep() {
  const id = view.ownSweep;
  view.ownSweep = null;
  if (!id || !view.sweep || view.sweep.id !== id || isTerminal(view.sweep.status)) return;
  try {
    await api(`/api/sweeps/${id}`, { method: "DELETE" });
  } catch { /* finished meanwhile */ }
}

/** Start (or fetch from the server's cache) the sweep of `source` and follow it. */
async function runSweep(source, { keepOverlays = false } = {}) {
  stopWatching();
  showProblems("sweep-errors", null);
  showProblems("custom-errors", null);
  const body = sweepBody(source);
  await cancelOwnSweep();
  let job;
  try {
    job = await api("/api/sweeps", { method: "POST", body });
  } catch (err) {
    showProblems(source.preset ? "sweep-errors" : "custom-errors", err);
    return;
  }
  // Only a sweep this page made is cancelled later: a joined one may be another page's.
  view.ownSweep = job.cached ? null : job.id;
  if (gallery) {
    gallery.mark(source.preset || null);
    gallery.poke();
  }
  if (!keepOverlays) {
    view.clicked = [];
    view.range = null;
    view.joint = null;
    drawTrajectories();
  }
  view.source = source;
  view.sweep = { id: job.id, status: job.status, result: null };
  view.thesis = null;
  renderClaims();
  saveUrl();
  progress(0, (job.progress || {}).total, job.status, (job.progress || {}).eta_s);
  if (source.preset) $("preset-select").value = source.preset;
  presetInfo();
  loadThesis(job.id);
  const id = job.id;
  let lastFetch = 0;
  let fetching = false;
  const refresh = async (final) => {
    if (fetching && !final) return;
    fetching = true;
    lastFetch = performance.now();
    try {
      const full = await api(`/api/sweeps/${id}`);
      if (!view.sweep || view.sweep.id !== id) return;
      view.sweep.status = full.status;
      if (full.result) {
        view.sweep.result = full.result;
        drawMap();
        restorePendingPoints();
        if (full.status === "done") rememberDrawn(source, full.result.spec);
      }
      if (full.status === "failed") showProblems("sweep-errors", { field: "", reason: full.error || "sweep failed" });
    } catch (err) {
      showProblems("sweep-errors", err);
    } finally {
      fetching = false;
    }
  };
  if (isTerminal(job.status)) {
    progress(job.progress && job.progress.done, job.progress && job.progress.total, job.status);
    await refresh(true);
    loadThesis(id);
    return;
  }
  refresh(false);
  stopWatching = watchSweep(id, (ev) => {
    if (!view.sweep || view.sweep.id !== id) return;
    progress(ev.done, ev.total, ev.status, ev.eta_s);
    if (isTerminal(ev.status)) {
      view.sweep.status = ev.status;
      refresh(true).then(() => loadThesis(id));
      if (gallery) gallery.poke();
      if (ev.status !== "done") showProblems("sweep-errors", { field: "", reason: ev.error || `sweep ${ev.status}` });
    } else if (performance.now() - lastFetch > RESULT_REFRESH_MS) {
      refresh(false);
    }
  });
}

// ---------- clicked cells and their trajectories ----------

function onMapClick(ev) {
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

function restorePendingPoints() {
  if (!pendingPoints.length || !view.sweep.result) return;
  const pts = pendingPoints;
  pendingPoints = [];
  for (const index of pts) addClicked(index);
}

function nextColour() {
  const used = new Set(view.clicked.map((c) => c.color));
  return PALETTE.find((c) => !used.has(c)) || PALETTE[view.clicked.length % PALETTE.length];
}

async function addClicked(index) {
  const result = view.sweep.result;
  const sweepId = view.sweep.id;
  const cell = cellAt(result, index);
  const model = result.spec.model;
  const entry = { index, color: nextColour(), params: cell.params, label: shortLabel(model, cell.params, result.spec),
                  status: "pending", result: null };
  view.clicked.push(entry);
  drawMap();
  saveUrl();
  setTrajStatus();
  try {
    const request = await api(`/api/sweeps/${sweepId}/cells/${index}`);
    // A model with replays records one only when asked (its replay option is null by default).
    const replay = replayOption(modelInfo(catalog, request.model));
    if (replay) request.options = { ...(request.options || {}), [replay.name]: REPLAY_FPS };
    const job = await api("/api/simulations", { method: "POST", body: request });
    entry.simId = job.id;
    const done = isTerminal(job.status) && job.result ? job
      : await waitForJob(`/api/simulations/${job.id}`);
    if (!view.clicked.includes(entry)) return; // cleared meanwhile
    if (done.status !== "done") throw new ApiError(0, [{ field: "", reason: done.error || `simulation ${done.status}` }]);
    entry.result = done.result;
    entry.status = "done";
    drawTrajectories();
    if (viewer) {
      viewer.noteRun(done);
      viewer.useCell(request);
      // A run with a replay plays in the 3D view at once (its panels follow the replay).
      if (done.result && done.result.has_replay) {
        viewer.refreshRuns();
        viewer.replay(job.id, { play: true });
      }
    }
  } catch (err) {
    entry.status = "failed";
    showProblems("traj-errors", err);
  }
  setTrajStatus();
}

function setTrajStatus() {
  const pending = view.clicked.filter((c) => c.status === "pending").length;
  const n = view.clicked.length;
  $("traj-status").textContent = !n ? "Click a point on the map."
    : pending ? `Simulating ${pending} of ${n} clicked cell${n > 1 ? "s" : ""}…`
    : `${n} trajectory${n > 1 ? "ies" : ""}.`.replace("trajectoryies", "trajectories");
}

function drawTrajectories() {
  const runs = view.clicked.filter((c) => c.result).map((c, k) => ({
    label: `${view.clicked.indexOf(c) + 1}: ${c.label}`, color: c.color, result: c.result, k,
  })).concat(compare ? compare.runs() : []);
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
  const fig = trajectoryFigure(runs, { joint: jointOfMetric(metric, runs) });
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
  Plotly.react($("path-xy"), figs.xy.data, figs.xy.layout, PLOT_CONFIG);
  Plotly.react($("path-xz"), figs.xz.data, figs.xz.layout, PLOT_CONFIG);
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

function clearTrajectories() {
  view.clicked = [];
  showProblems("traj-errors", null);
  drawTrajectories();
  drawMap();
  setTrajStatus();
  saveUrl();
}

// ---------- overlays ----------

function renderLevels() {
  const ul = $("level-list");
  ul.replaceChildren();
  view.levels.forEach((level, k) => {
    const li = document.createElement("li");
    const b = document.createElement("button");
    b.type = "button";
    b.className = "chip";
    b.textContent = `${level} ×`;
    b.setAttribute("aria-label", `Remove contour at ${level}`);
    b.addEventListener("click", () => {
      view.levels.splice(k, 1);
      renderLevels();
      drawMap();
      saveUrl();
    });
    li.append(b);
    ul.append(li);
  });
}

async function placeJoint(ev) {
  ev.preventDefault();
  showProblems("scale-errors", null);
  const physical = {};
  for (const input of $("scale-form").querySelectorAll("input")) physical[input.name] = Number(input.value);
  const spec = currentSpec();
  // The groups of the map's model where it is a nondimensional one; else the server's default.
  const mapModel = spec && modelInfo(catalog, spec.model);
  const body = mapModel && mapModel.kind === "nondimensional" ? { model: spec.model, physical } : { physical };
  let groups, model;
  try {
    ({ groups, model } = await api("/api/scale", { method: "POST", body }));
  } catch (err) {
    showProblems("scale-errors", err);
    return;
  }
  const tbody = $("scale-groups").querySelector("tbody");
  tbody.replaceChildren();
  for (const [name, value] of Object.entries(groups)) {
    const tr = document.createElement("tr");
    const th = document.createElement("th");
    th.scope = "row";
    th.innerHTML = htmlLabel(paramInfo(model, name), name, { unit: false });
    const td = document.createElement("td");
    td.textContent = Number(value).toPrecision(4);
    tr.append(th, td);
    tbody.append(tr);
  }
  $("scale-groups").hidden = false;
  const names = spec ? spec.axes.map((a) => a.name) : [];
  if (names.length && names.every((n) => n in groups)) {
    const at = (label) => names.map((n) => `${label(paramInfo(model, n), n, { unit: false })} = ${Number(groups[n]).toPrecision(3)}`);
    view.joint = { x: groups[names[0]], y: names.length > 1 ? groups[names[1]] : null, text: at(htmlLabel).join("<br>") };
    $("scale-note").textContent = `Marked on the map at ${at(textLabel).join(", ")}.`;
  } else {
    view.joint = null;
    $("scale-note").textContent = spec ? `The map's axes (${names.join(", ")}) are not among these groups.` : "";
  }
  drawMap();
}

// ---------- start-up ----------

async function loadCatalog() {
  const [models, presets] = await Promise.all([api("/api/models"), api("/api/presets")]);
  for (const m of models.models) catalog.models[m.name] = m;
  catalog.stimuli = models.stimuli || [];
  catalog.protocols = models.protocols || [];
  catalog.presets = presets.presets || [];
  catalog.reference = presets.reference;
  catalog.readings = models.readings || [];
}

function presetInfo() {
  const p = catalog.presets.find((q) => q.name === $("preset-select").value);
  const metric = p && metricInfo(catalog, p.model, p.metric);
  const m = p && modelInfo(catalog, p.model);
  $("preset-info").textContent = p
    ? `${p.caption} · ${p.n_cells} cells · ${textLabel(metric, p.metric)} · ${m ? m.description : ""}` : "";
}

function sweepBody(source) {
  return source.preset ? { preset: source.preset, ...(source.count ? { count: source.count } : {}) }
    : { spec: source.spec };
}

async function main() {
  try {
    await loadCatalog();
  } catch (err) {
    showProblems("sweep-errors", err);
    setStatus("The API is not answering.");
    return;
  }
  fillPresets($("preset-select"), catalog.presets);
  $("preset-select").addEventListener("change", presetInfo);
  const form = new CustomSweepForm(catalog);
  viewer = new ViewerPanel({ onSelect: () => saveUrl(), catalog });
  gallery = new Gallery($("gallery-list"), {
    onPick: (name) => {
      $("preset-count").value = "";
      runSweep({ preset: name });
      $("map").scrollIntoView({ block: "nearest" });
    },
  });
  compare = new ComparePanel({ catalog, current: () => view.source, onChange: () => saveUrl(),
                               drawn: () => drawn, shownSpec: () => currentSpec(),
                               paramLabel: (model, name, spec) => labelOf(model, name, spec),
                               metricLabel: (model, name) => htmlLabel(metricInfo(catalog, model, name), name, { unit: false }),
                               onRuns: () => drawTrajectories() });
  $("thesis-toggle").addEventListener("change", (ev) => {
    view.showThesis = ev.target.checked;
    drawMap();
    saveUrl();
  });

  $("preset-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const count = $("preset-count").value ? Number($("preset-count").value) : null;
    runSweep({ preset: $("preset-select").value, count });
  });
  $("preset-edit").addEventListener("click", () => {
    const p = catalog.presets.find((q) => q.name === $("preset-select").value);
    if (!p) return;
    form.load(p.spec);
    $("custom-card").open = true;
    $("custom-model").focus();
  });
  $("custom-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    let spec;
    try {
      spec = form.spec();
    } catch (err) {
      showProblems("custom-errors", err);
      return;
    }
    runSweep({ spec });
  });
  $("level-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const v = Number($("level-input").value);
    if (!Number.isFinite(v) || view.levels.includes(v)) return;
    view.levels.push(v);
    renderLevels();
    drawMap();
    saveUrl();
  });
  $("traj-clear").addEventListener("click", clearTrajectories);
  $("scale-form").addEventListener("submit", placeJoint);

  // Restore a shared view, or show the chapter 6 map the thesis opens with.
  const state = readState();
  view.levels = state.levels;
  view.range = state.view;
  view.showThesis = state.thesis;
  $("thesis-toggle").checked = state.thesis;
  renderLevels();
  gallery.refresh();
  let source = null;
  if (state.preset && catalog.presets.some((p) => p.name === state.preset)) {
    source = { preset: state.preset, count: state.count };
    $("preset-select").value = state.preset;
    if (state.count) $("preset-count").value = state.count;
  } else if (state.spec) {
    source = { spec: state.spec };
    try {
      form.load(state.spec);
      $("custom-card").open = true;
    } catch { /* a spec the form cannot show still runs */ }
  } else if (!state.any) {
    // A first visit: the reference map of chapter 6, drawn at once (no URL state to restore).
    const ref = catalog.reference;
    if (catalog.presets.some((p) => p.name === ref)) source = { preset: ref };
  }
  presetInfo();
  setStatus(`${catalog.presets.length} thesis maps, ${Object.keys(catalog.models).length} models.`);
  const viewerReady = viewer.init().then(() => {
    if (state.run) return viewer.replay(state.run);
    return null;
  });
  if (source) {
    pendingPoints = state.pts;
    await runSweep(source, { keepOverlays: true });
  }
  if (state.cmp) compare.restore(state.cmp);
  await viewerReady;
  window.__dashboardReady = true;
}

// For tests and for sharing: what the page shows, in plain data.
window.dashboardState = () => ({
  source: view.source,
  sweepId: view.sweep && view.sweep.id,
  sweepStatus: view.sweep && view.sweep.status,
  clicked: view.clicked.map((c) => ({ index: c.index, status: c.status, simId: c.simId || null })),
  levels: [...view.levels],
  run: viewer ? viewer.selected : null,
  url: window.location.href,
  showThesis: view.showThesis,
  thesis: view.thesis,
  compare: compare ? compare.state() : null,
  drawn: drawn.map((d) => d.source),
  firstMapMs: window.__firstMapMs ?? null,
});

main();
