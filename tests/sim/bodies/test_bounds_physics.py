"""Each parameter of a MuJoCo model at either end of its declared range (the others at their
defaults) runs without an exception, and its run is "ok" only when MuJoCo gave no warning and
its state stayed finite (sim.flags.of_physics): MuJoCo resets an unstable run and goes on, so
its numbers after a warning are not the model's. Also: a warned run is flagged."""

from __future__ import annotations

import numpy as np
import pytest

from sim import flags, models
from sim.params import ParameterError
from sim.requests import Limits, RunRequest

DURATION = {"locust_joint": 0.05, "beetle": 0.05}


def _cases(name):
    for k, info in models.MODELS[name].params.items():
        if info.numeric and not info.allow_inf:
            yield from (pytest.param(name, k, v, id=f"{name}-{k}-{v:g}") for v in (info.lo, info.hi))


@pytest.mark.slow  # about 60 short MuJoCo runs
@pytest.mark.parametrize("name, param, value", [c for n in DURATION for c in _cases(n)])
def test_a_parameter_at_its_bound_runs_and_is_ok_only_when_mujoco_did_not_warn(name, param, value):
    try:
        req = RunRequest.parse({"model": name, "params": {param: value}, "duration": DURATION[name]}, Limits())
        r = req.run()
    except ParameterError:  # a whole-set rule (theta_min below theta_max, a gain the tuning needs)
        return
    finite = np.all(np.isfinite(r.theta)) if r.theta is not None else True
    assert (r.flag == flags.OK) == (finite and r.mujoco_warnings == 0), (r.flag, r.mujoco_warnings)


def test_a_locust_run_that_mujoco_found_unstable_is_flagged_and_its_cell_nan():
    from sim.analysis.sweeps import SweepSpec, run_sweep
    r = RunRequest.parse({"model": "locust_joint", "params": {"eta_a": 1e12}, "duration": 0.2}, Limits()).run()
    assert r.mujoco_warnings > 0 and r.flag == flags.NONFINITE
    spec = SweepSpec.from_dict({"model": "locust_joint", "metric": "theta_peak", "duration": 0.2,
                                "axes": [{"name": "eta_a", "start": 66, "stop": 1e12, "count": 2, "scale": "log"}]})
    res = run_sweep(spec, workers=1)
    assert np.asarray(res.flags).tolist() == [flags.OK, flags.NONFINITE]
    values = np.asarray(res.values, dtype=float)
    assert np.isfinite(values[0]) and np.isnan(values[1])
