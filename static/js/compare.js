// Two readings side by side: the map shown, computed under two choices of one of the thesis's
// ambiguities (GET /api/models "readings"; POST /api/sweeps with "reading"), or beside another
// thesis figure over the same axes, or beside a map drawn before on this page (a preset or a
// custom sweep) over the same grid; with their difference map (B − A), linked hover and
// clicks (a click simulates the cell under both and overlays the two runs).

import { api, ApiError, waitForJob } from "./api.js";
import { axesOf, cellAt, transpose } from "./map.js";
import { escapeHtml, modelInfo, paramInfo, metricInfo, plainSymbol, setMarkup, subscripted, textLabel, unitSuffix } from "./registry.js";
import { PALETTE } from "./trajectories.js";
import { $, el, PLOT_CONFIG, showProblems, simulateCell, sourceKey, sweepBody } from "./util.js";

const OTHER = "figure:"; // option values: a reading's name, OTHER + a preset's name,
const DRAWN = "drawn:"; // or DRAWN + the index of a map drawn before (`drawn()`)
const DIVS = ["compare-map-a", "compare-map-b", "compare-diff"];

const asChoice = (raw) => (raw !== "" && Number.isFinite(Number(raw)) ? Number(raw) : raw);

const same = (u, v) => JSON.stringify(u ?? null) === JSON.stringify(v ?? null);
const valueText = (v) => (v === undefined || v === null ? "its default"
  : typeof v === "number" ? String(Number(v.toPrecision(6))) : typeof v === "object" ? JSON.stringify(v) : String(v));
// Spec fields other than the parameters, in words.
const FIELD_WORDS = { duration: "duration", dt_out: "output step", scheme: "integration scheme",
                      h_max: "largest step", metric_options: "metric options" };

export class ComparePanel {
  /** `current()`: the page's source ({preset, count} | {spec}); `onChange()`: the URL changed;
   * `onRuns()`: the compared runs changed (redraw the trajectory panel). */
  /** `drawn()`: the maps drawn on this page this visit, [{source, spec}] (spec: the server's);
   * `shownSpec()`: the spec of the map shown, once its result is there (else null). */
  constructor({ catalog, current, onChange, onRuns, paramLabel, metricLabel,
                drawn = () => [], shownSpec = () => null }) {
    Object.assign(this, { catalog, current, onChange, onRuns, paramLabel, metricLabel, drawn, shownSpec });
    this.job = null; // {a: {id, result}, b: {id, result}, choice: {...}}
    // {source, reading | null, a, b, other | null, other_source | null}: other_source is a
    // map drawn before ({preset, count} | {spec}), compared over the same grid.
    this.choice = null;
    this.clicked = []; // [{index, color, runs: [{label, color, dash, result}]}]
    this.linking = false;
    $("compare-reading").addEventListener("change", () => this.fillChoices());
    $("compare-card").addEventListener("toggle", () => { if ($("compare-card").open) this.fillReadings(); });
    $("compare-form").addEventListener("submit", (ev) => { ev.preventDefault(); this.submit(); });
    $("compare-close").addEventListener("click", () => this.close());
  }

  /** The spec the page's source sweeps (a preset's or a custom one). */
  baseSpec(source) {
    if (!source) return null;
    if (source.spec) return source.spec;
    const p = this.catalog.presets.find((q) => q.name === source.preset);
    return p ? p.spec : null;
  }

  /** The readings the shown map can take (its model or stimulus has the parameter, not an axis). */
  applicable(spec) {
    const m = modelInfo(this.catalog, spec.model);
    if (!m) return [];
    const axes = new Set(spec.axes.map((a) => a.name));
    const kind = spec.stimulus && spec.stimulus.kind;
    const stim = (this.catalog.stimuli || []).find((s) => s.kind === kind);
    return (this.catalog.readings || []).filter((r) => r.switchable && !axes.has(r.param) &&
      (r.where === "params" ? m.params.some((p) => p.name === r.param)
        : !!stim && stim.params.some((p) => p.name === r.param)));
  }

