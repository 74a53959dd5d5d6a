// The linked trajectory panel: joint angle, activations and torque of the clicked cells,
// one colour per run, overlaid on one time axis (from the earliest start to the latest end of
// the runs, whatever their lengths). Each panel's range comes from the runs' steady state (the
// samples after STEADY_FROM of each run's duration) of the runs that are not flagged; a sample
// outside it (the opening torque spike) is clipped and marked by a triangle at the panel's
// edge, its value on hover. A flagged run (unbounded, non-finite, ...) is drawn faint, named
// with its flag in the legend and left out of the ranges.

import { escapeHtml, unitSuffix } from "./registry.js";

export const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
                        "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f"];

const MAX_POINTS = 4000; // per trace; the SVG stays responsive and the shape is unchanged
/** The steady state of a run: its samples after this fraction of its duration. */
export const STEADY_FROM = 0.5;
const RANGE_PAD = 0.08; // of the steady span, above and below
const MAX_CLIP_MARKS = 40; // per trace: the largest excursions beyond the range

function stride(n) {
  return Math.max(1, Math.ceil(n / MAX_POINTS));
}

function thin(arr, s) {
  if (!arr || s === 1) return arr;
  const out = [];
  for (let k = 0; k < arr.length; k += s) out.push(arr[k]);
  return out;
}

/**
 * What to draw of a result: {t, angle, angleName, a_fl, a_ext, torque, torqueUnit}. A
 * whole-body beetle run has 18 joints: the L1 joint of type `joint` ("ThC", "CFe", "FeTi")
 * stands for it, with that joint's flexor/extensor-side activations.
 */
export function seriesOf(result, joint = "CFe", partName = (n) => n) {
  if (Array.isArray(result.theta_deg) && !Array.isArray(result.theta_deg[0])) {
    return { t: result.t, angle: result.theta_deg, angleName: "θ", a_fl: result.a_fl, a_ext: result.a_ext,
             torque: result.torque, torqueUnit: result.torque_unit };
  }
  const rows = result.joint_deg || result.theta_deg || [];
  const names = result.joint_names || [];
  let col = names.findIndex((n) => n.endsWith(`_${joint}`));
  if (col < 0) col = 0;
  const act = result.activation; // (n, 18, 2): flexor side, extensor side
  const side = (k) => (Array.isArray(act) ? act.map((row) => (row[col] || [])[k]) : undefined);
  const target = Array.isArray(result.target_deg) ? result.target_deg.map((row) => row.flat()[col]) : undefined;
  // The run's stance metrics: the duty factor of each leg.
  const duty = result.metrics && result.metrics.duty_factor;
  return { t: result.t_joint || result.t, angle: rows.map((row) => row.flat()[col]),
           angleName: names[col] ? partName(names[col]) : `joint ${col}`, a_fl: side(0), a_ext: side(1), target, duty };
}

const ACT_LABEL = { a_ext: "A<sup>ext</sup>", a_fl: "A<sup>fl</sup>" };

const AXIS_OF = { theta: "y", act: "y2", torque: "y3" };

/** The vertical domain of each panel (theta twice the height of the others). */
function panelDomains(panels) {
  const gap = 0.06;
  const weights = { theta: 2, act: 1, torque: 1 };
  const total = panels.reduce((sum, p) => sum + weights[p], 0);
  const usable = 1 - gap * (panels.length - 1);
  const domains = {};
  let top = 1;
  for (const p of panels) {
    const h = (usable * weights[p]) / total;
    domains[p] = [Math.max(0, top - h), top];
    top -= h + gap;
  }
  return domains;
}

/** The traces of one run: its angle (and target), activations and torque, thinned. */
function runTraces(run, sr, { hasAct, hasTorque }) {
  const out = [];
  const s = stride((sr.t || []).length);
  const t = thin(sr.t, s);
  const group = run.label;
  const flag = flagOf(run.result);
  const line = (extra) => ({ type: "scatter", mode: "lines", x: t, legendgroup: group, showlegend: false,
                             ...(flag ? { opacity: 0.45 } : {}), ...extra });
  out.push(line({
    y: thin(sr.angle, s), name: flag ? `${run.label} (${escapeHtml(flag)}: left out of the ranges)` : run.label,
    showlegend: true,
    line: { color: run.color, width: 1.8, dash: run.dash || "solid" }, yaxis: AXIS_OF.theta,
    hovertemplate: `${sr.angleName} = %{y:.2f}°<extra>${run.label}</extra>`,
  }));
  if (Array.isArray(sr.target)) {
    out.push(line({
      y: thin(sr.target, s), name: `${sr.angleName} target ${run.label}`, yaxis: AXIS_OF.theta,
      line: { color: run.color, width: 1.2, dash: "dash" },
      hovertemplate: `${sr.angleName} target = %{y:.2f}°<extra>${run.label}</extra>`,
    }));
  }
  for (const [key, dash] of hasAct ? [["a_ext", "solid"], ["a_fl", "dot"]] : []) {
    if (!Array.isArray(sr[key])) continue;
    out.push(line({
      y: thin(sr[key], s), name: `${key} ${run.label}`, yaxis: AXIS_OF.act, line: { color: run.color, width: 1.2, dash },
      hovertemplate: `${ACT_LABEL[key]} = %{y:.3f}<extra>${run.label}</extra>`,
    }));
  }
  if (hasTorque && Array.isArray(sr.torque)) {
    out.push(line({
      y: thin(sr.torque, s), name: `torque ${run.label}`, yaxis: AXIS_OF.torque, line: { color: run.color, width: 1.2 },
      hovertemplate: `T = %{y:.3g}<extra>${run.label}</extra>`,
    }));
  }
  return out;
}

