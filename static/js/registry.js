// What the page knows about the models comes from GET /api/models (the model registry): names,
// parameters with type, symbol and unit, stimuli, metrics (and the stimuli each is computed
// with), what a sweep of each model takes, the time unit's symbol, the flags' codes and the
// physical inputs of "place my joint". These helpers read that catalog; nothing here names a
// model, a metric, a parameter, a stimulus kind or a flag code, and nothing branches on a
// model's kind.

const ESCAPES = { "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" };
const UNESCAPES = Object.fromEntries(Object.entries(ESCAPES).map(([c, e]) => [e, c]));

/** `s` as text that HTML (and plotly's label markup) shows literally: & < > " ' escaped. Every
 * value from the URL, the API or a user field goes through this before it joins a label. */
export const escapeHtml = (s) => String(s).replace(/[&<>"']/g, (c) => ESCAPES[c]);

/**
 * Show label markup in element `node` without parsing HTML: `markup` is text escaped by
 * escapeHtml with, at most, the <sub>…</sub>, <sup>…</sup> and <br> that subscripted() and the
 * labels add. Those tags become elements (document.createElement), everything else a text node
 * (the five escapes decoded); any other tag shows as its text. This is the page's only way to
 * put a label with sub/superscripts into the DOM (no innerHTML: see
 * tests/app/test_static_safety.py).
 */
export function setMarkup(node, markup) {
  const root = document.createDocumentFragment();
  const stack = [root];
  for (const part of String(markup ?? "").split(/(<\/?(?:sub|sup)>|<br>)/)) {
    const top = stack[stack.length - 1];
    const tag = /^<(\/?)(sub|sup|br)>$/.exec(part);
    if (!tag) {
      if (part) top.append(document.createTextNode(part.replace(/&(?:amp|lt|gt|quot|#39);/g, (e) => UNESCAPES[e])));
    } else if (tag[2] === "br") {
      top.append(document.createElement("br"));
    } else if (!tag[1]) {
      const e = document.createElement(tag[2]);
      top.append(e);
      stack.push(e);
    } else if (stack.length > 1 && top.tagName.toLowerCase() === tag[2]) {
      stack.pop();
    }
  }
  node.replaceChildren(root);
}

/** "η_a" -> "η<sub>a</sub>", "η_a^eff" -> "η<sub>a</sub><sup>eff</sup>", "L_min/L_0" ->
 * "L<sub>min</sub>/L<sub>0</sub>": HTML for plotly labels and the page (escaped). */
export function subscripted(symbol) {
  return escapeHtml(symbol || "").replace(/([_^])([^_^/\s|]+)/g,
    (_, op, text) => (op === "_" ? `<sub>${text}</sub>` : `<sup>${text}</sup>`));
}

/** " [unit]", or "" for a dimensionless quantity (unit "1") or none; a scaled dimensionless
 * one ("1 (scaled)") in words, " (scaled, no unit)". */
export function unitSuffix(unit) {
  const scaled = /^1\s*\((.*)\)$/.exec(unit || "");
  if (scaled) return ` (${scaled[1]}, no unit)`;
  return unit && unit !== "1" ? ` [${unit}]` : "";
}

/** A parameter's value as the page writes it (`info`: its declaration, or null): a number to 3
 * significant digits with its unit ("0.886 Hz"), a boolean "true" or "false", a word as it is. */
export function valueText(info, v) {
  if (typeof v === "boolean") return v ? "true" : "false";
  if (typeof v !== "number") return String(v);
  const unit = info && info.unit && !/^1(\s|$)/.test(info.unit) ? ` ${info.unit}` : "";
  return `${Number(v.toPrecision(3))}${unit}`;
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

// Unicode's subscript and superscript letters and digits, for symbols in plain text (menus,
// form labels) where no <sub> can go.
const SUB = Object.fromEntries([..."0123456789aehijklmnoprstuvx+-=()"].map((c, i) => [c, [..."₀₁₂₃₄₅₆₇₈₉ₐₑₕᵢⱼₖₗₘₙₒₚᵣₛₜᵤᵥₓ₊₋₌₍₎"][i]]));
const SUP = Object.fromEntries([..."0123456789abcdefghijklmnoprstuvwxyz+-"].map((c, i) => [c, [..."⁰¹²³⁴⁵⁶⁷⁸⁹ᵃᵇᶜᵈᵉᶠᵍʰⁱʲᵏˡᵐⁿᵒᵖʳˢᵗᵘᵛʷˣʸᶻ⁺⁻"][i]]));

/** A symbol as plain text: "θ_p2p" -> "θₚ₂ₚ", "η_a^eff" -> "ηₐᵉᶠᶠ"; a part Unicode cannot
 * write (capitals: "ε_CFe") in parentheses, "ε(CFe)"; never an underscore or a caret. */
export function plainSymbol(symbol) {
  return String(symbol || "").replace(/([_^])([^_^/\s|]+)/g, (_, op, text) => {
    const table = op === "_" ? SUB : SUP;
    const chars = [...text];
    return chars.every((c) => table[c]) ? chars.map((c) => table[c]).join("") : op === "_" ? `(${text})` : `^(${text})`;
  });
}

/** Plain-text label (for <option> and textContent): "κₚₐₛₛ [mN mm/rad]". */
export function textLabel(info, name, { unit = true } = {}) {
  const sym = plainSymbol((info && info.symbol) || name);
  return unit && info ? sym + unitSuffix(info.unit) : sym;
}

/** The stimulus kinds a sweep of model `m` takes (GET /api/models `sweep_stimuli`). */
export function sweepStimulusKinds(m) {
  return m ? [...m.sweep_stimuli] : [];
}

/** The names of the parameters that can be a sweep axis of model `m` under stimulus `kind`
 * (GET /api/models `sweep_axes`: the model's, and where allowed the stimulus's). */
export function sweepAxisNames(m, kind) {
  return (m && m.sweep_axes[kind]) || [];
}

/** Whether metric `info` can be computed for a sweep with stimulus `kind` (GET /api/models:
 * the metric's `stimuli`) and, if it needs one (`needs_trace`), a reference trace. */
export function metricUsable(info, kind, hasTrace) {
  return !!info && info.stimuli.includes(kind) && (!info.needs_trace || hasTrace);
}

/** Why metric `info` cannot be computed here, in words ("" when it can). */
export function metricNeeds(info, kind, hasTrace) {
  if (!info.stimuli.includes(kind)) return `needs a stimulus of kind ${info.stimuli.join(" or ") || "(none)"}`;
  return info.needs_trace && !hasTrace ? "needs a reference trace" : "";
}

/** The code of flag `name` (GET /api/models `flag_codes`, e.g. "ok"); undefined when the
 * registry has no such flag. */
export function flagCode(catalog, name) {
  return catalog.flag_codes[name];
}

/** A model's time unit as written on screen (GET /api/models `time_unit_symbol`), or "". */
export function timeSymbol(catalog, model) {
  const m = modelInfo(catalog, model);
  return m ? m.time_unit_symbol : "";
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
