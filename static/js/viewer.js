// The 3D section: the viser viewer in an iframe, the runs that have a replay, playback
// controls (POST /api/viewer/control: play, seek, speed, follow, loop, frame), and for a
// beetle run a gait diagram, joint angles and its muscle signals (signals.js; the locust
// joint's too) that follow the replay time and seek it when clicked, and its body path from
// above. "Overlay replicates" runs the selected beetle run's replicates once and overlays them
// in the joint angles, the body path and the muscle signals (replicates.js).
//
// One clock: the viewer's state gives the replay time t (GET /api/viewer/state, the time of the
// poses it shows and of viser's own slider). Between two state reads the page runs that time on
// as the viewer does, t = t_state + speed * (now - when it arrived), so a late poll (a loaded
// server) does not stall the page; each state read re-anchors it, and after a pause or a seek
// it is the state's t exactly. That one time moves the slider, the readout and the cursor of
// every panel (gait, joints, signals, torque budget) together (`render`).

import { api, ApiError, waitForJob } from "./api.js";
import { htmlLabel, modelInfo, paramInfo, plainSymbol, replayableModels, setMarkup, textLabel, valueText } from "./registry.js";
import { hasSignals, isBodyRun, jointLabel, signalsFigure } from "./signals.js";
import { budgetFigure, hasBudget } from "./budget.js";
import { hasPath, pathFigures } from "./body_path.js";
import { DEFAULT_REPLICATES, MAX_REPLICATES, replicateLegend, replicateName, replicateTrace } from "./replicates.js";

const LEGS = ["L1", "L2", "L3", "R1", "R2", "R3"];
const JOINTS = ["ThC", "CFe", "FeTi"];
const LEG_COLOURS = { L1: "#1f77b4", L2: "#2ca02c", L3: "#9467bd", R1: "#d62728", R2: "#ff7f0e", R3: "#8c564b" };
const POLL_MS = 100; // ~10 state reads per second while a replay is loaded
const RENDER_MS = 50; // the page's time (slider, readout, cursors) redrawn ~20 times a second while playing
const RUN_PATH_COLOUR = "#222"; // the selected run's body path (its replicates: the same, dashed)
const PANELS = ["gait", "joints", "signals", "budget"]; // the plots that follow the replay time
const LIVE_ID = "live"; // the viewer's name of a live run (GET /api/viewer/state `loaded`)
const PLOT_CONFIG = { displaylogo: false, responsive: true, modeBarButtonsToRemove: ["lasso2d", "select2d"] };

const $ = (id) => document.getElementById(id);

// The run's small plots sit three abreast: each title sits just above its plot, below the row
// the plot's toolbar takes at the top (TOOLBAR_ROW px), so the two never meet.
const TOOLBAR_ROW = 28;
const smallTitle = (text) => ({ text, font: { size: 13 }, x: 0.02, xref: "paper", y: 1, yref: "paper",
                                yanchor: "bottom", pad: { b: 6 } });
const SMALL_TOP = TOOLBAR_ROW + 24;

/** [[start, end], ...] of the true runs of `flags` sampled at `t`. */
export function stanceIntervals(t, flags) {
  const out = [];
  let start = null;
  const dt = t.length > 1 ? t[1] - t[0] : 0;
  for (let k = 0; k < flags.length; k++) {
    if (flags[k] && start === null) start = t[k];
    if (!flags[k] && start !== null) { out.push([start, t[k]]); start = null; }
  }
  if (start !== null) out.push([start, t[t.length - 1] + dt]);
  return out;
}

function jointNames(result) {
  const n = result.joint_names;
  if (Array.isArray(n) && n.length) return n;
  return LEGS.flatMap((leg) => JOINTS.map((j) => `${leg}_${j}`));
}

function cursorShape(t) {
  return { type: "line", xref: "x", yref: "paper", x0: t, x1: t, y0: 0, y1: 1,
           line: { color: "black", width: 1.5 } };
}