  /** The spec of `source` as the server normalised it when known (the map shown, or one drawn
   * before), else the preset's or the custom one (a preset's count applied to every axis). */
  specOf(source) {
    if (!source) return null;
    const key = sourceKey(source);
    if (key === sourceKey(this.current()) && this.shownSpec()) return this.shownSpec();
    const d = this.drawn().find((e) => sourceKey(e.source) === key);
    if (d) return d.spec;
    const spec = this.baseSpec(source);
    if (!spec || !source.count) return spec;
    return { ...spec, axes: spec.axes.map((a) => ({ ...a, count: source.count })) };
  }

  /** Why the map of spec `b` cannot be subtracted from the map of spec `a` cell by cell, in
   * words (null when both have the same model, metric and grid: axis names, ranges, counts and
   * scales). */
  gridProblem(a, b) {
    const kind = (s) => s.stimulus && s.stimulus.kind;
    const sym = (s, name) => textLabel(paramInfo(this.catalog, s.model, name, kind(s)), name, { unit: false });
    if (a.model !== b.model) {
      const m = modelInfo(this.catalog, b.model);
      return `another model (${m ? m.description : "not in the registry"})`;
    }
    if (a.metric !== b.metric) {
      return `another quantity (${textLabel(metricInfo(this.catalog, b.model, b.metric), b.metric)}, here ` +
        `${textLabel(metricInfo(this.catalog, a.model, a.metric), a.metric)})`;
    }
    const names = (s) => s.axes.map((x) => sym(s, x.name)).join(" × ");
    if (a.axes.length !== b.axes.length || a.axes.some((x, k) => x.name !== b.axes[k].name)) {
      return `other axes (${names(b)}, here ${names(a)})`;
    }
    for (const [k, x] of a.axes.entries()) {
      const y = b.axes[k];
      const s = sym(a, x.name);
      if (Number(x.count) !== Number(y.count)) return `${y.count} cells along ${s}, here ${x.count}`;
      if (Number(x.start) !== Number(y.start) || Number(x.stop) !== Number(y.stop)) {
        return `${s} from ${valueText(Number(y.start))} to ${valueText(Number(y.stop))}, ` +
          `here ${valueText(Number(x.start))} to ${valueText(Number(x.stop))}`;
      }
      if ((x.scale || "log") !== (y.scale || "log")) return `${s} on a ${y.scale} scale, here ${x.scale}`;
    }
    return null;
  }

  /** What sets spec `b` apart from spec `a`, besides the grid: [{text, html, a, b}] (the fixed
   * and stimulus parameters by their symbols, then the other fields in words). */
  differences(a, b) {
    const out = [];
    const kind = (s) => s.stimulus && s.stimulus.kind;
    const param = (name, where) => {
      const info = paramInfo(this.catalog, a.model, name, kind(a));
      const words = where === "stimulus" && name === "kind" ? "stimulus" : null;
      return { text: words || textLabel(info, name, { unit: false }), html: words || subscripted((info && info.symbol) || name) };
    };
    for (const where of ["fixed", "stimulus"]) {
      const u = a[where] || {};
      const v = b[where] || {};
      for (const name of new Set([...Object.keys(u), ...Object.keys(v)])) {
        if (!same(u[name], v[name])) out.push({ ...param(name, where), a: valueText(u[name]), b: valueText(v[name]) });
      }
    }
    for (const [field, words] of Object.entries(FIELD_WORDS)) {
      if (!same(a[field], b[field])) out.push({ text: words, html: words, a: valueText(a[field]), b: valueText(b[field]) });
    }
    return out;
  }

  /** The option text of a map drawn before, set against the map shown (`here`). */
  drawnText(entry, here) {
    const s = entry.source;
    const p = s.preset && this.catalog.presets.find((q) => q.name === s.preset);
    const cells = entry.spec.axes.map((x) => x.count).join(" × ");
    const what = p ? `${p.figure}: ${p.caption}` : "Custom sweep";
    const diffs = this.differences(here, entry.spec);
    const shown = diffs.slice(0, 3).map((d) => `${d.text} = ${d.b} (here ${d.a})`);
    if (diffs.length > 3) shown.push(`${diffs.length - 3} more`);
    return `${what} (${cells} cells)${shown.length ? `: ${shown.join(", ")}` : ""}`;
  }

