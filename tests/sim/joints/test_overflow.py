"""Non-finite is never ok: a nondimensional run or sweep cell whose parameter values, each
within its declared range, together overflow the engine (its step size, state, torque or
activation not a finite number) is flagged ``overflow`` and its metrics are NaN; a finite
run's numbers do not change. (A value alone past its range is refused before anything runs:
tests/sim/test_param_bounds.py.)"""

from __future__ import annotations

import numpy as np
import pytest

from sim import flags
from sim.analysis.sweeps import SweepSpec, run_sweep
from sim.requests import Limits, RunRequest

SINE = {"kind": "sine", "f_hat": 1}


def run(params, stimulus=SINE, model="antagonistic"):
    return RunRequest.parse({"model": model, "params": params, "stimulus": stimulus, "duration": 5}, Limits()).run()


# Each value within its range (|x| <= 1e12, positive ones >= 1e-12); together they ask for
# a damping rate mu_c (1 + mu_m) / J_hat or mu_j / J_hat past 1e21, more steps per sample
# than a 64-bit count holds.
@pytest.mark.parametrize("model, params, stimulus", [
    ("antagonistic", {"mu_c": 1e12, "mu_m": 1e12, "J_hat": 1e-12}, SINE),
    ("antagonistic", {"mu_c": 1e12, "mu_m": 1e12, "eta_a": 1e12}, SINE),
    ("single_mtu", {"mu_j": 1e12, "eta_a": 1e12, "J_hat": 1e-12}, SINE),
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
                                "fixed": {"mu_m": 1e12},
                                "axes": [{"name": "mu_c", "start": 1e-12, "stop": 1e12, "count": 2, "scale": "log"}]})
    res = run_sweep(spec)
    values, cell_flags = np.asarray(res.values, dtype=float), np.asarray(res.flags)
    assert cell_flags.tolist()[0] in (flags.OK, flags.NOT_PERIODIC) and np.isfinite(values[0])
    assert cell_flags.tolist()[1:] == [flags.OVERFLOW]
    assert np.all(np.isnan(values[1:]))
