"""What the beetle and the locust joint record for the muscle panels: each beetle joint's
MTU-pair torque, the replay's stance marks, the locust joint's g_a, and that recording them
changed no simulated number.

``pins/trajectories_before_mtu_recording.npz`` was written by the engine as it was before
these recordings (commit 564e815, MuJoCo 4.1.0 of requirements.lock): a 0.4 s flat walk at
f = 1.2 Hz, a 0.4 s walk on uneven ground (replicate 2), and 0.3 s of the locust joint under
five spikes at 20 Hz."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from sim.bodies import beetle_engine, locust
from sim.bodies.beetle import cell_of, run_flat
from sim.bodies.beetle_body import JOINTS, LEGS, PAIRS, S_M
from sim.joints.activation import ActivationParams
from sim.joints.antagonistic import mtu_pair_torque_hat

PIN = Path(__file__).parent / "pins" / "trajectories_before_mtu_recording.npz"


def test_recording_mtu_torques_changed_no_trajectory():
    pin = np.load(PIN)
    # the default gains and placement the pin was written with
    pinned = {"kp_thc": 2.0, "kp_cfe": 2.0, "kp_feti": 2.0, "posture": "ours"}
    flat = run_flat({"f_hz": 1.2, **pinned}, 0.4)
    uneven = run_flat({"f_hz": 1.2, "terrain": "uneven", "replicate": 2, **pinned}, 0.4)
    for name, run in (("flat", flat), ("uneven", uneven)):
        np.testing.assert_array_equal(run.q_deg, pin[f"{name}_q_deg"])
        np.testing.assert_array_equal(run.path, pin[f"{name}_path"])
        np.testing.assert_array_equal(run.activation, pin[f"{name}_activation"])
    joint, opts = locust.from_flat({"lmin_ratio": 0.5})  # the default L_min/L_0 the pin was written with
    lr = locust.simulate(joint, locust.protocol("spikes_5_at_20hz", "activation", joint.activation), 0.3, opts)
    np.testing.assert_array_equal(lr.theta, pin["locust_theta"])
    np.testing.assert_array_equal(lr.torque, pin["locust_torque"])
    np.testing.assert_array_equal(lr.a, pin["locust_a"])


def test_the_recorded_mtu_torque_is_the_pairs_torque_of_eq_4_18():
    """Recorded every step, the torque is S_m times eq. 4.18's pair torque at the recorded
    angle, activations and the joint's rate (the semi-implicit Euler step makes the rate of
    step k exactly (q_k - q_(k-1)) / h), in dyn cm, for the printed length reading."""
    cell = cell_of({"f_hz": 1.2})
    (run,) = beetle_engine.run([cell], 0.15, record_every=1)
    h = 1e-3
    q = np.radians(run.q_deg.reshape(len(run.t), -1))
    act = run.activation.reshape(len(run.t), -1, 2)
    tq = run.mtu_torque.reshape(len(run.t), -1)
    assert np.abs(tq).max() > 10.0  # the muscles do work: tens of dyn cm and more
    S = np.array([S_M[PAIRS[int(leg[1]) - 1]][j] for leg in LEGS for j in JOINTS])
    checked = 0
    for k in range(60, len(run.t), 17):
        for j in range(len(S)):
            qd = (q[k, j] - q[k - 1, j]) / h
            tp = math.pi - (math.pi / 2 + q[k, j])
            t0 = -mtu_pair_torque_hat(tp, 0.0, act[k, j, 0], act[k, j, 1], cell.eta_a, 1.0, cell.lmin_ratio, 0.0, 0.0)
            t1 = -mtu_pair_torque_hat(tp, -1.0, act[k, j, 0], act[k, j, 1], cell.eta_a, 1.0, cell.lmin_ratio, 0.0, 0.0)
            assert tq[k, j] == pytest.approx(S[j] * (t0 - (t0 - t1) * qd), rel=1e-4, abs=1e-6 * S[j])
            checked += 1
    assert checked > 100


def test_a_replay_marks_each_legs_stance_at_its_frames():
    run = run_flat({"f_hz": 1.2}, 1.0, replay_fps=30)
    rep = run.replay
    assert rep["stance"].shape == (len(rep["t"]), len(LEGS)) and rep["stance"].dtype == bool
    assert [str(b) for b in rep["stance_body"]] == [f"{leg}_tibia" for leg in LEGS]
    assert set(map(str, rep["stance_body"])) <= set(map(str, rep["body"]))
    for i, tf in enumerate(rep["t"]):
        k = int(np.searchsorted(run.t, float(tf) + 1e-4, side="right")) - 1
        np.testing.assert_array_equal(rep["stance"][i], run.stance[k])
    # A tripod: at some frame three legs stand and three swing, not all six at once throughout.
    counts = rep["stance"].sum(axis=1)
    assert counts.min() < 6


def test_the_locust_joint_reports_g_a_where_eqs_4_19_to_4_21_make_the_activation():
    joint, opts = locust.from_flat({})
    spikes = locust.simulate(joint, locust.protocol("spikes_5_at_20hz", "activation", joint.activation), 0.5, opts)
    act = ActivationParams.table_5_3(adaptive=True)
    assert spikes.g_a.shape == spikes.t.shape
    assert spikes.g_a[0] == pytest.approx(joint.activation.g_a)
    # Adaptive (eq. 4.21): g_a falls while the spikes raise A_m, and stays above g_a,off.
    assert spikes.g_a.min() < 0.5 * spikes.g_a[0]
    assert spikes.g_a.min() >= act.g_a_off - 1e-12
    pulses = locust.simulate(joint, locust.protocol("single_spike", "pulse"), 0.1, opts)
    assert pulses.g_a is None  # square pulses prescribe A_m: no activation dynamics


def test_a_replays_first_frame_poses_the_beetle_where_it_stands():
    """Frame 0 is the initial pose (the thorax at its standing height), not every body at the
    origin; it matches the kinematics of the model's initial qpos."""
    import mujoco
    from sim.bodies.beetle_body import compile_model

    run = run_flat({"f_hz": 1.2}, 0.1, replay_fps=30)
    rep = run.replay
    m = compile_model(cell_of({"f_hz": 1.2}).body, None)
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    np.testing.assert_allclose(rep["pos"][0], d.xpos[1:], atol=1e-6)
    np.testing.assert_allclose(rep["quat"][0], d.xquat[1:], atol=1e-6)
    assert rep["pos"][0][0][2] > 0.2  # the thorax stands above the ground [cm]
