"""A run as data: parsing refuses what the models refuse, before anything runs."""

import numpy as np
import pytest

from sim.joints import engine, groups
from sim.params import ParameterError
from sim.requests import RunRequest


def test_parse_then_run_is_the_models_run():
    req = RunRequest.parse({"model": "antagonistic", "params": {"eta_a": 10}, "stimulus": {"kind": "sine", "f_hat": 1},
                            "duration": 3})
    out = req.run()
    tr = engine.simulate_batch("antagonistic", {"eta_a": 10}, req.build_stimulus(), 3.0)
    assert np.array_equal(out["theta"], tr.theta[0])


def test_key_is_canonical():
    a = RunRequest.parse({"model": "single_mtu", "params": {"eta_a": 1, "eta_p": 2}, "duration": 1})
    b = RunRequest.parse({"duration": 1, "params": {"eta_p": 2, "eta_a": 1}, "model": "single_mtu"})
    assert a.key() == b.key()


@pytest.mark.parametrize("d, field", [
    ({"model": 3}, "model"),
    ({"model": "antagonistic", "params": {"eta_a": [1, 2]}}, "eta_a"),
    ({"model": "antagonistic", "params": {"eta_a": True}}, "eta_a"),
    ({"model": "antagonistic", "duration": float("nan")}, "duration"),
    ({"model": "antagonistic", "options": {"dt_out": 1e-9}, "duration": 10}, "options.dt_out"),
    ({"model": "antagonistic", "options": {"scheme": "magic"}}, "options.scheme"),
    ({"model": "single_mtu_dimensional", "params": {"m": "heavy"}}, "m"),
    ({"model": "locust_joint", "params": {"adaptive": 1}}, "adaptive"),
    ({"model": "locust_joint", "stimulus": {"kind": "protocol", "bpm": 3}}, "stimulus.bpm"),
    ({"model": "antagonistic", "stimulus": {"kind": "protocol"}}, "stimulus.kind"),
    ({"model": "beetle", "stimulus": {"kind": "sine"}}, "stimulus"),
    ({"model": "beetle", "params": {"mode": "flying"}}, "mode"),
])
def test_refusals_name_the_field(d, field):
    with pytest.raises(ParameterError) as e:
        RunRequest.parse(d, max_duration=100)
    assert e.value.field == field


def test_net_torque_is_inertia_times_acceleration():
    out = RunRequest.parse({"model": "antagonistic", "params": {"eta_a": 10, "J_hat": 0.1},
                            "stimulus": {"kind": "sine", "f_hat": 1}, "duration": 5,
                            "options": {"dt_out": 1e-3}}).run()
    acc = np.gradient(out["omega"], out["t"])
    assert np.max(np.abs(0.1 * acc - out["torque"])[5:-5]) < 1e-3 * np.max(np.abs(out["torque"]))


@pytest.mark.parametrize("model, groups_in", [
    ("antagonistic", {"eta_a": 50.0, "eta_j": 3.0, "mu_c": 2.0, "gamma": 0.5, "J_hat": 0.01}),
    ("single_mtu", {"eta_a": 40.0, "eta_p": 2.0, "mu_j": 5.0, "gamma": 0.3, "J_hat": 0.002}),
])
def test_flat_group_conversion_round_trips(model, groups_in):
    phys = groups.physical_from_groups(model, groups_in, {"tau": 0.05, "L0": 1.5})
    back = groups.groups_from_flat(model, phys)
    for k, v in groups_in.items():
        assert back[k] == pytest.approx(v, rel=1e-12)
