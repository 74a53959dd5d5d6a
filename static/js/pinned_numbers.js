// The clicked cells' numbers on a map over two axes, placed clear of our regime labels: a
// cell clicked at a label (Fig. 6.4B's I, II, III sit at cells a reader is likely to click)
// would otherwise have its number on the label's square. Positions are worked out in the
// plot's pixels (from the axis ranges and the plot area's size), so that the rule holds at
// any zoom; plotly then draws each number as an annotation at its offset.

const CLEARANCE_PX = 3; // free space kept between a number and a label's square
const DEFAULT_OFFSET = [9, -11]; // beside the marker, up and right (where plotly puts "top right" text)
const RADII_PX = [24, 34, 46, 60]; // farther rings tried, in order
// Up-right first (the default's side), then the other diagonals, then straight out.
const DIRECTIONS = [[1, -1], [-1, -1], [1, 1], [-1, 1], [0, -1.2], [1.3, 0], [0, 1.2], [-1.3, 0]];

/** The box [px] a number's text takes at font size 12 (with its background's padding). */
export function numberBox(text) {
  return { w: 7 * String(text).length + 6, h: 16 };
}

const overlaps = (a, b) => a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;

/** Where a plotly axis value lies along the plot [px from the left or the top]: `range` in
 * plotly's units (log10 on a log axis), `size` the plot area's length, `down` for y. */
export function toPixel(value, scale, range, size, down = false) {
  const v = scale === "log" ? Math.log10(value) : value;
  const f = (v - range[0]) / (range[1] - range[0]);
  return (down ? 1 - f : f) * size;
}

/**
 * Offsets [px, y down] of each point's number: the default beside its marker unless that box
 * meets a square of `squares`, else the first place on the rings around the point that meets
 * none of them nor a number placed before, inside the plot when one is.
 * @param {Array<{x, y, text}>} points      pixel positions in the plot area and the number
 * @param {Array<{x, y, half}>} squares     the labels' squares: centre and half side [px]
 * @param {{w, h}} plot                      the plot area's size [px]
 * @returns {Array<{dx, dy, moved}>}
 */
export function placeNumbers(points, squares, plot) {
  const blocked = squares.map((s) => ({ x0: s.x - s.half - CLEARANCE_PX, x1: s.x + s.half + CLEARANCE_PX,
                                        y0: s.y - s.half - CLEARANCE_PX, y1: s.y + s.half + CLEARANCE_PX }));
  const placed = [];
  return points.map((p) => {
    const { w, h } = numberBox(p.text);
    const boxAt = ([dx, dy]) => ({ x0: p.x + dx - w / 2, x1: p.x + dx + w / 2, y0: p.y + dy - h / 2, y1: p.y + dy + h / 2 });
    const free = (b) => !blocked.some((q) => overlaps(b, q)) && !placed.some((q) => overlaps(b, q));
    const inside = (b) => b.x0 >= 0 && b.y0 >= 0 && b.x1 <= plot.w && b.y1 <= plot.h;
    const ring = RADII_PX.flatMap((r) => DIRECTIONS.map(([ux, uy]) => [ux * r * Math.SQRT1_2, uy * r * Math.SQRT1_2]));
    let offset = DEFAULT_OFFSET;
    let moved = false;
    if (!free(boxAt(offset))) {
      moved = true;
      offset = ring.find((o) => free(boxAt(o)) && inside(boxAt(o))) || ring.find((o) => free(boxAt(o))) || ring[ring.length - 1];
    }
    placed.push(boxAt(offset));
    return { dx: offset[0], dy: offset[1], moved };
  });
}
