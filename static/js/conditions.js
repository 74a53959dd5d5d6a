// A map over one axis of a few values (Fig. 7.8: a parameter at 0.2x, 1x and 5x its baseline)
// is a set of conditions, drawn as the thesis draws them: the metric on a categorical axis, and
// beside it each condition's body path (top and side view, equal aspect) and gait diagram from
// the cells' own recorded runs (GET /api/sweeps/ID/sketches: no click, no run again), and the
// walk's summary numbers in a table. Colours as in the thesis's Fig. 7.8: baseline blue,
// reduced orange, increased green.

import { api } from "./api.js";
import { escapeHtml, htmlLabel, metricInfo, paramInfo, setMarkup, unitSuffix } from "./registry.js";
import { $, SMALL_PLOT_CONFIG, fileName } from "./util.js";

const MAX_CONDITIONS = 5; // a one-axis map of at most this many cells is drawn as conditions
const BASELINE = "#1f77b4";
const BELOW = ["#ff7f0e", "#e377c2"];
const ABOVE = ["#2ca02c", "#9467bd"];
const LENGTH_UNIT = "cm"; // the sketches' path unit (GET /api/sweeps/ID/sketches)
const TIME_UNIT = "s";

/** 3 significant digits, no trailing zeros ("0.2", "1", "5", "12.3"). */
export const sig = (v, n = 3) => (Number.isFinite(v) ? String(Number(Number(v).toPrecision(n))) : "–");

/** Whether `result` is a map of conditions: one axis of at most MAX_CONDITIONS values. */
export function isConditions(result) {
  const axes = result && result.spec && result.spec.axes;
  return !!axes && axes.length === 1 && (result.axes[axes[0].name] || []).length <= MAX_CONDITIONS;
}

/** Each condition: {value, ratio (to the parameter's default, or null), label ("0.2×"), color}. */
export function conditionsOf(result, catalog) {
  const spec = result.spec;
  const name = spec.axes[0].name;
  const info = paramInfo(catalog, spec.model, name, spec.stimulus && spec.stimulus.kind);
  const base = info && Number.isFinite(info.default) && info.default > 0 ? info.default : null;
  const values = result.axes[name] || [];
  let b = 0;
  let a = 0;
  return values.map((v) => {
    const ratio = base !== null ? v / base : null;
    const color = ratio === null || Math.abs(ratio - 1) < 1e-3 ? BASELINE
      : ratio < 1 ? BELOW[b++ % BELOW.length] : ABOVE[a++ % ABOVE.length];
    const label = ratio !== null ? `${sig(ratio)}×` : sig(v);
    return { value: v, ratio, label, color };
  });
}

/** The map figure of a conditions map, with its one axis made categorical: each trace's x (an
 * axis value) becomes the condition's position, ticks read "0.2×" (hover gives the value), the
 * markers take the conditions' colours, and nothing is drawn at x = 1 (a line at 1 of the
 * value axis means nothing between categories). */
export function asConditions(fig, result, conds) {
  const values = conds.map((c) => c.value);
  const at = (x) => {
    let best = 0;
    values.forEach((v, i) => { if (Math.abs(Math.log(v / x)) < Math.abs(Math.log(values[best] / x))) best = i; });
    return best;
  };
  for (const t of fig.data) {
    if (!Array.isArray(t.x)) continue;
    t.x = t.x.map((x) => (Number.isFinite(x) && x > 0 ? at(x) : x));
    if (t.name === "map") {
      t.mode = "markers";
      t.marker = { size: 14, color: t.x.map((i) => conds[i].color), line: { width: 1, color: "#333" } };
      t.customdata = t.x.map((i) => conds[i].label);
    }
  }
  fig.layout.xaxis = {
    ...fig.layout.xaxis, type: "linear", range: [-0.5, conds.length - 0.5], tickvals: conds.map((_, i) => i),
    ticktext: conds.map((c) => c.label), exponentformat: undefined, fixedrange: true,
  };
  fig.layout.shapes = (fig.layout.shapes || []).filter((s) => s.xref !== "x");
  // Room above the highest marker (and its clicked number) and for the toolbar over the plot.
  const ys = (result.values || []).filter((v) => Number.isFinite(v));
  const lo = Math.min(0, ...ys);
  const hi = Math.max(0, ...ys);
  fig.layout.yaxis = { ...(fig.layout.yaxis || {}), range: [lo - 0.08 * (hi - lo || 1), hi + 0.2 * (hi - lo || 1)] };
  fig.layout.margin = { ...fig.layout.margin, t: 34 };
  return fig;
}

/** A click on a conditions map as the map's own axis reads it: x back to the cell's value. */
export function clickValue(ev, conds) {
  const p = ev.points && ev.points.length ? ev.points[0] : null;
  const x = p ? p.x : ev.xvals && ev.xvals[0];
  if (!Number.isFinite(x)) return ev;
  const i = Math.max(0, Math.min(conds.length - 1, Math.round(x)));
  return { points: [{ x: conds[i].value, y: p ? p.y : null }] };
}

