"""The L_min/L_0 scans of docs/model.md 7b (sim.analysis.report.lmin_scans): the rule's choice
and distances on known inputs, both ends of [0, 1] behaving as the equations say, and each
scan rerun picking the model's committed default."""

import math

import numpy as np
import pytest

from sim.analysis.report import lmin_scans as sc
from sim.bodies.locust import PhysicsJointOptions
from sim.data import thesis
from sim.joints.antagonistic import AntagonisticParams
from sim.tools import reproduce


def test_the_grid_is_the_whole_range_with_both_ends():
    assert sc.GRID[0] == 0.0 and sc.GRID[-1] == 1.0 and len(sc.GRID) == 21
    assert np.allclose(np.diff(sc.GRID), 0.05)


def test_choose_takes_the_least_distance_and_breaks_ties_to_the_larger_value():
    assert sc.choose({0.0: 3.0, 0.5: 1.0, 1.0: 2.0}, 0.01) == 0.5
    assert sc.choose({0.0: 1.0, 0.5: 1.005, 1.0: 2.0}, 0.01) == 0.5  # within the tie tolerance
    assert sc.choose({0.0: 1.0, 0.5: 1.02, 1.0: 2.0}, 0.01) == 0.0  # outside it
    assert sc.choose({0.0: math.nan, 0.5: 4.0, 1.0: math.inf}, 0.01) == 0.5  # not a number: infinitely far
    assert math.isnan(sc.choose({0.0: math.nan, 1.0: math.inf}, 0.01))


def test_the_distances_on_known_inputs():
    t1, t5 = (thesis.TABLE_5_5[n].theta_peak for n in sc.LOCUST_PROTOCOLS)
    m = {"single_spike": {"theta_peak": t1 - 3.0}, "spikes_5_at_20hz": {"theta_peak": t5 + 1.0}}
    assert sc.locust_distance(m) == pytest.approx(3.0)
    m["single_spike"]["theta_peak"] = math.nan
    assert sc.locust_distance(m) == math.inf
    assert sc.antagonistic_distance([10.0, 10.0, 10.0, 10.0]) == 0.0
    assert sc.antagonistic_distance([100.0, 10.0, 1.0, 20.0]) == pytest.approx(1.0)
    assert sc.antagonistic_distance([10.0, math.nan, 10.0, 10.0]) == math.inf


@pytest.mark.slow  # 42 MuJoCo runs of 2 s
def test_the_locust_scan_picks_the_locust_default():
    """Rerun over the whole grid, the rule picks the committed default. At L_min/L_0 = 1 the
    tension length stays L_0: activation only stiffens the extensor about rest, the tibia does
    not move. Both peaks rise as L_min/L_0 falls (a muscle that pulls further)."""
    s = sc.locust_lmin_scan()
    assert s.chosen == s.default == PhysicsJointOptions().lmin_ratio
    assert [r.value for r in s.rows] == list(sc.GRID)
    for name in sc.LOCUST_PROTOCOLS:
        assert s.row(1.0).metrics[name]["theta_peak"] == pytest.approx(90.0, abs=1e-6)
        peaks = [r.metrics[name]["theta_peak"] for r in s.rows]
        assert all(np.diff(peaks) < 0)
    md = "\n".join(reproduce.locust_lmin_section(s))
    assert md.count("\n| ") == len(sc.GRID) + 2 and f"| {s.chosen:g} (picked, default) |" in md


@pytest.mark.slow  # 84 eta_j scans of 33 cells
def test_the_antagonistic_scan_picks_the_antagonistic_default():
    """Rerun over the whole grid (without the maps beside it), the rule picks the committed
    default. At L_min/L_0 = 1 nothing moves, so no boundary exists at any eta_a."""
    s = sc.antagonistic_lmin_scan(map_cells=None)
    assert s.chosen == s.default == AntagonisticParams().lmin_ratio
    assert all(math.isnan(x) for x in s.row(1.0).boundary) and s.row(1.0).distance == math.inf
    finite = [r for r in s.rows if math.isfinite(r.distance)]
    assert finite and all(r.distance >= s.row(s.chosen).distance for r in finite)
    md = "\n".join(reproduce.antagonistic_lmin_section(s))
    assert md.count("\n| ") == len(sc.GRID) + 2 and f"| {s.chosen:g} (picked, default) |" in md
