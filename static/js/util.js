// What the dashboard's panels share: DOM look-ups, the plotly configuration, the error lists
// next to each form, the POST /api/sweeps body of a map's source and the simulation of one
// cell of a sweep.

import { api, ApiError, waitForJob, isTerminal } from "./api.js";

export const $ = (id) => document.getElementById(id);

/** A file name from words: letters, digits, ".", "_", "-" (the rest "_"), at most 100 characters. */
export function fileName(...parts) {
  const text = parts.filter((p) => p !== null && p !== undefined && p !== "").join("_");
  return text.normalize("NFKD").replace(/<[^>]*>/g, "").replace(/[^A-Za-z0-9_.-]+/g, "_")
    .replace(/_+/g, "_").replace(/^[_.]+|[_.]+$/g, "").slice(0, 100) || "figure";
}

/** The title a figure exports with: its `data-export-title` (plotly markup), else its label. */
const exportTitle = (gd) => gd.dataset.exportTitle || gd.getAttribute("aria-label") || "";

/** `text` broken into lines of about `width` characters at spaces (plotly titles do not wrap). */
function wrapped(text, width = 90) {
  const lines = [];
  let line = "";
  for (const word of String(text).split(" ")) {
    const visible = (line + " " + word).replace(/<[^>]*>/g, "");
    if (line && visible.length > width) { lines.push(line); line = word; } else { line = line ? `${line} ${word}` : word; }
  }
  if (line) lines.push(line);
  return lines;
}

/** Save plot `gd` as `format` ("png", "svg") with its title above it, on white, named by its
 * `data-export-name` (plotly's downloadImage on a copy of the figure: the page is unchanged). */
export function downloadFigure(gd, format) {
  const lines = wrapped(exportTitle(gd));
  const top = 24 + 18 * lines.length;
  const margin = { ...((gd.layout && gd.layout.margin) || {}) };
  margin.t = (margin.t ?? 20) + top;
  const layout = {
    ...gd.layout, margin, paper_bgcolor: "white",
    title: { text: lines.join("<br>"), x: 0.01, xanchor: "left", y: 1 - 8 / (gd.clientHeight + top), yanchor: "top",
             font: { size: 14 } },
  };
  return Plotly.downloadImage({ data: gd.data, layout }, {
    format, filename: gd.dataset.exportName || fileName(gd.id), width: gd.clientWidth, height: gd.clientHeight + top,
  });
}

const exportButton = (format, icon) => ({
  name: `download-${format}`, title: `Download as ${format.toUpperCase()} (with its title)`, icon,
  click: (gd) => downloadFigure(gd, format),
});

// Every plot: no lasso, no plotly logo; its own PNG and SVG buttons (with the figure's title)
// replace plotly's camera button, which saves the plot alone.
export const PLOT_CONFIG = {
  displaylogo: false, responsive: true, modeBarButtonsToRemove: ["lasso2d", "select2d", "toImage"],
  modeBarButtonsToAdd: typeof Plotly === "undefined" ? []
    : [exportButton("png", Plotly.Icons.camera), exportButton("svg", Plotly.Icons.disk)],
};

// A small plot (a path view, a gait diagram): its toolbar only resets the view and exports, so
// it fits beside the plot's title instead of over it.
export const SMALL_PLOT_CONFIG = {
  ...PLOT_CONFIG,
  modeBarButtonsToRemove: [...PLOT_CONFIG.modeBarButtonsToRemove, "zoom2d", "pan2d", "zoomIn2d", "zoomOut2d",
                           "autoScale2d", "toggleSpikelines", "hoverClosestCartesian", "hoverCompareCartesian"],
};

/** A new element with attributes and, if given, text. */
export function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

/** Show `err` (an ApiError, a {field, reason} or anything thrown) in the list `listId`; none
 * hides it. */
export function showProblems(listId, err) {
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

/** A map's source as one string: {preset, count} (count null when the figure's own) or {spec}. */
export function sourceKey(source) {
  if (!source) return "";
  return source.preset ? JSON.stringify({ preset: source.preset, count: source.count || null })
    : JSON.stringify({ spec: source.spec });
}

/** The POST /api/sweeps body of a source ({preset, count} | {spec}). */
export function sweepBody(source) {
  return source.preset ? { preset: source.preset, ...(source.count ? { count: source.count } : {}) }
    : { spec: source.spec };
}

/**
 * Simulate cell `index` of sweep `sweepId` as a single run: GET its request, POST it (with
 * `options` added) and wait. `onJob(job)` hears of the simulation once it is accepted, and
 * `onUpdate(job)` of each poll while it waits (its queue position and ETA in `progress`).
 * Resolves {request, job, done} (done: the finished simulation); throws an ApiError when the
 * run does not finish.
 */
export async function simulateCell(sweepId, index, { options = null, onJob = null, onUpdate = null } = {}) {
  const request = await api(`/api/sweeps/${sweepId}/cells/${index}`);
  if (options) request.options = { ...(request.options || {}), ...options };
  const job = await api("/api/simulations", { method: "POST", body: request });
  if (onJob) onJob(job);
  const done = isTerminal(job.status) && job.result ? job
    : await waitForJob(`/api/simulations/${job.id}`, { onUpdate });
  if (done.status !== "done") throw new ApiError(0, [{ field: "", reason: done.error || `simulation ${done.status}` }]);
  return { request, job, done };
}