function pathLayout(title, yName) {
  return {
    title: { text: title, font: { size: 12 }, x: 0.02, y: 0.97 },
    margin: { l: 62, r: 10, t: 30, b: 46 }, showlegend: false, hovermode: "closest",
    font: { family: "system-ui, sans-serif", size: 11 }, paper_bgcolor: "rgba(0,0,0,0)",
    xaxis: { title: { text: `x [${LENGTH_UNIT}]`, standoff: 6 }, zeroline: false, constrain: "domain", nticks: 4,
             tickangle: 0, ticklabelstandoff: 4 },
    yaxis: { title: { text: `${yName} [${LENGTH_UNIT}]`, standoff: 6 }, zeroline: false, scaleanchor: "x", scaleratio: 1,
             constrain: "domain", ticklabelstandoff: 4 },
  };
}

/** The top (x, y) and side (x, z) views of the conditions' paths, equal aspect. */
export function pathFigures(sketches, conds) {
  const xy = [];
  const xz = [];
  for (const s of sketches) {
    const c = conds[s.index];
    const x = s.path.map((r) => r[0]);
    const line = { color: c.color, width: 2 };
    const hover = (v) => `${c.label}: x = %{x:.2f} ${LENGTH_UNIT}, ${v} = %{y:.2f} ${LENGTH_UNIT}<extra></extra>`;
    xy.push({ type: "scatter", mode: "lines", name: c.label, x, y: s.path.map((r) => r[1]), line, hovertemplate: hover("y") });
    xz.push({ type: "scatter", mode: "lines", name: c.label, x, y: s.path.map((r) => r[2]), line, hovertemplate: hover("z") });
  }
  return { xy: { data: xy, layout: pathLayout("Top view (x, y)", "y") },
           xz: { data: xz, layout: pathLayout("Side view (x, z)", "z") } };
}

const LEGS = (sketches) => Object.keys((sketches[0] && sketches[0].stance) || {});

/** The gait diagrams: one panel per condition, stance bars per leg (grey, as in the thesis),
 * the condition's name in its colour above its panel. */
export function gaitFigure(sketches, conds, axisLabel) {
  const legs = LEGS(sketches);
  const n = sketches.length;
  const gap = 0.09;
  const h = (1 - gap * (n - 1)) / Math.max(1, n);
  const data = [];
  const layout = {
    margin: { l: 36, r: 10, t: 30, b: 40 }, showlegend: false, hovermode: "closest", bargap: 0.25,
    font: { family: "system-ui, sans-serif", size: 11 }, paper_bgcolor: "rgba(0,0,0,0)", annotations: [],
  };
  const tEnd = Math.max(...sketches.map((s) => s.t_end), 0);
  sketches.forEach((s, k) => {
    const c = conds[s.index];
    const suffix = k ? String(k + 1) : "";
    const top = 1 - k * (h + gap);
    const bars = { x: [], base: [], y: [] };
    for (const leg of legs) {
      for (const [a, b] of s.stance[leg] || []) { bars.base.push(a); bars.x.push(b - a); bars.y.push(leg); }
    }
    data.push({ type: "bar", orientation: "h", x: bars.x, base: bars.base, y: bars.y, xaxis: `x${suffix}`,
                yaxis: `y${suffix}`, marker: { color: "#8a8a8a" }, name: c.label,
                hovertemplate: `${c.label}: %{y} stance %{base:.2f}–%{x:.2f} ${TIME_UNIT}<extra></extra>` });
    layout[`yaxis${suffix}`] = { domain: [Math.max(0, top - h), top], anchor: `x${suffix}`, fixedrange: true,
                                 categoryorder: "array", categoryarray: [...legs].reverse(), tickfont: { size: 10 } };
    layout[`xaxis${suffix}`] = { anchor: `y${suffix}`, range: [0, tEnd], zeroline: false, fixedrange: true,
                                 showticklabels: k === n - 1,
                                 ...(k === n - 1 ? { title: { text: `t [${TIME_UNIT}]` } } : {}),
                                 ...(k ? { matches: "x" } : {}) };
    layout.annotations.push({ xref: "paper", yref: "paper", x: 0, y: top, xanchor: "left", yanchor: "bottom",
                              showarrow: false, font: { size: 11, color: c.color },
                              text: `<b>${c.label}</b> ${axisLabel}` });
  });
  return { data, layout };
}

/** The summary rows: per condition, each of `summary`'s metrics (GET /api/sweeps/ID/thesis
 * `summary`: what the figure's text reads each cell by; else the map's own metric), as the
 * cells recorded them. */
