// What the page knows about the models comes from GET /api/models (the model registry): names,
// kinds, parameters with type, symbol and unit, stimuli, metrics and sweep examples. These
// helpers read that catalog; nothing here names a model or a metric.

const ESCAPES = { "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" };
const escapeHtml = (s) => String(s).replace(/[&<>"]/g, (c) => ESCAPES[c]);

/** "η_a" -> "η<sub>a</sub>", "η_a^eff" -> "η<sub>a</sub><sup>eff</sup>", "L_min/L_0" ->
 * "L<sub>min</sub>/L<sub>0</sub>": HTML for plotly labels and the page (escaped). */
export function subscripted(symbol) {
  return escapeHtml(symbol || "").replace(/([_^])([^_^/\s|]+)/g,
    (_, op, text) => (op === "_" ? `<sub>${text}</sub>` : `<sup>${text}</sup>`));
}

/** " [unit]", or "" for a dimensionless quantity (unit "1") or none. */
export function unitSuffix(unit) {
  return unit && unit !== "1" ? ` [${unit}]` : "";
}

/** A model's time unit as written on screen: the characteristic time "tau" is τ. */
export function timeUnitText(unit) {
  return unit === "tau" ? "τ" : unit || "";
}

export function modelInfo(catalog, model) {
  return (catalog && catalog.models && catalog.models[model]) || null;
}

/** The declaration of parameter `name` of `model` (its own, else its stimulus `kind`'s, else
 * any stimulus's), or null. */
export function paramInfo(catalog, model, name, kind = null) {
  const m = modelInfo(catalog, model);
  const own = m && [...(m.params || []), ...(m.options || [])].find((p) => p.name === name);
  if (own) return own;
  const stimuli = (catalog && catalog.stimuli) || [];
  const ordered = kind ? [...stimuli.filter((s) => s.kind === kind), ...stimuli.filter((s) => s.kind !== kind)]
    : stimuli;
  for (const s of ordered) {
    const p = (s.params || []).find((q) => q.name === name);
    if (p) return p;
  }
  return null;
}

export function metricInfo(catalog, model, name) {
  const m = modelInfo(catalog, model);
  return (m && (m.metrics || []).find((q) => q.name === name)) || null;
}

/** HTML label of a parameter or metric: "κ<sub>pass</sub> [mN mm/rad]" (name when unknown). */
export function htmlLabel(info, name, { unit = true } = {}) {
  const sym = subscripted((info && info.symbol) || name);
  return unit && info ? sym + escapeHtml(unitSuffix(info.unit)) : sym;
}

/** Plain-text label (for <option> and textContent): "κ_pass [mN mm/rad]". */
export function textLabel(info, name, { unit = true } = {}) {
  const sym = (info && info.symbol) || name;
  return unit && info ? sym + unitSuffix(info.unit) : sym;
}

/** The stimulus kinds a sweep of model `m` takes: the model's own for the engine's
 * (nondimensional) models; MuJoCo sweeps take only the model's default stimulus kind
 * (sim.analysis.sweeps.spec: the API lists every kind a single run takes). */
export function sweepStimulusKinds(m) {
  if (!m) return [];
  if (m.kind === "nondimensional") return [...(m.stimuli || [])];
  const k = m.default_stimulus && m.default_stimulus.kind;
  return k ? [k] : [...(m.stimuli || []).slice(0, 1)];
}

/** Whether the stimulus's own parameters can be sweep axes (the engine's models only). */
export function stimulusParamsSweepable(m) {
  return !!m && m.kind === "nondimensional";
}

/** Whether metric `info` can be computed for a sweep with stimulus `kind` (and a reference
 * trace or not). `needs` is null, a stimulus kind, or "trace". */
export function metricUsable(catalog, info, kind, hasTrace) {
  if (!info || !info.needs) return true;
  if ((catalog.stimuli || []).some((s) => s.kind === info.needs)) return info.needs === kind;
  return hasTrace; // not a stimulus: a reference trace (metric_options.trace)
}

/** The option that asks a model with replays to record one (an optional frame rate), or null. */
export function replayOption(m) {
  if (!m || !m.has_replay) return null;
  return (m.options || []).find((o) => o.name === "replay_fps") || null;
}

/** Models whose map cells (simulated on a click) can be replayed in 3D. */
export function replayableModels(catalog) {
  return Object.values((catalog && catalog.models) || {}).filter((m) => m.has_replay && m.sweepable);
}
