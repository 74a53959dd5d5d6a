// "Place my joint": a physical joint's parameters (GET /api/models `physical_inputs` of the
// chosen model) to its dimensionless groups (POST /api/scale), marked on the map where the
// map's axes are among them.

import { api } from "./api.js";
import { htmlLabel, plainSymbol, setMarkup, textLabel } from "./registry.js";
import { $, el, showProblems } from "./util.js";
import { catalog, view, currentSpec, paramInfo } from "./page.js";
import { drawMap } from "./map_panel.js";

const scalable = () => Object.values(catalog.models).filter((m) => m.scalable);

/** One label and input per physical input of `model`, at its declared default. */
function buildFields(model) {
  const m = catalog.models[model];
  const box = $("scale-fields");
  box.replaceChildren();
  box.dataset.model = model || "";
  for (const p of (m && m.physical_inputs) || []) {
    const id = `scale-${p.name}`;
    const label = el("label", { for: id });
    setMarkup(label, htmlLabel(p, p.name));
    if (p.description) label.title = plainSymbol(p.description);
    const input = el("input", { id, name: p.name, type: "number", step: p.type === "int" ? "1" : "any", required: "" });
    if (p.default !== null && p.default !== undefined) input.value = String(p.default);
    // An exclusive minimum (a length, a mass) is left to the server, which names it.
    if (p.min !== null && p.min !== undefined && !p.min_exclusive) input.min = String(p.min);
    if (p.max !== null && p.max !== undefined) input.max = String(p.max);
    box.append(label, input);
  }
}

/** Set up the form: the models POST /api/scale converts, the first one's inputs. */
export function initPlaceJoint() {
  const sel = $("scale-model");
  for (const m of scalable()) sel.append(el("option", { value: m.name }, m.description));
  sel.addEventListener("change", () => buildFields(sel.value));
  buildFields(sel.value);
  $("scale-form").addEventListener("submit", placeJoint);
}

/** Show the inputs of the map's model `model` when the form can place a joint of it. */
export function followMapModel(model) {
  const sel = $("scale-model");
  if (sel.value === model || !scalable().some((m) => m.name === model)) return;
  sel.value = model;
  buildFields(model);
}

function showGroups(model, groups) {
  const rows = Object.entries(groups).map(([name, value]) => {
    const tr = document.createElement("tr");
    const th = el("th", { scope: "row" });
    setMarkup(th, htmlLabel(paramInfo(model, name), name, { unit: false }));
    tr.append(th, el("td", {}, Number(value).toPrecision(4)));
    return tr;
  });
  $("scale-groups").querySelector("tbody").replaceChildren(...rows);
  $("scale-groups").hidden = false;
}

/** Mark the joint on the map when the map's axes are among its groups. */
function markJoint(model, groups) {
  const spec = currentSpec();
  const names = spec ? spec.axes.map((a) => a.name) : [];
  if (spec && spec.model === model && names.every((n) => n in groups)) {
    const at = (label) => names.map((n) => `${label(paramInfo(model, n), n, { unit: false })} = ${Number(groups[n]).toPrecision(3)}`);
    view.joint = { x: groups[names[0]], y: names.length > 1 ? groups[names[1]] : null, text: at(htmlLabel).join("<br>") };
    $("scale-note").textContent = `Marked on the map at ${at(textLabel).join(", ")}.`;
  } else {
    view.joint = null;
    $("scale-note").textContent = spec ? `The map's axes (${names.join(", ")}) are not among these groups.` : "";
  }
  drawMap();
}

async function placeJoint(ev) {
  ev.preventDefault();
  showProblems("scale-errors", null);
  const physical = {};
  for (const input of $("scale-fields").querySelectorAll("input")) physical[input.name] = Number(input.value);
  let answer;
  try {
    answer = await api("/api/scale", { method: "POST", body: { model: $("scale-model").value, physical } });
  } catch (err) {
    showProblems("scale-errors", err);
    return;
  }
  showGroups(answer.model, answer.groups);
  markJoint(answer.model, answer.groups);
}