  /** Maps drawn before this visit, besides the one shown: [{entry, index, problem}]. */
  drawnOthers(source) {
    const here = this.specOf(source);
    const key = sourceKey(source);
    if (!here) return [];
    return this.drawn().map((entry, index) => ({ entry, index }))
      .filter(({ entry }) => sourceKey(entry.source) !== key)
      .map((d) => ({ ...d, problem: this.gridProblem(here, d.entry.spec) }));
  }

  /** Thesis figures over the same model and axes as `spec` (other than the page's). */
  sameAxes(spec, source) {
    const key = (s) => `${s.model}|${s.axes.map((a) => a.name).join(",")}`;
    return this.catalog.presets.filter((p) => key(p.spec) === key(spec) && p.name !== (source && source.preset));
  }

  fillReadings() {
    const source = this.current();
    const spec = this.baseSpec(source);
    const sel = $("compare-reading");
    const keep = sel.value;
    sel.replaceChildren();
    if (!spec) return;
    const readings = this.applicable(spec);
    if (readings.length) {
      const g = el("optgroup", { label: "An ambiguity of the thesis" });
      for (const r of readings) g.append(el("option", { value: r.name }, plainSymbol(`${r.name} (${r.equation})`)));
      sel.append(g);
    }
    const others = this.sameAxes(spec, source);
    if (others.length) {
      const g = el("optgroup", { label: "Another figure over the same axes" });
      for (const p of others) g.append(el("option", { value: OTHER + p.name }, plainSymbol(`${p.figure}: ${p.caption}`)));
      sel.append(g);
    }
    // Maps drawn before on this page: offered only over the very same grid (B − A cell by cell).
    const here = this.specOf(source);
    const drawn = this.drawnOthers(source);
    const aligned = drawn.filter((d) => !d.problem);
    if (aligned.length) {
      const g = el("optgroup", { label: "A map drawn before on this page (same axes)" });
      for (const d of aligned) g.append(el("option", { value: DRAWN + d.index }, this.drawnText(d.entry, here)));
      sel.append(g);
    }
    const apart = $("compare-unaligned");
    apart.replaceChildren();
    const misaligned = drawn.filter((d) => d.problem);
    if (misaligned.length) {
      apart.append(el("p", {}, "Drawn before but not offered: their grid differs from this map's, so no cell-by-cell difference:"));
      const ul = el("ul");
      for (const d of misaligned) ul.append(el("li", {}, `${this.drawnText(d.entry, here)} — ${d.problem}.`));
      apart.append(ul);
    }
    apart.hidden = !misaligned.length;
    // The readings no map can switch, of this map's model only (GET /api/models `models`).
    const none = (this.catalog.readings || []).filter((r) => !r.switchable && (r.models || []).includes(spec.model));
    $("compare-unswitchable").textContent = none.length
      ? plainSymbol(`Not switchable: ${none.map((r) => `${r.name} (${r.why})`).join(" ")}`) : "";
    $("compare-unswitchable").hidden = !none.length;
    if ([...sel.options].some((o) => o.value === keep)) sel.value = keep;
    this.fillChoices();
  }

  fillChoices() {
    const name = $("compare-reading").value;
    const r = (this.catalog.readings || []).find((q) => q.name === name);
    const spec = this.baseSpec(this.current());
    const kept = this.filledFor === name ? { a: $("compare-a").value, b: $("compare-b").value } : null;
    this.filledFor = name;
    for (const k of ["a", "b"]) {
      const sel = $(`compare-${k}`);
      sel.replaceChildren();
      sel.disabled = !r;
      if (!r) continue;
      const info = paramInfo(this.catalog, spec.model, r.param, spec.stimulus && spec.stimulus.kind);
      for (const c of r.choices) {
        sel.append(el("option", { value: String(c) }, `${plainSymbol(info ? info.symbol : r.name)} = ${c}${unitSuffix(info && info.unit)}`));
      }
      sel.selectedIndex = k === "a" ? 0 : Math.min(1, r.choices.length - 1);
      if (kept && [...sel.options].some((o) => o.value === kept[k])) sel.value = kept[k];
    }
    const drawn = name.startsWith(DRAWN) ? this.drawn()[Number(name.slice(DRAWN.length))] : null;
    $("compare-why").textContent = r ? plainSymbol(`${r.why} (thesis: ${r.equation})`)
      : drawn ? "A is the map shown, B the map drawn before: the same grid, so B − A is taken cell by cell." : "";
  }

