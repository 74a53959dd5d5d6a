// The gallery of the thesis's figures (GET /api/gallery, in the thesis's order): one card per
// preset with its figure and what tells it from the figure's other presets ("γ = 0.1"), a
// one-line caption, where our map shows another quantity than the thesis's and why, whether
// our map is ready (or computing, with its ETA) and a thumbnail of our map once computed, in a
// wrapped grid per chapter that the page scrolls (no scrolling box of its own). A click on a
// card draws that map.

import { api } from "./api.js";
import { plainSymbol, setMarkup, subscripted } from "./registry.js";

const REFRESH_MS = 3000; // while any map is computing
// Plotly's "Portland" colour scale (the maps'), as [stop, [r, g, b]].
const PORTLAND = [[0, [12, 51, 131]], [0.25, [10, 136, 186]], [0.5, [242, 211, 56]], [0.75, [242, 143, 56]],
                  [1, [217, 30, 30]]];

function colour(t) {
  for (let k = 1; k < PORTLAND.length; k++) {
    const [s1, c1] = PORTLAND[k];
    const [s0, c0] = PORTLAND[k - 1];
    if (t <= s1) {
      const f = (t - s0) / (s1 - s0 || 1);
      return `rgb(${c0.map((c, i) => Math.round(c + f * (c1[i] - c))).join(",")})`;
    }
  }
  return "rgb(217,30,30)";
}

/** Draw a thumbnail ({x, y, z[j][i]}) on `canvas`: rows upwards, the maps' colour scale. */
export function drawThumbnail(canvas, th) {
  const ctx = canvas.getContext("2d");
  const z = th.z || [];
  const ny = z.length;
  const nx = ny ? z[0].length : 0;
  ctx.fillStyle = "#e6e6e6";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  const finite = z.flat().filter((v) => v !== null && Number.isFinite(v));
  if (!finite.length) return;
  const lo = Math.min(...finite);
  const hi = Math.max(...finite);
  const w = canvas.width / nx;
  const h = canvas.height / ny;
  for (let j = 0; j < ny; j++) {
    for (let i = 0; i < nx; i++) {
      const v = z[j][i];
      if (v === null || !Number.isFinite(v)) continue;
      ctx.fillStyle = colour(hi > lo ? (v - lo) / (hi - lo) : 0.5);
      ctx.fillRect(Math.floor(i * w), Math.floor(canvas.height - (j + 1) * h), Math.ceil(w), Math.ceil(h));
    }
  }
}

export function etaText(eta) {
  if (eta === null || eta === undefined || !Number.isFinite(eta)) return "";
  if (eta < 60) return `${Math.max(1, Math.round(eta))} s left`;
  const m = Math.floor(eta / 60);
  return m < 60 ? `${m} min ${Math.round(eta - 60 * m)} s left` : `${Math.floor(m / 60)} h ${m % 60} min left`;
}

