"""Dimensionless groups (Table 4.1): the nondimensional models are the dimensional ones rescaled."""

import math

import numpy as np
import pytest

from sim import flags as flag_codes
from sim.joints import engine, groups, reference
from sim.joints.antagonistic import AntagonisticParams, AntagonisticPhysical
from sim.joints.mtu import MTUParams
from sim.params import ParameterError
from sim.joints.single_mtu import SingleMTUParams, SingleMTUPhysical
from sim.joints.stimuli import Pulses, Sine

DT, N_SUB = 0.01, 20  # output interval [tau] and RK4 substeps, the same in both integrators


def _logu(rng, lo, hi):
    return float(np.exp(rng.uniform(math.log(lo), math.log(hi))))


def random_antagonistic(rng):
    """A random physical antagonistic joint (CGS) with equal kappa_max/beta_max in both muscles."""
    tau = rng.uniform(0.2, 1.0)
    b_fl, b_ext, eta = _logu(rng, 3, 20), _logu(rng, 3, 20), _logu(rng, 5, 100)
    lmin = rng.uniform(0.3, 0.7)
    q = AntagonisticPhysical(
        flexor=MTUParams(kappa_max=eta * b_fl / tau, beta_max=b_fl, L0=rng.uniform(1, 2.5), lmin_ratio=lmin),
        extensor=MTUParams(kappa_max=eta * b_ext / tau, beta_max=b_ext, L0=rng.uniform(1, 2.5), lmin_ratio=lmin),
        kappa_j=_logu(rng, 10, 200), beta_j=_logu(rng, 20, 100), m=_logu(rng, 0.01, 0.1),
        l=rng.uniform(1, 3), J=_logu(rng, 1, 20))
    return q, tau


def random_single(rng):
    """A random physical single-MTU joint (CGS)."""
    tau = rng.uniform(0.2, 1.0)
    b_max = _logu(rng, 5, 40)
    b_p = b_max / _logu(rng, 1, 8)
    mus = MTUParams(kappa_max=_logu(rng, 10, 40) * b_max / tau, beta_max=b_max,
                    kappa_p=_logu(rng, 0.5, 10) * b_p / tau, beta_p=b_p, L0=rng.uniform(1, 3),
                    lmin_ratio=rng.uniform(0.3, 0.8))
    q = SingleMTUPhysical(muscle=mus, m=_logu(rng, 0.01, 0.1), l=rng.uniform(1, 3), J=_logu(rng, 1, 10))
    return q, tau


def nondim_run(model, p, stim, duration):
    tr = engine.simulate_batch(model, p.as_dict(), stim, duration, dt_out=DT, h_max=DT / N_SUB)
    assert tr.flags[0] == flag_codes.OK
    np.testing.assert_allclose(tr.steps, DT / N_SUB)  # same step as the dimensional reference
    return tr


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_antagonistic_nondimensional_equals_dimensional(seed):
    """theta(t_hat) of eq. 4.15 equals theta(tau t_hat) of eq. 4.7 under the sine (f = f_hat/tau), random joints."""
    q, tau = random_antagonistic(np.random.default_rng(seed))
    p = AntagonisticParams(**groups.antagonistic_groups(q, tau), theta0_deg=100.0, theta_rest_deg=85.0,
                           gravity_zero_deg=10.0)
    f_hat, amp, dur = 1.3, 0.8, 2.0
    tr = nondim_run("antagonistic", p, Sine(f_hat=f_hat, amplitude=amp), dur)
    t_s, th, om = reference.simulate_dimensional(q, p, Sine(f_hat=f_hat / tau, amplitude=amp), dur * tau,
                                                 DT * tau, N_SUB)
    np.testing.assert_allclose(t_s, tau * tr.t, rtol=1e-12)
    assert np.ptp(np.degrees(th)) > 5.0  # the drive really moves the joint
    np.testing.assert_allclose(tr.theta[0], th, atol=1e-9)
    np.testing.assert_allclose(tr.omega[0], om * tau, atol=1e-7)


