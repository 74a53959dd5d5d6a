"""Non-finite is never ok: a nondimensional run or sweep cell whose parameter or stimulus value
overflows the engine (its step size, state, torque or activation not a finite number) is
flagged ``overflow`` and its metrics are NaN; a finite run's numbers do not change."""

from __future__ import annotations

import numpy as np
import pytest

from sim import flags
from sim.analysis.sweeps import SweepSpec, run_sweep
from sim.requests import Limits, RunRequest

SINE = {"kind": "sine", "f_hat": 1}


def run(params, stimulus=SINE, model="antagonistic"):
    return RunRequest.parse({"model": model, "params": params, "stimulus": stimulus, "duration": 5}, Limits()).run()


@pytest.mark.parametrize("model, params, stimulus", [
    ("antagonistic", {"eta_a": 1e308, "eta_j": 1}, SINE),
    ("antagonistic", {"eta_a": 1, "eta_j": 1}, {"kind": "sine", "f_hat": 1e308}),
    ("antagonistic", {"eta_a": 1e150, "eta_j": 1}, SINE),
    ("single_mtu", {"eta_a": 1e308}, SINE),
])
def test_an_overflowing_run_is_flagged(model, params, stimulus):
    r = run(params, stimulus, model)
    assert r.flag == flags.OVERFLOW and r.flag_name.startswith("overflow")
    assert r.flag != flags.OK


def test_a_finite_run_is_ok_and_unchanged():
    r = run({"eta_a": 100, "eta_j": 1})
    assert r.flag == flags.OK
    assert np.all(np.isfinite(r.theta)) and np.all(np.isfinite(r.torque))


def test_an_overflowing_sweep_cell_is_flagged_and_its_metric_nan():
    spec = SweepSpec.from_dict({"model": "antagonistic", "metric": "theta_p2p", "stimulus": SINE, "duration": 2,
                                "axes": [{"name": "eta_a", "start": 1, "stop": 1e308, "count": 3, "scale": "log"}]})
    res = run_sweep(spec)
    values, cell_flags = np.asarray(res.values, dtype=float), np.asarray(res.flags)
    assert cell_flags.tolist()[0] in (flags.OK, flags.NOT_PERIODIC) and np.isfinite(values[0])
    assert cell_flags.tolist()[1:] == [flags.OVERFLOW, flags.OVERFLOW]
    assert np.all(np.isnan(values[1:]))
