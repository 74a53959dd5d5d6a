"""Single-MTU joint (thesis eqs. 4.4-4.5 and 4.11-4.12)."""

import math

import numpy as np
import pytest

from sim import flags as flag_codes
from sim.joints import measures as metrics

from sim.joints import engine, groups, single_mtu
from sim.joints.mtu import MTUParams, length_offsets
from sim.joints.stimuli import NoStimulus, Pulses
from sim.joints.single_mtu import SingleMTUParams, SingleMTUPhysical


def test_physical_torque_is_scaled_nondimensional_torque():
    """Eq. 4.4 equals (L_0^2 beta_p / tau) times eq. 4.11 at random states, for random joints."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        mus = MTUParams(kappa_max=rng.uniform(100, 3000), beta_max=rng.uniform(2, 40),
                        kappa_p=rng.uniform(0, 50), beta_p=rng.uniform(0.5, 10),
                        L0=rng.uniform(0.5, 3), lmin_ratio=rng.uniform(0.2, 0.8))
        q = SingleMTUPhysical(muscle=mus, m=rng.uniform(0.001, 0.1), l=rng.uniform(0.5, 3))
        tau = rng.uniform(0.05, 2.0)
        p = SingleMTUParams(**groups.single_mtu_groups(q, tau), theta_rest_deg=rng.uniform(60, 120),
                            gravity_zero_deg=rng.uniform(-30, 30))
        th, om_hat, a = rng.uniform(0.2, 2.9), rng.uniform(-5, 5), rng.uniform(-0.2, 1.2)
        off_ext, _ = length_offsets(math.radians(p.theta_rest_deg), "rest")
        g0 = math.radians(p.gravity_zero_deg)
        T_hat = single_mtu.torque_hat(th, om_hat, a, p.eta_a, p.eta_p, p.mu_j, p.gamma, p.lmin_ratio,
                                      off_ext, math.cos(g0), math.sin(g0))
        T = single_mtu.torque_physical(q, p, th, om_hat / tau, a)
        assert T == pytest.approx(T_hat * mus.L0 ** 2 * mus.beta_p / tau, rel=1e-9, abs=1e-9)


def test_rest_is_an_equilibrium_without_gravity():
    """With gamma = 0 and no activation the joint released at theta_rest stays there."""
    tr = engine.simulate_batch("single_mtu", {"gamma": 0.0, "theta0_deg": [80.0, 90.0],
                                              "theta_rest_deg": [80.0, 90.0]}, NoStimulus(), 0.5)
    np.testing.assert_allclose(tr.theta_deg, [[80.0], [90.0]] * np.ones_like(tr.theta), atol=1e-12)


def test_extensor_pulse_extends_then_joint_relaxes_to_rest():
    """A 3 ms extensor pulse extends the joint (sec. 5.3.1); with gamma = 0 the passive MTU returns it to rest."""
    p = SingleMTUParams.table_5_1(gamma=0.0).as_dict()
    tr = engine.simulate_batch("single_mtu", p, Pulses(width=0.003, amplitude=1.0), 3.0)
    assert tr.flags[0] == flag_codes.OK
    assert metrics.theta_peak(tr.t, tr.theta)[0] > 92.0
    assert np.all(tr.theta_deg[0] >= 90.0 - 1e-9)
    assert tr.theta_deg[0, -1] == pytest.approx(90.0, abs=0.05)


def test_refit_eta_p_relaxes_more_slowly():
    """Table 5.2: lowering eta_p from 3 to 0.05 slows the passive relaxation after the pulse."""
    cells = {"eta_p": [3.0, 0.05], "gamma": 0.0}
    p = {k: v for k, v in SingleMTUParams.table_5_1().as_dict().items() if k not in cells}
    tr = engine.simulate_batch("single_mtu", {**p, **cells}, Pulses(width=0.003), 2.0)
    tau, flags = metrics.tau_relax(tr.t, tr.theta, math.pi / 2, start="peak")
    assert flags[0] == flag_codes.OK and tau[0] < 1.0
    # eta_p = 0.05 has not relaxed to 1/e within the run (time constant ~ 1/eta_p = 20 tau)
    assert flags[1] == flag_codes.UNDEFINED or tau[1] > 2 * tau[0]
    dev = np.abs(tr.theta - math.pi / 2)
    remaining = dev[:, -1] / dev.max(axis=1)
    assert remaining[1] > remaining[0]


def test_physical_defaults_give_locust_inertia():
    """J defaults to the uniform-rod value m l^2 / 3 of the locust tibia (section 4.3)."""
    q = SingleMTUPhysical()
    assert q.J == pytest.approx(0.0149 * 2.28 ** 2 / 3)
