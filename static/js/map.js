// The regime map: a plotly.js contour (two axes) or line (one axis) of a sweep result, drawn
// as the thesis draws them (log axes, dashed lines at 1), with our regime labels, the thesis's
// layer (its claims, legend entries "Thesis: ...") and overlays the user adds (contour levels,
// clicked cells, "my joint").

import { thesisTraces, regimeTraces, REGIME_SQUARE_PX } from "./thesis_layer.js";
import { placeNumbers, toPixel } from "./pinned_numbers.js";
import { subscripted, unitSuffix } from "./registry.js";
import { spreadOf, spreadText } from "./spread.js";

export { subscripted };

const fmt = (v) => (v === null || v === undefined || !Number.isFinite(v) ? "–" : Number(v).toPrecision(3));
// A level as the user typed or the server set it, to 4 significant digits without padding ("30", "121.6").
const levelText = (v) => String(Number(Number(v).toPrecision(4)));

/** Per-axis values, names and scales of a result. */
export function axesOf(result) {
  return result.spec.axes.map((a) => ({
    name: a.name,
    scale: a.scale,
    values: result.axes[a.name] || [],
  }));
}

function nearestIndex(values, v, log) {
  const f = log ? Math.log10 : (x) => x;
  let best = 0;
  let bestD = Infinity;
  values.forEach((x, i) => {
    const d = Math.abs(f(x) - f(v));
    if (d < bestD) { bestD = d; best = i; }
  });
  return best;
}

/** The flat cell index (C order, last axis fastest) nearest to (x, y) in axis units. */
export function cellIndexAt(result, x, y) {
  const ax = axesOf(result);
  const i = nearestIndex(ax[0].values, x, ax[0].scale === "log");
  if (ax.length === 1) return i;
  const j = nearestIndex(ax[1].values, y, ax[1].scale === "log");
  return i * ax[1].values.length + j;
}

/** {i, j, params: {name: value}, value} of flat cell `index`. */
export function cellAt(result, index) {
  const ax = axesOf(result);
  if (ax.length === 1) {
    return { i: index, j: null, params: { [ax[0].name]: ax[0].values[index] }, value: result.values[index] };
  }
  const n1 = ax[1].values.length;
  const i = Math.floor(index / n1);
  const j = index % n1;
  return {
    i, j,
    params: { [ax[0].name]: ax[0].values[i], [ax[1].name]: ax[1].values[j] },
    value: (result.values[i] || [])[j],
  };
}

function shortFlag(flagNames, code) {
  const s = (flagNames && (flagNames[code] ?? flagNames[String(code)])) || `flag ${code}`;
  return s.split(":")[0].replace(/_/g, " "); // "not_periodic: ..." -> "not periodic"
}

/** Cells worth marking: flags other than `codes.ok` (GET /api/models `flag_codes`); while
 * running, not-yet-computed cells (`codes.undefined` without a value) are not flagged. */
function flaggedCells(result, finished, codes) {
  const out = [];
  const ax = axesOf(result);
  const flags = result.flags || [];
  const mark = (code, value, params) => {
    if (code === codes.ok || code === null || code === undefined) return;
    if (!finished && code === codes.undefined && (value === null || value === undefined)) return;
    out.push({ code, params });
  };
  if (ax.length === 1) {
    flags.forEach((code, i) => mark(code, result.values[i], [ax[0].values[i]]));
  } else {
    flags.forEach((row, i) => (row || []).forEach((code, j) =>
      mark(code, (result.values[i] || [])[j], [ax[0].values[i], ax[1].values[j]])));
  }
  return out;
}

/** Summary line of the flagged cells, e.g. "312 cells flagged: unbounded 200, not_periodic 112"
 * (`codes`: GET /api/models `flag_codes`). */
export function flagSummary(result, finished, codes) {
  const cells = flaggedCells(result, finished, codes);
  if (!cells.length) return "";
  const counts = new Map();
  for (const c of cells) {
    const k = shortFlag(result.flag_names, c.code);
    counts.set(k, (counts.get(k) || 0) + 1);
  }
  const parts = [...counts].map(([k, n]) => `${k} ${n}`).join(", ");
  return `${cells.length} cell${cells.length > 1 ? "s" : ""} flagged (hatched): ${parts}`;
}

