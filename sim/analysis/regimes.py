"""Regime labels read off OUR map, by a stated criterion (not placed at the thesis's points).

The thesis names three regimes of the joint amplitude maps (sec. 6.2.2): I, where the range
is set by the active properties; II, where it needs a balance of active and passive
components; III, where it is suppressed almost entirely. It draws them but gives no
criterion. Ours is the amplitude relative to the map's largest finite value,
r = value / max:

* I: r >= :data:`UPPER` (0.9, the "90 %" reading of the I -> II boundary in
  docs/reproduction.md);
* II: :data:`LOWER` <= r < :data:`UPPER`;
* III: r < :data:`LOWER` (0.1: an amplitude under a tenth of the largest is "suppressed").

Flagged cells (not periodic, unbounded, ...) and cells without a value take no class. A
label sits at the cell of its class nearest the class's centroid (in the axes' own scale,
log10 on log axes), so it lies inside its region even when the region is not convex. A class
with no cell gets no label.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

UPPER = 0.9
LOWER = 0.1
NAMES = ("I", "II", "III")
#: Each class's rule on r = value / map maximum.
RULES = dict(zip(NAMES, (f"r ≥ {UPPER:g}", f"{LOWER:g} ≤ r < {UPPER:g}", f"r < {LOWER:g}")))
CRITERION = (f"r = value / map maximum: I where {RULES['I']}, II where {RULES['II']}, III where {RULES['III']} "
             "(unflagged cells only); each label at the cell of its class nearest the class's centroid")


@dataclass(frozen=True)
class Label:
    name: str
    at: dict[str, float]  # axis name -> value of the labelled cell
    cells: int  # cells of the class
    fraction: float  # of the classified cells

    def public(self) -> dict:
        return {"name": self.name, "at": self.at, "cells": self.cells, "fraction": self.fraction,
                "rule": RULES.get(self.name, "")}


def classify(values: np.ndarray, ok: np.ndarray | None = None) -> np.ndarray:
    """Class per cell: 0 (I), 1 (II), 2 (III), -1 (none: not finite, not ``ok``, or no positive
    maximum)."""
    v = np.asarray(values, dtype=float)
    use = np.isfinite(v) & (True if ok is None else np.asarray(ok, dtype=bool))
    out = np.full(v.shape, -1, dtype=int)
    if not use.any():
        return out
    top = v[use].max()
    if not top > 0:
        return out
    r = np.where(use, v / top, np.nan)
    out[use & (r >= UPPER)] = 0
    out[use & (r >= LOWER) & (r < UPPER)] = 1
    out[use & (r < LOWER)] = 2
    return out


def labels(axes: list[tuple[str, np.ndarray, str]], values: np.ndarray, ok: np.ndarray | None = None,
           names: tuple[str, ...] = NAMES) -> list[Label]:
    """Labels of a two-axis map: ``axes`` = [(name, values, scale)] (values[i, j] at axes[0][i],
    axes[1][j]); ``names`` the regimes to label, in order I, II, III."""
    if len(axes) != 2:
        return []
    cls = classify(values, ok)
    (na, xa, sa), (nb, xb, sb) = axes
    f = lambda x, s: np.log10(x) if s == "log" else np.asarray(x, dtype=float)  # noqa: E731
    X, Y = np.meshgrid(f(xa, sa), f(xb, sb), indexing="ij")
    # Distances in units of the axis span, so neither axis dominates.
    span = [max(np.ptp(X), 1e-12), max(np.ptp(Y), 1e-12)]
    total = int((cls >= 0).sum())
    out = []
    for k, name in enumerate(names[:3]):
        mask = cls == k
        n = int(mask.sum())
        if not n:
            continue
        cx, cy = X[mask].mean(), Y[mask].mean()
        d = ((X - cx) / span[0]) ** 2 + ((Y - cy) / span[1]) ** 2
        i, j = np.unravel_index(np.argmin(np.where(mask, d, np.inf)), cls.shape)
        out.append(Label(name=name, at={na: float(xa[i]), nb: float(xb[j])}, cells=n, fraction=n / total))
    return out


def falls_to(x: np.ndarray, y: np.ndarray, fraction: float = 0.5) -> float:
    """Where ``y`` (an amplitude along a log axis ``x``, e.g. theta_p2p over eta_j) first
    falls below ``fraction`` of its first value, interpolated in log x: the I -> II boundary
    of docs/reproduction.md by its half (0.5) or 90 % (0.9) criterion. NaN if it never does,
    or if the first value is not a positive number."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if not (np.isfinite(y[0]) and y[0] > 0):
        return float("nan")
    below = np.nonzero(y < fraction * y[0])[0]
    if not below.size or below[0] == 0:
        return float("nan")
    i = below[0]
    return float(10 ** np.interp(fraction * y[0], [y[i], y[i - 1]], np.log10([x[i], x[i - 1]])))
