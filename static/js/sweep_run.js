// Running a map: start (or join, or fetch from the server's cache) the sweep of a source and
// follow it, redrawing the map as its cells arrive.

import { api, watchSweep, isTerminal } from "./api.js";
import { modelInfo, metricInfo, plainSymbol, textLabel } from "./registry.js";
import { $, showProblems, sweepBody } from "./util.js";
import { catalog, view, panels, rememberDrawn, saveUrl } from "./page.js";
import { drawMap, progress, loadThesis, renderClaims } from "./map_panel.js";
import { drawCellMetrics, drawTrajectories, restorePendingPoints, setTrajStatus } from "./cells.js";
import { followMapModel } from "./place_joint.js";

const RESULT_REFRESH_MS = 700; // how often a running sweep's partial grid is re-read

let stopWatching = () => {};

/** The line under the preset <select>: its caption, size, metric and model. */
export function presetInfo() {
  const p = catalog.presets.find((q) => q.name === $("preset-select").value);
  const metric = p && metricInfo(catalog, p.model, p.metric);
  const m = p && modelInfo(catalog, p.model);
  $("preset-info").textContent = p
    ? plainSymbol(`${p.caption} · ${p.n_cells} cells · ${textLabel(metric, p.metric)} · ${m ? m.description : ""}`) : "";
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

/** POST the sweep of `source` (after cancelling this page's last one); null when refused. */
async function submit(source) {
  stopWatching();
  showProblems("sweep-errors", null);
  showProblems("custom-errors", null);
  const body = sweepBody(source);
  await cancelOwnSweep();
  try {
    return await api("/api/sweeps", { method: "POST", body });
  } catch (err) {
    showProblems(source.preset ? "sweep-errors" : "custom-errors", err);
    return null;
  }
}

/** Show the accepted sweep `job` of `source` (its overlays reset unless kept). */
function showJob(source, job, keepOverlays) {
  // Only a sweep this page made is cancelled later: a joined one may be another page's.
  view.ownSweep = job.cached ? null : job.id;
  if (panels.gallery) {
    panels.gallery.mark(source.preset || null);
    panels.gallery.poke();
  }
  if (!keepOverlays) {
    view.clicked = [];
    view.range = null;
    view.joint = null;
    drawTrajectories();
    drawCellMetrics(); // nor another map's stored metrics
    setTrajStatus(); // the panel belongs to its map: no count of another map's runs
  }
  if (panels.conditions) panels.conditions.hide();
  view.source = source;
  view.sweep = { id: job.id, status: job.status, result: null };
  view.thesis = null;
  renderClaims();
  saveUrl();
  progress(0, (job.progress || {}).total, job.status, (job.progress || {}).eta_s);
  if (source.preset) $("preset-select").value = source.preset;
  presetInfo();
  loadThesis(job.id);
}

/** A function that re-reads sweep `id`'s result (at most one read at a time unless final). */
function resultReader(source, id) {
  let fetching = false;
  const read = async (final) => {
    if (fetching && !final) return;
    fetching = true;
    read.last = performance.now();
    try {
      const full = await api(`/api/sweeps/${id}`);
      if (!view.sweep || view.sweep.id !== id) return;
      view.sweep.status = full.status;
      if (full.result) {
        view.sweep.result = full.result;
        followMapModel(full.result.spec.model);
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
  read.last = 0;
  return read;
}

/** Follow running sweep `id`: progress, partial maps, and the final result. */
function follow(id, refresh) {
  refresh(false);
  stopWatching = watchSweep(id, (ev) => {
    if (!view.sweep || view.sweep.id !== id) return;
    progress(ev.done, ev.total, ev.status, ev.eta_s);
    if (isTerminal(ev.status)) {
      view.sweep.status = ev.status;
      refresh(true).then(() => loadThesis(id));
      if (panels.gallery) panels.gallery.poke();
      if (ev.status !== "done") showProblems("sweep-errors", { field: "", reason: ev.error || `sweep ${ev.status}` });
    } else if (performance.now() - refresh.last > RESULT_REFRESH_MS) {
      refresh(false);
    }
  });
}

/** Start (or fetch from the server's cache) the sweep of `source` and follow it. */
export async function runSweep(source, { keepOverlays = false } = {}) {
  const job = await submit(source);
  if (!job) return;
  showJob(source, job, keepOverlays);
  const refresh = resultReader(source, job.id);
  if (isTerminal(job.status)) {
    progress(job.progress && job.progress.done, job.progress && job.progress.total, job.status);
    await refresh(true);
    loadThesis(job.id);
    return;
  }
  follow(job.id, refresh);
}
