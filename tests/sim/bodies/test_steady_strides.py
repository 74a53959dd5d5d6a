"""A walk's steady part holds its strides (``min_steady_strides``, docs/model.md §10; the Fig.
7.6 maps set 3): a slow gait's run is lengthened past the 2 s transient, in single runs, sweep
cells, limits and the service's cost model alike; a fast gait's is not; unset (0), a run lasts
what it was asked."""

import numpy as np
import pytest

from sim import models
from sim.analysis import presets
from sim.analysis.sweeps import Axis, SweepSpec
from sim.bodies import beetle, gait_analysis
from sim.params import ParameterError
from sim.requests import Limits, RunRequest


def steady_strides(t: np.ndarray, f_hz: float) -> float:
    """Strides of ``f_hz`` in the steady part of a run recorded at ``t`` [s]."""
    ts = t[gait_analysis.steady_state(t)]
    return (ts[-1] - ts[0]) * f_hz


THREE = {"min_steady_strides": 3}


def test_the_shortest_run_whose_steady_part_holds_the_strides():
    assert beetle.walk_seconds({"f_hz": 0.1, **THREE}, 10.0) == pytest.approx(32.01)  # 2 s + 3 strides + a record
    assert beetle.walk_seconds({"f_hz": 1.2, **THREE}, 10.0) == 10.0  # 2 + 2.5 s < 10 s: unchanged
    assert beetle.walk_seconds({"f_hz": 1.2, **THREE}, 4.0) == pytest.approx(4.51)
    assert beetle.walk_seconds({"f_hz": 0.1}, 10.0) == 10.0  # the default, 0: as asked
    assert beetle.walk_seconds({"f_hz": 0.0, **THREE}, 10.0) == 10.0  # no gait, no stride
    assert beetle.walk_seconds({"f_hz": 10.0, **THREE}, 0.2) == pytest.approx(0.62)  # short: steady from half the run
    for f in (0.1, 0.37, 1.2, 3.0, 10.0):
        for n in (1, 3, 5):
            d = beetle.walk_seconds({"f_hz": f, "min_steady_strides": n}, 0.1)
            t = np.arange(int(round(d / 1e-3)) // 10 + 1) * 0.01  # the engine's records: every 10 steps of 1 ms
            t[200:] += 1e-12  # a record's time summed step by step may fall short of or past its value
            assert n - 1e-9 <= steady_strides(t, f) <= n + 0.02 * f + 1e-9  # at most two records more than needed


def test_the_fig_7_6_map_asks_for_each_cells_own_length():
    spec = presets.get("fig7_6_cfe_rmse_deg").with_count(3)  # f = 0.1, 1, 10 Hz
    seconds = spec.cell_seconds().reshape(spec.shape)
    f = spec.axis_values()["f_hz"]
    np.testing.assert_allclose(seconds, np.array([[beetle.walk_seconds({"f_hz": x, **THREE}, 10.0)] * 3 for x in f]))
    assert spec.fixed["min_steady_strides"] == presets.FIG7_6_STEADY_STRIDES == 3
    assert seconds[0, 0] == pytest.approx(32.01) and np.all(seconds[1:] == 10.0)
    assert "10 s," in spec.title and "32.01 s at 0.1 Hz" in spec.title
    assert models.get("antagonistic").seconds({}, 5.0) == 5.0  # a model without a rule: the duration


def test_limits_judge_the_real_length_of_a_run():
    slow = {"model": "beetle", "params": {"f_hz": 0.02, **THREE}, "duration": 10.0}  # 2 s + 150 s
    with pytest.raises(ParameterError, match="duration.*152"):
        RunRequest.parse(slow, Limits(max_duration_costly_s=60.0))
    RunRequest.parse({**slow, "params": {"f_hz": 0.02, "min_steady_strides": 0}}, Limits(max_duration_costly_s=60.0))
    sweep = SweepSpec(model="beetle", metric="cfe_rmse_deg", duration=10.0, fixed=THREE,
                      axes=(Axis(name="f_hz", start=0.02, stop=1.0, count=2, scale="log"),))
    with pytest.raises(ParameterError, match="spec.duration"):
        Limits(max_duration_costly_s=60.0).check_sweep(sweep)
    with pytest.raises(ParameterError, match="spec.axes"):
        Limits(max_costly_sweep_s=100.0).check_sweep(sweep)  # 152 + 10 s of walks, not 2 x 10


@pytest.mark.slow
def test_a_slow_cell_walks_three_steady_strides_and_a_fast_cell_is_unchanged():
    """A sweep task's cells at 0.1 and 1.2 Hz, one batch each: the 0.1 Hz walk lasts 32 s and its
    metrics' steady part holds 3 strides; the 1.2 Hz walk lasts the asked 10 s and equals its
    single run of 10 s (the cells of another length do not change it)."""
    spec = SweepSpec(model="beetle", metric="cfe_rmse_deg", duration=10.0, fixed={"terrain": "flat", **THREE},
                     axes=(Axis(name="f_hz", start=0.1, stop=1.2, count=2, scale="log"),))
    batch = spec.cell_batch(np.arange(2))
    slow, fast = beetle._simulate_cells(batch)
    assert slow.t[-1] >= 32.0 and steady_strides(slow.t, 0.1) >= 3.0
    assert fast.t[-1] == pytest.approx(10.0)
    alone = beetle.run_flat({"terrain": "flat", "f_hz": batch.cell(1)["f_hz"], **THREE}, 10.0)
    np.testing.assert_array_equal(fast.q_deg, alone.q_deg)
    assert fast.metrics["cfe_rmse_deg"] == alone.metrics["cfe_rmse_deg"]
    # The request layer runs a clicked cell as long as its sweep did.
    req = RunRequest.parse(spec.cell_request(0))
    assert req.run().t[-1] == pytest.approx(slow.t[-1])
