// The two ways to ask for a map: a thesis preset (grouped by chapter) or a custom sweep
// spec built from GET /api/models.

import { modelInfo, paramInfo, plainSymbol, textLabel, sweepStimulusKinds, sweepAxisNames, metricUsable,
         metricNeeds } from "./registry.js";
import { $, el } from "./util.js";

export const CHAPTERS = [
  ["fig5_", "Chapter 5: locust joint (MuJoCo)"],
  ["fig6_", "Chapter 6: antagonistic joint"],
  ["fig7_", "Chapter 7: dung beetle"],
];

function parseValue(v) {
  if (v === "true" || v === "false") return v === "true";
  if (v === "null") return null;
  if (v !== "" && Number.isFinite(Number(v))) return Number(v);
  return v;
}

/** A value as parameter `info` (GET /api/models: type float | int | bool | choice) takes it;
 * throws {field, reason} for what can be told here (the server checks ranges). */
function typedValue(info, raw, field) {
  if (raw === "null" && info.optional) return null;
  const problem = (reason) => { throw { field, reason }; };
  switch (info.type) {
    case "bool":
      if (raw !== "true" && raw !== "false") problem(`must be true or false, got "${raw}"`);
      return raw === "true";
    case "int":
      if (!/^[+-]?\d+$/.test(raw)) problem(`must be an integer, got "${raw}"`);
      return Number(raw);
    case "choice":
      if ((info.choices || []).length && !info.choices.includes(raw)) {
        problem(`must be one of ${info.choices.join(", ")}; got "${raw}"`);
      }
      return raw;
    case "float":
      if (raw === "" || !Number.isFinite(Number(raw))) problem(`must be a number, got "${raw}"`);
      return Number(raw);
    default:
      return parseValue(raw);
  }
}

/**
 * "name=value" lines -> {name: value}. With `infoOf(name)` (a parameter's declaration or
 * null) values take their declared type; otherwise numbers, booleans and null are parsed.
 * Throws {field, reason}.
 */
export function parseAssignments(text, field, infoOf = null) {
  const out = {};
  text.split("\n").forEach((raw, k) => {
    const line = raw.trim();
    if (!line || line.startsWith("#")) return;
    const m = /^([A-Za-z_][\w.]*)\s*=\s*(.*)$/.exec(line);
    if (!m) throw { field, reason: `line ${k + 1}: expected name=value, got "${line}"` };
    const v = m[2].trim();
    const info = infoOf ? infoOf(m[1]) : null;
    out[m[1]] = info ? typedValue(info, v, `${field}.${m[1]}`) : parseValue(v);
  });
  return out;
}

export function formatAssignments(obj) {
  return Object.entries(obj || {}).map(([k, v]) => `${k}=${v === null ? "null" : v}`).join("\n");
}

/** A preset as the page names it: its figure and caption (GET /api/presets). */
const presetText = (p) => plainSymbol(p.figure && p.caption ? `${p.figure}: ${p.caption}` : p.title || p.name);

/** Fill the preset <select> with one <optgroup> per chapter. */
export function fillPresets(select, presets) {
  select.replaceChildren();
  const used = new Set();
  for (const [prefix, title] of CHAPTERS) {
    const group = el("optgroup", { label: title });
    for (const p of presets.filter((q) => q.name.startsWith(prefix))) {
      group.append(el("option", { value: p.name }, presetText(p)));
      used.add(p.name);
    }
    if (group.children.length) select.append(group);
  }
  const rest = presets.filter((p) => !used.has(p.name));
  if (rest.length) {
    const group = el("optgroup", { label: "Other" });
    for (const p of rest) group.append(el("option", { value: p.name }, presetText(p)));
    select.append(group);
  }
}