function gaitFigure(result, t0) {
  const t = result.t_joint || result.t;
  const duty = result.metrics && result.metrics.duty_factor;
  const bars = { x: [], base: [], y: [], color: [] };
  for (const leg of LEGS) {
    const flags = (result.stance || {})[leg] || [];
    for (const [a, b] of stanceIntervals(t, flags)) {
      bars.base.push(a); bars.x.push(b - a); bars.y.push(leg); bars.color.push(LEG_COLOURS[leg]);
    }
  }
  return {
    data: [{
      type: "bar", orientation: "h", x: bars.x, base: bars.base, y: bars.y,
      marker: { color: bars.color }, width: 0.7,
      hovertemplate: "%{y} stance %{base:.2f}–%{x:.2f} s<extra></extra>",
    }],
    layout: {
      title: smallTitle(duty ? "Gait: stance per leg (duty factor beside each leg)" : "Gait: stance per leg"),
      margin: { l: 62, r: 10, t: SMALL_TOP, b: 40 }, showlegend: false, clickanywhere: true,
      xaxis: { title: { text: "t [s]" }, range: [t[0] ?? 0, t[t.length - 1] ?? 1], zeroline: false },
      yaxis: { categoryorder: "array", categoryarray: [...LEGS].reverse(), fixedrange: true,
               // The run's stance metrics: each leg's duty factor beside its name.
               tickvals: LEGS, ticktext: LEGS.map((leg) => (duty && Number.isFinite(duty[leg])
                 ? `${leg} ${Number(duty[leg]).toFixed(2)}` : leg)) },
      font: { family: "system-ui, sans-serif", size: 11 }, paper_bgcolor: "rgba(0,0,0,0)",
      shapes: [cursorShape(t0)], dragmode: false,
    },
  };
}

/** The joint angles of type `joint` ("CFe") of each leg, with `replicates` ([result]) of the
 * same run overlaid (replicate k in each leg's colour, in its own dash pattern). */
function jointFigure(result, joint, t0, replicates = []) {
  const names = jointNames(result);
  const legs = [];
  names.forEach((name, col) => {
    const m = /^(L\d|R\d)_(.+)$/.exec(name);
    if (m && m[2] === joint) legs.push({ leg: m[1], col });
  });
  const angles = (res) => {
    const rows = (res.joint_deg || []).map((row) => row.flat());
    return (col) => rows.map((r) => r[col]);
  };
  const data = [];
  replicates.forEach((rep, i) => {
    const k = i + 1;
    const of = angles(rep);
    data.push(replicateLegend(k));
    for (const { leg, col } of legs) {
      data.push({ type: "scatter", mode: "lines", x: rep.t_joint || rep.t, y: of(col), name: `${leg}, ${replicateName(k)}`,
                  ...replicateTrace(k, LEG_COLOURS[leg] || "#333"),
                  hovertemplate: `${jointLabel(names[col])}, ${replicateName(k)} = %{y:.1f}°<extra></extra>` });
    }
  });
  const of = angles(result);
  for (const { leg, col } of legs) {
    data.push({
      type: "scatter", mode: "lines", x: result.t_joint || result.t, y: of(col), name: leg,
      line: { color: LEG_COLOURS[leg] || "#333", width: 1.4 },
      hovertemplate: `${jointLabel(names[col])} = %{y:.1f}°<extra></extra>`,
    });
  }
  return {
    data,
    layout: {
      title: smallTitle(`${joint} joint angles`),
      // The legend below the plot, where it covers no line (with replicates it takes two rows).
      margin: { l: 50, r: 10, t: SMALL_TOP, b: replicates.length ? 112 : 92 }, clickanywhere: true, hovermode: "x",
      legend: { orientation: "h", x: 0, y: -0.36, yanchor: "top", font: { size: 10 } },
      xaxis: { title: { text: "t [s]" }, zeroline: false },
      yaxis: { title: { text: "angle [deg]" }, zeroline: false },
      font: { family: "system-ui, sans-serif", size: 11 }, paper_bgcolor: "rgba(0,0,0,0)",
      shapes: [cursorShape(t0)], dragmode: false,
    },
  };
}

/** Show `value` in a live form's `input`: a float to at most 4 significant digits (a clicked
 * cell's f can be 1.1288378916846888), its exact value kept in `data-exact` and sent unless
 * the field is edited (then the typed value). */
function setLiveValue(input, value) {
  if (input.dataset.type === "float" && Number.isFinite(Number(value))) {
    input.dataset.exact = String(value);
    input.value = String(Number(Number(value).toPrecision(4)));
  } else {
    delete input.dataset.exact;
    input.value = String(value);
  }
}

/** The selected run's body path from above (x, y, equal aspect), with `replicates` overlaid
 * (body_path.js's top view; replicate k dashed in its own pattern). */
