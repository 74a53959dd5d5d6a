// The dashboard's shared state: the catalog read from the API at start-up, what the page shows
// (`view`: everything but the sweep's job details goes into the URL), the panels, and the
// labels of parameters by their registry symbols.

import { api } from "./api.js";
import { writeState } from "./url_state.js";
import { paramInfo as registryParam, escapeHtml, htmlLabel, metricInfo, valueText } from "./registry.js";
import { sourceKey } from "./util.js";

// GET /api/models and GET /api/presets: {models: {name: model}, stimuli, protocols, readings,
// flags, flag_codes, presets, reference}.
export const catalog = { models: {}, stimuli: [], protocols: [], presets: [] };

export const view = {
  source: null, // {preset, count} | {spec}
  sweep: null, // {id, status, result, done, total}
  clicked: [], // [{index, color, label, params, simId, result, status}]
  levels: [],
  joint: null, // {x, y, text}
  range: null, // map zoom [x0, x1, y0, y1]
  thesis: null, // GET /api/sweeps/ID/thesis of the map shown
  showThesis: true, // the thesis's layer is drawn
  spread: false, // a map with replicates shows their range (max − min), not their median
  ownSweep: null, // id of the sweep this page started (not joined): cancelled when another starts
};

// The panels with a life of their own, set up by main: {viewer, gallery, compare, conditions}.
export const panels = { viewer: null, gallery: null, compare: null, conditions: null };

// The maps drawn on this page this visit, oldest first: [{source, spec}] (spec: the server's,
// with its defaults filled in), offered for a comparison over the same grid.
export const drawn = [];

export async function loadCatalog() {
  const [models, presets] = await Promise.all([api("/api/models"), api("/api/presets")]);
  for (const m of models.models) catalog.models[m.name] = m;
  catalog.stimuli = models.stimuli || [];
  catalog.protocols = models.protocols || [];
  catalog.readings = models.readings || [];
  catalog.flags = models.flags;
  catalog.flag_codes = models.flag_codes;
  catalog.presets = presets.presets || [];
  catalog.reference = presets.reference;
}

/** Remember a finished map (once per source; a source drawn again moves to the end). */
export function rememberDrawn(source, spec) {
  const key = sourceKey(source);
  const at = drawn.findIndex((d) => sourceKey(d.source) === key);
  if (at >= 0) drawn.splice(at, 1);
  drawn.push({ source, spec });
  if (panels.compare) panels.compare.refresh();
}

/** The spec of the map shown, once its result is there (else null). */
export function currentSpec() {
  return view.sweep && view.sweep.result ? view.sweep.result.spec : null;
}

/** The declaration of parameter `name` of the map's model (or of its stimulus). */
export function paramInfo(model, name, spec = null) {
  return registryParam(catalog, model, name, spec && spec.stimulus ? spec.stimulus.kind : null);
}

/** An axis label like "η<sub>a</sub>" or "κ<sub>pass</sub> [mN mm/rad]". */
export function labelOf(model, name, spec = null) {
  return htmlLabel(paramInfo(model, name, spec), name);
}

/** A metric's label by its symbol, without its unit (HTML). */
export function metricLabel(model, name) {
  return htmlLabel(metricInfo(catalog, model, name), name, { unit: false });
}

/** "η<sub>a</sub>=1.00, η<sub>j</sub>=10.0": a cell's parameters by their symbols. */
export function shortLabel(model, params, spec = null) {
  return Object.entries(params).map(([k, v]) => {
    const info = paramInfo(model, k, spec);
    const number = typeof v === "number" ? Number(v).toPrecision(3) : valueText(info, v);
    const unit = typeof v === "number" ? valueText(info, 1).replace(/^1/, "") : ""; // " Hz", or ""
    return `${htmlLabel(info, k, { unit: false })}=${escapeHtml(number + unit)}`;
  }).join(", ");
}

export function setStatus(text) {
  document.getElementById("page-status").textContent = text;
}

/** Write what the page shows into the URL. */
export function saveUrl() {
  const s = view.source || {};
  writeState({
    preset: s.preset || null,
    count: s.count || null,
    spec: s.spec || null,
    pts: view.clicked.map((c) => c.index),
    levels: view.levels,
    view: view.range,
    run: panels.viewer ? panels.viewer.selected : null,
    thesis: view.showThesis,
    cmp: panels.compare ? panels.compare.urlState() : null,
  });
}