@pytest.mark.parametrize("seed", [21, 22, 23])
def test_single_mtu_nondimensional_equals_dimensional(seed):
    """theta(t_hat) of eq. 4.12 equals theta(tau t_hat) of eq. 4.5 under pulses (times x tau), random joints."""
    q, tau = random_single(np.random.default_rng(seed))
    p = SingleMTUParams(**groups.single_mtu_groups(q, tau), theta0_deg=95.0, theta_rest_deg=92.0)
    # pulse edges fall between the integrators' (half-)steps, so both see the same drive
    w, rate, onset, dur = 0.0333, 7.7, 0.01234, 1.5
    tr = nondim_run("single_mtu", p, Pulses(amplitude=0.5, width=w, count=3, rate=rate, onset=onset), dur)
    stim_s = Pulses(amplitude=0.5, width=w * tau, count=3, rate=rate / tau, onset=onset * tau)
    _, th, om = reference.simulate_dimensional(q, p, stim_s, dur * tau, DT * tau, N_SUB)
    assert np.ptp(np.degrees(th)) > 2.0
    np.testing.assert_allclose(tr.theta[0], th, atol=1e-9)
    np.testing.assert_allclose(tr.omega[0], om * tau, atol=1e-7)


def test_different_physical_joints_with_equal_groups_move_alike():
    """Antagonistic joints with different L_0, beta_max, tau but equal groups trace the same theta(t / tau)."""
    p = AntagonisticParams(eta_a=50.0, eta_j=2.0, mu_c=0.8, mu_m=1.7, gamma=0.5, J_hat=0.2, theta0_deg=110.0)
    q1 = groups.antagonistic_physical(p, L0_fl=2.0, beta_max_fl=20.0, L0_ext=2.5, tau=1.0)
    q2 = groups.antagonistic_physical(p, L0_fl=0.3, beta_max_fl=3.0, L0_ext=0.1, tau=0.05, l=0.4, g=500.0)
    runs = [reference.simulate_dimensional(q, p, Sine(f_hat=1.5 / tau), 2.0 * tau, DT * tau, N_SUB)
            for q, tau in ((q1, 1.0), (q2, 0.05))]
    assert np.ptp(runs[0][1]) > 0.1
    np.testing.assert_allclose(runs[0][1], runs[1][1], atol=1e-9)


def test_different_single_mtu_joints_with_equal_groups_move_alike():
    """Single-MTU joints with different L_0, beta_max, tau but equal groups trace the same theta(t / tau)."""
    p = SingleMTUParams(eta_a=30.0, eta_p=2.0, mu_j=3.0, gamma=0.3, J_hat=0.05)
    q1 = groups.single_mtu_physical(p, L0=2.052, beta_max=20.0, tau=1.0)
    q2 = groups.single_mtu_physical(p, L0=0.5, beta_max=300.0, tau=0.01, l=0.2)
    runs = [reference.simulate_dimensional(q, p, Pulses(width=0.0333 * tau, rate=5.0 / tau, count=2), 1.0 * tau,
                                           DT * tau, N_SUB) for q, tau in ((q1, 1.0), (q2, 0.01))]
    assert np.ptp(runs[0][1]) > 0.01
    np.testing.assert_allclose(runs[0][1], runs[1][1], atol=1e-9)


def test_groups_physical_groups_round_trip():
    """groups -> physical joint -> groups is the identity for random groups and scales."""
    rng = np.random.default_rng(5)
    for _ in range(10):
        pa = AntagonisticParams(eta_a=_logu(rng, 0.1, 1e4), eta_j=_logu(rng, 0.01, 100), mu_c=_logu(rng, 0.1, 50),
                                mu_m=_logu(rng, 0.1, 10), gamma=_logu(rng, 0.01, 100), J_hat=_logu(rng, 0.01, 100),
                                lmin_ratio=rng.uniform(0.1, 0.9))
        tau = _logu(rng, 0.01, 10)
        qa = groups.antagonistic_physical(pa, L0_fl=rng.uniform(0.1, 3), beta_max_fl=_logu(rng, 1, 100),
                                          L0_ext=rng.uniform(0.1, 3), tau=tau, l=rng.uniform(0.5, 3))
        ga = groups.antagonistic_groups(qa, tau)
        for k, v in ga.items():
            assert v == pytest.approx(getattr(pa, k), rel=1e-12), k
        ps = SingleMTUParams(eta_a=_logu(rng, 1, 1e3), eta_p=_logu(rng, 0.01, 10), mu_j=_logu(rng, 0.1, 30),
                             gamma=_logu(rng, 0.01, 10), J_hat=_logu(rng, 1e-5, 1), lmin_ratio=rng.uniform(0.1, 0.9))
        qs = groups.single_mtu_physical(ps, L0=rng.uniform(0.1, 3), beta_max=_logu(rng, 1, 100), tau=tau)
        gs = groups.single_mtu_groups(qs, tau)
        for k, v in gs.items():
            assert v == pytest.approx(getattr(ps, k), rel=1e-12), k


