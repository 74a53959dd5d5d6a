// The two ways to ask for a map: a thesis preset (grouped by chapter) or a custom sweep
// spec built from GET /api/models.

export const SWEEPABLE = ["single_mtu", "antagonistic", "locust_joint", "beetle"];

// The metrics each kind of model can be swept over (sim.analysis.sweeps METRICS, PHYSICS_METRICS,
// BEETLE_METRICS); /api/models does not list them. "rmse" needs an uploaded trace.
const ENGINE_METRICS = ["theta_p2p", "theta_peak", "peak_velocity", "tau_relax", "theta_ext", "theta_fl",
                        "theta_final"];
export const METRICS_OF = {
  single_mtu: ENGINE_METRICS,
  antagonistic: ENGINE_METRICS,
  locust_joint: ["theta_peak", "peak_velocity", "tau_relax", "theta_final"],
  beetle: ["forward_distance_cm", "mean_speed_cm_s", "cfe_rmse_deg", "p2p_ratio", "feti_p2p_deg",
           "min_thorax_height_cm", "max_tilt_deg", "lateral_drift_cm"],
};

// Starting points of a new custom sweep, per model (the axes of the thesis's maps).
const DEFAULTS = {
  single_mtu: { axes: [["eta_a", 0.1, 1e4, "log"], ["eta_p", 0.01, 100, "log"]], metric: "theta_peak",
                stimulus: "pulse", duration: 5 },
  antagonistic: { axes: [["eta_a", 0.1, 1e4, "log"], ["eta_j", 0.01, 100, "log"]], metric: "theta_p2p",
                  stimulus: "sine", stimulusText: "f_hat=1\namplitude=1",
                  fixed: "gamma=1\nJ_hat=0.1\nmu_c=1\nmu_m=1\ngravity_zero_deg=90", duration: 5 },
  locust_joint: { axes: [["kappa_pass", 1e-4, 100, "log"], ["beta_pass", 1e-3, 10, "log"]], metric: "theta_peak",
                  stimulus: "protocol", stimulusText: "name=single_spike\ndrive=activation", duration: 1, count: 8 },
  beetle: { axes: [["f_hz", 0.1, 10, "log"], ["S_mass", 1, 20, "linear"]], metric: "forward_distance_cm",
            stimulus: "none", fixed: "terrain=flat", duration: 4, count: 4 },
};

export const CHAPTERS = [
  ["fig5_", "Chapter 5: locust joint (MuJoCo)"],
  ["fig6_", "Chapter 6: antagonistic joint"],
  ["fig7_", "Chapter 7: dung beetle"],
];

const $ = (id) => document.getElementById(id);

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

/** "name=value" lines -> {name: value}; numbers and booleans parsed. Throws {field, reason}. */
export function parseAssignments(text, field) {
  const out = {};
  text.split("\n").forEach((raw, k) => {
    const line = raw.trim();
    if (!line || line.startsWith("#")) return;
    const m = /^([A-Za-z_][\w.]*)\s*=\s*(.*)$/.exec(line);
    if (!m) throw { field, reason: `line ${k + 1}: expected name=value, got "${line}"` };
    const v = m[2].trim();
    if (v === "true" || v === "false") out[m[1]] = v === "true";
    else if (v !== "" && Number.isFinite(Number(v))) out[m[1]] = Number(v);
    else out[m[1]] = v;
  });
  return out;
}

export function formatAssignments(obj) {
  return Object.entries(obj || {}).map(([k, v]) => `${k}=${v}`).join("\n");
}

/** Fill the preset <select> with one <optgroup> per chapter. */
export function fillPresets(select, presets) {
  select.replaceChildren();
  const used = new Set();
  for (const [prefix, title] of CHAPTERS) {
    const group = el("optgroup", { label: title });
    for (const p of presets.filter((q) => q.name.startsWith(prefix))) {
      group.append(el("option", { value: p.name }, p.title || p.name));
      used.add(p.name);
    }
    if (group.children.length) select.append(group);
  }
  const rest = presets.filter((p) => !used.has(p.name));
  if (rest.length) {
    const group = el("optgroup", { label: "Other" });
    for (const p of rest) group.append(el("option", { value: p.name }, p.title || p.name));
    select.append(group);
  }
}

