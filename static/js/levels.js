// The user's contour levels on the map: added from the overlay form, removed by their chips.

import { $ } from "./util.js";
import { view, saveUrl } from "./page.js";
import { drawMap } from "./map_panel.js";

/** The chips of the levels drawn, each removing its level on a click. */
export function renderLevels() {
  const items = view.levels.map((level, k) => {
    const li = document.createElement("li");
    const b = document.createElement("button");
    b.type = "button";
    b.className = "chip";
    b.textContent = `${level} ×`;
    b.setAttribute("aria-label", `Remove contour at ${level}`);
    b.addEventListener("click", () => {
      view.levels.splice(k, 1);
      renderLevels();
      drawMap();
      saveUrl();
    });
    li.append(b);
    return li;
  });
  $("level-list").replaceChildren(...items);
}

/** The overlay form: a new level (once). */
export function initLevels() {
  $("level-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const v = Number($("level-input").value);
    if (!Number.isFinite(v) || view.levels.includes(v)) return;
    view.levels.push(v);
    renderLevels();
    drawMap();
    saveUrl();
  });
}
