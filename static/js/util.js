// What the dashboard's panels share: DOM look-ups, the plotly configuration, the error lists
// next to each form, the POST /api/sweeps body of a map's source and the simulation of one
// cell of a sweep.

import { api, ApiError, waitForJob, isTerminal } from "./api.js";

export const $ = (id) => document.getElementById(id);

export const PLOT_CONFIG = { displaylogo: false, responsive: true, modeBarButtonsToRemove: ["lasso2d", "select2d"] };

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
