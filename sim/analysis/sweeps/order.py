"""The order a sweep's cells are computed in, coarse to fine: a whole map is covered early.

Level 0 is every ``stride``-th index along each axis (and the last one, so the edges are
covered too), each next level halves the stride, the last is every cell. A cell belongs to
the first level whose index set along every axis holds its index. Within a level, the cells
of a region that should come first (a mask; e.g. a thesis figure's region of interest) go
ahead of the rest; otherwise flat order (last axis fastest). Pure index arithmetic: the
cells' values do not depend on their order.
"""

from __future__ import annotations

import numpy as np

COARSE_STRIDE = 4


def axis_levels(n: int, stride: int = COARSE_STRIDE) -> np.ndarray:
    """Level of each index 0..n-1 of one axis: 0 for multiples of ``stride`` and the last
    index, 1 for multiples of ``stride // 2``, ... up to the level of stride 1."""
    i = np.arange(n)
    strides = [stride >> k for k in range(max(1, stride).bit_length())]  # 4, 2, 1
    out = np.full(n, len(strides) - 1, dtype=int)
    for level in range(len(strides) - 1, -1, -1):
        out[i % strides[level] == 0] = level
    if n:
        out[n - 1] = 0
    return out


def coarse_to_fine(shape: tuple[int, ...], stride: int = COARSE_STRIDE, first: np.ndarray | None = None) -> np.ndarray:
    """Every flat cell index of a grid of ``shape``, in the order to compute them; ``first``
    (a boolean array over the flat cells) goes ahead within each level."""
    shape = tuple(int(n) for n in shape)
    grids = np.meshgrid(*(axis_levels(n, stride) for n in shape), indexing="ij")
    level = np.max(np.stack(grids), axis=0).ravel() if grids else np.zeros(1, dtype=int)
    later = np.zeros(level.size, dtype=int) if first is None else (~np.asarray(first, dtype=bool).ravel()).astype(int)
    return np.lexsort((np.arange(level.size), later, level))


def region_mask(axes: list[np.ndarray], bounds: list[tuple[float, float] | None]) -> np.ndarray:
    """Flat boolean mask of the cells whose value along each axis lies in its (low, high)
    bounds (None: any value)."""
    masks = [np.ones(len(a), dtype=bool) if b is None else (np.asarray(a) >= b[0]) & (np.asarray(a) <= b[1])
             for a, b in zip(axes, bounds)]
    grids = np.meshgrid(*masks, indexing="ij")
    return np.logical_and.reduce(grids).ravel()