function statusText(it) {
  if (it.status === "done") return "ready";
  if (it.status === "running" || it.status === "queued") {
    const eta = etaText(it.eta_s);
    return `computing ${it.done} / ${it.n_cells}${eta ? ` · ${eta}` : ""}`;
  }
  if (it.status === "failed" || it.status === "cancelled") { // its job stopped; a click resumes it
    const why = (it.error || "").split(/[(:;]/)[0].trim();
    return `${it.status} at ${it.done} / ${it.n_cells}${why ? `: ${why}` : ""} · click to resume`;
  }
  return it.costly ? `not computed (${it.n_cells} costly runs, on demand)` : "not computed (seconds)";
}

export class Gallery {
  /** `onPick(name)` draws preset `name`; `el`: the list element. */
  constructor(el, { onPick }) {
    this.el = el;
    this.onPick = onPick;
    this.items = [];
    this.current = null;
    this.timer = null;
    this.drawn = new Map(); // name -> sweep id whose thumbnail is on its card
  }

  async refresh() {
    clearTimeout(this.timer);
    this.timer = null;
    try {
      const body = await api("/api/gallery");
      this.reference = body.reference;
      this.items = body.items;
    } catch {
      // A refresh that failed (a busy server) tries again, so a card never stays "computing".
      if (this.items.some((it) => it.status === "running" || it.status === "queued")) {
        this.timer = setTimeout(() => this.refresh(), REFRESH_MS);
      }
      return;
    }
    this.render();
    if (this.items.some((it) => it.status === "running" || it.status === "queued")) {
      this.timer = setTimeout(() => this.refresh(), REFRESH_MS);
    }
  }

  /** Refresh soon (a map was started or finished). */
  poke() {
    if (!this.timer) this.timer = setTimeout(() => this.refresh(), 300);
  }

  mark(name) {
    this.current = name;
    for (const li of this.el.querySelectorAll("li[data-name]")) li.classList.toggle("selected", li.dataset.name === name);
  }

  /** The list of chapter `n`'s cards (made, in order, the first time). */
  chapterList(n) {
    let group = this.el.querySelector(`li.chapter[data-chapter="${n}"]`);
    if (!group) {
      group = document.createElement("li");
      group.className = "chapter";
      group.dataset.chapter = n;
      const h = document.createElement("h3");
      h.textContent = n ? `Chapter ${n}` : "Other maps";
      const ul = document.createElement("ul");
      ul.className = "gallery-grid";
      ul.setAttribute("aria-label", h.textContent);
      group.append(h, ul);
      this.el.append(group);
    }
    return group.querySelector("ul");
  }

  render() {
    const byName = new Map([...this.el.querySelectorAll("li[data-name]")].map((li) => [li.dataset.name, li]));
    for (const it of this.items) {
      let li = byName.get(it.name);
      if (!li) {
        li = document.createElement("li");
        li.dataset.name = it.name;
        const b = document.createElement("button");
        b.type = "button";
        b.className = "gallery-pick";
        const canvas = document.createElement("canvas");
        canvas.width = 96;
        canvas.height = 72;
        canvas.setAttribute("aria-hidden", "true");
        const fig = document.createElement("strong");
        fig.className = "gallery-figure";
        const cap = document.createElement("span");
        cap.className = "caption";
        const st = document.createElement("span");
        st.className = "gallery-status";
        b.append(canvas, fig, cap, st);
        b.addEventListener("click", () => this.onPick(it.name));
        li.append(b);
        // The chapter is the figure's first number ("Fig. 7.3A": 7); the API lists them in order.
        const chapter = /^Fig\.\s*(\d+)\./.exec(it.figure);
        this.chapterList(chapter ? Number(chapter[1]) : 0).append(li);
      }
      const [canvas, fig, cap, st] = li.querySelector("button").children;
      // The figure, then what tells it from the figure's other presets, never cut off.
      setMarkup(fig, subscripted(it.variant ? `${it.figure} · ${it.variant}` : it.figure));
      setMarkup(cap, subscripted(it.caption));
      st.textContent = statusText(it);
      li.dataset.status = it.status || "absent";
      // The tooltip in plain text: symbols as Unicode ("τₛ × gᵤ"), never the notation "τ_s".
      li.querySelector("button").title = plainSymbol(
        `${it.figure}${it.variant ? ` (${it.variant})` : ""}: ${it.caption} — ${statusText(it)}${it.note ? `. ${it.note}` : ""}`);
      if (it.thumbnail && this.drawn.get(it.name) !== it.sweep_id) {
        drawThumbnail(canvas, it.thumbnail);
        this.drawn.set(it.name, it.sweep_id);
      } else if (!it.thumbnail && this.drawn.has(it.name)) {
        canvas.getContext("2d").clearRect(0, 0, canvas.width, canvas.height);
        this.drawn.delete(it.name);
      }
    }
    this.notes();
    this.mark(this.current);
  }

  /** Under each chapter's grid, once each, what its maps show instead of the thesis's and why
   * (the presets' `note`: the chapter 5 maps' θ_peak), naming the figures it concerns. */
  notes() {
    for (const group of this.el.querySelectorAll("li.chapter")) {
      const names = new Set([...group.querySelectorAll("li[data-name]")].map((li) => li.dataset.name));
      const byNote = new Map();
      for (const it of this.items) {
        if (!names.has(it.name) || !it.note) continue;
        const figs = byNote.get(it.note) || [];
        if (!figs.includes(it.figure)) figs.push(it.figure);
        byNote.set(it.note, figs);
      }
      let box = group.querySelector(".gallery-notes");
      if (!byNote.size) { if (box) box.remove(); continue; }
      if (!box) {
        box = document.createElement("div");
        box.className = "gallery-notes";
        group.append(box);
      }
      box.replaceChildren(...[...byNote].map(([text, figs]) => {
        const p = document.createElement("p");
        setMarkup(p, subscripted(`${figs.join(", ")}: ${text}`));
        return p;
      }));
    }
  }
}
