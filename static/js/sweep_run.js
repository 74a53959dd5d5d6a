// Running a map: start (or join, or fetch from the server's cache) the sweep of a source and
// follow it, redrawing the map as its cells arrive.

import { api, watchSweep, isTerminal } from "./api.js";
import { modelInfo, metricInfo, plainSymbol, textLabel } from "./registry.js";
import { $, showProblems, sweepBody } from "./util.js";
import { etaText } from "./gallery.js";
import { catalog, view, panels, rememberDrawn, saveUrl } from "./page.js";
import { drawMap, progress, loadThesis, renderClaims } from "./map_panel.js";
import { drawCellMetrics, drawTrajectories, restorePendingPoints, setTrajStatus } from "./cells.js";
import { followMapModel } from "./place_joint.js";

const RESULT_REFRESH_MS = 700; // how often a running sweep's partial grid is re-read

let stopWatching = () => {};

/** "about 9 min" (a wait's order of magnitude: the queue ahead changes as it drains). */
export function aboutText(s) {
  if (s === null || s === undefined || !Number.isFinite(s)) return "";
  if (s < 60) return `about ${Math.max(1, Math.round(s))} s`;
  const m = Math.round(s / 60);
  return m < 60 ? `about ${m} min` : `about ${Math.floor(m / 60)} h ${m % 60} min`;
}

/** "Fig. 7.6A", "Fig. 7.6A and a beetle run", "Fig. 7.6A, Fig. 7.8A and 2 more". */
function aheadNames(ahead) {
  const names = ahead.map((a) => a.label);
  if (names.length <= 2) return names.join(" and ");
  return `${names.slice(0, 2).join(", ")} and ${names.length - 2} more`;
}

/** The Resume button of a stopped sweep (made once, in the progress box). */
function resumeButton() {
  let b = $("sweep-resume");
  if (!b) {
    b = document.createElement("button");
    b.type = "button";
    b.id = "sweep-resume";
    b.textContent = "Resume";
    b.title = "Compute the missing cells of this map (its finished cells are kept)";
    b.hidden = true;
    b.addEventListener("click", () => {
      b.hidden = true;
      if (view.source) runSweep(view.source, { keepOverlays: true });
    });
    $("sweep-progress").append(b);
  }
  return b;
}

/**
 * The progress box of the sweep shown: map_panel's bar and ETA, with a queued sweep's work
 * ahead ("after Fig. 7.6A: about 9 min", `p.ahead`, `p.wait_s`) and a stopped one's reason
 * and Resume button. `p`: {done, total, eta_s, wait_s, ahead}.
 */
function showProgress(p, status, error) {
  progress(p.done, p.total, status, p.eta_s);
  const stopped = status === "failed" || status === "cancelled";
  const resume = resumeButton();
  resume.hidden = !stopped;
  if (stopped) {
    $("sweep-progress").hidden = false;
    $("sweep-progress-label").textContent =
      `Sweep ${status} at ${p.done || 0} / ${p.total || "?"} cells: ${error || "no reason was given"}`;
    $("sweep-eta").textContent = "Resume computes only its missing cells.";
    return;
  }
  const ahead = p.ahead || [];
  if (status === "queued" && ahead.length) {
    const own = Number.isFinite(p.eta_s) && Number.isFinite(p.wait_s) ? p.eta_s - p.wait_s : null;
    $("sweep-eta").textContent = `Place ${ahead.length + 1} in the queue: after ${aheadNames(ahead)}: `
      + `${aboutText(p.wait_s) || "time not known yet"}`
      + (own !== null ? `, then ${aboutText(own)} for this map (ETA: ${etaText(p.eta_s)})` : "");
  }
}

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
  showProgress({ ...(job.progress || {}), done: 0 }, job.status, job.error);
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
      if (full.status === "failed" || full.status === "cancelled") {
        showProgress(full.progress || {}, full.status, full.error);
        showProblems("sweep-errors", { field: "", reason: full.error || `sweep ${full.status}` });
      }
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
    showProgress(ev, ev.status, ev.error);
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
    showProgress({ ...(job.progress || {}), eta_s: null }, job.status, job.error);
    await refresh(true);
    loadThesis(job.id);
    return;
  }
  follow(job.id, refresh);
}