export function transpose(values, nx, ny) {
  const z = [];
  for (let j = 0; j < ny; j++) {
    const row = new Array(nx);
    for (let i = 0; i < nx; i++) row[i] = (values[i] || [])[j] ?? null;
    z.push(row);
  }
  return z;
}

// Annotations on log axes take log10 coordinates in plotly.js (shapes and traces take data).
const annCoord = (v, scale) => (scale === "log" ? Math.log10(v) : v);

/** An axis range (plotly units: log10 on log axes) spanning the grid. */
function extent(axis) {
  const lo = Math.min(...axis.values);
  const hi = Math.max(...axis.values);
  return axis.scale === "log" ? [Math.log10(lo), Math.log10(hi)] : [lo, hi];
}

const CLICKED = "Clicked cells (numbered)";
const FRAME_PX = REGIME_SQUARE_PX + 8; // a clicked cell at one of our regime labels: a frame round the label

const within = (values, v) => values.length && Math.min(...values) <= v && v <= Math.max(...values);

/** Whether axis `name` is a pure number (unit "1"), where the thesis's dashed line at 1 means
 * something (a ratio equal to one); `o.unit(name)`: its declared unit. */
const nondimensional = (o, name) => !o.unit || o.unit(name) === "1";


/** The layout every map starts from (axes added by the two- or one-axis traces). */
function baseLayout(ax, spec) {
  return {
    margin: { l: 70, r: 20, t: 10, b: 55 },
    hovermode: "closest",
    showlegend: false,
    legend: { orientation: "h", x: 0, y: -0.16, yanchor: "top", font: { size: 11 }, bgcolor: "rgba(255,255,255,0.6)" },
    // Keep zoom while a running sweep refills the map; a new sweep resets it.
    uirevision: JSON.stringify(spec),
    xaxis: { type: ax[0].scale === "log" ? "log" : "linear", title: { text: "" }, exponentformat: "power",
             zeroline: false, ticklabelstandoff: 4 },
    font: { family: "system-ui, sans-serif", size: 12 },
    paper_bgcolor: "rgba(0,0,0,0)",
    plot_bgcolor: "#f2f2f2",
  };
}

/** The map itself over two axes: a heatmap while it fills, contours once complete. Its hover is
 * the cells' own trace (hoverGrid): plotly bins a contour's hover at arithmetic midpoints,
 * which on a log axis is not the cell drawn nor the one a click picks. */
function surfaceTrace(result, ax, z, m) {
  const [a, b] = ax;
  return {
    type: m.o.finished ? "contour" : "heatmap",
    name: "map",
    x: a.values, y: b.values, z,
    colorscale: "Portland",
    connectgaps: false,
    contours: { coloring: "fill", showlines: true },
    line: { width: 0.5, color: "rgba(0,0,0,0.25)" },
    ncontours: 18,
    colorbar: { title: { text: m.metricTitle, side: "right" }, thickness: 14, exponentformat: "power" },
    hoverinfo: "skip",
  };
}

/** The edges of the cells centred on `values` (ascending): midway between neighbours, in
 * log10 on a log axis (where the cells are drawn and clicked), half a step beyond the ends. */
export function cellEdges(values, scale) {
  const f = scale === "log" ? Math.log10 : (v) => v;
  const g = scale === "log" ? (v) => 10 ** v : (v) => v;
  const t = values.map(f);
  if (t.length === 1) return [g(t[0] - 0.5), g(t[0] + 0.5)];
  const mid = t.slice(1).map((v, k) => (v + t[k]) / 2);
  return [2 * t[0] - mid[0], ...mid, 2 * t[t.length - 1] - mid[mid.length - 1]].map(g);
}

/** What a cell's hover says: its axes (with units), its value (with unit), the replicates'
 * median and range where it has replicates, and its flag. HTML. */