export function summaryRows(result, conds, catalog, summary) {
  const spec = result.spec;
  const names = (summary && summary.length ? summary : [spec.metric]).filter((m) => metricInfo(catalog, spec.model, m));
  const column = (m) => (m === spec.metric ? result.values : (result.extra || {})[m]);
  const cols = names.filter((m) => Array.isArray(column(m)));
  // What each symbol means, in words (the metrics' declarations): the table's columns, then the
  // other metrics the cells recorded (shown on hover and beside a clicked cell).
  const said = (m) => { const info = metricInfo(catalog, spec.model, m); return `${htmlLabel(info, m, { unit: false })}: ${escapeHtml(info.description || "")}`; };
  const others = [spec.metric, ...Object.keys(result.extra || {})]
    .filter((m, k, all) => all.indexOf(m) === k && !cols.includes(m) && metricInfo(catalog, spec.model, m));
  return {
    head: cols.map((m) => { const info = metricInfo(catalog, spec.model, m); return htmlLabel(info, m, { unit: false }) + unitSuffix(info.unit); }),
    rows: conds.map((c, i) => ({ label: c.label, color: c.color, cells: cols.map((m) => sig(column(m)[i])) })),
    words: [`The columns: ${cols.map(said).join("; ")}.`, ...(others.length ? [`Each cell also records ${others.map(said).join("; ")}.`] : [])],
  };
}

/** The conditions panel below the map: shown for a finished conditions map, else hidden. */
export class ConditionsPanel {
  constructor(catalog) {
    this.catalog = catalog;
    this.cache = new Map(); // sweep id -> sketches
    this.shown = null;
  }

  hide() {
    $("conditions-panel").hidden = true;
    for (const id of ["cond-xy", "cond-xz", "cond-gait"]) Plotly.purge($(id));
    this.shown = null;
  }

  /** Draw `sweep` ({id, status, result}) when it is a finished conditions map. */
  async show(sweep, thesis = null) {
    const result = sweep && sweep.result;
    if (!result || sweep.status !== "done" || !isConditions(result)) { this.hide(); return; }
    const figure = (thesis && thesis.figure) || null;
    if (this.shown === sweep.id && this.figure === figure) return;
    this.figure = figure; // the thesis's figure ("Fig. 7.8"), for titles and file names
    this.summary = (thesis && thesis.summary) || [];
    this.shown = sweep.id;
    let sketches = this.cache.get(sweep.id);
    if (!sketches) {
      try {
        sketches = (await api(`/api/sweeps/${sweep.id}/sketches`)).cells;
      } catch { sketches = []; }
      this.cache.set(sweep.id, sketches);
    }
    if (this.shown !== sweep.id) return; // another map meanwhile
    this.draw(result, sketches);
  }

  draw(result, sketches) {
    const conds = conditionsOf(result, this.catalog);
    const spec = result.spec;
    const name = spec.axes[0].name;
    const info = paramInfo(this.catalog, spec.model, name, spec.stimulus && spec.stimulus.kind);
    const axisLabel = htmlLabel(info, name, { unit: false });
    const values = result.axes[name];
    const indexed = sketches.map((s) => ({ ...s, index: values.findIndex((v) => Math.abs(v - s.params[name]) <= 1e-9 * Math.abs(v)) }))
      .filter((s) => s.index >= 0);
    const panel = $("conditions-panel");
    panel.hidden = false;
    setMarkup($("conditions-title"), `Each condition of ${axisLabel} (${conds.map((c) => `${c.label} = ${sig(c.value)}`).join(", ")}): `
      + "its body path and gait, from the map's own runs");
    const table = summaryRows(result, conds, this.catalog, this.summary);
    this.fillTable(table);
    const plots = $("conditions-plots");
    plots.hidden = !indexed.length;
    $("conditions-none").hidden = indexed.length > 0;
    if (!indexed.length) return;
    const what = `${conds.map((c) => c.label).join(", ")} ${axisLabel}`;
    const stem = fileName(this.figure || spec.model, "conditions", name);
    for (const [id, title, tail] of [["cond-gait", "Gait diagrams", "gait"], ["cond-xy", "Body paths, top view", "path_top"],
                                     ["cond-xz", "Body paths, side view", "path_side"]]) {
      $(id).dataset.exportTitle = `${this.figure ? `${this.figure}: ` : ""}${title} at ${what}`;
      $(id).dataset.exportName = `${stem}_${tail}`;
    }
    const paths = pathFigures(indexed, conds);
    const gait = gaitFigure(indexed, conds, axisLabel);
    Plotly.react($("cond-gait"), gait.data, gait.layout, SMALL_PLOT_CONFIG);
    Plotly.react($("cond-xy"), paths.xy.data, paths.xy.layout, SMALL_PLOT_CONFIG);
    Plotly.react($("cond-xz"), paths.xz.data, paths.xz.layout, SMALL_PLOT_CONFIG);
  }

  fillTable({ head, rows, words = [] }) {
    setMarkup($("conditions-words"), words.join("<br>"));
    const thead = $("conditions-table").querySelector("thead");
    const tbody = $("conditions-table").querySelector("tbody");
    const tr = document.createElement("tr");
    const corner = document.createElement("th");
    corner.textContent = "condition";
    tr.append(corner);
    for (const h of head) { const th = document.createElement("th"); setMarkup(th, h); tr.append(th); }
    thead.replaceChildren(tr);
    tbody.replaceChildren(...rows.map((r) => {
      const row = document.createElement("tr");
      const th = document.createElement("th");
      th.textContent = r.label;
      th.style.color = r.color;
      row.append(th, ...r.cells.map((v) => { const td = document.createElement("td"); td.textContent = v; return td; }));
      return row;
    }));
  }
}
