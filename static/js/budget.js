// The torque budget of the selected run's joint (the joint the muscle signals show), on one
// time axis with the replay's cursor: each part of the joint's generalised force (the MTU
// pair, the implicit MTU stiffness term, the passive spring and damper, joint limits,
// contacts, gravity and velocity products) and their sum M q̈, from the run JSON's
// `torque_budget` (docs/model.md §10, "Torque budget"); the legend gives each part's share
// of the joint's RMS torque over the steady state (`metrics.torque_budget_share`).

import { jointLabel } from "./signals.js";

/** The parts' colours, in the order the result lists them (sim/bodies/torque_budget.py's PARTS;
 * their words come with the result, `torque_budget_words`); the last part is their sum. */
const COLOURS = ["#2ca02c", "#98df8a", "#1f77b4", "#17becf", "#9467bd", "#ff7f0e", "#8c564b"];
const SUM_COLOUR = "#222";

/** Whether a result carries a torque budget. */
export function hasBudget(result) {
  return !!(result && result.torque_budget && Array.isArray(result.torque_budget.inertia));
}

/** The column of `joint` in the budget's (T, n_joints) arrays: a beetle joint by name, the
 * locust joint's only one. */
function columnOf(result, joint) {
  return Array.isArray(result.joint_names) ? Math.max(0, result.joint_names.indexOf(joint)) : 0;
}

/** The name of the budget's joint in `metrics.torque_budget_share`. */
function shareKey(result, col) {
  return Array.isArray(result.joint_names) ? result.joint_names[col] : "FeTi";
}

/**
 * The figure ({data, layout}) of `result`'s torque budget of `joint` (e.g. "R3_CFe"; the
 * locust joint has one) at replay time `t0`.
 */
export function budgetFigure(result, { joint = "L1_CFe", t0 = 0 } = {}) {
  const col = columnOf(result, joint);
  const b = result.torque_budget;
  const t = result.t_joint || result.t;
  const shares = ((result.metrics || {}).torque_budget_share || {})[shareKey(result, col)] || {};
  const unit = result.torque_unit || "";
  const wordsOf = result.torque_budget_words || {};
  const keys = Object.keys(b).filter((key) => Array.isArray(b[key]));
  const data = keys.map((key, i) => {
    const sum = i === keys.length - 1;
    const words = wordsOf[key] || key;
    const color = sum ? SUM_COLOUR : COLOURS[i % COLOURS.length];
    const y = b[key].map((row) => (Array.isArray(row) ? row[col] : row));
    const share = Number.isFinite(shares[key]) ? ` (${(100 * shares[key]).toFixed(1)} %)` : "";
    return {
      type: "scatter", mode: "lines", x: t, y, name: `${words}${share}`, meta: key,
      line: { color, width: sum ? 2 : 1.3, dash: sum ? "dot" : "solid" },
      hovertemplate: `${words} = %{y:.3g} ${unit}<extra></extra>`,
    };
  });
  const body = Array.isArray(result.joint_names);
  const title = body ? jointLabel(result.joint_names[col]) : "Femur-tibia joint";
  // the beetle's shares are over the steady walk, the locust joint's (a transient) over the run
  const over = body ? "steady state" : "whole run";
  return {
    data,
    layout: {
      title: { text: `${title}: torque budget (share of the RMS torque, ${over})`, font: { size: 13 },
               x: 0.01, y: 0.99, yanchor: "top" },
      // the legend (eight parts, one to three rows) below the time axis's title, not over it
      margin: { l: 62, r: 12, t: 34, b: 120 }, clickanywhere: true, hovermode: "x unified", dragmode: false,
      legend: { orientation: "h", x: 0, y: -0.25, yanchor: "top", font: { size: 11 } },
      font: { family: "system-ui, sans-serif", size: 11 }, paper_bgcolor: "rgba(0,0,0,0)",
      xaxis: { title: { text: "t [s]" }, zeroline: false },
      yaxis: { title: { text: unit ? `torque [${unit}]` : "torque" }, zeroline: true, zerolinecolor: "#bbb" },
      shapes: [{ type: "line", xref: "x", yref: "paper", x0: t0, x1: t0, y0: 0, y1: 1,
                 line: { color: "black", width: 1.5 } }],
    },
  };
}