function cellText(m, ax, i, j, value, flag, spread) {
  const [a, b] = ax;
  const unit = m.unit ? ` ${m.unit}` : "";
  const computed = value !== null && value !== undefined;
  const v = computed ? `${fmt(value)}${Number.isFinite(value) ? unit : ""}`
    : (flag === null || flag === undefined || flag === m.codes.undefined) && !m.o.finished ? "not computed yet" : "undefined";
  return `${m.o.label(a.name)} = ${fmt(a.values[i])}<br>${m.o.label(b.name)} = ${fmt(b.values[j])}<br>` +
    `${m.metricName} = ${v}${computed ? spreadText(spread, i, j) : ""}` +
    (flag !== null && flag !== undefined && flag !== m.codes.ok && flag !== m.codes.undefined ? `<br>flag: ${m.flagText(flag)}` : "");
}

/** The cells' hover: an invisible heatmap whose bricks are the cells (edges: cellEdges), so
 * the hover names the cell under the pointer, the one a click picks (map.js cellIndexAt). */
function hoverGrid(result, ax, z, m) {
  const [a, b] = ax;
  const flagsT = transpose(result.flags || [], a.values.length, b.values.length);
  const spread = m.o.spread ? null : spreadOf(result); // the median's range over replicates
  const text = z.map((row, j) => row.map((v, i) => cellText(m, ax, i, j, v, flagsT[j][i], spread)));
  return {
    type: "heatmap", name: "map cells", x: cellEdges(a.values, a.scale), y: cellEdges(b.values, b.scale),
    z: z.map((row) => row.map((v) => (v === null || v === undefined ? 0 : 1))), text, opacity: 0, showscale: false,
    colorscale: [[0, "#000"], [1, "#000"]], hoverlabel: { align: "left" }, hovertemplate: "%{text}<extra></extra>",
  };
}

/** `z` (rows of cells) where `known`, elsewhere the value of a nearest known cell (in grid
 * steps, breadth first over the 8 neighbours): the shading of a map that is still filling. */
export function nearestFilled(z, known) {
  const out = z.map((row) => row.slice());
  const seen = known.map((row) => row.slice());
  let frontier = [];
  known.forEach((row, j) => row.forEach((k, i) => { if (k) frontier.push([j, i]); }));
  while (frontier.length) {
    const next = [];
    for (const [j, i] of frontier) {
      for (let dj = -1; dj <= 1; dj++) {
        for (let di = -1; di <= 1; di++) {
          const y = j + dj;
          const x = i + di;
          if (y < 0 || y >= out.length || x < 0 || x >= out[y].length || seen[y][x]) continue;
          seen[y][x] = true;
          out[y][x] = out[j][i];
          next.push([y, x]);
        }
      }
    }
    frontier = next;
  }
  return out;
}

/** A map still filling (or one that stopped short): the computed cells' count, a faded
 * nearest-computed-cell shading under them (same colours: `surface` gets its range) and a
 * visible "partial: n of N cells" mark. A cell is computed when it has a value or a flag
 * other than `codes.undefined` (GET /api/sweeps/ID leaves the others null and undefined). */
function partialLayer(result, ax, z, m, surface, fig) {
  const [a, b] = ax;
  const flagsT = transpose(result.flags || [], a.values.length, b.values.length);
  const known = z.map((row, j) => row.map((v, i) => v !== null || (flagsT[j][i] ?? m.codes.undefined) !== m.codes.undefined));
  const n = known.reduce((s, row) => s + row.filter(Boolean).length, 0);
  const total = a.values.length * b.values.length;
  if (n >= total) return;
  const values = z.flat().filter((v) => v !== null && Number.isFinite(v));
  if (values.length) {
    const zmin = Math.min(...values);
    const zmax = Math.max(...values);
    Object.assign(surface, { zmin, zmax, zauto: false });
    fig.data.unshift({
      type: "heatmap", name: "partial shading", x: a.values, y: b.values, z: nearestFilled(z, known),
      colorscale: surface.colorscale, zmin, zmax, zauto: false, opacity: 0.35, showscale: false, hoverinfo: "skip",
    });
  }
  fig.annotations.push({
    name: "partial", xref: "paper", yref: "paper", x: 0.01, y: 0.99, xanchor: "left", yanchor: "top",
    text: `partial: ${n} of ${total} cells${n ? " (faded: the nearest computed cell's value)" : ""}`,
    showarrow: false, bgcolor: "rgba(255,255,255,0.85)", bordercolor: "#888", borderwidth: 1,
    font: { size: 12, color: "#222" },
  });
}

