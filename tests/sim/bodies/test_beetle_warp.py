"""The beetle engine on MuJoCo Warp equals the CPU engine within float32, on Warp's CPU device
(no GPU needed; CUDA hidden). Slow: the first Warp step of a model shape compiles its kernels
for a minute or two (cached under the user's Warp cache), then the CPU device runs about 60
world-steps per second, so the runs are short (0.2-0.3 s) and few.

Tolerances, and why:

* smooth motion (Fig. 7.4's ramps, body fixed, no contact): 1e-3 deg, two orders above the
  float32 differences measured (1e-5 deg);
* a walk is chaotic: contacts amplify any difference, so a step-by-step comparison holds only
  until they do. Up to 0.15 s the two engines agree within 1e-3 deg and 1e-4 cm (measured:
  5e-5 deg); over 0.3 s Warp departs from the CPU run by no more than twice as far as the CPU
  run's own replicates do (initial angles moved by 1e-6 rad): float32 is one more such
  perturbation. Longer walks are compared by their metrics' spread over replicates
  (docs/model.md), not here;
* a batch of different cells equals its single runs within the smooth tolerance (on Warp's
  CPU device they were bit-identical).
"""

import os

os.environ["CUDA_VISIBLE_DEVICES"] = ""  # Warp's CPU device, even where a GPU is present

import dataclasses

import numpy as np
import pytest

from sim.analysis import presets
from sim.analysis.sweeps import SweepSpec, run_sweep
from sim.bodies import beetle_engine, beetle_warp
from sim.bodies.beetle_body import JOINTS, BeetleParams
from sim.bodies.beetle_engine import Cell
from sim.bodies.controller_tuning import GOALS_DEG, R3, Ramp
from sim.bodies.terrain import UnevenBoxes

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1200)]  # the first Warp step compiles its kernels

SMOOTH_DEG = 1e-3
EARLY_S = 0.15
EARLY_CM = 1e-4


def warp(cells, duration, **kw):
    return beetle_warp.run(cells, duration, device="cpu", **kw)


def _max_dev(a, b, until=None):
    keep = slice(None) if until is None else a.t <= until
    return (float(np.abs(a.q_deg[keep] - b.q_deg[keep]).max()), float(np.abs(a.path[keep] - b.path[keep]).max()))


def test_a_flat_walk_agrees_with_the_cpu_engine_within_float32_and_the_walks_chaos():
    cpu, rep1, rep2 = beetle_engine.run([Cell(), Cell(replicate=1), Cell(replicate=2)], 0.3)
    (gpu,) = warp([Cell()], 0.3)
    assert gpu.q_deg.shape == cpu.q_deg.shape and gpu.path.shape == cpu.path.shape
    np.testing.assert_allclose(gpu.t, cpu.t, atol=1e-9)
    q_early, path_early = _max_dev(cpu, gpu, EARLY_S)
    assert q_early < SMOOTH_DEG and path_early < EARLY_CM, (q_early, path_early)
    q_all, path_all = _max_dev(cpu, gpu)
    q_chaos = max(_max_dev(cpu, rep1)[0], _max_dev(cpu, rep2)[0])
    path_chaos = max(_max_dev(cpu, rep1)[1], _max_dev(cpu, rep2)[1])
    assert q_chaos > 10 * SMOOTH_DEG  # the walk is chaotic over 0.3 s: the bound below is not vacuous
    assert q_all <= 2 * q_chaos and path_all <= 2 * path_chaos, (q_all, q_chaos, path_all, path_chaos)
    assert gpu.warnings == 0 and np.all(np.isfinite(gpu.path))
    assert gpu.stance.shape == cpu.stance.shape and (gpu.stance == cpu.stance).mean() > 0.95
    assert set(gpu.metrics) == set(cpu.metrics)
    assert gpu.metrics["total_mass_g"] == cpu.metrics["total_mass_g"]


def test_fig7_4_ramps_agree_with_the_cpu_engine_within_float32():
    body = BeetleParams(fixed_body=True, contact_exclusions="all_pairs")
    cells = [Cell(body=body, gait=Ramp(j, GOALS_DEG[name])) for j, name in enumerate(JOINTS)]
    cpu = beetle_engine.run(cells, 0.3, record_every=2)
    gpu = warp(cells, 0.3, record_every=2)
    for j, (a, b) in enumerate(zip(cpu, gpu)):
        assert np.ptp(a.q_deg[:, R3, j]) > 20.0  # the ramped joint moves
        assert np.abs(a.q_deg - b.q_deg).max() < SMOOTH_DEG
        assert np.abs(a.activation - b.activation).max() < 1e-4
        np.testing.assert_allclose(b.target_deg, a.target_deg, atol=1e-9)  # targets: float64 on both


