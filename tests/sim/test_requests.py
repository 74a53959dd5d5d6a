"""A run as data: parsing refuses what the models refuse, before anything runs."""

import numpy as np
import pytest

from sim.joints import engine, groups
from sim.params import ParameterError
from sim import models
from sim.requests import Limits, RunRequest


def test_parse_then_run_is_the_models_run():
    req = RunRequest.parse({"model": "antagonistic", "params": {"eta_a": 10}, "stimulus": {"kind": "sine", "f_hat": 1},
                            "duration": 3})
    out = req.run()
    tr = engine.simulate_batch("antagonistic", {"eta_a": 10}, req.build()[1], 3.0)
    assert np.array_equal(out.theta, tr.theta[0])


def test_unset_fields_take_the_registry_defaults():
    """No stimulus, duration or options: the model's default stimulus and duration, the
    declared option defaults; the result equals the explicit request."""
    for name, spec in models.MODELS.items():
        req = RunRequest.parse({"model": name, "duration": 0.01})
        assert req.stimulus == spec.default_stimulus and req.options == {}
        assert RunRequest.parse({"model": name}).duration == spec.default_duration
    a = RunRequest.parse({"model": "antagonistic", "duration": 0.5}).run()
    b = RunRequest.parse({"model": "antagonistic", "duration": 0.5, "stimulus": {"kind": "none"},
                          "options": {"dt_out": 1e-3, "scheme": "rk4"}}).run()
    assert np.array_equal(a.theta, b.theta)


def test_strings_are_parsed_by_the_declarations():
    """The CLI's words become the declared types; what the type refuses is named alike."""
    req = RunRequest.parse({"model": "beetle", "params": {"f_hz": "1.5", "terrain": "uneven", "terrain_seed": "3",
                                                          "feti_eta_a": "null"}, "duration": "0.5"}, strings=True)
    assert req.params == {"f_hz": 1.5, "terrain": "uneven", "terrain_seed": 3, "feti_eta_a": None}
    assert req.duration == 0.5
    req = RunRequest.parse({"model": "locust_joint", "params": {"adaptive": "false", "mtu": "true"}}, strings=True)
    assert req.params == {"adaptive": False, "mtu": True}
    for params, field in (({"terrain_seed": "3.5"}, "params.terrain_seed"), ({"f_hz": "fast"}, "params.f_hz"),
                          ({"mode": "flying"}, "params.mode")):
        with pytest.raises(ParameterError) as e:
            RunRequest.parse({"model": "beetle", "params": params}, strings=True)
        with pytest.raises(ParameterError) as e2:  # the same words from JSON
            RunRequest.parse({"model": "beetle", "params": {k: (3.5 if k == "terrain_seed" else v)
                                                            for k, v in params.items()}})
        assert e.value.field == e2.value.field == field and e.value.reason.split(",")[0] == e2.value.reason.split(",")[0]


def test_key_is_canonical():
    a = RunRequest.parse({"model": "single_mtu", "params": {"eta_a": 1, "eta_p": 2}, "duration": 1})
    b = RunRequest.parse({"duration": 1, "params": {"eta_p": 2, "eta_a": 1}, "model": "single_mtu"})
    assert a.key() == b.key()


@pytest.mark.parametrize("d, field", [
    ({"model": 3}, "model"),
    ({"model": "antagonistic", "params": {"eta_a": [1, 2]}}, "params.eta_a"),
    ({"model": "antagonistic", "params": {"eta_a": True}}, "params.eta_a"),
    ({"model": "antagonistic", "duration": float("nan")}, "duration"),
    ({"model": "antagonistic", "duration": 1000}, "duration"),
    ({"model": "antagonistic", "options": {"dt_out": 1e-9}, "duration": 10}, "options.dt_out"),
    ({"model": "antagonistic", "options": {"scheme": "magic"}}, "options.scheme"),
    ({"model": "single_mtu_dimensional", "params": {"m": "heavy"}}, "params.m"),
    ({"model": "single_mtu_dimensional", "params": {"theta_min_deg": 90, "theta_max_deg": 10}},
     "params.theta_min_deg"),
    ({"model": "locust_joint", "params": {"adaptive": 1}}, "params.adaptive"),
    ({"model": "locust_joint", "stimulus": {"kind": "protocol", "bpm": 3}}, "stimulus.bpm"),
    ({"model": "antagonistic", "stimulus": {"kind": "protocol"}}, "stimulus.kind"),
    ({"model": "antagonistic", "stimulus": {"kind": "pulse", "count": 1.5}}, "stimulus.count"),
    ({"model": "beetle", "stimulus": {"kind": "sine"}}, "stimulus.kind"),
    ({"model": "beetle", "params": {"mode": "flying"}}, "params.mode"),
    ({"model": "beetle", "params": {"terrain_n": 2.5}}, "params.terrain_n"),
])
def test_refusals_name_the_field(d, field):
    with pytest.raises(ParameterError) as e:
        RunRequest.parse(d, Limits(max_duration=100))
    assert e.value.field == field


def test_net_torque_is_inertia_times_acceleration():
    out = RunRequest.parse({"model": "antagonistic", "params": {"eta_a": 10, "J_hat": 0.1},
                            "stimulus": {"kind": "sine", "f_hat": 1}, "duration": 5,
                            "options": {"dt_out": 1e-3}}).run()
    acc = np.gradient(out.omega, out.t)
    assert np.max(np.abs(0.1 * acc - out.torque)[5:-5]) < 1e-3 * np.max(np.abs(out.torque))


@pytest.mark.parametrize("model, groups_in", [
    ("antagonistic", {"eta_a": 50.0, "eta_j": 3.0, "mu_c": 2.0, "gamma": 0.5, "J_hat": 0.01}),
    ("single_mtu", {"eta_a": 40.0, "eta_p": 2.0, "mu_j": 5.0, "gamma": 0.3, "J_hat": 0.002}),
])
def test_flat_group_conversion_round_trips(model, groups_in):
    phys = groups.physical_from_groups(model, groups_in, {"tau": 0.05, "L0": 1.5})
    back = groups.groups_from_flat(model, phys)
    for k, v in groups_in.items():
        assert back[k] == pytest.approx(v, rel=1e-12)