/** The custom sweep form: builds a SPEC for POST /api/sweeps from the registry's models. */
export class CustomSweepForm {
  constructor(catalog) {
    this.catalog = catalog; // {models: {name: model}, stimuli: [{kind, params}], protocols}
    this.extras = {}; // spec fields the form does not show (dt_out, h_max, metric_options, ...)
    for (const k of [0, 1]) this.buildAxis(k);
    const modelSel = $("custom-model");
    const sweepable = Object.values(catalog.models).filter((m) => m.sweepable);
    for (const m of sweepable) modelSel.append(el("option", { value: m.name }, m.description));
    // The registry's order: the first sweepable model starts the form.
    if (sweepable.length) modelSel.value = sweepable[0].name;
    modelSel.addEventListener("change", () => { this.extras = {}; this.setModel(modelSel.value); });
    $("axis-1-on").addEventListener("change", () => { $("axis-1").disabled = !$("axis-1-on").checked; });
    $("custom-stimulus").addEventListener("change", () => this.setStimulus($("custom-stimulus").value));
    if (modelSel.value) this.setModel(modelSel.value);
  }

  buildAxis(k) {
    const fs = $(`axis-${k}`);
    const id = (f) => `axis-${k}-${f}`;
    fs.append(el("label", { for: id("name") }, "Parameter"));
    fs.append(el("select", { id: id("name"), required: "" }));
    const nums = [["start", "Start", "any"], ["stop", "Stop", "any"], ["count", "Cells", "1"]];
    for (const [f, text, step] of nums) {
      fs.append(el("label", { for: id(f) }, text));
      const attrs = { id: id(f), type: "number", step, required: "" };
      if (f === "count") Object.assign(attrs, { min: "1", max: "4096" });
      fs.append(el("input", attrs));
    }
    fs.append(el("label", { for: id("scale") }, "Scale"));
    const scale = el("select", { id: id("scale") });
    scale.append(el("option", { value: "log" }, "log"), el("option", { value: "linear" }, "linear"));
    fs.append(scale);
  }

  /** The parameters a sweep of `model` with stimulus `kind` can vary (GET /api/models
   * `sweep_axes`), by their declarations. */
  sweepParams(model, kind) {
    const m = modelInfo(this.catalog, model);
    return sweepAxisNames(m, kind).map((name) => paramInfo(this.catalog, model, name, kind) || { name });
  }

  /** The axis parameter choices of `model` with stimulus `kind`, keeping what is chosen. */
  fillAxisNames(model, kind) {
    const params = this.sweepParams(model, kind);
    for (const k of [0, 1]) {
      const sel = $(`axis-${k}-name`);
      const chosen = sel.value;
      sel.replaceChildren();
      for (const p of params) {
        const label = textLabel(p, p.name);
        sel.append(el("option", { value: p.name }, p.description ? `${label}: ${plainSymbol(p.description)}` : label));
      }
      if (params.some((p) => p.name === chosen)) sel.value = chosen;
    }
  }

  /** The metric choices of `model`: those its stimulus `kind` (and trace, if any) allow. */
  fillMetrics(model, kind, chosen) {
    const m = modelInfo(this.catalog, model);
    const sel = $("custom-metric");
    const keep = chosen === undefined ? sel.value : chosen;
    sel.replaceChildren();
    const hasTrace = !!(this.extras.metric_options && this.extras.metric_options.trace);
    for (const mtr of (m && m.metrics) || []) {
      const usable = metricUsable(mtr, kind, hasTrace);
      const text = `${textLabel(mtr, mtr.name)}: ${plainSymbol(mtr.description || mtr.name)}` +
        (usable ? "" : ` (${metricNeeds(mtr, kind, hasTrace)})`);
      const opt = el("option", { value: mtr.name }, text);
      opt.disabled = !usable;
      sel.append(opt);
    }
    const options = [...sel.options];
    const pick = options.find((o) => o.value === keep && !o.disabled) || options.find((o) => !o.disabled);
    if (pick) sel.value = pick.value;
  }

  /** A new stimulus kind: its parameters (at their defaults) and what the axes may vary. */
  setStimulus(kind) {
    const model = $("custom-model").value;
    this.fillAxisNames(model, kind);
    this.fillMetrics(model, kind);
    const stim = this.catalog.stimuli.find((q) => q.kind === kind);
    $("custom-stimulus-params").value = stim
      ? formatAssignments(Object.fromEntries(stim.params.filter((q) => q.default !== null).map((q) => [q.name, q.default])))
      : "";
    this.stimulusHint(kind);
  }