def test_effective_capacity_round_trip():
    """A joint built from eta_a^eff carries eta_a = 2 eta_a^eff / (1 + mu_m) in both muscles (sec. 6.2.3)."""
    p = AntagonisticParams(eta_a_eff=1000.0, mu_m=3.0)
    g = groups.antagonistic_groups(groups.antagonistic_physical(p))
    assert g["eta_a"] == pytest.approx(500.0)
    assert g["mu_m"] == pytest.approx(3.0)


def test_table_4_1_mu_c_sums_both_muscles():
    """Table 4.1 as printed: mu_c sums both muscles, (1 + mu_m) x eq. 4.15's; single-MTU gamma, J_hat use beta_max."""
    q, tau = random_antagonistic(np.random.default_rng(1))
    exact, printed = groups.antagonistic_groups(q, tau), groups.antagonistic_groups(q, tau, "table_4_1")
    fl, ext = q.flexor, q.extensor
    assert printed["mu_c"] == pytest.approx((fl.beta_max * fl.L0 ** 2 + ext.beta_max * ext.L0 ** 2) / q.beta_j)
    assert printed["mu_c"] == pytest.approx(exact["mu_c"] * (1 + exact["mu_m"]))
    qs, tau = random_single(np.random.default_rng(2))
    e, t41 = groups.single_mtu_groups(qs, tau), groups.single_mtu_groups(qs, tau, "table_4_1")
    assert t41["gamma"] == pytest.approx(e["gamma"] / e["mu_j"])
    assert t41["J_hat"] == pytest.approx(e["J_hat"] / e["mu_j"])


def test_table_5_4_groups_from_table_5_3_joint():
    """Table 5.4: kappa_pass = 0.001, beta_pass = 0.29 mN mm give eta_pass 0.003, mu_j 29, gamma 6, J_hat 0.01."""
    g = groups.physics_joint_groups(0.001, 0.29)
    assert round(g["eta_pass"], 3) == 0.003
    assert round(g["mu_j"]) == 29
    assert round(g["gamma"]) == 6
    assert round(g["J_hat"], 2) == 0.01


def test_group_converters_reject_impossible_joints():
    """Unequal eta_a between the muscles, missing passive damping or an unknown convention raise."""
    q = AntagonisticPhysical(flexor=MTUParams(kappa_max=100.0, beta_max=10.0),
                             extensor=MTUParams(kappa_max=300.0, beta_max=10.0))
    with pytest.raises(ParameterError) as e:
        groups.antagonistic_groups(q)
    assert e.value.field == "kappa_max"
    with pytest.raises(ParameterError) as e:
        groups.single_mtu_groups(SingleMTUPhysical(muscle=MTUParams(beta_p=0.0)))
    assert e.value.field == "beta_p"
    with pytest.raises(ParameterError) as e:
        groups.antagonistic_groups(AntagonisticPhysical(), convention="metric")
    assert e.value.field == "convention"


@pytest.mark.parametrize("model, name", [("single_mtu", "L0"), ("single_mtu", "l"),
                                         ("antagonistic", "L0_fl"), ("antagonistic", "l")])
def test_an_overflowing_physical_joint_is_refused_by_name(model, name):
    """A length so large that L0^2 or m l^2 overflows is bad input, named by its declared
    bound (sim.params.MAGNITUDE_MAX), not a crash."""
    with pytest.raises(ParameterError, match=f"^{name}: must be <= 1e\\+12 cm"):
        groups.groups_from_flat(model, {name: 1e200})
    with pytest.raises(ParameterError, match="^(L0: must be <= 1e\\+12 cm|physical: )"):
        groups.physical_from_groups(model, {}, {"L0": 1e200})




def test_a_distal_link_whose_inertia_overflows_names_its_length():
    from sim.joints.joint import DistalLink
    with pytest.raises(ParameterError, match="^l: must be <= 1e\\+12 cm"):
        DistalLink(l=1e200)
