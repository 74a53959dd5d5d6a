"""Coarse to fine (sim.analysis.sweeps.order): every 4th cell along each axis first, then the
refinements; a region named first goes ahead within each level; every cell exactly once."""

import numpy as np

from sim.analysis.sweeps.order import axis_levels, coarse_to_fine, region_mask


def test_the_first_cells_of_a_20_by_20_map_cover_every_4th_row_and_column():
    order = coarse_to_fine((20, 20))
    assert sorted(order.tolist()) == list(range(400))
    coarse = {(i, j) for i in (*range(0, 20, 4), 19) for j in (*range(0, 20, 4), 19)}
    first = {divmod(int(c), 20) for c in order[:len(coarse)]}
    assert first == coarse  # rows and columns 0, 4, ..., 16 and the edge 19
    # Then every 2nd, then the rest.
    half = {(i, j) for i in (*range(0, 20, 2), 19) for j in (*range(0, 20, 2), 19)}
    assert {divmod(int(c), 20) for c in order[:len(half)]} == half


def test_levels_of_one_axis_and_one_axis_maps():
    assert axis_levels(9).tolist() == [0, 2, 1, 2, 0, 2, 1, 2, 0]
    assert axis_levels(1).tolist() == [0]
    assert coarse_to_fine((7,)).tolist() == [0, 4, 6, 2, 1, 3, 5]


def test_a_region_goes_first_within_each_level():
    x, y = np.linspace(0, 1, 20), np.linspace(0, 1, 20)
    first = region_mask([x, y], [(0.5, 1.0), None])
    order = coarse_to_fine((20, 20), first=first)
    assert sorted(order.tolist()) == list(range(400))
    lead = order[:first.reshape(20, 20)[[0, 4, 8, 12, 16, 19]][:, [0, 4, 8, 12, 16, 19]].sum()]
    assert first[lead].all()  # the region's coarse cells, before any other
    plain = coarse_to_fine((20, 20))
    assert set(order[:36].tolist()) == set(plain[:36].tolist())  # still the coarse level first