function runPathFigure(result, replicates = []) {
  const runs = [{ label: "this run", color: RUN_PATH_COLOUR, result }];
  replicates.forEach((rep, i) => {
    runs.push({ label: replicateName(i + 1), color: RUN_PATH_COLOUR, result: rep });
  });
  const { xy } = pathFigures(runs);
  xy.data.forEach((trace, i) => {
    if (i > 0) Object.assign(trace, { line: replicateTrace(i, RUN_PATH_COLOUR).line, opacity: 0.85 });
  });
  xy.layout.title = smallTitle("Body path from above");
  xy.layout.margin.t = SMALL_TOP;
  if (replicates.length) {
    xy.layout.showlegend = true;
    xy.layout.legend = { orientation: "h", x: 0, y: -0.25, yanchor: "top", font: { size: 10 } };
    xy.layout.margin.b = 80;
  }
  return xy;
}

export class ViewerPanel {
  /** `onSelect(id | null)` tells the page which run is selected (for the URL); `catalog`:
   * the models of GET /api/models (labels, and which maps give replays). */
  constructor({ onSelect, catalog = null }) {
    this.onSelect = onSelect;
    this.catalog = catalog;
    this.selected = null;
    this.selectedResult = null;
    this.state = null;
    this.pollTimer = null;
    this.dragging = false;
    this.lastSeekSent = 0;
    this.joint = "CFe";
    this.signalJoint = "L1_CFe"; // the beetle joint whose muscle signals are drawn
    this.replicates = new Map(); // simulation id -> [result] of its replicates 1..n (run once, shared by the panels)
    this.shownReplicates = new Map(); // simulation id -> how many of them its panels overlay
    this.clock = null; // {t [s], speed, at [ms, performance.now()], running, duration [s], loop}: see render
    this.renderTimer = null;
    this.details = new Map(); // simulation id -> {model, params, has_replay, result}
    this.liveModel = null; // GET /api/viewer: the model a live run simulates, and its form's parameters
    this.liveForm = [];
    this.liveExtra = {}; // the clicked cell's other parameters, sent with the form's
    this.bind();
  }

  bind() {
    $("joint-kind").addEventListener("change", (ev) => {
      this.joint = ev.target.value;
      this.drawBodyPanels();
    });
    $("runs-refresh").addEventListener("click", () => this.refreshRuns());
    $("live-form").addEventListener("submit", (ev) => { ev.preventDefault(); this.live(); });
    $("play-toggle").addEventListener("click", () => {
      const playing = this.state && this.state.playing;
      this.control(playing ? "pause" : "play");
    });
    $("play-speed").addEventListener("change", (ev) => this.control("speed", Number(ev.target.value)));
    $("play-follow").addEventListener("change", (ev) => this.control("follow", undefined, ev.target.checked));
    $("play-loop").addEventListener("change", (ev) => this.control("loop", undefined, ev.target.checked));
    $("play-frame").addEventListener("click", () => this.control("frame"));
    $("signals-joint").addEventListener("change", (ev) => {
      this.signalJoint = ev.target.value;
      this.drawSignals();
    });
    $("replicates-run").addEventListener("click", () => this.overlayReplicates());
    const count = $("replicates-count");
    Object.assign(count, { min: "1", max: String(MAX_REPLICATES), value: String(DEFAULT_REPLICATES) });
    const slider = $("play-time");
    slider.addEventListener("pointerdown", () => { this.dragging = true; });
    slider.addEventListener("pointerup", () => { this.dragging = false; });
    slider.addEventListener("input", () => {
      // Seek while dragging, but not faster than the state poll.
      const now = performance.now();
      if (now - this.lastSeekSent > POLL_MS) { this.lastSeekSent = now; this.seek(Number(slider.value)); }
      $("play-readout").value = `${Number(slider.value).toFixed(2)} s`;
    });
    slider.addEventListener("change", () => { this.dragging = false; this.seek(Number(slider.value)); });
  }

  async init() {
    try {
      const info = await api("/api/viewer");
      const url = info.url;
      $("viewer-frame").src = url + (url.includes("?") ? "&" : "?") + "hideViserLogo";
      this.liveModel = info.live_model;
      this.liveForm = info.live_form || [];
      this.buildLiveForm();
      this.applyState(info.state);
      // A live run that ended before this page opened: its panels too.
      if (info.state && info.state.loaded === LIVE_ID && info.state.live_records) this.showLiveRecords();
    } catch (err) {
      this.error(err);
      $("viewer-status").textContent = "3D viewer unavailable.";
    }
    await this.refreshRuns();
  }

