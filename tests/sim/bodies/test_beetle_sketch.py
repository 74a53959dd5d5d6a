"""A beetle sweep cell keeps its run drawn small (sim.bodies.beetle_sketch): the path thinned
from the run's own and the stance bars of its debounced stance."""

import numpy as np
import pytest

from sim.analysis import presets
from sim.analysis.sweeps.runner import run_chunk
from sim.bodies import beetle, beetle_sketch
from sim.bodies.beetle_body import LEGS


def test_stance_bars_are_the_runs_of_true_with_the_last_closed_one_interval_later():
    t = np.arange(6) * 0.01
    stance = np.zeros((6, len(LEGS)), dtype=bool)
    stance[1:3, 0] = True      # L1: samples 1-2
    stance[4:, 0] = True       # L1: on at the end
    stance[:, 5] = True        # R3: always
    bars = beetle_sketch.stance_bars(t, stance)
    assert bars["L1"] == [[0.01, 0.03], [0.04, 0.06]]
    assert bars["R3"] == [[0.0, 0.06]]
    assert bars["L2"] == []


def test_path_rows_keep_first_and_last_and_at_most_the_limit():
    path = np.cumsum(np.ones((1001, 3)), axis=0)
    rows = beetle_sketch.path_rows(path, 200)
    assert len(rows) <= 200
    assert (rows[0] == path[0]).all() and (rows[-1] == path[-1]).all()
    assert (np.diff(rows[:, 0]) > 0).all()
    assert beetle_sketch.path_rows(path[:50], 200) is not None and len(beetle_sketch.path_rows(path[:50], 200)) == 50


@pytest.mark.slow
def test_a_fig7_8_cell_keeps_the_sketch_of_its_own_run():
    spec = presets.get("fig7_8_alpha")
    spec = type(spec).from_dict({**spec.to_dict(), "duration": 1.0})
    res = run_chunk(spec.to_dict(), [2])
    (sk,) = res.sketches
    run = beetle.run_flat(spec.cell_request(2)["params"], 1.0)
    assert len(sk["path"]) <= beetle_sketch.PATH_POINTS
    assert sk["path"][0] == pytest.approx(run.path[0].tolist(), abs=1e-4)
    assert sk["path"][-1] == pytest.approx(run.path[-1].tolist(), abs=1e-4)
    assert sk["t_end"] == pytest.approx(run.t[-1])
    # The same run as the cell's metric: its forward distance from the sketch's path ends.
    assert sk["path"][-1][0] - sk["path"][0][0] == pytest.approx(res.values["forward_distance_cm"][0], abs=2e-4)
    assert set(sk["stance"]) == set(LEGS)
    for leg, i in zip(LEGS, range(len(LEGS))):
        held = sum(b - a for a, b in sk["stance"][leg])
        dt = run.t[1] - run.t[0]
        assert held == pytest.approx(run.stance[:, i].sum() * dt, abs=1e-6 + 1e-3 * len(sk["stance"][leg]))