  /** Refill the form (the maps drawn before have changed) when it is open. */
  refresh() {
    if ($("compare-card").open) this.fillReadings();
  }

  /** Compare from the form's choices. */
  submit() {
    const v = $("compare-reading").value;
    const source = this.current();
    if (!source || !v) return;
    let choice;
    if (v.startsWith(DRAWN)) {
      const entry = this.drawn()[Number(v.slice(DRAWN.length))];
      if (!entry) return;
      choice = { source, reading: null, other: null, other_source: entry.source };
    } else if (v.startsWith(OTHER)) {
      choice = { source, reading: null, other: v.slice(OTHER.length) };
    } else {
      choice = { source, reading: v, a: asChoice($("compare-a").value), b: asChoice($("compare-b").value), other: null };
    }
    this.run(choice);
  }

  /** A compared pair from the URL. */
  restore(choice) {
    if (!choice || !choice.source) return;
    $("compare-card").open = true;
    this.run(choice);
  }

  urlState() {
    return this.choice;
  }

  state() {
    return {
      choice: this.choice,
      a: this.job && this.job.a.id, b: this.job && this.job.b.id,
      done: !!(this.job && this.job.a.result && this.job.b.result),
      clicked: this.clicked.map((c) => ({ index: c.index, runs: c.runs.length })),
    };
  }

  bodies(choice) {
    const base = sweepBody(choice.source);
    if (choice.other_source) return [base, sweepBody(choice.other_source)];
    if (choice.other) {
      const other = { preset: choice.other, ...(choice.source.count ? { count: choice.source.count } : {}) };
      return [base, other];
    }
    return [{ ...base, reading: { name: choice.reading, choice: choice.a } },
            { ...base, reading: { name: choice.reading, choice: choice.b } }];
  }

  labels(choice) {
    if (choice.other_source) {
      const a = this.specOf(choice.source);
      const b = this.specOf(choice.other_source);
      const figure = (s) => { const p = s.preset && this.catalog.presets.find((q) => q.name === s.preset); return p ? subscripted(p.figure) : ""; };
      const diffs = a && b ? this.differences(a, b).slice(0, 3) : [];
      const side = (s, k) => {
        const words = diffs.map((d) => `${d.html} = ${escapeHtml(d[k])}`).join(", ");
        return [figure(s), words].filter(Boolean).join(", ") || (k === "a" ? "the map shown" : "the map drawn before");
      };
      return [`A: ${side(choice.source, "a")}`, `B: ${side(choice.other_source, "b")}`];
    }
    if (choice.other) {
      const name = (n) => { const p = this.catalog.presets.find((q) => q.name === n); return escapeHtml(p ? p.figure : n ?? ""); };
      return [`A: ${name(choice.source.preset) || "the map shown"}`, `B: ${name(choice.other)}`];
    }
    const r = (this.catalog.readings || []).find((q) => q.name === choice.reading);
    const spec = this.baseSpec(choice.source);
    const info = r && spec && paramInfo(this.catalog, spec.model, r.param, spec.stimulus && spec.stimulus.kind);
    const sym = subscripted(info ? info.symbol : choice.reading);
    return [`A: ${sym} = ${escapeHtml(choice.a)}`, `B: ${sym} = ${escapeHtml(choice.b)}`];
  }

