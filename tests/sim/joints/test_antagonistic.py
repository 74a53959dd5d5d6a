"""Antagonistic-MTU joint (thesis eqs. 4.6-4.7, 4.13-4.15; chapter 6)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from sim import flags as flag_codes
from sim.joints import measures as metrics

from sim.joints import antagonistic, engine, groups
from sim.joints.antagonistic import AntagonisticParams, AntagonisticPhysical
from sim.joints.mtu import MTUParams, length_offsets
from sim.joints.stimuli import NoStimulus, Sine

REST = math.pi / 2
DTH0 = math.radians(50.0)  # released from 140 deg


def linear_oscillator(t, x0, J, k):
    """Closed-form x(t) of J x'' + x' + k x = 0 with x(0) = x0, x'(0) = 0 (any damping)."""
    s = np.sqrt(complex(1.0 - 4.0 * J * k))
    r1, r2 = (-1.0 + s) / (2.0 * J), (-1.0 - s) / (2.0 * J)
    A, B = -x0 * r2 / (r1 - r2), x0 * r1 / (r1 - r2)
    return (A * np.exp(r1 * t) + B * np.exp(r2 * t)).real


def first_relax_time(x0, J, k):
    """First t with |x(t)| = |x0|/e, by brentq on the closed-form solution."""
    level = abs(x0) / math.e
    tt = np.linspace(0.0, 50.0, 500001)
    i = int(np.argmax(np.abs(linear_oscillator(tt, x0, J, k)) <= level))
    assert i > 0
    return brentq(lambda s: abs(linear_oscillator(s, x0, J, k)) - level, tt[i - 1], tt[i], xtol=1e-13)


def passive(eta_j, J_hat, duration, **kw):
    params = {"eta_j": eta_j, "J_hat": J_hat, "gamma": 0.0, "theta0_deg": 140.0, **kw}
    return engine.simulate_batch("antagonistic", params, NoStimulus(), duration)


def test_physical_torque_is_scaled_nondimensional_torque():
    """Eq. 4.6 equals (beta_j / tau) times eq. 4.14 (flexor-normalised mu_c) at random states."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        tau, eta_a, lmin = rng.uniform(0.1, 2), rng.uniform(1, 200), rng.uniform(0.2, 0.8)
        b_fl, b_ext = rng.uniform(2, 40), rng.uniform(2, 40)
        q = AntagonisticPhysical(
            flexor=MTUParams(kappa_max=eta_a * b_fl / tau, beta_max=b_fl, L0=rng.uniform(0.5, 3), lmin_ratio=lmin),
            extensor=MTUParams(kappa_max=eta_a * b_ext / tau, beta_max=b_ext, L0=rng.uniform(0.5, 3), lmin_ratio=lmin),
            kappa_j=rng.uniform(0, 200), beta_j=rng.uniform(5, 200), m=rng.uniform(0, 0.1), l=rng.uniform(0.5, 3))
        p = AntagonisticParams(**groups.antagonistic_groups(q, tau), theta_rest_deg=rng.uniform(60, 120),
                               gravity_zero_deg=rng.uniform(-20, 20))
        th, om_hat = rng.uniform(0.2, 2.9), rng.uniform(-5, 5)
        a_fl, a_ext = rng.uniform(-0.2, 1.2, size=2)
        rest = math.radians(p.theta_rest_deg)
        off_ext, off_fl = length_offsets(rest, "rest")
        g0 = math.radians(p.gravity_zero_deg)
        T_hat = antagonistic.torque_hat(th, om_hat, a_fl, a_ext, p.eta_a, p.eta_j, p.mu_c, p.mu_m, p.gamma,
                                        p.lmin_ratio, rest, off_ext, off_fl, math.cos(g0), math.sin(g0))
        T = antagonistic.torque_physical(q, p, th, om_hat / tau, a_fl, a_ext)
        assert T == pytest.approx(T_hat * q.beta_j / tau, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("eta_j", [0.5, 20.0], ids=["overdamped", "underdamped"])
def test_passive_joint_is_linear_oscillator(eta_j):
    """gamma = 0, no activation: J theta'' + theta' + eta_j (theta - theta_rest) = 0 in closed form."""
    J = 0.1
    assert (1 - 4 * J * eta_j > 0) == (eta_j == 0.5)
    tr = passive(eta_j, J, 5.0)
    exact = REST + linear_oscillator(tr.t, DTH0, J, eta_j)
    np.testing.assert_allclose(tr.theta[0], exact, atol=1e-6)


def test_tau_relax_matches_closed_form_first_crossing():
    """tau_relax equals the analytic first 1/e crossing of the linear oscillator (over- and underdamped batch)."""
    eta_j = np.array([0.5, 20.0, 2.0, 1.0, 5.0])
    J_hat = np.array([0.1, 0.1, 0.01, 1.0, 0.5])
    tr = passive(eta_j, J_hat, 6.0)
    tau, flags = metrics.tau_relax(tr.t, tr.theta, REST, start="initial", mode="first")
    assert np.all(flags == flag_codes.OK)
    expected = [first_relax_time(DTH0, J, k) for k, J in zip(eta_j, J_hat)]
    np.testing.assert_allclose(tau, expected, rtol=1e-3)


def test_symmetric_actuation_oscillates_symmetrically_about_rest():
    """Fig. 6.4A: mu_m = 1, gamma = 0, anti-phase sine: theta_ext - 90 = 90 - theta_fl."""
    p = {"gamma": 0.0, "J_hat": 0.1, "mu_c": 1.0, "mu_m": 1.0, "eta_a": [100.0, 1000.0], "eta_j": [1.0, 10.0]}
    tr = engine.simulate_batch("antagonistic", p, Sine(f_hat=1.0), 6.0)
    p2p, ext, fl, flags = metrics.theta_p2p(tr.t, tr.theta, 1.0)
    assert np.all(flags == flag_codes.OK)
    assert np.all(p2p > 10.0)
    np.testing.assert_allclose(ext - 90.0, 90.0 - fl, atol=1e-3)


def test_swapping_muscle_drives_mirrors_the_trajectory():
    """mu_m = 1, gamma = 0: swapping the drives (sine phase + pi) maps theta(t) to 180 deg - theta(t) exactly."""
    p = {"gamma": 0.0, "J_hat": 0.1, "mu_c": 1.0, "mu_m": 1.0, "eta_a": 100.0, "eta_j": 1.0}
    a = engine.simulate_batch("antagonistic", p, Sine(f_hat=1.0), 3.0)
    b = engine.simulate_batch("antagonistic", p, Sine(f_hat=1.0, phase=math.pi), 3.0)
    np.testing.assert_allclose(b.theta, math.pi - a.theta, atol=1e-9)


def test_swapping_flexor_and_extensor_mirrors_response():
    """Exchanging the physical muscles (mu_m -> 1/mu_m, mu_c -> mu_c mu_m) mirrors the joint about 90 deg (Fig 6.6E)."""
    # mu_m -> 1/mu_m at fixed total capacity sum(beta_max L_0^2): in the flexor-normalised groups
    # mu_c -> mu_c mu_m. With the drives swapped too, the whole trajectory mirrors and the extremes swap.
    fl = MTUParams(kappa_max=600.0, beta_max=6.0, L0=1.5)
    ext = MTUParams(kappa_max=2000.0, beta_max=20.0, L0=2.0)
    q = AntagonisticPhysical(flexor=fl, extensor=ext, kappa_j=30.0, beta_j=40.0, m=0.0, J=4.0)
    q_swapped = AntagonisticPhysical(flexor=ext, extensor=fl, kappa_j=30.0, beta_j=40.0, m=0.0, J=4.0)
    g, g_sw = groups.antagonistic_groups(q), groups.antagonistic_groups(q_swapped)
    assert g_sw["mu_m"] == pytest.approx(1.0 / g["mu_m"])
    assert g_sw["mu_c"] == pytest.approx(g["mu_c"] * g["mu_m"])
    a = engine.simulate_batch("antagonistic", g, Sine(f_hat=1.0), 6.0, h_max=1e-3)
    b = engine.simulate_batch("antagonistic", g_sw, Sine(f_hat=1.0, phase=math.pi), 6.0, h_max=1e-3)
    np.testing.assert_allclose(b.theta, math.pi - a.theta, atol=1e-9)
    _, ext_a, fl_a, _ = metrics.theta_p2p(a.t, a.theta, 1.0)
    _, ext_b, fl_b, _ = metrics.theta_p2p(b.t, b.theta, 1.0)
    assert abs((ext_a[0] - 90.0) - (90.0 - fl_a[0])) > 0.5  # asymmetric, so the mirror is not trivial
    np.testing.assert_allclose([ext_b[0] - 90.0, 90.0 - fl_b[0]], [90.0 - fl_a[0], ext_a[0] - 90.0], atol=1e-6)


def test_fixed_total_capacity_sets_eta_a():
    """Section 6.2.3: eta_a^eff = eta_a (1 + mu_m) / 2, so eta_a_eff = E runs as eta_a = 2E/(1 + mu_m)."""
    mu_m = np.array([0.25, 1.0, 4.0])
    stim = Sine(f_hat=1.0)
    a = engine.simulate_batch("antagonistic", {"eta_a_eff": 1000.0, "mu_m": mu_m}, stim, 2.0)
    b = engine.simulate_batch("antagonistic", {"eta_a": 2000.0 / (1.0 + mu_m), "mu_m": mu_m}, stim, 2.0)
    np.testing.assert_allclose(a.params["eta_a"], 2000.0 / (1.0 + mu_m))
    np.testing.assert_allclose(a.theta, b.theta, atol=1e-12)


def test_mtu_action_is_bounded_by_tension_lengths():
    """Fully active MTUs pull to L = L_min: with L_min/L_0 = 0.5 a stiff driven joint swings between 60 and 120 deg."""
    p = {"gamma": 0.0, "mu_c": 50.0, "eta_a": 1e4, "eta_j": 0.01, "lmin_ratio": 0.5}
    tr = engine.simulate_batch("antagonistic", p, Sine(f_hat=1.0), 3.0, dt_out=5e-3)
    _, ext, fl, flags = metrics.theta_p2p(tr.t, tr.theta, 1.0)
    assert flags[0] == flag_codes.OK
    assert ext[0] == pytest.approx(120.0, abs=0.1)
    assert fl[0] == pytest.approx(60.0, abs=0.1)


def test_range_of_motion_stop_holds_in_both_forms():
    """A strong extensor drive against a 100 deg stop: both the engine and the dimensional
    reference stay at or below the stop and agree."""
    import numpy as np
    from sim.joints import engine
    from sim.joints.antagonistic import AntagonisticParams
    from sim.joints.groups import antagonistic_physical
    from sim.joints.reference import simulate_dimensional
    from sim.joints.stimuli import Pulses

    p = AntagonisticParams(eta_a=200.0, eta_j=1.0, gamma=0.0, theta_max_deg=100.0)
    stim = Pulses(width=0.5, count=1)
    tr = engine.simulate_batch("antagonistic", p.as_dict(), stim, 1.0, dt_out=1e-2)
    assert np.degrees(tr.theta.max()) <= 100.0 + 1e-9
    assert np.degrees(tr.theta[0, 30]) == pytest.approx(100.0)  # pinned at the stop while driven
    q = antagonistic_physical(p)
    _, th, _ = simulate_dimensional(q, p, stim, 1.0, 1e-2, substeps=int(round(1e-2 / tr.steps[0])))
    assert np.degrees(th.max()) <= 100.0 + 1e-9
    np.testing.assert_allclose(th, tr.theta[0], atol=1e-6)