  /** The choices of the stimulus's word parameters (e.g. a protocol's name), from the registry. */
  stimulusHint(kind) {
    const stim = this.catalog.stimuli.find((q) => q.kind === kind);
    const words = stim ? stim.params.filter((q) => q.type === "choice" && (q.choices || []).length) : [];
    $("custom-stimulus-hint").textContent = words.map((q) => `${q.name}: ${q.choices.join(", ")}`).join("; ");
  }

  /** Show `model` with `spec` (a preset's or a shared one) or else the model's sweep example. */
  setModel(model, spec = null) {
    const m = modelInfo(this.catalog, model);
    const example = (m && m.sweep_example) || {};
    const d = spec || example;
    $("custom-model").value = model;
    const stimSel = $("custom-stimulus");
    stimSel.replaceChildren();
    const kinds = sweepStimulusKinds(m);
    for (const k of kinds) stimSel.append(el("option", { value: k }, k.replace(/_/g, " "))); // "beetle profile"
    const stimulus = d.stimulus || (m && m.default_stimulus) || { kind: kinds[0] };
    if (kinds.includes(stimulus.kind)) stimSel.value = stimulus.kind;
    this.fillMetrics(model, stimSel.value, d.metric);
    this.fillAxisNames(model, stimSel.value);
    const axes = d.axes || [];
    for (const k of [0, 1]) {
      const axis = axes[k];
      if (axis) {
        $(`axis-${k}-name`).value = axis.name;
        $(`axis-${k}-start`).value = axis.start;
        $(`axis-${k}-stop`).value = axis.stop;
        $(`axis-${k}-count`).value = axis.count;
        $(`axis-${k}-scale`).value = axis.scale || "log";
      }
    }
    const two = axes.length !== 1;
    $("axis-1-on").checked = two;
    $("axis-1").disabled = !two;
    const { kind, ...stimRest } = stimulus;
    $("custom-stimulus-params").value = formatAssignments(stimRest);
    $("custom-fixed").value = formatAssignments(d.fixed);
    const duration = d.duration ?? (m && m.default_duration);
    $("custom-duration").value = duration ?? "";
    this.stimulusHint(stimSel.value);
    $("custom-duration-unit").textContent = m ? `[${m.time_unit_symbol}]` : "";
  }

  /** Load `spec` (e.g. a preset's) into the form, keeping the fields the form does not show. */
  load(spec) {
    // The title names the preset, which an edited sweep no longer is.
    const { model, axes, metric, fixed, stimulus, duration, title, ...extras } = spec;
    this.extras = extras;
    this.setModel(model, spec);
  }

  /** The spec the form describes; throws {field, reason} for what it can tell locally. */
  spec() {
    const model = $("custom-model").value;
    const axes = [];
    for (const k of $("axis-1-on").checked ? [0, 1] : [0]) {
      axes.push({
        name: $(`axis-${k}-name`).value,
        start: Number($(`axis-${k}-start`).value),
        stop: Number($(`axis-${k}-stop`).value),
        count: Number($(`axis-${k}-count`).value),
        scale: $(`axis-${k}-scale`).value,
      });
    }
    const kind = $("custom-stimulus").value;
    const stim = this.catalog.stimuli.find((s) => s.kind === kind);
    const stimInfo = (name) => (stim ? stim.params.find((p) => p.name === name) || null : null);
    const modelParam = (name) => {
      const m = modelInfo(this.catalog, model);
      return (m && m.params.find((p) => p.name === name)) || null;
    };
    const stimulus = { kind, ...parseAssignments($("custom-stimulus-params").value, "stimulus", stimInfo) };
    return {
      ...this.extras,
      model,
      axes,
      metric: $("custom-metric").value,
      fixed: parseAssignments($("custom-fixed").value, "fixed", modelParam),
      stimulus,
      duration: Number($("custom-duration").value),
    };
  }
}
