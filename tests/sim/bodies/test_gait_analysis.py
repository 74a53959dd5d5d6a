"""Gait analysis: debounced stance, one stance bar per leg per stride, tripod phases."""

import json
import subprocess
import sys

import numpy as np
import pytest

from sim.bodies import beetle, beetle_engine
from sim.bodies.beetle_body import LEGS, compile_model, BeetleParams
from sim.bodies import gait_analysis as gait
from sim.bodies.gait_analysis import EXPECTED_PHASE_DEG, debounce, stance_bars


def test_debounce_closes_short_swings_and_drops_short_stances():
    x = np.array([1, 1, 1, 0, 1, 1, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 1, 1, 1], dtype=bool)[:, None]
    out = debounce(x, 0.01, 0.03)[:, 0]
    assert stance_bars(out[:, None]) == [2]
    assert out[3] and not out[12]  # the 10 ms lift closed, the 10 ms brush dropped
    assert np.array_equal(out[7:12], x[7:12, 0])  # a 50 ms swing stays


def test_a_perfect_tripod_has_index_one_and_phases_zero_and_half():
    t = np.arange(0, 6, 0.01)
    f = 1.0
    stance = np.stack([np.sin(2 * np.pi * f * t + np.radians(EXPECTED_PHASE_DEG[leg])) > 0 for leg in LEGS], axis=1)
    heading = np.tile([1.0, 0.0, 0.0], (len(t), 1))
    path = np.column_stack([0.5 * t, 0 * t, 0 * t])
    phase = gait.leg_phases(t, stance, f)
    assert gait.tripod_index(phase) == pytest.approx(1.0, abs=1e-6)
    duty = gait.duty_factors(t, stance)
    for leg in LEGS:
        assert min(abs(phase[leg] - EXPECTED_PHASE_DEG[leg]), 360 - abs(phase[leg] - EXPECTED_PHASE_DEG[leg])) < 1e-6
        assert duty[leg] == pytest.approx(0.5, abs=0.02)
    assert gait.stride_length(t, f, path) == pytest.approx(0.5, rel=0.02) and gait.heading_drift(t, heading) == 0.0


@pytest.mark.parametrize("f_hz", [0.8, 1.2, 2.0])
def test_walking_shows_one_stance_bar_per_leg_per_stride(f_hz):
    """As in Fig. 7.5C: over the steady 4 s, each leg's stance bars number its strides (the
    window's edges may cut one), and the two tripods are half a cycle apart. Rest lengths and
    the gains (4, 6, 6/rad) the debounce window was set with (docs/model.md §10; the tuning
    procedure's rest-length gains since issue 27, 25/rad, are not those); the printed
    default walks a tripod too (tests/sim/bodies/test_readings.py) with, at 1.2 Hz, one hind
    leg's extra brush."""
    r = beetle.run_flat({"f_hz": f_hz, "length_convention": "rest", "kp_thc": 4.0, "kp_cfe": 6.0, "kp_feti": 6.0,
                         "posture": "ours"}, 6.0)  # the placement the window was set with
    steady = r.t >= 2.0
    strides = f_hz * (r.t[steady][-1] - r.t[steady][0])
    assert all(abs(n - strides) <= 1.2 for n in stance_bars(r.stance[steady])), stance_bars(r.stance[steady])
    m = r.metrics
    assert m["tripod_index"] > 0.9 and m["phase_deg"]["L1"] == pytest.approx(0.0, abs=1e-9)
    assert all(0.3 < d < 0.8 for d in m["duty_factor"].values())
    assert m["stride_length_cm"] > 0


def test_eta_j_scale_scales_stiffness_at_fixed_damping():
    one, five = compile_model(BeetleParams()), compile_model(BeetleParams(eta_j_scale=5.0))
    hinge = one.jnt_stiffness > 0
    np.testing.assert_allclose(five.jnt_stiffness[hinge], 5 * one.jnt_stiffness[hinge])
    np.testing.assert_array_equal(five.dof_damping, one.dof_damping)


def test_lmin_ratio_is_a_beetle_parameter():
    a = beetle.run_flat({}, 0.3)
    b = beetle.run_flat({"lmin_ratio": 0.5}, 0.3)
    assert not np.array_equal(a.q_deg, b.q_deg)


def test_cli_contract_of_a_beetle_run():
    """The CLI contract of issue 12: metrics with the gait analysis, params with every default."""
    args = ["simulate", "beetle", "--set", "f_hz=1.2", "--set", "S_mass=1", "--set", "terrain=flat",
            "--set", "terrain_seed=0", "--set", "eta_j_scale=1", "--set", "eta_a=100", "--set", "alpha=1",
            "--set", "mode=free", "--set", "posture=ours", "--duration", "2.5", "--format", "json"]
    # our placement: every leg steps, so every leg has a phase (the solved posture's front feet stay up)
    p = subprocess.run([sys.executable, "-m", "sim", *args], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    m = out["metrics"]
    for key in ("cfe_rmse_deg", "p2p_ratio", "forward_distance_cm", "mean_speed_cm_s", "total_mass_g",
                "tripod_index"):
        assert isinstance(m[key], float), key
    assert set(m["duty_factor"]) == set(m["phase_deg"]) == set(LEGS) and abs(m["phase_deg"]["L1"]) < 1e-9
    assert set(out["stance"]) == set(LEGS)
    assert set(beetle.parameter_infos()) <= set(out["params"]) and out["params"]["lmin_ratio"] == beetle_engine.LMIN_RATIO


def test_straightness_is_one_on_a_straight_path_and_near_zero_on_a_circle():
    t = np.linspace(0.0, 4.0, 401)
    line = np.c_[2.0 * t, 0.5 * t, 0.3 + 0.01 * np.sin(80 * t)]  # a little bounce in z does not count
    assert gait.straightness(t, line) == pytest.approx(1.0, abs=1e-9)
    circle = np.c_[np.cos(2 * np.pi * t / 4.0), np.sin(2 * np.pi * t / 4.0), 0.3 + 0 * t]
    assert gait.straightness(t, circle) < 1e-6
    assert np.isnan(gait.straightness(t, np.zeros((len(t), 3))))


def test_joint_rmse_is_each_joints_steady_offset():
    t = np.linspace(0.0, 4.0, 401)
    target = np.zeros((len(t), 6, 3))
    q = target + np.array([1.0, 2.0, 3.0])  # ThC off by 1 deg, CFe 2, FeTi 3 on every leg
    q[t < 2.0] += 50.0  # the first 2 s are not the steady state
    out = gait.joint_rmse(t, q, target)
    assert out["R3"] == pytest.approx({"ThC": 1.0, "CFe": 2.0, "FeTi": 3.0})