/** The user's contour levels and the server's iso line over two axes. */
function levelTraces(result, ax, z, o) {
  const [a, b] = ax;
  const out = (o.levels || []).map((level) => ({
    type: "contour", name: `Contour at ${levelText(level)}`, showlegend: true, x: a.values, y: b.values, z,
    autocontour: false, contours: { start: level, end: level, size: 1, coloring: "lines", showlabels: true,
                                    labelfont: { color: "white", size: 11 } },
    colorscale: [[0, "#333"], [1, "#333"]], showscale: false,
    line: { width: 2, dash: "dot", color: "#333" }, hoverinfo: "skip",
  }));
  const iso = result.iso_line;
  if (iso && iso.points && iso.points.length) {
    const isoName = o.isoLabel ? o.isoLabel(iso.metric) : iso.metric;
    out.push({
      type: "scatter", mode: "markers", name: `Equal peak: ${isoName} = ${levelText(iso.level)}`, showlegend: true,
      x: iso.points.map((p) => p[0]), y: iso.points.map((p) => p[1]),
      marker: { size: 3, color: "black" },
      hovertemplate: `${isoName} = ${fmt(iso.level)} (server iso line)<extra></extra>`,
    });
  }
  return out;
}

/** The thesis's layer over two axes (its claims as traces), when shown. */
function thesisLayer(result, ax, o) {
  if (!o.showThesis || !o.thesis) return [];
  const [a, b] = ax;
  const grid = (metric) => {
    const values = metric === result.spec.metric ? result.values : (result.extra || {})[metric];
    return values ? transpose(values, a.values.length, b.values.length) : null;
  };
  return thesisTraces(o.thesis.claims, ax, { grid, label: o.label, metricLabel: o.isoLabel || ((name) => name),
                                            metricUnit: o.metricUnit || (() => "") });
}

/** Traces, shapes and annotations of a map over two axes. */
function twoAxisMap(result, ax, m, fig) {
  const [a, b] = ax;
  const nx = a.values.length;
  const ny = b.values.length;
  const z = transpose(result.values, nx, ny);
  const surface = surfaceTrace(result, ax, z, m);
  fig.data.push(surface);
  if (!m.o.finished) partialLayer(result, ax, z, m, surface, fig);
  fig.data.push(hoverGrid(result, ax, z, m));
  // Labels set off the axes so the corner's first x and y ticks (10⁻¹, 10⁻²) do not touch.
  fig.layout.yaxis = { type: b.scale === "log" ? "log" : "linear", title: { text: "" }, exponentformat: "power",
                       zeroline: false, ticklabelstandoff: 6 };
  if (m.flagged.length) {
    const cellPx = Math.max(4, Math.min(16, (m.o.plotWidth || 480) / Math.max(nx, ny)));
    fig.data.push({
      type: "scatter", mode: "markers", name: "Flagged cells (hatched)", showlegend: true,
      x: m.flagged.map((c) => c.params[0]), y: m.flagged.map((c) => c.params[1]),
      text: m.flagged.map((c) => m.flagText(c.code)),
      marker: { symbol: "line-ne", size: cellPx, line: { width: 1, color: "rgba(40,40,40,0.55)" } },
      hovertemplate: "%{text}<extra>flagged</extra>",
    });
  }
  fig.data.push(...levelTraces(result, ax, z, m.o));
  fig.data.push(...regimeTraces(m.o.thesis && m.o.thesis.regimes, ax));
  fig.data.push(...thesisLayer(result, ax, m.o));
  if (within(b.values, 1) && nondimensional(m.o, b.name)) {
    fig.shapes.push({ type: "line", xref: "paper", x0: 0, x1: 1, yref: "y", y0: 1, y1: 1,
                      line: { dash: "dash", width: 1.2, color: "black" } });
  }
}

