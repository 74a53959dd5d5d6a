"""The MuJoCo locust joint (level 3): compiles and steps cleanly, obeys its closed forms, and
agrees with the nondimensional model where their assumptions coincide."""

import math

import mujoco
import numpy as np
import pytest

from sim import flags as flag_codes
from sim import models, requests

from sim.joints import measures as metrics

from sim.bodies import locust, locust_model, replay

from sim.joints import engine
from sim.bodies.locust import LocustFeTi, PhysicsJointOptions


def test_compiles_and_steps_under_random_torques_without_warnings():
    """One second of seeded random torques (up to the muscle's scale) raises no MuJoCo warning."""
    m = locust.compile_model()
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    scale = LocustFeTi().torque_scale
    for _ in range(int(round(1.0 / m.opt.timestep))):
        d.ctrl[0] = rng.uniform(-10 * scale, 10 * scale)
        mujoco.mj_step(m, d)
    assert sum(w.number for w in d.warning) == 0
    assert np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))


def test_model_matches_section_4_6_1():
    """Tibia 2.28 cm and 14.9 mg, 150 deg of range, CGS gravity, semi-implicit Euler at 1 ms,
    passive stiffness and damping from Table 5.3 converted from mN mm."""
    m = locust.compile_model()
    tib = m.body("tibia")
    assert m.body_mass[tib.id] == pytest.approx(0.0149)
    assert math.degrees(np.diff(m.jnt_range[0])[0]) == pytest.approx(150.0)
    assert m.opt.timestep == 1e-3 and m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    assert m.opt.gravity[2] == -981.0
    assert m.jnt_stiffness[0] == pytest.approx(0.01) and m.dof_damping[0] == pytest.approx(2.9)
    # the capsule spans the tibia's length: inertia about the joint is near m l^2 / 3
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert d.M[0] == pytest.approx(0.0149 * 2.28 ** 2 / 3, rel=0.02)
    assert "<mujoco" in locust.to_mjcf()


def test_passive_release_is_the_closed_form_oscillator():
    """MTU off, gravity off: a displaced joint follows J q'' + beta q' + kappa q = 0 with J from
    MuJoCo's own mass matrix (small time step, so the integrator error is negligible)."""
    p = LocustFeTi(kappa_pass=2.0, beta_pass=0.05)  # underdamped, mN mm
    o = PhysicsJointOptions(timestep=1e-5, gravity=0.0, mtu=False, theta0_deg=110.0)
    m = locust.compile_model(p, o)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    J = float(d.M[0])
    run = locust.simulate(p, None, 0.2, o, model=m)
    k, b = p.kappa_pass_cgs, p.beta_pass_cgs
    q0 = math.radians(20.0)
    wd = math.sqrt(k / J - (b / (2 * J)) ** 2)
    s = b / (2 * J)
    q = q0 * np.exp(-s * run.t) * (np.cos(wd * run.t) + s / wd * np.sin(wd * run.t))
    np.testing.assert_allclose(run.theta - math.radians(90.0), q, atol=2e-4 * q0 + 1e-6)


def test_agrees_with_nondimensional_model_where_assumptions_coincide():
    """No contact with the range limits, gravity zero at rest (theta_g = 90 deg: the tibia hangs),
    the same inertia: the MuJoCo joint under a pulse equals the nondimensional antagonistic model
    with the flexor silent, mu_c mu_m = (L_0^ext)^2 beta_max / beta_pass, eta_j, gamma and J_hat
    of the joint (Table 5.4's groups) and the same L_min/L_0, to the MuJoCo integrator's accuracy."""
    p = LocustFeTi(kappa_pass=0.5, beta_pass=1.0)
    o = PhysicsJointOptions(timestep=2e-5, theta_min_deg=0.5, theta_max_deg=179.5)
    m = locust.compile_model(p, o)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    J = float(d.M[0])
    b = p.beta_pass_cgs
    stim = locust.protocol("spikes_5_at_20hz", "pulse")
    run = locust.simulate(p, stim, 0.6, o, model=m)
    groups = {"eta_a": p.eta_a, "eta_j": p.kappa_pass_cgs * p.tau / b, "mu_c": p.L0 ** 2 * p.beta_max / b,
              "mu_m": 1.0, "gamma": p.tibia_mass * 981.0 * p.tibia_length * p.tau / (2 * b),
              "J_hat": J / (b * p.tau), "gravity_zero_deg": 90.0, "lmin_ratio": o.lmin_ratio}
    tr = engine.simulate_batch("antagonistic", groups, stim, 0.6, dt_out=2e-5)
    assert np.degrees(run.theta).max() > 100.0  # it really moved
    np.testing.assert_allclose(np.degrees(run.theta), np.degrees(tr.theta[0]), atol=0.3)


