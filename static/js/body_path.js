// The body path of the clicked runs that carry one (a whole-body run's result has `path`: the
// thorax position per sample, x forward, y left, z up, in cm): seen from above (x, y, equal
// aspect) and from the side (x, z), one trace per run in that run's colour, as in the thesis's
// paths of the walking beetle on uneven ground (Fig. 7.8).

const MAX_POINTS = 2000; // per trace; the first and the last sample are always kept
const LENGTH_UNIT = "cm"; // the unit of a result's `path` (GET /api/simulations/ID)

/** Whether `result` carries a body path: an array of [x, y, z] rows. */
export function hasPath(result) {
  const p = result && result.path;
  return Array.isArray(p) && p.length > 0 && Array.isArray(p[0]) && p[0].length >= 3;
}

/** The rows of `path` to draw: at most MAX_POINTS, evenly spaced, the last one included. */
function thinned(path) {
  const s = Math.max(1, Math.ceil(path.length / MAX_POINTS));
  if (s === 1) return path;
  const out = [];
  for (let k = 0; k < path.length; k += s) out.push(path[k]);
  if (out[out.length - 1] !== path[path.length - 1]) out.push(path[path.length - 1]);
  return out;
}

function axisTitle(name) {
  return { text: `${name} [${LENGTH_UNIT}]`, standoff: 6 };
}

function baseLayout(title) {
  return {
    title: { text: title, font: { size: 12 }, x: 0.02 },
    margin: { l: 62, r: 10, t: 30, b: 46 },
    showlegend: false,
    hovermode: "closest",
    font: { family: "system-ui, sans-serif", size: 11 },
    paper_bgcolor: "rgba(0,0,0,0)",
  };
}

/** Equal x and y ranges (the larger span, 8 % padded) centred on the traces' points. */
function squareRanges(traces) {
  const xs = traces.flatMap((t) => t.x).filter(Number.isFinite);
  const ys = traces.flatMap((t) => t.y).filter(Number.isFinite);
  if (!xs.length || !ys.length) return [undefined, undefined];
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const half = 0.54 * Math.max(x1 - x0, y1 - y0, 1e-3);
  const cx = (x0 + x1) / 2;
  const cy = (y0 + y1) / 2;
  return [[cx - half, cx + half], [cy - half, cy + half]];
}

/**
 * The two figures ({xy, xz}, each {data, layout}) of the runs ([{label, color, result}]) that
 * carry a path; the others are left out. `xy` is the top view (equal aspect), `xz` the side view.
 */
export function pathFigures(runs) {
  const xy = [];
  const xz = [];
  for (const run of runs) {
    if (!hasPath(run.result)) continue;
    const rows = thinned(run.result.path);
    const x = rows.map((r) => r[0]);
    const line = { color: run.color, width: 1.8, dash: run.dash || "solid" };
    xy.push({
      type: "scatter", mode: "lines", x, y: rows.map((r) => r[1]), name: run.label, line,
      hovertemplate: `x = %{x:.2f} ${LENGTH_UNIT}, y = %{y:.2f} ${LENGTH_UNIT}<extra>${run.label}</extra>`,
    });
    xz.push({
      type: "scatter", mode: "lines", x, y: rows.map((r) => r[2]), name: run.label, line,
      hovertemplate: `x = %{x:.2f} ${LENGTH_UNIT}, z = %{y:.2f} ${LENGTH_UNIT}<extra>${run.label}</extra>`,
    });
  }
  const top = baseLayout("Top view");
  // A square window around the paths (equal aspect): a path mostly along one axis would
  // otherwise squeeze the other axis's domain until its tick labels overlap.
  const [xr, yr] = squareRanges(xy);
  top.xaxis = { title: axisTitle("x"), zeroline: false, constrain: "domain", nticks: 4, tickangle: 0,
                ticklabelstandoff: 4, range: xr };
  top.yaxis = { title: axisTitle("y"), zeroline: false, scaleanchor: "x", scaleratio: 1, constrain: "domain",
                ticklabelstandoff: 4, range: yr };
  const side = baseLayout("Side view");
  side.xaxis = { title: axisTitle("x"), zeroline: false, ticklabelstandoff: 4 };
  side.yaxis = { title: axisTitle("z"), zeroline: false, ticklabelstandoff: 4 };
  return { xy: { data: xy, layout: top }, xz: { data: xz, layout: side } };
}
