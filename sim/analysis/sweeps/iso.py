"""Iso-lines of a two-axis map: where a metric crosses a level (e.g. equal peak amplitude to a
target peak, or the epsilon = 3 deg contour)."""

from __future__ import annotations

import numpy as np


def iso_line(axes, values: np.ndarray, level: float) -> list[tuple[float, float]]:
    """Points (x, y) where ``values`` (shape = the two axes' counts) cross ``level``, by linear
    interpolation along both grid directions (in log space on log axes); x is the first axis."""
    if len(axes) != 2:
        raise ValueError("iso lines need two axes")
    log = [a.scale == "log" for a in axes]
    u, v = [np.log10(a.values()) if lg else a.values() for a, lg in zip(axes, log)]
    z = np.asarray(values, dtype=float) - level
    back = [(lambda x: 10 ** x) if lg else (lambda x: x) for lg in log]
    pts = []
    for di, dj in ((1, 0), (0, 1)):  # crossings along the first axis, then along the second
        a, b = z[: z.shape[0] - di, : z.shape[1] - dj], z[di:, dj:]
        cross = np.isfinite(a) & np.isfinite(b) & (a != b) & (((a <= 0) & (b > 0)) | ((b <= 0) & (a > 0)))
        for i, j in zip(*np.nonzero(cross)):
            w = a[i, j] / (a[i, j] - b[i, j])
            pts.append((i, j, di, dj, float(back[0](u[i] + w * (u[i + di] - u[i]))),
                        float(back[1](v[j] + w * (v[j + dj] - v[j])))))
    pts.sort(key=lambda p: (p[0], p[1], -p[2]))  # the order of a scan over the cells
    return [(x, y) for *_, x, y in pts]