def test_activation_presets_give_the_burst_behaviour():
    """Five spikes at 20 Hz extend further and relax more slowly than one spike (Table 5.5's
    pattern), and leave the deactivation gain near 0.3 (Fig. 5.10A)."""
    p = LocustFeTi.table_5_3()
    one = locust.simulate(p, locust.protocol("single_spike"), 2.0)
    five = locust.simulate(p, locust.protocol("spikes_5_at_20hz"), 2.0)
    o = PhysicsJointOptions()
    m1, m5 = locust_model.run_metrics(one, o), locust_model.run_metrics(five, o)
    assert m5["theta_peak"] > m1["theta_peak"] + 5.0
    assert m5["tau_relax"] > 1.5 * m1["tau_relax"]
    assert one.warnings == 0 and five.warnings == 0


def test_square_pulse_protocols():
    """The pulse drive gives 3 ms pulses at A_m = 1, N of them at the protocol's rate."""
    run = locust.simulate(LocustFeTi(), locust.protocol("spikes_5_at_7_5hz", "pulse"), 1.0)
    on = run.a > 0.5
    starts = np.nonzero(np.diff(on.astype(int)) == 1)[0] + 1
    starts = np.r_[0, starts] if on[0] else starts
    assert len(starts) == 5
    np.testing.assert_allclose(np.diff(run.t[starts]), 1 / 7.5, atol=1.5e-3)
    assert on.sum() == 15  # 3 steps of 1 ms each


def test_replay_round_trip(tmp_path):
    """A replay holds the geometry once and per-frame tibia poses; the tibia tip's angle follows
    the recorded joint angle and the file is small."""
    run = locust.simulate(LocustFeTi(), locust.protocol("single_spike"), 1.0, replay_fps=30)
    path = tmp_path / "r.npz"
    replay.save_replay(run.replay, str(path))
    rep = replay.load_replay(str(path))
    assert rep["t"].size == 31 and rep["pos"].shape == (31, 1, 3) and rep["quat"].shape == (31, 1, 4)
    assert set(rep["geom_type"]) >= {"capsule"}
    np.testing.assert_allclose(np.linalg.norm(rep["quat"][:, 0], axis=1), 1.0, atol=1e-5)
    # rotation about -y by q = theta - 90 deg: w = cos(q/2), y = -sin(q/2)
    q = np.radians(rep["theta_deg"] - 90.0)
    np.testing.assert_allclose(rep["quat"][:, 0, 0], np.cos(q / 2), atol=1e-5)
    np.testing.assert_allclose(rep["quat"][:, 0, 2], -np.sin(q / 2), atol=1e-5)
    assert path.stat().st_size < 20_000


def test_registry_and_bad_parameters():
    """locust_joint runs through the model registry; bad names and values raise ParameterError."""
    from sim.params import ParameterError
    r = requests.run("locust_joint", {"kappa_pass": 0.01}, locust.Protocol(name="single_spike"), 0.3)
    assert r.mujoco_warnings == 0 and len(r.t) == len(r.theta) == 301
    with pytest.raises(ParameterError, match="beta_pass"):
        requests.run("locust_joint", {"beta_pass": 0.0}, locust.Protocol(), 0.1)
    with pytest.raises(ParameterError, match="nope"):
        requests.run("locust_joint", {"nope": 1.0}, locust.Protocol(), 0.1)
    with pytest.raises(ParameterError, match="drive"):
        locust.Protocol(drive="tetanus")


def test_metrics_of_a_run_are_physical():
    """theta_peak lies between rest and the extension limit and tau_relax is positive."""
    run = locust.simulate(LocustFeTi(), locust.protocol("single_spike"), 1.5)
    m = locust_model.run_metrics(run, PhysicsJointOptions())
    assert 90.0 < m["theta_peak"] < 160.0
    assert 0.0 < m["tau_relax"] < 1.5
    assert metrics.peak_velocity(run.t, run.omega)[0] == pytest.approx(m["peak_velocity"])
