// The thesis's layer over a map: what the thesis states about the figure (GET
// /api/sweeps/ID/thesis: lines, regions, contour levels, representative points, each with its
// quoted sentence), drawn as traces whose legend entries begin with "Thesis", apart from our
// data; and our own regime labels, read off our map by the server's stated criterion.

import { subscripted } from "./registry.js";

export const THESIS_COLOUR = "#00b7c7";
const POINT_SYMBOLS = ["star", "circle", "diamond", "square", "triangle-up", "cross"];
const POINT_COLOURS = ["#ffd21f", "#2ca02c", "#e0218a", "#d62728", "#1f77b4", "#ff7f0e"];

const ESC = { "&": "&amp;", "<": "&lt;", ">": "&gt;" };
const esc = (s) => String(s).replace(/[&<>]/g, (c) => ESC[c]);

/** The quote, wrapped for a hover label (plotly breaks lines only at <br>). */
export function wrap(text, width = 70) {
  const out = [];
  let line = "";
  for (const word of String(text).split(/\s+/)) {
    if (line && line.length + word.length + 1 > width) { out.push(line); line = word; } else line = line ? `${line} ${word}` : word;
  }
  if (line) out.push(line);
  return out.map(esc).join("<br>");
}

function hoverOf(c) {
  const note = c.note ? `<br><i>${wrap(c.note)}</i>` : "";
  return `<b>Thesis, ${esc(c.section)}</b><br>${wrap(`“${c.quote}”`)}${note}<extra></extra>`;
}

const num = (v) => String(Number(Number(v).toPrecision(3)));

/** A thesis contour's legend entry: "Thesis: ε<sub>CFe</sub> = 3 deg", and where our map (`z`,
 * rows of cells) never reaches the level, so nothing is drawn, why: ": not reached, our least
 * is 4.5 deg" (or "our greatest"). */
export function contourName(c, z, metric, unit) {
  const u = unit && unit !== "1" ? ` ${unit}` : "";
  const name = `Thesis: ${metric} = ${num(c.level)}${u}`;
  const values = z.flat().filter((v) => v !== null && Number.isFinite(v));
  if (!values.length) return name;
  const lo = Math.min(...values);
  const hi = Math.max(...values);
  if (c.level < lo) return `${name}: not reached, our least is ${num(lo)}${u}`;
  if (c.level > hi) return `${name}: not reached, our greatest is ${num(hi)}${u}`;
  return name;
}

/**
 * Traces of the claims on a map with axes `ax` ([{name, scale, values}]). `grid(metric)` gives
 * the z grid (rows = y) of a metric the map records, or null. `label(name)` a parameter's
 * HTML symbol; `metricLabel(name)` a metric's; `metricUnit(name)` its unit ("deg"; "1": none).
 */
export function thesisTraces(claims, ax, { grid, label, metricLabel, metricUnit = () => "" }) {
  const data = [];
  if (ax.length !== 2) return data;
  const [a, b] = ax;
  const lo = (v) => Math.min(...v.values);
  const hi = (v) => Math.max(...v.values);
  let k = 0;
  for (const c of claims || []) {
    const name = `Thesis: ${subscripted(c.label)}`;
    const common = { name, showlegend: true, legendgroup: "thesis", hovertemplate: hoverOf(c), hoverlabel: { align: "left" } };
    if (c.kind === "line") {
      const onX = c.param === a.name;
      data.push({ ...common, type: "scatter", mode: "lines",
                  x: onX ? [c.value, c.value] : [lo(a), hi(a)], y: onX ? [lo(b), hi(b)] : [c.value, c.value],
                  line: { color: "#0b1f8f", width: 2.5, dash: "dot" } });
    } else if (c.kind === "region") {
      const [x0, x1] = c.bounds[a.name];
      const [y0, y1] = c.bounds[b.name];
      data.push({ ...common, type: "scatter", mode: "lines", x: [x0, x1, x1, x0, x0], y: [y0, y0, y1, y1, y0],
                  line: { color: THESIS_COLOUR, width: 2.5, dash: "dash" } });
    } else if (c.kind === "contour") {
      const z = grid(c.metric);
      if (!z) continue;
      // A contour covers the whole grid: with a hovertemplate plotly would show its quote over
      // every cell (hoverinfo "skip" does not stop a template), so it has none; its quote is in
      // the claims list, its legend says whether our map reaches its level.
      const contour = { ...common, hovertemplate: undefined, hoverlabel: undefined, type: "contour", x: a.values, y: b.values, z, autocontour: false,
                        name: contourName(c, z, metricLabel(c.metric), metricUnit(c.metric)),
                        contours: { start: c.level, end: c.level, size: 1, coloring: "lines" }, showscale: false,
                        hoverinfo: "skip" };
      // White dashes (as the thesis draws them) over a dark casing: the casing is the legend's
      // swatch, visible on the white page where a white one would not be.
      data.push({ ...contour, colorscale: [[0, "#222222"], [1, "#222222"]],
                  line: { width: 4.5, dash: "dash", color: "#222222" } });
      data.push({ ...contour, showlegend: false, colorscale: [[0, "#ffffff"], [1, "#ffffff"]],
                  line: { width: 2.5, dash: "dash", color: "#ffffff" } });
    } else if (c.kind === "point") {
      const x = c.at[a.name];
      const y = c.at[b.name];
      if (x === undefined || y === undefined) continue;
      data.push({ ...common, type: "scatter", mode: "markers", x: [x], y: [y],
                  marker: { symbol: POINT_SYMBOLS[k % POINT_SYMBOLS.length], size: 15,
                            color: POINT_COLOURS[k % POINT_COLOURS.length], line: { width: 1.5, color: "black" } } });
      k += 1;
    }
  }
  return data;
}

/** The side [px] of our regime labels' squares (pinned_numbers.js keeps clicked numbers off them). */
export const REGIME_SQUARE_PX = 30;

/** Our regime labels (server: sim.analysis.regimes) as one trace each, marked as ours: the
 * label on a dark square at its cell, in the legend with its rule ("Ours: I, r ≥ 0.9"), its
 * hover saying what the regime means (the thesis's words) and how we class a cell. */
export function regimeTraces(regimes, ax) {
  if (!regimes || ax.length !== 2) return [];
  const meaning = Object.fromEntries((regimes.names || []).map((r) => [r.name, r.meaning]));
  // Each label its own dark colour (white text reads on it over any map colour), so that the
  // legend's swatches tell the labels apart as the squares on the map do.
  const colours = ["rgb(84,39,143)", "rgb(0,90,50)", "rgb(40,40,40)"];
  return (regimes.labels || []).map((r, k) => ({
    type: "scatter", mode: "markers+text", x: [r.at[ax[0].name]], y: [r.at[ax[1].name]],
    text: [`<b>${esc(r.name)}</b>`], textposition: "middle center", textfont: { size: 17, color: "white" },
    marker: { symbol: "square", size: REGIME_SQUARE_PX, color: colours[k % colours.length], opacity: 0.85,
              line: { width: 1, color: "white" } },
    name: `Ours: regime ${esc(r.name)}, ${esc(r.rule || "")}`, showlegend: true, legendgroup: "regimes",
    hoverlabel: { align: "left" },
    hovertemplate: `<b>Our regime ${esc(r.name)}</b>: ${wrap(meaning[r.name] || "")}<br>` +
      `${(100 * r.fraction).toFixed(0)} % of the classed cells; read off our map:<br>${wrap(regimes.criterion)}<extra></extra>`,
  }));
}