  error(err) {
    const ul = $("viewer-errors");
    ul.replaceChildren();
    if (!err) { ul.hidden = true; return; }
    const problems = err instanceof ApiError ? err.problems : [{ field: "", reason: String(err.message || err) }];
    for (const p of problems) {
      const li = document.createElement("li");
      li.textContent = p.field ? `${p.field}: ${p.reason}` : p.reason;
      ul.append(li);
    }
    ul.hidden = false;
  }

  /** Remember what a finished simulation job is (model, parameters, replay) without a refetch. */
  noteRun(job) {
    if (!job || job.status !== "done" || !job.result) return;
    const req = job.request || {};
    this.details.set(job.id, { model: req.model, params: req.params, request: req,
                               has_replay: !!job.result.has_replay, result: job.result.has_replay ? job.result : null });
  }

  async refreshRuns() {
    let items = [];
    try {
      items = (await api("/api/simulations?limit=50")).items || [];
    } catch (err) {
      this.error(err);
      return;
    }
    // The list gives no model or replay flag: read each finished run once (results never change).
    const unknown = items.filter((it) => it.status === "done" && !this.details.has(it.id) &&
                                         it.has_replay === undefined).slice(0, 30);
    await Promise.all(unknown.map(async (it) => {
      try {
        this.noteRun(await api(`/api/simulations/${encodeURIComponent(it.id)}`));
      } catch { /* gone meanwhile */ }
    }));
    const runs = items.filter((it) => it.status === "done" &&
                                      (it.has_replay ?? (this.details.get(it.id) || {}).has_replay))
      .map((it) => ({ ...this.details.get(it.id), ...it }));
    const ul = $("runs-list");
    ul.replaceChildren();
    if (!runs.length) {
      const li = document.createElement("li");
      li.className = "hint";
      const names = replayableModels(this.catalog).map((m) => m.description.split(/[,(]/)[0].trim()); // by name, not code
      li.textContent = names.length ? `No replays yet: click a map of ${names.join(" or ")}, or start a live run.`
        : "No replays yet: start a live run.";
      ul.append(li);
    }
    for (const run of runs) ul.append(this.runItem(run));
    this.markSelected();
  }

  runItem(run) {
    const li = document.createElement("li");
    li.dataset.id = run.id;
    const pick = document.createElement("button");
    pick.type = "button";
    pick.className = "link run-pick";
    const info = (k) => paramInfo(this.catalog, run.model, k);
    const params = run.params ? Object.entries(run.params).slice(0, 3)
      .map(([k, v]) => `${textLabel(info(k), k, { unit: false })} = ${valueText(info(k), v)}`).join(", ") : "";
    const m = modelInfo(this.catalog, run.model);
    const what = m ? m.description.split(/[,(]/)[0].trim() : "run";
    pick.textContent = `${what}: ${params || run.id.slice(0, 8)}`;
    pick.title = `simulation ${run.id}`;
    pick.addEventListener("click", () => this.select(run.id));
    const replay = document.createElement("button");
    replay.type = "button";
    replay.className = "run-replay";
    replay.textContent = "Replay in 3D";
    replay.setAttribute("aria-label", `Replay ${pick.textContent} in 3D`);
    replay.addEventListener("click", () => this.replay(run.id));
    const dl = document.createElement("a");
    dl.href = `/api/viewer/standalone/${encodeURIComponent(run.id)}`;
    dl.textContent = "Download standalone replay";
    dl.className = "run-download";
    dl.setAttribute("download", `replay-${run.id}.html`);
    const bundle = document.createElement("a");  // the run's JSON, CSV and replay in one zip
    bundle.href = `/api/simulations/${encodeURIComponent(run.id)}/bundle`;
    bundle.textContent = "Download all (JSON, CSV, replay)";
    bundle.className = "run-bundle";
    li.append(pick, replay, dl, bundle);
    return li;
  }

  markSelected() {
    for (const li of $("runs-list").children) {
      li.classList.toggle("selected", li.dataset.id === this.selected);
      if (li.dataset.id === this.selected) li.setAttribute("aria-current", "true");
      else li.removeAttribute("aria-current");
    }
  }

  /** Select run `id`: highlight it and draw its gait and joint panels (beetle runs). */
  async select(id, { notify = true } = {}) {
    this.selected = id;
    $("replicates-status").textContent = this.shownReplicates.get(id) ? replicatesNote(this.shownReplicates.get(id)) : "";
    this.markSelected();
    if (notify) this.onSelect(id);
    try {
      let known = this.details.get(id);
      if (!known || !known.result) {
        this.noteRun(await api(`/api/simulations/${encodeURIComponent(id)}`));
        known = this.details.get(id);
      }
      if (this.selected !== id) return;
      this.selectedResult = (known && known.result) || null;
      this.drawBodyPanels();
    } catch (err) {
      this.error(err);
    }
  }

  /** Load run `id`'s replay into the viewer; with `play`, start playing it at once; with
   * `reveal` (true, or a function asked once the replay is loaded), scroll the 3D view and its
   * panels into the window (after a map click). */
  async replay(id, { play = false, reveal = false } = {}) {
    this.error(null);
    await this.select(id);
    try {
      this.applyState(await api("/api/viewer/replay", { method: "POST", body: { simulation_id: id } }));
      if (play) await this.control("play");
      if (typeof reveal === "function" ? reveal() : reveal) $("viewer-frame").closest("section").scrollIntoView({ behavior: "smooth", block: "start" });
    } catch (err) {
      this.error(err);
    }
  }

  /** The live run's form: the parameters GET /api/viewer names, by symbol and unit, at the
   * live model's defaults (GET /api/models). */
  buildLiveForm() {
    const box = $("live-fields");
    box.replaceChildren();
    const m = modelInfo(this.catalog, this.liveModel);
    for (const name of this.liveForm) {
      const info = paramInfo(this.catalog, this.liveModel, name);
      if (!info) continue;
      const id = `live-${name}`;
      const label = document.createElement("label");
      label.htmlFor = id;
      setMarkup(label, htmlLabel(info, name));
      label.title = plainSymbol(info.description || "");
      let input;
      if (info.type === "choice") {
        input = document.createElement("select");
        for (const c of info.choices) input.append(new Option(c, c));
      } else {
        input = document.createElement("input");
        input.type = "number";
        input.step = info.type === "int" ? "1" : "any";
        if (info.min !== null && info.min !== undefined) input.min = String(info.min);
        if (info.max !== null && info.max !== undefined) input.max = String(info.max);
      }
      input.id = id;
      input.name = name;
      input.dataset.type = info.type;
      // Typing a value drops the exact one a clicked cell set (the typed value is sent).
      input.addEventListener("input", () => { delete input.dataset.exact; });
      if (info.default !== null && info.default !== undefined) setLiveValue(input, info.default);
      box.append(label, input);
    }
    $("live-hint").textContent = m ? `Streams a ${m.description} run into the viewer as it simulates; ` +
      "a click on a map of this model fills the form with that cell." : "";
  }

  /** A clicked cell's run request: a cell of the live model fills the live form with its values. */
  useCell(request) {
    if (!request || request.model !== this.liveModel) return;
    const params = { ...(request.params || {}) };
    for (const name of this.liveForm) {
      const input = $(`live-${name}`);
      if (input && name in params) setLiveValue(input, params[name]);
      delete params[name];
    }
    this.liveExtra = params;
    $("live-source").textContent = "From the clicked cell.";
  }

  liveParams() {
    const out = { ...this.liveExtra };
    for (const name of this.liveForm) {
      const input = $(`live-${name}`);
      if (!input || input.value === "") continue;
      out[name] = input.dataset.type === "choice" ? input.value
        : Number(input.dataset.exact !== undefined ? input.dataset.exact : input.value);
    }
    return out;
  }

  async live() {
    this.error(null);
    try {
      $("live-run").disabled = true;
      // The form's parameters (the clicked cell's, or the model's defaults), for 10 s; a live
      // run still streaming is replaced (the API refuses a second one unless asked to).
      const body = { params: this.liveParams(), duration: 10, replace: true };
      const state = await api("/api/viewer/live", { method: "POST", body });
      this.applyState(state);
    } catch (err) {
      this.error(err);
    } finally {
      $("live-run").disabled = false;
    }
  }

  async control(action, value, on) {
    const body = { action };
    if (value !== undefined) body.value = value;
    if (on !== undefined) body.on = on;
    try {
      this.applyState(await api("/api/viewer/control", { method: "POST", body }));
    } catch (err) {
      this.error(err);
    }
  }

  seek(t) {
    return this.control("seek", t);
  }

  applyState(state) {
    if (!state) return;
    this.state = state;
    const loaded = state.loaded !== null && state.loaded !== undefined;
    for (const id of ["play-toggle", "play-speed", "play-time", "play-loop"]) $(id).disabled = !loaded || state.live;
    for (const id of ["play-follow", "play-frame"]) $(id).disabled = !loaded;
    $("play-follow").checked = !!state.follow;
    $("play-loop").checked = !!state.loop;
    $("play-toggle").textContent = state.playing ? "Pause" : "Play";
    $("play-toggle").setAttribute("aria-pressed", state.playing ? "true" : "false");
    if (state.duration) $("play-time").max = String(state.duration);
    if (loaded) this.nameBody(state.body_word);
    if (Number.isFinite(state.speed)) {
      const sel = $("play-speed");
      if ([...sel.options].some((o) => Number(o.value) === state.speed)) sel.value = String(state.speed);
    }
    $("viewer-status").textContent = statusText(state);
    $("viewer-status").dataset.status = state.status || "";
    if (state.live && this.selected === LIVE_ID) this.forgetLive(); // a new live run: the last one's panels go
    // Its records once it has finished (not for a run stopped early: it has none to draw).
    const liveEnded = this.wasLive && !state.live && state.loaded === LIVE_ID && state.live_records;
    this.wasLive = !!state.live;
    if (liveEnded) this.showLiveRecords();
    this.anchorClock(state);
    this.render();
    if (loaded || state.live) this.startPolling();
    else this.stopPolling();
  }

  /** The labels of follow and frame name what the shown model's replay shows (the state's
   * `body_word`, its ModelSpec's: "Follow the joint" for the locust). */
  nameBody(word) {
    if (!word || word === this.bodyWord) return;
    this.bodyWord = word;
    const follow = $("play-follow");
    const label = follow.closest("label");
    if (label) label.replaceChildren(follow, ` Follow the ${word}`);
    $("play-frame").textContent = `Frame the ${word}`;
  }

  /** Anchor the page's clock at `state`'s time, now. It runs while a replay plays (not while a
   * live run streams: that plays as far as frames have arrived, which only the viewer knows). */
  anchorClock(state) {
    const running = !!(state.playing && !state.live && Number.isFinite(state.speed));
    this.clock = Number.isFinite(state.t) ? { t: state.t, speed: state.speed, at: performance.now(), running,
                                              duration: Number(state.duration) || 0, loop: !!state.loop } : null;
    if (running && !this.renderTimer) this.renderLater();
  }

  /** Render again RENDER_MS after this render ended while the clock runs (chained, not an
   * interval: on a loaded machine renders never queue up behind one another). */
  renderLater() {
    this.renderTimer = setTimeout(() => {
      this.renderTimer = null;
      if (!this.clock || !this.clock.running) return;
      this.render();
      this.renderLater();
    }, RENDER_MS);
  }

  /** The replay time [s] the page shows: the state's t, run on at its speed since it arrived
   * while playing (to the end, or round again when looping, as the viewer does). */
  replayTime() {
    const c = this.clock;
    if (!c) return null;
    if (!c.running) return c.t;
    const t = c.t + c.speed * (performance.now() - c.at) / 1000;
    if (t < c.duration) return t;
    return c.loop && c.duration > 0 ? t % c.duration : c.duration;
  }

  /** The one time moves the slider (unless it is being dragged), the readout and every cursor. */
  render() {
    const t = this.replayTime();
    if (!Number.isFinite(t)) return;
    if (!this.dragging) {
      $("play-time").value = String(t);
      $("play-readout").value = `${t.toFixed(2)} / ${Number(this.clock.duration).toFixed(2)} s`;
    }
    this.moveCursors(t);
  }

  /** The time the run's panels are drawn at: the replay time for the run the viewer shows, 0
   * for another run (its cursor would mean nothing). */
  panelTime() {
    const t = this.state && this.state.loaded === this.selected ? this.replayTime() : null;
    return Number.isFinite(t) ? t : 0;
  }

  startPolling() {
    if (this.pollTimer) return;
    const tick = async () => {
      try {
        const state = await api("/api/viewer/state");
        this.pollTimer = null;
        this.applyState(state);
      } catch {
        this.pollTimer = null;
        return; // the server went away; the next replay restarts polling
      }
      if (!this.pollTimer && this.state && (this.state.loaded || this.state.live)) {
        this.pollTimer = setTimeout(tick, POLL_MS);
      }
    };
    this.pollTimer = setTimeout(tick, POLL_MS);
  }

  stopPolling() {
    if (this.pollTimer) clearTimeout(this.pollTimer);
    this.pollTimer = null;
  }

  /** Every shown panel's cursor (its first shape) to `t` [s]: each panel is compared with `t`
   * itself, so that a panel redrawn or left behind meanwhile is brought along with the rest.
   * Only for the run the viewer shows: the cursor of another run's panels means nothing. */
  moveCursors(t) {
    if (!Number.isFinite(t) || !this.state || this.state.loaded !== this.selected) return;
    for (const id of PANELS) {
      const gd = $(id);
      if (!gd.data || gd.closest("[hidden]")) continue;
      const [cursor, ...rest] = (gd.layout && gd.layout.shapes) || [];
      // The whole shapes array, not "shapes[0].x0": plotly redraws only the shapes then (about
      // 1 ms a panel, measured), where a nested edit recomputes the plot (35-140 ms).
      if (!cursor || cursor.x0 !== t || cursor.x1 !== t) {
        Plotly.relayout(gd, { shapes: [{ ...(cursor || cursorShape(t)), x0: t, x1: t }, ...rest] });
      }
    }
  }

  /** Draw the panels of the live run the viewer shows, once it has ended (GET /api/viewer/live:
   * its request and its result, the same as a simulation job's); they follow its time as a
   * replay's do. */
  async showLiveRecords() {
    let run;
    try {
      run = await api("/api/viewer/live");
    } catch {
      return; // another run was shown meanwhile, or the live run failed
    }
    if (!this.state || this.state.loaded !== LIVE_ID || this.state.live) return;
    const req = run.request || {};
    this.details.set(LIVE_ID, { model: req.model, params: req.params, request: req, has_replay: false,
                                result: run.result });
    this.replicates.delete(LIVE_ID);
    this.shownReplicates.delete(LIVE_ID);
    await this.select(LIVE_ID, { notify: false }); // not a stored run: the URL keeps its own
  }

  forgetLive() {
    this.details.delete(LIVE_ID);
    this.replicates.delete(LIVE_ID);
    this.shownReplicates.delete(LIVE_ID);
    this.selected = null;
    this.selectedResult = null;
    this.drawBodyPanels();
  }

  /** A click in the gait or joint panel seeks the replay there (loading it first). */
  async seekFromClick(id, ev) {
    // clickanywhere gives the x under the pointer; a bar's own x is its width.
    let t = ev.xvals && Number.isFinite(ev.xvals[0]) ? ev.xvals[0] : null;
    if (t === null && id !== "gait" && ev.points && ev.points.length) t = ev.points[0].x;
    if (!Number.isFinite(t) || !this.selected) return;
    if (!this.state || this.state.loaded !== this.selected) await this.replay(this.selected);
    await this.seek(Math.max(0, t));
  }

  drawBodyPanels() {
    const t0 = this.panelTime();
    this.drawSignals(t0);
    const r = this.selectedResult;
    const panels = $("body-panels");
    if (!r || !r.stance) {
      panels.hidden = true;
      return;
    }
    panels.hidden = false;
    const gait = gaitFigure(r, t0);
    const reps = this.overlaid(this.selected);
    const joints = jointFigure(r, this.joint, t0, reps);
    Plotly.react($("gait"), gait.data, gait.layout, PLOT_CONFIG);
    Plotly.react($("joints"), joints.data, joints.layout, PLOT_CONFIG);
    const pathPlot = $("run-path");
    pathPlot.hidden = !hasPath(r);
    if (hasPath(r)) {
      const path = runPathFigure(r, reps.filter(hasPath));
      Plotly.react(pathPlot, path.data, path.layout, PLOT_CONFIG);
    } else {
      Plotly.purge(pathPlot);
    }
    this.bindSeek(["gait", "joints"]);
  }

  bindSeek(ids) {
    for (const id of ids) {
      const gd = $(id);
      if (gd.dataset.bound) continue;
      gd.dataset.bound = "1";
      gd.on("plotly_click", (ev) => this.seekFromClick(id, ev));
    }
  }

  /** The muscle signals of the selected run (a beetle joint by name, or the locust joint), its
   * cursor at `t0` [s]. */
  drawSignals(t0 = this.panelTime()) {
    const r = this.selectedResult;
    const panel = $("signals-panel");
    if (!hasSignals(r)) {
      panel.hidden = true;
      return;
    }
    panel.hidden = false;
    const body = isBodyRun(r);
    const sel = $("signals-joint");
    $("signals-joint-label").hidden = sel.hidden = !body;
    if (body) {
      const names = r.joint_names;
      if (sel.options.length !== names.length || [...sel.options].some((o, k) => o.value !== names[k])) {
        sel.replaceChildren(...names.map((n) => new Option(jointLabel(n), n)));
      }
      if (!names.includes(this.signalJoint)) this.signalJoint = names[0];
      sel.value = this.signalJoint;
    }
    const known = this.details.get(this.selected) || {};
    const model = modelInfo(this.catalog, known.model);
    const replicable = !!(body && model && model.replicate_param);
    $("replicates-tools").hidden = !replicable;
    const fig = signalsFigure(r, { joint: this.signalJoint, t0, replicates: this.overlaid(this.selected) });
    Plotly.react($("signals"), fig.data, fig.layout, PLOT_CONFIG);
    this.bindSeek(["signals"]);
    this.drawBudget(r, t0);
  }

  /** The torque budget of the joint the muscle signals show (budget.js), when the run has one. */
  drawBudget(r, t0) {
    const panel = $("budget-panel");
    const gd = $("budget");
    panel.hidden = !hasBudget(r);
    if (panel.hidden) {
      Plotly.purge(gd);
      return;
    }
    const fig = budgetFigure(r, { joint: this.signalJoint, t0 });
    Plotly.react(gd, fig.data, fig.layout, PLOT_CONFIG);
    this.bindSeek(["budget"]);
  }

  /** How many replicates to overlay (the count field, within 1..MAX_REPLICATES). */
  replicateCount() {
    const n = Math.round(Number($("replicates-count").value));
    return Number.isFinite(n) ? Math.min(Math.max(n, 1), MAX_REPLICATES) : DEFAULT_REPLICATES;
  }

  /** Run the selected beetle run's replicates 1..n (the same request, only its replicate
   * parameter changed; no replay) once, and overlay them in every panel of the run: the joint
   * angles, the body path and the muscle signals share these results (a replicate already run
   * is not asked for again). */
  async overlayReplicates() {
    const id = this.selected;
    const known = this.details.get(id) || {};
    const model = modelInfo(this.catalog, known.model);
    if (!known.request || !model || !model.replicate_param) return;
    const n = this.replicateCount();
    const status = $("replicates-status");
    const button = $("replicates-run");
    const have = (this.replicates.get(id) || []).slice(0, n);
    button.disabled = true;
    try {
      const results = [...have];
      if (results.length < n) status.textContent = `Running ${n - results.length} replicates…`;
      for (let k = results.length + 1; k <= n; k++) {
        const { options, ...rest } = known.request;
        const request = { ...rest, params: { ...(known.request.params || {}), [model.replicate_param]: k } };
        const job = await api("/api/simulations", { method: "POST", body: request });
        const done = job.status === "done" && job.result ? job : await waitForJob(`/api/simulations/${job.id}`);
        if (done.status !== "done") throw new ApiError(0, [{ field: "", reason: done.error || `replicate ${k} ${done.status}` }]);
        results.push(done.result);
        status.textContent = `Replicates: ${k} of ${n} done.`;
      }
      // Kept beyond n: a larger count later runs only the ones still missing.
      const kept = this.replicates.get(id) || [];
      this.replicates.set(id, results.length >= kept.length ? results : [...results, ...kept.slice(results.length)]);
      this.shownReplicates.set(id, n);
      status.textContent = replicatesNote(n);
      if (this.selected === id) this.drawBodyPanels();
    } catch (err) {
      this.error(err);
      status.textContent = "";
    } finally {
      button.disabled = false;
    }
  }

  /** The replicates overlaid on run `id`'s panels (as many as were last asked for). */
  overlaid(id) {
    return (this.replicates.get(id) || []).slice(0, this.shownReplicates.get(id) || 0);
  }
}

/** What an overlay of `n` replicates shows, and what it leaves out. */
function replicatesNote(n) {
  return `${n} replicates overlaid (dashed, one pattern each) in the joint angles, the body path and the ` +
    "muscle signals: the same run with its initial joint angles perturbed by 1e-6 rad. The gait diagram keeps " +
    "the run's own stance (several runs' bars in one leg's row would cover one another).";
}

/** What the viewer is doing, in words: the run by its parameters and whether it plays. */
export function statusText(state) {
  if (!state || state.status === "empty") return "No replay loaded.";
  const what = state.title || "Replay";
  if (state.error) return `${what}: live run failed: ${state.error}`;
  const words = { live: "streaming live", playing: "playing", ended: "ended",
                  paused: `paused at ${Number(state.t || 0).toFixed(2)} s` };
  return `${what}: ${words[state.status] || state.status}.`;
}