/** A run's flag in words ("unbounded", "not periodic"), or "" when it is ok. */
export function flagOf(result) {
  const name = (result && result.flag_name) || "ok";
  return name === "ok" ? "" : name.replace(/_/g, " ");
}

/** The arrays each panel draws of a run's series. */
const PANEL_SERIES = { theta: (sr) => [sr.angle, sr.target], act: (sr) => [sr.a_ext, sr.a_fl], torque: (sr) => [sr.torque] };

/**
 * A panel's range [lo, hi] from the steady state (t after STEADY_FROM of each run's span) of
 * the series `pick(sr)` of the runs not flagged (`ok[k]`), padded by RANGE_PAD of the span; a
 * flat steady state gets a span of 1 % of its size (or 1). null when nothing is finite there.
 */
export function steadyRange(series, ok, pick) {
  let lo = Infinity;
  let hi = -Infinity;
  series.forEach((sr, k) => {
    const t = sr.t || [];
    if (!ok[k] || !t.length) return;
    const from = t[0] + STEADY_FROM * (t[t.length - 1] - t[0]);
    for (const arr of pick(sr)) {
      if (!Array.isArray(arr)) continue;
      for (let i = 0; i < arr.length; i++) {
        const v = arr[i];
        if (t[i] < from || v === null || !Number.isFinite(v)) continue;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
  });
  if (!(hi >= lo)) return null;
  const span = hi - lo || Math.max(Math.abs(hi) * 0.01, 1);
  return [lo - RANGE_PAD * span, hi + RANGE_PAD * span];
}

/**
 * Where `arr` (at times `t`) leaves [lo, hi]: one mark per excursion, at its extreme sample,
 * {t, v, above}; the MAX_CLIP_MARKS farthest kept.
 */
export function clippedPeaks(t, arr, [lo, hi]) {
  const out = [];
  let cur = null;
  for (let i = 0; i <= arr.length; i++) {
    const v = i < arr.length ? arr[i] : null;
    const side = v === null || !Number.isFinite(v) ? 0 : v > hi ? 1 : v < lo ? -1 : 0;
    if (cur && side !== cur.side) { out.push(cur.mark); cur = null; }
    if (!side) continue;
    const far = side > 0 ? v - hi : lo - v;
    if (!cur) cur = { side, mark: { t: t[i], v, above: side > 0, far } };
    else if (far > cur.mark.far) cur.mark = { t: t[i], v, above: side > 0, far };
  }
  return out.sort((a, b) => b.far - a.far).slice(0, MAX_CLIP_MARKS).sort((a, b) => a.t - b.t);
}

/** The marks of one panel's clipped samples of the runs not flagged: triangles at the edge. */
function clipTraces(runs, series, ok, panel, range) {
  const out = [];
  series.forEach((sr, k) => {
    if (!ok[k]) return;
    for (const arr of PANEL_SERIES[panel](sr)) {
      if (!Array.isArray(arr)) continue;
      const marks = clippedPeaks(sr.t, arr, range);
      if (!marks.length) continue;
      out.push({
        type: "scatter", mode: "markers", x: marks.map((m) => m.t), y: marks.map((m) => (m.above ? range[1] : range[0])),
        yaxis: AXIS_OF[panel], legendgroup: runs[k].label, showlegend: false, cliponaxis: false,
        name: `clipped ${runs[k].label}`, customdata: marks.map((m) => m.v),
        marker: { symbol: marks.map((m) => (m.above ? "triangle-up" : "triangle-down")), size: 8, color: runs[k].color },
        hovertemplate: `clipped: %{customdata:.3g}<extra>${runs[k].label}</extra>`,
      });
    }
  });
  return out;
}

const note = (x, y, xanchor, text, color = "#555") => ({
  xref: "paper", yref: "paper", x, y, xanchor, yanchor: "bottom", showarrow: false, font: { size: 10, color }, text,
});

/** The notes above the panels: which line is which, and a body run's duty factors. */
function annotationsOf(series, domains, hasAct) {
  const out = [];
  if (hasAct) out.push(note(1, domains.act[1], "right", "solid: A<sup>ext</sup>, dotted: A<sup>fl</sup>"));
  const targets = series.filter((sr) => Array.isArray(sr.target));
  if (!targets.length) return out;
  out.push(note(1, 1, "right", `solid: ${targets[0].angleName}, dashed: its target`));
  const duty = series.find((sr) => sr.duty);
  if (duty) {
    const text = Object.entries(duty.duty).map(([leg, d]) => `${leg} ${Number(d).toFixed(2)}`).join("  ");
    out.push({ ...note(0, 1, "left", `duty factor: ${text}`, "#333"), yshift: 15 });
  }
  return out;
}

/** The figure of `runs` ([{label, color, result}]); `joint`: which beetle joint to draw;
 * `timeSymbol`: the runs' time unit as written (GET /api/models `time_unit_symbol`);
 * `partName(code)`: a joint's name in words (GET /api/models `part_names`). */
export function trajectoryFigure(runs, { joint = "CFe", timeSymbol = "", partName = (n) => n } = {}) {
  const series = runs.map((r) => seriesOf(r.result, joint, partName));
  const hasTorque = series.some((s) => Array.isArray(s.torque) && s.torque.length);
  const hasAct = series.some((s) => Array.isArray(s.a_fl) || Array.isArray(s.a_ext));
  const panels = ["theta", ...(hasAct ? ["act"] : []), ...(hasTorque ? ["torque"] : [])];
  const domains = panelDomains(panels);
  const data = runs.flatMap((run, k) => runTraces(run, series[k], { hasAct, hasTorque }));
  const torqueUnit = (series.find((s) => s.torqueUnit) || {}).torqueUnit;
  // The ranges: each panel's from the steady state of the runs not flagged (all runs when
  // every one is flagged), samples beyond it marked; one time axis over every run.
  const flagged = runs.map((r) => !!flagOf(r.result));
  const ok = flagged.every(Boolean) ? flagged.map(() => true) : flagged.map((f) => !f);
  const ranges = {};
  for (const p of panels) {
    ranges[p] = steadyRange(series, ok, PANEL_SERIES[p]);
    if (p === "act" && ranges[p]) ranges[p] = [Math.min(0, ranges[p][0]), ranges[p][1]];
    if (ranges[p]) data.push(...clipTraces(runs, series, ok, p, ranges[p]));
  }
  const ends = series.flatMap((sr) => (sr.t && sr.t.length ? [sr.t[0], sr.t[sr.t.length - 1]] : []));
  const tRange = ends.length ? [Math.min(...ends), Math.max(...ends)] : null;
  const ranged = (p, axis) => (ranges[p] ? { ...axis, range: ranges[p], autorange: false } : axis);
  const layout = {
    margin: { l: 60, r: 15, t: 10, b: 45 },
    showlegend: true,
    legend: { orientation: "h", y: -0.12, yanchor: "top", font: { size: 11 } },
    hovermode: "x unified",
    font: { family: "system-ui, sans-serif", size: 12 },
    paper_bgcolor: "rgba(0,0,0,0)",
    // Tick labels set off their axes: the corner's first t and the lowest panel's first value
    // would otherwise touch.
    xaxis: { title: { text: timeSymbol ? `t [${timeSymbol}]` : "t" }, anchor: AXIS_OF[panels[panels.length - 1]],
             zeroline: false, ticklabelstandoff: 4, ...(tRange && tRange[1] > tRange[0] ? { range: tRange } : {}) },
    yaxis: ranged("theta", { title: { text: "θ [deg]" }, domain: domains.theta, zeroline: false, ticklabelstandoff: 4 }),
  };
  if (hasAct) {
    layout.yaxis2 = ranged("act", { title: { text: "A [1]" }, domain: domains.act, anchor: "x", zeroline: false,
                                    rangemode: "tozero", ticklabelstandoff: 4 });
  }
  if (hasTorque) {
    layout.yaxis3 = ranged("torque", { title: { text: `T${unitSuffix(torqueUnit)}` }, domain: domains.torque, anchor: "x",
                                       zeroline: false, ticklabelstandoff: 4 });
  }
  const annotations = annotationsOf(series, domains, hasAct);
  // What the triangles are, once, in the gap above the first panel below the angle's that has
  // some (the activations' or the torque's; right, where an opening spike is not).
  const marked = new Set(data.filter((tr) => tr.mode === "markers" && String(tr.name).startsWith("clipped "))
    .map((tr) => tr.yaxis));
  const where = ["act", "torque"].find((p) => panels.includes(p) && marked.has(AXIS_OF[p]))
    || (marked.size ? panels.find((p) => p !== "theta") : null);
  const text = "▲▼ clipped beyond the steady-state range (hover: value)";
  // The activations' panel has its own note on the right.
  if (where) annotations.push(where === "act" ? note(0, domains.act[1], "left", text) : note(1, domains[where][1], "right", text));
  if (annotations.length) layout.annotations = annotations;
  // The notes above the plot sit below the toolbar's row (28 px at the top).
  if (series.some((sr) => Array.isArray(sr.target))) layout.margin.t = series.some((sr) => sr.duty) ? 62 : 46;
  return { data, layout };
}
