"""The locust FeTi preset: Table 5.3 in CGS and Table 5.4 recovered from it."""

import pytest

from sim.bodies.locust import LocustFeTi


def test_table_5_4_from_table_5_3():
    """The preset's groups are Table 5.4's values to the thesis's one significant figure."""
    g = LocustFeTi.table_5_3().groups()
    assert g["eta_pass"] == pytest.approx(0.003, abs=0.0005)
    assert round(g["mu_j"]) == 29
    assert round(g["gamma"]) == 6
    assert g["J_hat"] == pytest.approx(0.01, abs=0.0015)


def test_cgs_conversion_and_torque_scale():
    """1 mN mm = 10 dyn cm; eq. 4.17's torque scale is L_0^2 beta_max / tau = 84.2 dyn cm."""
    p = LocustFeTi.table_5_3()
    assert p.beta_pass_cgs == pytest.approx(2.9)
    assert p.torque_scale == pytest.approx(2.052 ** 2 * 20.0)
    assert p.activation.adaptive and p.activation.C_a == 210.0 and p.activation.tau_s == 7.1
