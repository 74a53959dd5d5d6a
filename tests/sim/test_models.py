"""Model registry: one uniform run() for the four joint models."""

import numpy as np
import pytest

from sim import models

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
    r = models.run(name, params, stim, duration)
    n = len(r["t"])
    assert n > 10
    for key in ("theta", "omega", "a_fl", "a_ext"):
        assert r[key].shape == (n,)
        assert np.all(np.isfinite(r[key]))
    assert r["t"][-1] == pytest.approx(duration)
    assert r["flags"] == engine.OK and r["time_unit"] == unit
    assert np.ptp(r["theta"]) > 0.0  # the drive moves the joint
    for k, v in params.items():
        assert r["params"][k] == pytest.approx(v)


def test_registry_lists_documented_parameters():
    """Every model documents its parameters (symbol, unit, default inside its own range)."""
    for spec in models.MODELS.values():
        assert spec.params
        for info in spec.params.values():
            assert info.symbol and info.doc
            assert info.lo <= info.default <= info.hi or np.isnan(info.default)


def test_unknown_model_or_parameter_raises_named_error():
    """An unknown model, an unknown parameter or a bad value raise ParameterError naming it."""
    with pytest.raises(ParameterError) as e:
        models.run("hexapod", {}, Pulses(), 0.1)
    assert e.value.field == "model"
    for name in models.MODELS:
        with pytest.raises(ParameterError) as e:
            models.run(name, {"wingspan": 1.0}, Pulses(), 0.01)
        assert e.value.field == "wingspan"
    with pytest.raises(ParameterError) as e:
        models.run("antagonistic_dimensional", {"beta_j": -3.0}, Pulses(), 0.01)
    assert e.value.field == "beta_j"
    with pytest.raises(ParameterError) as e:
        models.run("single_mtu", {}, Pulses(), float("nan"))
    assert e.value.field == "duration"


def test_make_stimulus_validates_fields():
    """Stimuli are built by kind; unknown kinds and fields are refused by name."""
    assert models.make_stimulus("sine", {"f_hat": 2.0}) == Sine(f_hat=2.0)
    with pytest.raises(ParameterError) as e:
        models.make_stimulus("chirp", {})
    assert e.value.field == "stimulus"
    with pytest.raises(ParameterError) as e:
        models.make_stimulus("pulse", {"colour": 1})
    assert e.value.field == "colour"


def test_dimensional_defaults_are_the_documented_physical_joints():
    """Dimensional models run with no parameters simulate SingleMTUPhysical() and AntagonisticPhysical() defaults."""
    # Without the extensor's passive element (kappa_p = 15, beta_p = 5) eq. 4.10 has no mu_j = beta_max / beta_p.
    used = models.run("single_mtu_dimensional", {}, Pulses(), 0.01)["params"]
    mus = SingleMTUPhysical().muscle
    assert {k: used[k] for k in ("kappa_max", "beta_max", "kappa_p", "beta_p", "L0")} == \
        {k: getattr(mus, k) for k in ("kappa_max", "beta_max", "kappa_p", "beta_p", "L0")}
    used = models.run("antagonistic_dimensional", {}, Pulses(), 0.01)["params"]
    q = AntagonisticPhysical()
    assert (used["kappa_max_fl"], used["kappa_max_ext"]) == (q.flexor.kappa_max, q.extensor.kappa_max)
