"""The MuJoCo bodies predict their steps (issue 29 item 3): duration / timestep per run, the
walk's own length (ModelSpec.seconds) for a beetle, replicates counted in a sweep; past the
costly models' step limits a refusal names the field that set them and spells out the
product, and the work factor the ETA scales by is the default timestep over the run's."""

from __future__ import annotations

import pytest

from sim import models
from sim.analysis.sweeps import SweepSpec
from sim.bodies.timestep import TIMESTEP_DEFAULT_S
from sim.params import ParameterError
from sim.requests import Limits, RunRequest

LIMITS = Limits(max_costly_run_steps=6e4, max_costly_sweep_steps=2e7)


@pytest.mark.parametrize("model", ["locust_joint", "beetle"])
def test_a_bodys_steps_are_its_duration_over_its_timestep(model):
    spec = models.get(model)
    assert spec.steps(None, 2.0, spec.options(), {"timestep": 2e-4})[0] == 10_000
    assert spec.steps(None, 2.0, spec.options(), {})[0] == round(2.0 / TIMESTEP_DEFAULT_S)
    assert spec.work(None, 2.0, spec.options(), {"timestep": 2e-4}) == pytest.approx(TIMESTEP_DEFAULT_S / 2e-4)
    assert spec.work(None, 2.0, spec.options(), {"timestep": 4e-3}) == pytest.approx(0.25)


@pytest.mark.parametrize("body", [{"model": "locust_joint", "params": {"timestep": 1e-5}, "duration": 1.0},
                                  {"model": "beetle", "params": {"timestep": 1e-4}, "duration": 10.0}])
def test_a_run_past_the_step_limit_names_its_timestep_and_the_product(body):
    with pytest.raises(ParameterError) as e:
        RunRequest.parse(body, LIMITS)
    n = round(body["duration"] / body["params"]["timestep"])
    assert e.value.field == "params.timestep"
    assert f"{n} MuJoCo steps (duration {body['duration']:g} s / timestep {body['params']['timestep']:g} s)" in str(e.value)
    assert "at most 6e+04 in one run" in str(e.value)
    RunRequest.parse({**body, "duration": body["duration"] / 2}, LIMITS)  # 5e4 steps: within


def test_a_beetles_steps_count_the_walk_its_strides_lengthen():
    """A slow walk lasts until its steady part holds its strides (ModelSpec.seconds: 3 strides at
    0.1 Hz last over 32 s of a 10 s request): its steps are that walk's, over the limit at 0.5 ms
    and within it at 1 ms."""
    params = {"f_hz": 0.1, "min_steady_strides": 3, "timestep": 5e-4}
    seconds = models.get("beetle").seconds(params, 10.0)
    assert seconds > 32.0
    with pytest.raises(ParameterError, match=rf"{round(seconds / 5e-4)} MuJoCo steps \(duration {seconds:g} s"):
        RunRequest.parse({"model": "beetle", "params": params, "duration": 10.0}, LIMITS)
    RunRequest.parse({"model": "beetle", "params": {**params, "timestep": 1e-3}, "duration": 10.0}, LIMITS)


def _beetle_sweep(**kw) -> SweepSpec:
    d = {"model": "beetle", "metric": "forward_distance_cm", "duration": 6.0,
         "axes": [{"name": "f_hz", "start": 1.0, "stop": 2.0, "count": 16, "scale": "linear"},
                  {"name": "S_mass", "start": 1.0, "stop": 2.0, "count": 16, "scale": "linear"}]}
    return SweepSpec.from_dict({**d, **kw})


def test_a_sweeps_steps_count_its_replicates_and_name_where_the_timestep_is_given():
    LIMITS.check_sweep(_beetle_sweep(fixed={"timestep": 1e-4}))  # 256 runs x 6e4 = 1.5e7
    with pytest.raises(ParameterError) as e:
        LIMITS.check_sweep(_beetle_sweep(fixed={"timestep": 1e-4}, replicates=2))
    assert e.value.field == "spec.fixed.timestep"
    assert str(e.value).endswith("= 3.07e+07 integrator steps; at most 2e+07 in one sweep: fewer cells or "
                                 "replicates, a larger timestep, or a shorter duration")
    assert "256 cells x 2 replicates x (60000 MuJoCo steps (duration 6 s / timestep 0.0001 s))" in str(e.value)
    axes = [{"name": "timestep", "start": 1e-5, "stop": 1e-3, "count": 4, "scale": "log"}]
    with pytest.raises(ParameterError) as e:  # its smallest step: 6e5 steps a cell
        LIMITS.check_sweep(_beetle_sweep(axes=axes))
    assert e.value.field == "spec.axes.timestep" and "in one run" in str(e.value)


def test_the_engines_limits_do_not_apply_to_a_body_nor_the_bodies_to_an_engine():
    RunRequest.parse({"model": "beetle", "params": {"timestep": 1e-4}, "duration": 10.0},
                     Limits(max_run_steps=1.0, max_sweep_steps=1.0))
    RunRequest.parse({"model": "antagonistic", "duration": 100.0}, Limits(max_costly_run_steps=1.0))