  async run(choice) {
    this.error(null);
    if (choice.other_source) {
      const a = this.specOf(choice.source);
      const b = this.specOf(choice.other_source);
      const problem = a && b ? this.gridProblem(a, b) : null;
      if (problem) {
        this.error(new ApiError(0, [{ field: "", reason: `not compared: ${problem}` }]));
        return;
      }
    }
    this.choice = choice;
    this.clicked = [];
    this.onRuns();
    this.onChange();
    $("compare-panel").hidden = false;
    for (const id of DIVS) { Plotly.purge($(id)); $(id).replaceChildren(); }
    const [la, lb] = this.labels(choice);
    setMarkup($("compare-title"), `${choice.other_source ? "Two maps" : "Two readings"}: ${la} · ${lb}`);
    let jobs;
    try {
      jobs = await Promise.all(this.bodies(choice).map((body) => api("/api/sweeps", { method: "POST", body })));
    } catch (err) {
      this.error(err);
      return;
    }
    const job = { a: { id: jobs[0].id, result: null }, b: { id: jobs[1].id, result: null }, choice };
    this.job = job;
    const status = {};
    const show = () => {
      $("compare-status").textContent = ["a", "b"].map((k) => {
        const s = status[k] || {};
        return `${k.toUpperCase()}: ${s.status || "queued"} ${s.done ?? 0} / ${s.total ?? "?"}`;
      }).join(" · ");
    };
    try {
      const done = await Promise.all(["a", "b"].map((k) => waitForJob(`/api/sweeps/${job[k].id}`, {
        onUpdate: (j) => { status[k] = { status: j.status, ...(j.progress || {}) }; show(); },
      })));
      if (this.job !== job) return;
      for (const [k, d] of [["a", done[0]], ["b", done[1]]]) {
        if (d.status !== "done") throw new ApiError(0, [{ field: "", reason: `${k.toUpperCase()}: sweep ${d.status}` }]);
        job[k].result = d.result;
      }
    } catch (err) {
      this.error(err);
      return;
    }
    $("compare-status").textContent = "Hover one map to read the same cell on the others; click a cell to simulate it under both.";
    this.draw();
  }

  draw() {
    const job = this.job;
    const A = job.a.result;
    const B = job.b.result;
    const ax = axesOf(A);
    if (ax.length !== 2 || JSON.stringify(axesOf(B).map((a) => a.values)) !== JSON.stringify(ax.map((a) => a.values))) {
      this.error(new ApiError(0, [{ field: "", reason: "the two maps do not share their grid" }]));
      return;
    }
    const [x, y] = ax;
    const nx = x.values.length;
    const ny = y.values.length;
    const spec = A.spec;
    const za = transpose(A.values, nx, ny);
    const zb = transpose(B.values, nx, ny);
    const diff = za.map((row, j) => row.map((v, i) => (v === null || zb[j][i] === null ? null : zb[j][i] - v)));
    const finite = (z) => z.flat().filter((v) => v !== null && Number.isFinite(v));
    const both = [...finite(za), ...finite(zb)];
    const lo = Math.min(...both);
    const hi = Math.max(...both);
    const dmax = Math.max(1e-12, ...finite(diff).map(Math.abs));
    const metric = this.metricLabel(spec.model, spec.metric);
    const unit = unitSuffix(A.unit);
    const xl = this.paramLabel(spec.model, x.name, spec);
    const yl = this.paramLabel(spec.model, y.name, spec);
    const [la, lb] = this.labels(job.choice);
    const hover = (what) => `${xl} = %{x:.3g}<br>${yl} = %{y:.3g}<br>${what} = %{z:.3g}${unit}<extra></extra>`;
    const marks = this.clicked.map((c) => cellAt(A, c.index));
    const figs = [
      { z: za, title: la, zmin: lo, zmax: hi, colorscale: "Portland", what: metric, bar: `${metric}${unit}` },
      { z: zb, title: lb, zmin: lo, zmax: hi, colorscale: "Portland", what: metric, bar: `${metric}${unit}` },
      { z: diff, title: `B − A`, zmin: -dmax, zmax: dmax, colorscale: "RdBu", what: `Δ${metric}`,
        bar: `Δ${metric}${unit}`, reversescale: true },
    ];
    figs.forEach((f, k) => {
      const { data, layout } = this.panelFigure(f, { x, y, xl, yl, hover, marks, uirevision: `${job.a.id}|${job.b.id}` });
      const gd = $(DIVS[k]);
      Plotly.react(gd, data, layout, PLOT_CONFIG);
      if (!gd.dataset.bound) {
        gd.dataset.bound = "1";
        gd.on("plotly_hover", (ev) => this.linkHover(k, ev));
        gd.on("plotly_unhover", () => this.linkUnhover(k));
        gd.on("plotly_click", (ev) => this.click(ev));
      }
    });
  }