/** Traces and shapes of a map over one axis (a line). */
function oneAxisMap(result, ax, m, fig) {
  const [a] = ax;
  const spread = m.o.spread ? null : spreadOf(result);
  fig.data.push({
    type: "scatter", mode: "lines+markers", name: "map", x: a.values, y: result.values,
    line: { color: "#1f4e9c" }, marker: { size: 6 }, text: a.values.map((_, i) => spreadText(spread, i)),
    hovertemplate: `${m.o.label(a.name)} = %{x:.3g}<br>${m.metricName} = %{y:.3g}${m.unit ? ` ${m.unit}` : ""}%{text}<extra></extra>`,
  });
  fig.layout.yaxis = { title: { text: m.metricTitle }, exponentformat: "power" };
  if (m.flagged.length) {
    const ys = m.flagged.map((c) => result.values[a.values.indexOf(c.params[0])]);
    fig.data.push({
      type: "scatter", mode: "markers", name: "Flagged cells", showlegend: true, x: m.flagged.map((c) => c.params[0]),
      y: ys.map((v) => v ?? 0), text: m.flagged.map((c) => m.flagText(c.code)),
      marker: { symbol: "x", size: 10, color: "rgba(60,60,60,0.8)" },
      hovertemplate: "%{text}<extra>flagged</extra>",
    });
  }
  for (const level of m.o.levels || []) {
    fig.shapes.push({ type: "line", xref: "paper", x0: 0, x1: 1, yref: "y", y0: level, y1: level,
                      line: { dash: "dot", width: 2, color: "#444" } });
  }
}

/** The user's overlays: the clicked cells (numbered, in their colours) and "my joint". */
function userOverlays(result, ax, o) {
  const out = [];
  const clicked = o.clicked || [];
  if (clicked.length) {
    const cells = clicked.map((c) => cellAt(result, c.index));
    const xs = cells.map((c) => c.params[ax[0].name]);
    const ys = ax.length === 2 ? cells.map((c) => c.params[ax[1].name]) : cells.map((c) => c.value ?? 0);
    // Over two axes the numbers are annotations placed clear of our regime labels (pinClickedNumbers).
    out.push({
      type: "scatter", mode: ax.length === 2 ? "markers" : "markers+text", name: CLICKED, showlegend: true, x: xs, y: ys,
      text: clicked.map((c, k) => String(k + 1)), textposition: "top right",
      textfont: { color: "black", size: 12 },
      marker: { symbol: "circle-open", size: 13, color: clicked.map((c) => c.color), line: { width: 3 } },
      hovertemplate: clicked.map((c) => `${c.label}<extra>clicked</extra>`),
    });
  }
  if (o.joint) {
    out.push({
      type: "scatter", mode: "markers", name: "My joint", showlegend: true, x: [o.joint.x],
      y: [ax.length === 2 ? o.joint.y : 0],
      marker: { symbol: "diamond", size: 14, color: "#e0218a", line: { width: 1.5, color: "white" } },
      hovertemplate: `${o.joint.text}<extra>my joint</extra>`,
    });
  }
  return out;
}

/** The clicked cells' numbers over two axes as annotations that keep off our regime labels'
 * squares (pinned_numbers.js), in the plot's pixels from the axis ranges and the plot area's
 * size (`o.plotWidth`: the map's width less its margins and colour bar; `o.plotHeight`: its
 * height); a cell clicked at a label is framed round the label instead of ringed over its letter. */
