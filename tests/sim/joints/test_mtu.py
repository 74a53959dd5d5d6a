"""Muscle-tendon unit force laws (thesis eqs. 4.1-4.3, 4.8-4.10, A.4-A.6)."""

import math

import numpy as np
import pytest

from sim.joints import mtu
from sim.params import ParameterError


def test_sigma_clips_activation_to_unit_interval():
    """sigma(A) is the piecewise-linear clip of section 4.2: 0 below 0, A inside, 1 above 1."""
    for a, expected in [(-2.0, 0.0), (0.0, 0.0), (0.25, 0.25), (0.999, 0.999), (1.0, 1.0), (7.0, 1.0)]:
        assert mtu.sigma(a) == expected


def test_tension_length_runs_from_rest_to_minimum():
    """L_t/L_0 = 1 - sigma(A)(1 - L_min/L_0): rest length when inactive, L_min at full activation."""
    assert mtu.tension_length_hat(0.0, 0.3) == 1.0
    assert mtu.tension_length_hat(1.0, 0.3) == pytest.approx(0.3)
    assert mtu.tension_length_hat(2.0, 0.3) == pytest.approx(0.3)  # clipped
    assert mtu.tension_length_hat(0.5, 0.3) == pytest.approx(0.65)


@pytest.mark.parametrize("theta_rest_deg", [60.0, 90.0, 135.0])
def test_muscles_at_rest_length_produce_no_force(theta_rest_deg):
    """At theta_rest ('rest' convention) both MTUs are at L_0: no passive force, and no active force when inactive."""
    rest = math.radians(theta_rest_deg)
    off_ext, off_fl = mtu.length_offsets(rest, "rest")
    L_ext = mtu.extensor_length_hat(rest, off_ext)
    L_fl = mtu.flexor_length_hat(rest, off_fl)
    assert L_ext == pytest.approx(1.0, abs=1e-15)
    assert L_fl == pytest.approx(1.0, abs=1e-15)
    for L in (L_ext, L_fl):
        assert mtu.passive_force_hat(3.0, L, 0.0) == pytest.approx(0.0, abs=1e-14)
        assert mtu.active_force_hat(0.0, 66.0, 0.5, L, 0.0) == 0.0


def test_inactive_muscle_has_no_active_force_anywhere():
    """With A <= 0 the active element is absent (sigma = 0) at any length and rate."""
    rng = np.random.default_rng(0)
    for L, Ldot in rng.uniform(-2, 2, size=(20, 2)):
        assert mtu.active_force_hat(0.0, 100.0, 0.5, L, Ldot) == 0.0
        assert mtu.active_force_hat(-0.3, 100.0, 0.5, L, Ldot) == 0.0


def test_printed_convention_stretches_passive_spring_at_rest():
    """With the lengths printed in section 4.2 (L_ext = cos theta) the passive force at 90 deg is eta_p."""
    off_ext, _ = mtu.length_offsets(math.pi / 2, "printed")
    L = mtu.extensor_length_hat(math.pi / 2, off_ext)
    assert mtu.passive_force_hat(3.0, L, 0.0) == pytest.approx(3.0)


def test_full_activation_isometric_force_at_rest_length():
    """Eq. 4.1 at A = 1, L = L_0, no motion: f_a = kappa_max (L_min - L_0) (contractile, negative)."""
    p = mtu.MTUParams(kappa_max=1320.0, beta_max=20.0, L0=2.052, lmin_ratio=0.5)
    f = mtu.active_force(p, 1.0, p.L0, 0.0)
    assert f == pytest.approx(-1320.0 * 2.052 * 0.5)
    assert f < 0


def test_nondimensional_forces_equal_scaled_dimensional_forces():
    """f_a_hat = f_a / (L_0 beta_max / tau) and f_p_hat = f_p / (L_0 beta_p / tau) (A.4-A.6) for random MTUs."""
    rng = np.random.default_rng(42)
    for _ in range(25):
        p = mtu.MTUParams(kappa_max=rng.uniform(10, 5000), beta_max=rng.uniform(1, 50),
                          kappa_p=rng.uniform(0, 100), beta_p=rng.uniform(0.5, 20),
                          L0=rng.uniform(0.2, 5), lmin_ratio=rng.uniform(0, 1))
        tau = rng.uniform(0.01, 3.0)
        a = rng.uniform(-0.5, 1.5)
        L = p.L0 * rng.uniform(0.3, 1.7)
        Ldot = rng.uniform(-20, 20)
        L_hat, Ldot_hat = L / p.L0, Ldot * tau / p.L0
        eta_a, eta_p = p.kappa_max * tau / p.beta_max, p.kappa_p * tau / p.beta_p
        fa_hat = mtu.active_force_hat(a, eta_a, p.lmin_ratio, L_hat, Ldot_hat)
        fp_hat = mtu.passive_force_hat(eta_p, L_hat, Ldot_hat)
        fa = mtu.active_force(p, a, L, Ldot)
        fp = mtu.passive_force(p, L, Ldot)
        assert fa_hat == pytest.approx(fa / (p.L0 * p.beta_max / tau), rel=1e-10, abs=1e-10)
        assert fp_hat == pytest.approx(fp / (p.L0 * p.beta_p / tau), rel=1e-10, abs=1e-10)
        assert mtu.total_force(p, a, L, Ldot) == pytest.approx(fa + fp)


def test_mtu_params_reject_unphysical_values():
    """A zero active damping or a negative stiffness is refused with the field named."""
    with pytest.raises(ParameterError) as e:
        mtu.MTUParams(beta_max=0.0)
    assert e.value.field == "beta_max"
    with pytest.raises(ParameterError) as e:
        mtu.MTUParams(kappa_max=-1.0)
    assert e.value.field == "kappa_max"
    with pytest.raises(ValueError):
        mtu.length_offsets(1.0, "sideways")
