"""Model registry: one uniform run() returning a RunResult, and each model's capabilities."""

import numpy as np
import pytest

from sim import flags as flag_codes
from sim import models, requests

from sim.joints import engine
from sim.joints.antagonistic import AntagonisticPhysical
from sim.params import ParameterError
from sim.joints.single_mtu import SingleMTUPhysical
from sim.joints.stimuli import Pulses, Sine

RUNS = [
    ("single_mtu", {}, Pulses(), 0.2, "tau"),
    ("antagonistic", {"eta_j": 2.0}, Sine(f_hat=1.0), 1.0, "tau"),
    ("single_mtu_dimensional", {"kappa_p": 15.0, "beta_p": 5.0}, Pulses(), 0.05, "s"),
    ("antagonistic_dimensional", {"kappa_max_fl": 2000.0, "kappa_max_ext": 2000.0}, Sine(f_hat=10.0), 0.05, "s"),
]


@pytest.mark.parametrize("name,params,stim,duration,unit", RUNS, ids=[r[0] for r in RUNS])
def test_every_model_runs_to_finite_trajectory(name, params, stim, duration, unit):
    """Each registered model returns equal-length, finite t, theta, omega and activations in its time unit."""
    r = requests.run(name, params, stim, duration)
    n = len(r.t)
    assert n > 10
    for key in ("theta", "omega", "a_fl", "a_ext"):
        assert getattr(r, key).shape == (n,)
        assert np.all(np.isfinite(getattr(r, key)))
    assert r.t[-1] == pytest.approx(duration)
    assert r.flag == flag_codes.OK and r.time_unit == unit == models.get(name).time_unit
    assert np.ptp(r.theta) > 0.0  # the drive moves the joint
    for k, v in params.items():
        assert r.params[k] == pytest.approx(v)


def test_registry_lists_documented_parameters():
    """Every model documents its parameters (symbol, unit, default inside its own range)."""
    for spec in models.MODELS.values():
        assert spec.params
        for info in spec.params.values():
            assert info.symbol and info.doc
            assert info.kind in ("float", "int", "bool", "choice")
            if info.kind == "choice":
                assert info.default in info.choices
            elif info.default is None:
                assert info.optional
            elif info.numeric:
                assert info.lo <= info.default <= info.hi and isinstance(info.default, (int, float))
                assert isinstance(info.default, int) == (info.kind == "int")
            else:
                assert isinstance(info.default, bool)


def test_registry_carries_each_models_capabilities():
    """Kind, replays, metrics, default duration, chunk size and stimuli live on the entry; the
    metrics' units follow the model's time unit."""
    for spec in models.MODELS.values():
        assert spec.kind in ("nondimensional", "dimensional", "mujoco")
        assert spec.time_unit == ("tau" if spec.kind == "nondimensional" else "s")
        assert spec.default_duration > 0 and spec.default_stimulus["kind"] in spec.stimuli
        assert spec.has_replay == (spec.kind == "mujoco")
        assert spec.sweepable == bool(spec.metrics) == (spec.kind != "dimensional")
        if spec.sweepable:  # its example is a valid sweep
            from sim.analysis.sweeps import Axis, SweepSpec
            ex = spec.sweep_example
            SweepSpec(**{**ex, "model": spec.name, "axes": tuple(Axis(**a) for a in ex["axes"])})
        pub = spec.public()
        assert [m["name"] for m in pub["metrics"]] == [m.name for m in spec.metrics]
    assert models.get("locust_joint").metric("tau_relax").unit_in("s") == "s"
    assert models.get("antagonistic").metric("peak_velocity").unit_in("tau") == "deg/τ"
    with pytest.raises(ParameterError) as e:
        models.get("beetle").metric("theta_p2p")
    assert e.value.field == "metric"


def test_unknown_model_or_parameter_raises_named_error():
    """An unknown model, an unknown parameter or a bad value raise ParameterError naming it."""
    with pytest.raises(ParameterError) as e:
        requests.run("hexapod", {}, Pulses(), 0.1)
    assert e.value.field == "model"
    for name in models.MODELS:
        with pytest.raises(ParameterError) as e:
            requests.run(name, {"wingspan": 1.0}, Pulses(), 0.01)
        assert e.value.field == "params.wingspan"
    with pytest.raises(ParameterError) as e:
        requests.run("antagonistic_dimensional", {"beta_j": -3.0}, Pulses(), 0.01)
    assert e.value.field == "params.beta_j"
    with pytest.raises(ParameterError) as e:
        requests.run("single_mtu", {}, Pulses(), float("nan"))
    assert e.value.field == "duration"


def test_build_stimulus_validates_fields():
    """Stimuli are built by kind; unknown kinds and fields are refused by name."""
    spec = models.get("antagonistic")
    assert spec.build_stimulus("sine", {"f_hat": 2.0}) == Sine(f_hat=2.0)
    with pytest.raises(ParameterError) as e:
        spec.build_stimulus("chirp", {})
    assert e.value.field == "stimulus.kind"
    with pytest.raises(ParameterError) as e:
        spec.build_stimulus("pulse", {"colour": 1})
    assert e.value.field == "colour"
    with pytest.raises(ParameterError) as e:
        spec.build_stimulus("pulse", {"count": 2.5})
    assert e.value.field == "count" and "integer" in e.value.reason


def test_dimensional_defaults_are_the_documented_physical_joints():
    """Dimensional models run with no parameters simulate SingleMTUPhysical() and AntagonisticPhysical() defaults."""
    # Without the extensor's passive element (kappa_p = 15, beta_p = 5) eq. 4.10 has no mu_j = beta_max / beta_p.
    used = requests.run("single_mtu_dimensional", {}, Pulses(), 0.01).params
    mus = SingleMTUPhysical().muscle
    assert {k: used[k] for k in ("kappa_max", "beta_max", "kappa_p", "beta_p", "L0")} == \
        {k: getattr(mus, k) for k in ("kappa_max", "beta_max", "kappa_p", "beta_p", "L0")}
    used = requests.run("antagonistic_dimensional", {}, Pulses(), 0.01).params
    q = AntagonisticPhysical()
    assert (used["kappa_max_fl"], used["kappa_max_ext"]) == (q.flexor.kappa_max, q.extensor.kappa_max)
