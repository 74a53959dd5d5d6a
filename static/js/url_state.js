// The view as a shareable URL hash: #preset=fig6_4B&pts=12,345&run=ID&levels=17&view=...
// A custom sweep travels as base64url JSON in `spec`, a comparison in `cmp` (both sweeps: two
// readings, or the map shown and another map, a custom sweep's spec in full), the thesis's
// layer switched off as `thesis=0`. history.replaceState keeps
// the back button for real navigation.

function toBase64Url(text) {
  const bytes = new TextEncoder().encode(text);
  let bin = "";
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}

function fromBase64Url(text) {
  const bin = atob(text.replace(/-/g, "+").replace(/_/g, "/"));
  return new TextDecoder().decode(Uint8Array.from(bin, (c) => c.charCodeAt(0)));
}

const numbers = (s) => (s ? s.split(",").map(Number).filter((v) => Number.isFinite(v)) : []);

/** The state in `hash` (location.hash by default); fields absent from the hash are null/[]. */
export function readState(hash = window.location.hash) {
  const q = new URLSearchParams(hash.replace(/^#/, ""));
  const json = (key) => {
    if (!q.get(key)) return null;
    try { return JSON.parse(fromBase64Url(q.get(key))); } catch { return null; }
  };
  const spec = json("spec");
  const count = q.get("count") ? Number(q.get("count")) : null;
  const view = numbers(q.get("view"));
  return {
    preset: q.get("preset"),
    count: Number.isInteger(count) ? count : null,
    spec,
    pts: numbers(q.get("pts")).filter(Number.isInteger),
    run: q.get("run"),
    levels: numbers(q.get("levels")),
    // [x0, x1, y0, y1] in plotly's axis range units (log10 on log axes)
    view: view.length === 4 || view.length === 2 ? view : null,
    thesis: q.get("thesis") !== "0",
    cmp: json("cmp"),
    any: [...q.keys()].length > 0, // a first visit has no state to restore
  };
}

export function stateHash(state) {
  const q = new URLSearchParams();
  if (state.preset) q.set("preset", state.preset);
  if (state.preset && state.count) q.set("count", String(state.count));
  if (!state.preset && state.spec) q.set("spec", toBase64Url(JSON.stringify(state.spec)));
  if (state.pts && state.pts.length) q.set("pts", state.pts.join(","));
  if (state.levels && state.levels.length) q.set("levels", state.levels.join(","));
  if (state.view) q.set("view", state.view.map((v) => Number(v.toPrecision(6))).join(","));
  if (state.run) q.set("run", state.run);
  if (state.thesis === false) q.set("thesis", "0");
  if (state.cmp) q.set("cmp", toBase64Url(JSON.stringify(state.cmp)));
  return "#" + q.toString();
}

export function writeState(state) {
  const hash = stateHash(state);
  if (hash !== window.location.hash) {
    history.replaceState(null, "", hash === "#" ? location.pathname + location.search : hash);
  }
}
