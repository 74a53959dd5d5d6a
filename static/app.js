// The dashboard: regime maps (presets or custom sweeps), the trajectories of clicked cells,
// "place my joint", and the 3D viewer. This module wires the panels (static/js/) together and
// restores a shared view; what the page shows lives in js/page.js.

import { readState } from "./js/url_state.js";
import { CustomSweepForm, fillPresets } from "./js/sweep_form.js";
import { ViewerPanel } from "./js/viewer.js";
import { Gallery } from "./js/gallery.js";
import { ComparePanel } from "./js/compare.js";
import { ConditionsPanel } from "./js/conditions.js";
import { $, showProblems } from "./js/util.js";
import { catalog, view, panels, drawn, loadCatalog, currentSpec, labelOf, metricLabel, saveUrl,
         setStatus } from "./js/page.js";
import { drawMap, onMapClick as whenMapClicked } from "./js/map_panel.js";
import { onMapClick, clearTrajectories, drawTrajectories, setPendingPoints } from "./js/cells.js";
import { runSweep, presetInfo } from "./js/sweep_run.js";
import { initLevels, renderLevels } from "./js/levels.js";
import { initPlaceJoint } from "./js/place_joint.js";
import { presetSource, hasReplicates } from "./js/spread.js";

/** The viewer, the gallery and the comparison panel. */
function makePanels() {
  panels.viewer = new ViewerPanel({ onSelect: () => saveUrl(), catalog });
  panels.conditions = new ConditionsPanel(catalog);
  panels.gallery = new Gallery($("gallery-list"), {
    onPick: (name) => {
      $("preset-count").value = "";
      runSweep({ preset: name });
      $("map").scrollIntoView({ block: "nearest" });
    },
  });
  panels.compare = new ComparePanel({
    catalog, current: () => view.source, onChange: () => saveUrl(), drawn: () => drawn,
    shownSpec: () => currentSpec(), paramLabel: labelOf, metricLabel, onRuns: () => drawTrajectories(),
  });
}

/** The preset form, its "Edit as custom sweep", and the custom sweep form. */
function wireSweepForms(form) {
  fillPresets($("preset-select"), catalog.presets);
  // Replicates a cell, for a preset whose model runs them (the beetle's chaotic walks).
  const replicatesField = () => {
    const p = catalog.presets.find((q) => q.name === $("preset-select").value);
    const on = hasReplicates(catalog, p);
    $("preset-replicates").hidden = !on;
    $("preset-replicates-label").hidden = !on;
  };
  $("preset-select").addEventListener("change", () => { presetInfo(); replicatesField(); });
  replicatesField();
  $("preset-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const count = $("preset-count").value ? Number($("preset-count").value) : null;
    const p = catalog.presets.find((q) => q.name === $("preset-select").value);
    const n = !$("preset-replicates").hidden && $("preset-replicates").value ? Number($("preset-replicates").value) : 1;
    runSweep(p ? presetSource(p, count, n) : { preset: $("preset-select").value, count });
  });
  $("preset-edit").addEventListener("click", () => {
    const p = catalog.presets.find((q) => q.name === $("preset-select").value);
    if (!p) return;
    form.load(p.spec);
    $("custom-card").open = true;
    $("custom-model").focus();
  });
  $("custom-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    let spec;
    try {
      spec = form.spec();
    } catch (err) {
      showProblems("custom-errors", err);
      return;
    }
    runSweep({ spec });
  });
}

function wireOverlays() {
  $("thesis-toggle").addEventListener("change", (ev) => {
    view.showThesis = ev.target.checked;
    drawMap();
    saveUrl();
  });
  initLevels();
  whenMapClicked(onMapClick);
  $("traj-clear").addEventListener("click", clearTrajectories);
  initPlaceJoint();
}

/** The source a URL names (its preset or custom spec, shown in the forms), or on a first
 * visit the reference map of chapter 6; null for none. */
function sourceOf(state, form) {
  if (state.preset && catalog.presets.some((p) => p.name === state.preset)) {
    $("preset-select").value = state.preset;
    $("preset-select").dispatchEvent(new Event("change")); // its info and replicates field
    if (state.count) $("preset-count").value = state.count;
    return { preset: state.preset, count: state.count };
  }
  if (state.spec) {
    try {
      form.load(state.spec);
      $("custom-card").open = true;
    } catch { /* a spec the form cannot show still runs */ }
    return { spec: state.spec };
  }
  const ref = catalog.reference;
  return !state.any && catalog.presets.some((p) => p.name === ref) ? { preset: ref } : null;
}

/** Restore a shared view, or show the chapter 6 map the thesis opens with. */
async function restore(form) {
  const state = readState();
  view.levels = state.levels;
  view.range = state.view;
  view.showThesis = state.thesis;
  $("thesis-toggle").checked = state.thesis;
  renderLevels();
  panels.gallery.refresh();
  const source = sourceOf(state, form);
  presetInfo();
  setStatus(`${catalog.presets.length} thesis maps, ${Object.keys(catalog.models).length} models.`);
  const viewerReady = panels.viewer.init().then(() => (state.run ? panels.viewer.replay(state.run) : null));
  if (source) {
    setPendingPoints(state.pts);
    await runSweep(source, { keepOverlays: true });
  }
  if (state.cmp) panels.compare.restore(state.cmp);
  await viewerReady;
}

async function main() {
  try {
    await loadCatalog();
  } catch (err) {
    showProblems("sweep-errors", err);
    setStatus("The API is not answering.");
    return;
  }
  const form = new CustomSweepForm(catalog);
  makePanels();
  wireSweepForms(form);
  wireOverlays();
  await restore(form);
  window.__dashboardReady = true;
}

// For tests and for sharing: what the page shows, in plain data.
window.dashboardState = () => ({
  source: view.source,
  sweepId: view.sweep && view.sweep.id,
  sweepStatus: view.sweep && view.sweep.status,
  clicked: view.clicked.map((c) => ({ index: c.index, status: c.status, simId: c.simId || null })),
  levels: [...view.levels],
  run: panels.viewer ? panels.viewer.selected : null,
  url: window.location.href,
  showThesis: view.showThesis,
  thesis: view.thesis,
  compare: panels.compare ? panels.compare.state() : null,
  drawn: drawn.map((d) => d.source),
  firstMapMs: window.__firstMapMs ?? null,
});

main();