  /** One of the three maps: its heatmap `f` over axes `x`, `y`, with the clicked cells. */
  panelFigure(f, { x, y, xl, yl, hover, marks, uirevision }) {
    const data = [{
      type: "heatmap", name: f.title, x: x.values, y: y.values, z: f.z, zmin: f.zmin, zmax: f.zmax,
      colorscale: f.colorscale, reversescale: !!f.reversescale, hovertemplate: hover(f.what),
      colorbar: { title: { text: f.bar, side: "right" }, thickness: 10, exponentformat: "power" },
    }];
    if (marks.length) {
      data.push({ type: "scatter", mode: "markers", name: "clicked", showlegend: false,
                  x: marks.map((c) => c.params[x.name]), y: marks.map((c) => c.params[y.name]),
                  marker: { symbol: "circle-open", size: 12, color: this.clicked.map((c) => c.color), line: { width: 3 } },
                  hoverinfo: "skip" });
    }
    const layout = {
      title: { text: f.title, font: { size: 13 }, x: 0.02 }, margin: { l: 60, r: 10, t: 30, b: 45 },
      xaxis: { type: x.scale === "log" ? "log" : "linear", title: { text: xl }, exponentformat: "power" },
      yaxis: { type: y.scale === "log" ? "log" : "linear", title: { text: yl }, exponentformat: "power" },
      font: { family: "system-ui, sans-serif", size: 11 }, paper_bgcolor: "rgba(0,0,0,0)", showlegend: false,
      uirevision,
    };
    return { data, layout };
  }

  linkHover(from, ev) {
    if (this.linking || !ev.points || !ev.points.length || ev.points[0].curveNumber !== 0) return;
    // The same cell on the others: hover at its axis values (data units on every axis type).
    const at = { xval: ev.points[0].x, yval: ev.points[0].y };
    this.linking = true;
    try {
      DIVS.forEach((id, k) => { if (k !== from) Plotly.Fx.hover($(id), at); });
    } finally {
      this.linking = false;
    }
  }

  linkUnhover(from) {
    if (this.linking) return;
    DIVS.forEach((id, k) => { if (k !== from) Plotly.Fx.unhover($(id)); });
  }

  /** A click on any of the three: simulate that cell under A and under B. */
  async click(ev) {
    const job = this.job;
    if (!job || !job.a.result || !ev.points || !ev.points.length) return;
    const [j, i] = ev.points[0].pointNumber;
    const ny = axesOf(job.a.result)[1].values.length;
    const index = i * ny + j;
    if (this.clicked.some((c) => c.index === index)) return;
    const color = PALETTE[(this.clicked.length + 5) % PALETTE.length];
    const entry = { index, color, runs: [] };
    this.clicked.push(entry);
    this.draw();
    this.onChange();
    const [la, lb] = this.labels(job.choice).map((s) => s.replace(/<[^>]+>/g, ""));
    try {
      const results = await Promise.all([job.a, job.b].map(async (side) =>
        (await simulateCell(side.id, index)).done.result));
      if (this.job !== job || !this.clicked.includes(entry)) return;
      entry.runs = [{ label: `${la}, cell ${index}`, color, dash: "solid", result: results[0] },
                    { label: `${lb}, cell ${index}`, color, dash: "dash", result: results[1] }];
      this.onRuns();
    } catch (err) {
      this.error(err);
    }
  }

  runs() {
    return this.clicked.flatMap((c) => c.runs);
  }

  close() {
    this.job = null;
    this.choice = null;
    this.clicked = [];
    $("compare-panel").hidden = true;
    for (const id of DIVS) Plotly.purge($(id));
    this.onRuns();
    this.onChange();
  }

  error(err) {
    showProblems("compare-errors", err);
  }
}