function pinClickedNumbers(fig, ax, o) {
  const trace = fig.data.find((t) => t.name === CLICKED);
  if (!trace) return;
  const { layout } = fig;
  const plot = { w: Math.max(100, o.plotWidth || 480),
                 h: Math.max(100, (o.plotHeight || 520) - layout.margin.t - layout.margin.b) };
  const px = (x, y) => ({ x: toPixel(x, ax[0].scale, layout.xaxis.range, plot.w),
                          y: toPixel(y, ax[1].scale, layout.yaxis.range, plot.h, true) });
  const labels = (o.thesis && o.thesis.regimes && o.thesis.regimes.labels) || [];
  const squares = labels.map((r) => ({ ...px(r.at[ax[0].name], r.at[ax[1].name]), half: REGIME_SQUARE_PX / 2 }));
  const points = trace.x.map((x, k) => ({ ...px(x, trace.y[k]), text: trace.text[k] }));
  const onLabel = points.map((p) => squares.some((s) => Math.abs(p.x - s.x) < s.half && Math.abs(p.y - s.y) < s.half));
  trace.marker.symbol = onLabel.map((on) => (on ? "square-open" : "circle-open"));
  trace.marker.size = onLabel.map((on) => (on ? FRAME_PX : 13));
  const frames = points.filter((_, k) => onLabel[k]).map((p) => ({ x: p.x, y: p.y, half: FRAME_PX / 2 + 1.5 }));
  placeNumbers(points, [...squares, ...frames], plot).forEach(({ dx, dy, moved }, k) => {
    const color = Array.isArray(trace.marker.color) ? trace.marker.color[k] : trace.marker.color;
    layout.annotations.push({
      name: `clicked ${trace.text[k]}`, text: trace.text[k], xref: "x", yref: "y",
      x: annCoord(trace.x[k], ax[0].scale), y: annCoord(trace.y[k], ax[1].scale),
      font: { color: "black", size: 12 }, bgcolor: "rgba(255,255,255,0.75)", borderpad: 1,
      ...(moved ? { showarrow: true, ax: dx, ay: dy, arrowhead: 0, arrowwidth: 1.5, arrowcolor: color,
                    standoff: onLabel[k] ? FRAME_PX * Math.SQRT1_2 : 7 } // from the frame's corner
        : { showarrow: false, xshift: dx, yshift: -dy }),
    });
  });
}

/** Axis titles and ranges (the grid's extent, or the user's zoom) and the legend. */
function finishLayout(fig, ax, o) {
  const { layout, data } = fig;
  layout.xaxis.title = { text: o.label(ax[0].name) };
  if (ax.length === 2) layout.yaxis.title = { text: o.label(ax[1].name) };
  // The grid's extent (overlay markers would otherwise pad the autorange).
  layout.xaxis.range = extent(ax[0]);
  if (ax.length === 2) layout.yaxis.range = extent(ax[1]);
  if (o.view) {
    layout.xaxis.range = o.view.slice(0, 2);
    if (o.view.length === 4) layout.yaxis.range = o.view.slice(2, 4);
  }
  if (within(ax[0].values, 1) && nondimensional(o, ax[0].name)) {
    fig.shapes.push({ type: "line", yref: "paper", y0: 0, y1: 1, xref: "x", x0: 1, x1: 1,
                      line: { dash: "dash", width: 1.2, color: "black" } });
  }
  // The legend: the thesis's entries, our regime labels and every overlay that names itself
  // (showlegend: true); the map itself is named by its colour bar.
  for (const t of data) if (t.legendgroup !== "thesis" && t.showlegend !== true) t.showlegend = false;
  layout.showlegend = data.some((t) => t.showlegend);
  if (layout.showlegend) layout.margin.b = 110;
  layout.shapes = fig.shapes;
  layout.annotations = fig.annotations;
}

/**
 * The figure ({data, layout}) of a map.
 * @param {object} result   GET /api/sweeps/{id} "result"
 * @param {object} o        {finished, label(name), metricLabel, isoLabel(metric name),
 *                          flagCodes: GET /api/models "flag_codes",
 *                          thesis: GET /api/sweeps/ID/thesis | null, showThesis,
 *                          levels: [number], clicked: [{index, color, label}],
 *                          joint: {x, y, text} | null, view: [x0, x1, y0, y1] | null, plotWidth, plotHeight,
 *                          spread: the values are the replicates' range (spread.js)}
 */
export function mapFigure(result, o) {
  const ax = axesOf(result);
  const spec = result.spec;
  const metricName = o.metricLabel || spec.metric;
  const m = {
    o, codes: o.flagCodes, metricName, metricTitle: `${metricName}${unitSuffix(result.unit)}`,
    unit: result.unit && result.unit !== "1" ? result.unit : "",
    flagged: flaggedCells(result, o.finished, o.flagCodes), flagText: (code) => shortFlag(result.flag_names, code),
  };
  const fig = { data: [], shapes: [], annotations: [], layout: baseLayout(ax, spec) };
  if (ax.length === 2) twoAxisMap(result, ax, m, fig);
  else oneAxisMap(result, ax, m, fig);
  fig.data.push(...userOverlays(result, ax, o));
  finishLayout(fig, ax, o);
  if (ax.length === 2) pinClickedNumbers(fig, ax, o);
  return { data: fig.data, layout: fig.layout };
}
