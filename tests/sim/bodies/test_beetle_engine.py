"""The batched beetle engine: a batch is N single runs, cell for cell, to the last bit."""

import json

import numpy as np
import pytest

from sim.bodies import beetle, beetle_engine
from sim.bodies.beetle_body import LEGS, BeetleParams

CELLS = [{}, {"S_mass": 3.0, "f_hz": 2.0}, {"alpha": 2.0, "eta_a": 50.0, "passive_scale": 2.0},
         {"terrain": "uneven", "terrain_seed": 1}, {"feti_eta_a": 10.0, "feti_eta_j": 3.0, "kp_cfe": 9.0},
         {"terrain": "uneven", "terrain_seed": 2, "S_mass": 2.0}]


@pytest.mark.parametrize("nthread", [1, 2])
def test_a_batch_equals_its_single_runs_exactly(nthread):
    """Cells that differ in body, gait, controller, muscles and terrain seed: the batch's
    recordings, torque budgets and metrics equal each cell run alone, on any number of threads."""
    duration = 0.6
    batch = beetle_engine.run([beetle.cell_of(c) for c in CELLS], duration, nthread=nthread, budget=True)
    for values, got in zip(CELLS, batch):
        alone = beetle.run_flat(values, duration)
        assert json.dumps(got.metrics, sort_keys=True) == json.dumps(alone.metrics, sort_keys=True), values
        assert np.array_equal(got.q_deg, alone.q_deg) and np.array_equal(got.stance, alone.stance)
        assert np.array_equal(got.activation, alone.activation) and np.array_equal(got.path, alone.path)
        assert all(np.array_equal(got.budget[k], alone.budget[k]) for k in alone.budget)
    assert batch[0].metrics["cfe_rmse_deg"] != batch[1].metrics["cfe_rmse_deg"]  # the cells do differ


def test_stance_is_read_from_the_touch_sensors():
    """Standing passively, every leg carries weight; in a walking tripod, legs lift in turn (our
    placement: the solved posture's front feet stay up while it walks, docs/model.md §10)."""
    ours = BeetleParams(posture="ours")
    stand = beetle.simulate(ours, gait=None, duration=1.0)
    assert stand.stance[50:].all()
    walk = beetle.simulate(ours, duration=4.0)
    late = walk.stance[200:]
    assert late.mean() < 0.95 and all(late[:, i].any() and not late[:, i].all() for i in range(len(LEGS)))


def test_stop_ends_a_batch():
    calls = []
    with pytest.raises(beetle_engine.RunCancelled):
        beetle_engine.run([beetle.cell_of({})], 5.0, stop=lambda: calls.append(1) or len(calls) > 3)
    assert len(calls) == 4


def test_compiled_gait_targets_equal_the_gaits_own():
    """The step computes the tripod targets in compiled code; they are TripodGait.targets,
    FeTi swing flexion included (the fixed-body targets of sec. 7.2.2), to rounding."""
    from sim.bodies.controllers import TripodGait
    gait = TripodGait(f_hz=1.3, feti_swing_deg=17.0, ramp_s=0.3)
    run = beetle_engine.run([beetle_engine.Cell(body=BeetleParams(fixed_body=True), gait=gait)], 1.5,
                            record_every=7)[0]
    want = np.degrees([gait.targets(t) for t in run.t])
    np.testing.assert_allclose(run.target_deg, want, atol=1e-6)
    feti = run.target_deg[run.t > 0.5, :, 2]
    assert np.ptp(feti, axis=0) == pytest.approx(np.full(6, 17.0), abs=0.05)
