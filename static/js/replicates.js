// How a run's replicates look in each of its panels (joint angles, body path, muscle signals):
// replicate k is drawn in the colour of the line it repeats, thinner, in its own dash pattern,
// and has one legend entry per panel, "replicate k", whose swatch is that dash pattern.

export const DEFAULT_REPLICATES = 4; // replicates 1..4 overlaid beside the run (replicate 0)
export const MAX_REPLICATES = 8;
// Patterns unlike the plain "dash" that marks a target.
const DASHES = ["dot", "dashdot", "longdashdot", "1px,4px", "8px,2px,2px,2px,2px,2px", "12px,3px,1px,3px",
                "2px,2px", "3px,6px"];
const SWATCH = "#444"; // dark on the white page: the legend's swatch shows the dash pattern

/** The name of replicate `k` (1, 2, ...) in legends and hovers. */
export const replicateName = (k) => `replicate ${k}`;

/** The line style of replicate `k` drawn over a line of `color`. */
export function replicateLine(k, color) {
  return { color, width: 1, dash: DASHES[(k - 1) % DASHES.length] };
}

/** The legend entry of replicate `k` (a trace with no points; the replicate's lines share its
 * legend group, so a click on it hides them all). `yaxis`: the axis it sits on. */
export function replicateLegend(k, yaxis = "y") {
  return { type: "scatter", mode: "lines", x: [null], y: [null], yaxis, name: replicateName(k),
           legendgroup: replicateName(k), showlegend: true, hoverinfo: "skip", legendrank: 1000 + k, // after the run's

           line: { ...replicateLine(k, SWATCH), width: 1.6 } };
}

/** Trace fields of replicate `k`'s line of `color`: its group, no legend entry of its own. */
export function replicateTrace(k, color) {
  return { line: replicateLine(k, color), legendgroup: replicateName(k), showlegend: false, opacity: 0.85 };
}
