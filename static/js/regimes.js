// What the thesis draws on top of its chapter 6 maps, as data.

/** The thesis figure (GET /api/presets name) these overlays belong to: they are drawn on maps
 * of its model and metric, whose spec the caller passes as `figure`. */
export const REGIME_FIGURE = "fig6_4B";

function likeFigure(spec, figure) {
  return !!(spec && figure && spec.model === figure.model && spec.metric === figure.metric && spec.axes.length === 2);
}

function axisNames(spec) {
  return spec.axes.map((a) => a.name);
}

/**
 * Regime labels I-III of the eta_a x eta_j maps (Figs. 6.4B, 6.5): at the representative
 * points of Fig. 6.5A (sec. 6.2.2): regime I (active-dominated) at eta_a = 100,
 * eta_j = 0.1; II (balanced) at eta_a = 100, eta_j = 10; III (passive-dominated) at
 * eta_a = 1, eta_j = 10. `figure`: the spec of REGIME_FIGURE's preset (null: no labels).
 * Returns [{x, y, text, hover}] in the map's axis order, or [].
 */
export function regimeLabels(spec, figure) {
  if (!likeFigure(spec, figure)) return [];
  const names = axisNames(spec);
  if (!(names.includes("eta_a") && names.includes("eta_j"))) return [];
  const points = [
    { eta_a: 100, eta_j: 0.1, text: "I", hover: "Regime I: active muscle stiffness sets the range" },
    { eta_a: 100, eta_j: 10, text: "II", hover: "Regime II: balance of active and passive elements" },
    { eta_a: 1, eta_j: 10, text: "III", hover: "Regime III: passive resistance suppresses the range" },
  ];
  return points.map((p) => ({ x: p[names[0]], y: p[names[1]], text: p.text, hover: p.hover }));
}

/**
 * The yellow star of Fig. 6.4 (eta_a = 1000, eta_j = 1, f_hat = 1) on the mu_c = 1 maps
 * (of REGIME_FIGURE's model and metric, `figure`) whose two axes are among those three
 * parameters; null elsewhere.
 */
export function referenceStar(spec, figure) {
  if (!likeFigure(spec, figure)) return null;
  const star = { eta_a: 1000, eta_j: 1, f_hat: 1 };
  const names = axisNames(spec);
  if (!names.every((n) => n in star)) return null;
  const fixed = spec.fixed || {};
  if ((fixed.mu_c ?? 1) !== 1 || (fixed.mu_m ?? 1) !== 1) return null;
  return { x: star[names[0]], y: star[names[1]], text: "η<sub>a</sub> = 1000, η<sub>j</sub> = 1, f̂ = 1 (Fig. 6.4 star)" };
}
