// Replicate spread: a sweep with replicates (spec.replicates > 1) maps the median over each
// cell's replicates and records the mapped metric's range (`<metric>_min`, `<metric>_max` in
// the result's extra). The hover gives median and range; the "spread" view maps max − min.

/** {min, max, n} grids of `result`'s replicate range, or null when it has no replicates. */
export function spreadOf(result) {
  const spec = result && result.spec;
  const extra = (result && result.extra) || {};
  const lo = spec && extra[`${spec.metric}_min`];
  const hi = spec && extra[`${spec.metric}_max`];
  if (!spec || !(spec.replicates > 1) || !Array.isArray(lo) || !Array.isArray(hi)) return null;
  return { min: lo, max: hi, n: spec.replicates };
}

const diff = (a, b) => (Number.isFinite(a) && Number.isFinite(b) ? b - a : null);

/** `result` with its values replaced by each cell's range over replicates (max − min). */
export function spreadResult(result) {
  const s = spreadOf(result);
  if (!s) return result;
  const values = s.min.map((row, i) => (Array.isArray(row)
    ? row.map((v, j) => diff(v, (s.max[i] || [])[j])) : diff(row, s.max[i])));
  return { ...result, values, iso_line: null };
}

const fmt = (v) => (Number.isFinite(v) ? Number(v).toPrecision(3) : "–");

/** Hover words of cell (i[, j]): "median of 5 replicates, range 1.23 – 4.56". */
export function spreadText(s, i, j = null) {
  if (!s) return "";
  const lo = j === null ? s.min[i] : (s.min[i] || [])[j];
  const hi = j === null ? s.max[i] : (s.max[i] || [])[j];
  return `<br>median of ${s.n} replicates, range ${fmt(lo)} – ${fmt(hi)}`;
}

/** The sweep source of preset `p` ({name, model, spec} of GET /api/presets) at `count` cells
 * per axis (null: the preset's) with `n` replicates a cell: the preset itself for one, else its
 * spec (which names the preset, so the thesis's layer stays) with `replicates` set. */
export function presetSource(p, count, n) {
  if (!(n > 1)) return { preset: p.name, count };
  const axes = p.spec.axes.map((a) => (count ? { ...a, count } : a));
  return { spec: { ...p.spec, axes, replicates: n } };
}

/** Whether preset `p`'s model runs replicates (GET /api/models `replicate_param`). */
export function hasReplicates(catalog, p) {
  const m = p && catalog.models && (catalog.models[p.model] || null);
  return !!(m && m.replicate_param);
}
