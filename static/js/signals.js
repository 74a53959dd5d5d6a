// The muscle signals of the selected run, on one time axis with the replay's cursor: for a
// beetle joint (chosen by leg and joint name) its target and angle, flexor and extensor
// activation and the MTU pair's torque; for the locust joint its angle, activation A_m with
// the deactivation rate g_a, and the extensor's torque. Replicates of a beetle run overlay in
// the colour of each signal, thin, each in its own dash pattern (replicates.js).

import { replicateLegend, replicateName, replicateTrace } from "./replicates.js";
import { unitSuffix } from "./registry.js";

const SIDES = { L: "left", R: "right" };
const PAIRS = { 1: "front", 2: "middle", 3: "hind" };
const JOINT_WORDS = { ThC: "thorax-coxa", CFe: "coxa-femur", FeTi: "femur-tibia" };
const COLOURS = { angle: "#222", target: "#222", flexor: "#1f77b4", extensor: "#d62728", torque: "#2ca02c",
                  gain: "#9467bd" };

/** "R3_CFe" -> "right hind coxa-femur" (the name unchanged when it is not a leg's joint). */
export function jointLabel(name) {
  const m = /^([LR])([123])_(ThC|CFe|FeTi)$/.exec(name || "");
  return m ? `${SIDES[m[1]]} ${PAIRS[m[2]]} ${JOINT_WORDS[m[3]]}` : name;
}

/** "R3" -> "right hind". */
export function legLabel(leg) {
  const m = /^([LR])([123])$/.exec(leg || "");
  return m ? `${SIDES[m[1]]} ${PAIRS[m[2]]}` : leg;
}

/** Whether a result has signals to draw: a beetle run (per joint) or a single joint's run. */
export function hasSignals(result) {
  if (!result) return false;
  return (Array.isArray(result.joint_names) && Array.isArray(result.activation)) ||
    (Array.isArray(result.theta_deg) && Array.isArray(result.a_ext));
}

export const isBodyRun = (result) => Array.isArray(result && result.joint_names);

/** The series of one beetle joint (column `col` of the (T, 18) arrays). */
function bodySeries(result, col) {
  const pick = (rows) => (Array.isArray(rows) ? rows.map((r) => (Array.isArray(r) ? r.flat()[col] : null)) : null);
  const act = Array.isArray(result.activation) ? result.activation : [];
  return {
    t: result.t_joint || result.t,
    angle: pick(result.joint_deg), target: pick(result.target_deg),
    flexor: act.map((row) => (row[col] || [])[0]), extensor: act.map((row) => (row[col] || [])[1]),
    torque: pick(result.joint_torque),
  };
}

const DOMAINS = { top: [0.68, 1], mid: [0.36, 0.62], low: [0, 0.3] };

function line(x, y, name, color, axis, extra = {}) {
  return { type: "scatter", mode: "lines", x, y, name, yaxis: axis, line: { color, width: 1.5, ...(extra.line || {}) },
           hovertemplate: `${name} = %{y:.3g}${extra.unit || ""}<extra></extra>`, ...extra.trace };
}

function cursorShape(t) {
  return { type: "line", xref: "x", yref: "paper", x0: t, x1: t, y0: 0, y1: 1, line: { color: "black", width: 1.5 } };
}

function layoutOf(title, axes, t0, torqueUnit) {
  return {
    title: { text: title, font: { size: 13 }, x: 0.01, y: 0.99, yanchor: "top" },
    margin: { l: 62, r: 12, t: 34, b: 40 }, clickanywhere: true, hovermode: "x unified", dragmode: false,
    legend: { orientation: "h", x: 0, y: -0.12, yanchor: "top", font: { size: 11 } },
    font: { family: "system-ui, sans-serif", size: 11 }, paper_bgcolor: "rgba(0,0,0,0)",
    xaxis: { title: { text: "t [s]" }, anchor: "y3", zeroline: false },
    yaxis: { title: { text: axes[0] }, domain: DOMAINS.top, zeroline: false },
    yaxis2: { title: { text: axes[1] }, domain: DOMAINS.mid, anchor: "x", zeroline: false, rangemode: "tozero" },
    yaxis3: { title: { text: `${axes[2]}${unitSuffix(torqueUnit)}` }, domain: DOMAINS.low, anchor: "x",
              zeroline: true, zerolinecolor: "#bbb" },
    shapes: [cursorShape(t0)],
  };
}

