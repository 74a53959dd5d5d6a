"""Replicated walks in the report: a verdict holds only if the median and four fifths of the
replicates satisfy it; replicates of one walk differ, and the median is what the report quotes."""

import math

import numpy as np
import pytest

from sim.analysis.report.replicates import Spread, replicate_cells, replicated, works_of


def test_four_fifths_of_the_replicates_and_the_median_must_hold():
    assert works_of(5) == 4 and works_of(10) == 8 and works_of(2) == 2
    assert Spread((1.0, 2.0, 3.0, 4.0, 10.0)).holds(lambda x: x < 5)  # 4 of 5 and the median 3
    assert not Spread((1.0, 2.0, 6.0, 7.0, 8.0)).holds(lambda x: x < 5)  # 2 of 5
    assert not Spread((1.0, 2.0, 3.0, math.nan, math.nan)).holds(lambda x: x < 5)  # an undefined one fails
    s = Spread((3.0, 1.0, math.nan, 2.0))
    assert s.median == 2.0 and (s.lo, s.hi) == (1.0, 3.0) and s.text(1) == "2.0 (1.0 to 3.0), 1 of 4 undefined"


def test_a_replicate_is_a_terrain_seed_on_uneven_ground_and_a_posture_seed_on_flat():
    assert [c["terrain_seed"] for c in replicate_cells({"terrain": "uneven"}, 3)] == [0, 1, 2]
    assert [c["replicate"] for c in replicate_cells({"f_hz": 1.2}, 3)] == [0, 1, 2]


@pytest.mark.slow  # three 1.5 s walks
def test_replicates_of_one_walk_differ_and_the_quoted_median_is_theirs():
    from sim.bodies import beetle
    (w,) = replicated([{"f_hz": 1.2}], duration=1.5, n=3)
    eps = [r["cfe_rmse_deg"] for r in w.records]
    assert len(set(eps)) == 3  # the chaos of the walk shows in the third decimal or sooner
    assert w["cfe_rmse_deg"].median == pytest.approx(float(np.median(eps)), abs=0)
    single = beetle.run_records([{"f_hz": 1.2, "replicate": 2}], 1.5)[0]
    assert single["cfe_rmse_deg"] == pytest.approx(eps[2], abs=1e-12)  # a batch equals its single runs
    assert w.records[0]["joint_rmse_deg"]["R3"]["CFe"] == pytest.approx(eps[0], rel=1e-9)