/** The custom sweep form: builds a SPEC for POST /api/sweeps. */
export class CustomSweepForm {
  constructor(catalog) {
    this.catalog = catalog; // {models: {name: model}, stimuli: [{kind, params}], protocols}
    this.extras = {}; // spec fields the form does not show (dt_out, h_max, metric_options, ...)
    for (const k of [0, 1]) this.buildAxis(k);
    const modelSel = $("custom-model");
    for (const name of SWEEPABLE.filter((n) => n in catalog.models)) {
      modelSel.append(el("option", { value: name }, `${name}: ${catalog.models[name].description}`));
    }
    if ("antagonistic" in catalog.models) modelSel.value = "antagonistic"; // the chapter 6 joint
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

  /** Parameters a sweep of `model` can vary: the model's, and the engine stimulus's. */
  sweepParams(model, stimulusKind) {
    const m = this.catalog.models[model];
    const params = [...(m ? m.params : [])];
    const stim = this.catalog.stimuli.find((s) => s.kind === stimulusKind);
    if (stim && (model === "single_mtu" || model === "antagonistic")) params.push(...stim.params);
    return params;
  }

  /** The axis parameter choices of `model` with stimulus `kind`, keeping what is chosen. */
  fillAxisNames(model, kind) {
    const params = this.sweepParams(model, kind);
    for (const k of [0, 1]) {
      const sel = $(`axis-${k}-name`);
      const chosen = sel.value;
      sel.replaceChildren();
      for (const p of params) {
        const unit = p.unit && p.unit !== "1" ? ` [${p.unit}]` : "";
        sel.append(el("option", { value: p.name }, `${p.name}${unit}`));
      }
      if (params.some((p) => p.name === chosen)) sel.value = chosen;
    }
  }

  /** A new stimulus kind: its parameters (at their defaults) and what the axes may vary. */
  setStimulus(kind) {
    const model = $("custom-model").value;
    this.fillAxisNames(model, kind);
    const stim = this.catalog.stimuli.find((q) => q.kind === kind);
    $("custom-stimulus-params").value = kind === "protocol" ? (DEFAULTS.locust_joint.stimulusText)
      : stim ? stim.params.map((q) => `${q.name}=${q.default}`).join("\n") : "";
    this.stimulusHint(kind);
  }

  stimulusHint(kind) {
    $("custom-stimulus-hint").textContent = kind === "protocol"
      ? `name: ${this.catalog.protocols.join(", ")}; drive: pulse or activation` : "";
  }

  setModel(model, spec = null) {
    const d = DEFAULTS[model] || DEFAULTS.antagonistic;
    $("custom-model").value = model;
    const stimSel = $("custom-stimulus");
    stimSel.replaceChildren();
    const kinds = model === "locust_joint" ? ["protocol"]
      : model === "beetle" ? ["none"] : this.catalog.stimuli.map((s) => s.kind);
    for (const k of kinds) stimSel.append(el("option", { value: k }, k));
    const stimulusKind = spec ? (spec.stimulus || {}).kind || "none" : d.stimulus;
    if (kinds.includes(stimulusKind)) stimSel.value = stimulusKind;
    const metricSel = $("custom-metric");
    metricSel.replaceChildren();
    for (const mtr of METRICS_OF[model] || ENGINE_METRICS) metricSel.append(el("option", { value: mtr }, mtr));
    metricSel.value = spec ? spec.metric : d.metric;
    this.fillAxisNames(model, stimSel.value);
    for (const k of [0, 1]) {
      const sel = $(`axis-${k}-name`);
      const axis = spec ? spec.axes[k] : d.axes[k] && { name: d.axes[k][0], start: d.axes[k][1],
                                                          stop: d.axes[k][2], scale: d.axes[k][3],
                                                          count: d.count || 24 };
      if (axis) {
        sel.value = axis.name;
        $(`axis-${k}-start`).value = axis.start;
        $(`axis-${k}-stop`).value = axis.stop;
        $(`axis-${k}-count`).value = axis.count;
        $(`axis-${k}-scale`).value = axis.scale || "log";
      }
    }
    const two = spec ? spec.axes.length === 2 : true;
    $("axis-1-on").checked = two;
    $("axis-1").disabled = !two;
    if (spec) {
      const { kind, ...stimRest } = spec.stimulus || {};
      $("custom-stimulus-params").value = formatAssignments(stimRest);
      $("custom-fixed").value = formatAssignments(spec.fixed);
      $("custom-duration").value = spec.duration;
    } else {
      $("custom-stimulus-params").value = d.stimulusText || "";
      $("custom-fixed").value = d.fixed || "";
      $("custom-duration").value = d.duration;
    }
    this.stimulusHint(stimSel.value);
    const m = this.catalog.models[model];
    $("custom-duration-unit").textContent = m ? `[${m.time_unit === "tau" ? "τ" : m.time_unit}]` : "";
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
    const stimulus = { kind: $("custom-stimulus").value,
                       ...parseAssignments($("custom-stimulus-params").value, "stimulus") };
    return {
      ...this.extras,
      model: $("custom-model").value,
      axes,
      metric: $("custom-metric").value,
      fixed: parseAssignments($("custom-fixed").value, "fixed"),
      stimulus,
      duration: Number($("custom-duration").value),
    };
  }
}
