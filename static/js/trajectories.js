// The linked trajectory panel: joint angle, activations and torque of the clicked cells,
// one colour per run, overlaid on shared time axes.

export const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
                        "#8c564b", "#e377c2", "#bcbd22", "#7f7f7f"];

const MAX_POINTS = 4000; // per trace; the SVG stays responsive and the shape is unchanged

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
  const line = (extra) => ({ type: "scatter", mode: "lines", x: t, legendgroup: group, showlegend: false, ...extra });
  out.push(line({
    y: thin(sr.angle, s), name: run.label, showlegend: true,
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
             zeroline: false, ticklabelstandoff: 4 },
    yaxis: { title: { text: "θ [deg]" }, domain: domains.theta, zeroline: false, ticklabelstandoff: 4 },
  };
  if (hasAct) {
    layout.yaxis2 = { title: { text: "A [1]" }, domain: domains.act, anchor: "x", zeroline: false,
                      rangemode: "tozero", ticklabelstandoff: 4 };
  }
  if (hasTorque) {
    layout.yaxis3 = { title: { text: torqueUnit ? `T [${torqueUnit}]` : "T" }, domain: domains.torque, anchor: "x", zeroline: false,
                      ticklabelstandoff: 4 };
  }
  const annotations = annotationsOf(series, domains, hasAct);
  if (annotations.length) layout.annotations = annotations;
  // The notes above the plot sit below the toolbar's row (28 px at the top).
  if (series.some((sr) => Array.isArray(sr.target))) layout.margin.t = series.some((sr) => sr.duty) ? 62 : 46;
  return { data, layout };
}