def test_a_batch_of_different_cells_equals_its_single_runs():
    """Bodies, muscles and terrains that differ: uneven ground's boxes are static geoms, which
    MuJoCo Warp poses once per world (each world must get its own cell's boxes)."""
    cells = [Cell(), Cell(body=BeetleParams(S_mass=3.0)), Cell(eta_a=50.0, body=BeetleParams(passive_scale=2.0)),
             Cell(terrain=UnevenBoxes(seed=0)), Cell(terrain=UnevenBoxes(seed=1))]
    batch = warp(cells, 0.15)
    singles = [warp([c], 0.15)[0] for c in cells]
    for r, s in zip(batch, singles):
        q, path = _max_dev(r, s)
        assert q < SMOOTH_DEG and path < EARLY_CM, (q, path)
    # and the cells differ from each other (their per-world model fields reach each world)
    assert _max_dev(batch[0], batch[1])[1] > 100 * EARLY_CM
    assert batch[1].metrics["total_mass_g"] > batch[0].metrics["total_mass_g"]
    assert _max_dev(batch[3], batch[4])[0] > 100 * SMOOTH_DEG  # the two seeds' boxes differ


def test_a_sweep_runs_on_warp_through_the_same_contract():
    """A sweep on Warp through the CPU engine's contract, its 0.1 s cells within 1 % of the CPU's.
    Our placement (posture "ours"), which settles from 0.42 cm: the solved default settles from
    0.8 cm, and over its first 0.1 s Warp's float32 departs from C MuJoCo by about 4 % in ε_CFe,
    the spread a chaotic walk's touchdowns give (docs/model.md §10, "How it is compared")."""
    spec = dataclasses.replace(presets.get("fig7_6_cfe_rmse_deg").with_count(2), duration=0.1)
    spec = dataclasses.replace(spec, fixed={**spec.fixed, "posture": "ours"})
    spec = SweepSpec.from_dict({**spec.to_dict(), "axes": [{**a, "count": c} for a, c in
                                                           zip(spec.to_dict()["axes"], (2, 1))]})
    on_cpu = run_sweep(spec, workers=1)
    on_warp = run_sweep(dataclasses.replace(spec, backend="warp"), workers=1)
    assert on_warp.spec.backend == "warp" and on_warp.values.shape == on_cpu.values.shape == (2, 1)
    np.testing.assert_allclose(on_warp.values, on_cpu.values, rtol=1e-2, atol=1e-2)
    assert np.all(on_warp.extra["warnings"] == 0)


def test_the_warp_benchmark_prints_the_maps_time_world_steps_and_the_cpu_time(capsys):
    import json

    from sim.tools import bench
    assert bench.main(["--beetle", "--backend", "warp", "--json", "--cells", "2", "--duration", "0.02",
                       "--device", "cpu"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["backend"] == "warp" and out["device"] == "cpu" and out["cells"] == 2 and not out["whole_map"]
    assert out["warp_s"] > 0 and out["cpu_s"] > 0 and out["warp_warnings"] == 0
    assert out["world_steps_per_s"] == pytest.approx(2 * 20 / out["warp_s"])
    assert out["speedup_over_cpu"] == pytest.approx(out["cpu_s"] / out["warp_s"])


def test_a_run_on_warp_through_the_request_names_its_backend_and_records_its_replay():
    import sim
    on_cpu = sim.run("beetle", duration=0.05, replay_fps=100.0)
    on_warp = sim.run("beetle", duration=0.05, replay_fps=100.0, backend="warp")
    assert (on_cpu.backend, on_warp.backend) == ("cpu", "warp")
    assert on_warp.to_json()["backend"] == "warp"
    a, b = on_cpu.replay, on_warp.replay
    assert b is not None and b["pos"].shape == a["pos"].shape and len(b["t"]) == 6
    np.testing.assert_allclose(b["t"], a["t"], atol=1e-6)
    # 50 ms: before the walk parts them. Frame 0 is left out: the CPU engine's first frame holds
    # every body at the origin (seen here, cause not looked into: that engine is not this
    # test's); Warp's holds the start pose, the thorax at its start height.
    assert np.abs(b["pos"][1:] - a["pos"][1:]).max() < EARLY_CM
    assert b["pos"][0, 0, 2] == pytest.approx(b["pos"][1, 0, 2], abs=0.01) and b["pos"][0, 0, 2] > 0.4
    np.testing.assert_allclose(on_warp.joint_deg, on_cpu.joint_deg, atol=SMOOTH_DEG)


def test_the_torque_budget_of_a_warp_walk_sums_to_its_inertia_term():
    """The budget by the CPU engine's probe, on Warp's state: the parts sum to M q̈ (C MuJoCo's
    forward pass of each record's state), the MTU part is the torque Warp's kernel applied, and
    the walk itself is the one without the budget (the probe only reads)."""
    from sim.bodies.torque_budget import PARTS
    (plain,) = warp([Cell()], 0.1)
    (run,) = warp([Cell()], 0.1, budget=True)
    np.testing.assert_array_equal(run.q_deg, plain.q_deg)
    parts = np.stack([run.budget[p] for p in PARTS])
    scale = np.abs(parts).max(axis=(0, 1))
    assert np.max(np.abs(parts[:-1].sum(axis=0) - parts[-1]) / scale) < 1e-6
    np.testing.assert_allclose(run.budget["mtu"], run.mtu_torque, rtol=1e-9, atol=1e-9 * np.abs(run.mtu_torque).max())
    assert np.abs(run.budget["contact"]).max() > 0  # standing on the ground
    assert isinstance(run.self_contacts, dict) and "torque_budget_share" in run.metrics