/**
 * The figure ({data, layout}) of `result`'s signals at replay time `t0`; a beetle run's joint
 * `joint` (e.g. "R3_CFe"), with `replicates` ([result]) of the same run overlaid.
 */
export function signalsFigure(result, { joint = "L1_CFe", t0 = 0, replicates = [] } = {}) {
  if (isBodyRun(result)) {
    const col = Math.max(0, result.joint_names.indexOf(joint));
    const s = bodySeries(result, col);
    const data = [];
    replicates.forEach((rep, i) => {
      const k = i + 1; // replicate 0 is the run itself
      const r = bodySeries(rep, col);
      const copy = (x, y, what, color, axis, unit = "") => {
        const { line: style, ...trace } = replicateTrace(k, color);
        data.push(line(x, y, `${what}, ${replicateName(k)}`, color, axis, { line: style, trace, unit }));
      };
      data.push(replicateLegend(k));
      copy(r.t, r.angle, "angle", COLOURS.angle, "y", "°");
      copy(r.t, r.flexor, "flexor A<sub>fl</sub>", COLOURS.flexor, "y2");
      copy(r.t, r.extensor, "extensor A<sub>ext</sub>", COLOURS.extensor, "y2");
      if (r.torque) copy(r.t, r.torque, "MTU torque", COLOURS.torque, "y3", ` ${rep.torque_unit || ""}`);
    });
    data.push(line(s.t, s.target, "target", COLOURS.target, "y", { line: { dash: "dash", width: 1.2 }, unit: "°" }));
    data.push(line(s.t, s.angle, "angle", COLOURS.angle, "y", { unit: "°" }));
    data.push(line(s.t, s.flexor, "flexor A<sub>fl</sub>", COLOURS.flexor, "y2"));
    data.push(line(s.t, s.extensor, "extensor A<sub>ext</sub>", COLOURS.extensor, "y2"));
    if (s.torque) data.push(line(s.t, s.torque, "MTU torque", COLOURS.torque, "y3", { unit: ` ${result.torque_unit || ""}` }));
    const layout = layoutOf(`${jointLabel(result.joint_names[col])}: target and angle, activations, MTU torque`,
                            ["angle [deg]", "activation [1]", "torque"], t0, result.torque_unit);
    if (replicates.length) { // a longer legend: below the time axis's title, not over it
      layout.legend.y = -0.17;
      layout.margin.b = 66;
    }
    return { data, layout };
  }
  const t = result.t;
  const data = [
    line(t, result.theta_deg, "angle θ", COLOURS.angle, "y", { unit: "°" }),
    line(t, result.a_ext, "activation A<sub>m</sub>", COLOURS.extensor, "y2"),
  ];
  if (Array.isArray(result.deactivation_rate)) data.push(line(t, result.deactivation_rate, "g<sub>a</sub>", COLOURS.gain, "y2"));
  if (Array.isArray(result.torque)) {
    data.push(line(t, result.torque, "extensor torque", COLOURS.torque, "y3", { unit: ` ${result.torque_unit || ""}` }));
  }
  const words = Array.isArray(result.deactivation_rate) ? "activation and g<sub>a</sub>" : "activation";
  const layout = layoutOf(`Femur-tibia joint: angle, ${words}, torque`,
                          ["angle [deg]", Array.isArray(result.deactivation_rate) ? "A<sub>m</sub>, g<sub>a</sub> [1]" : "A<sub>m</sub> [1]",
                           "torque"], t0, result.torque_unit);
  return { data, layout };
}

export { cursorShape as signalsCursor };
