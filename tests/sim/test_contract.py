"""The model contract (sim.contract) refuses, when a model is declared, what would otherwise
surface later as a wrong map: a metric its runs do not measure, a metric with no computation,
a model declared twice."""

from __future__ import annotations

import sys
import types

import numpy as np
import pytest

from sim import flags, models
from sim.bodies.replay import ReplayOptions
from sim.contract import CellBatch, CellRunner, Metric, MetricContext, ModelSpec, StimulusKind, measured_runs
from sim.joints.stimuli import NoStimulus

HEIGHT = Metric(name="height_cm", symbol="h", unit="cm", description="height", of_run=lambda run, ctx: run.h)
SPEED = Metric(name="speed_cm_s", symbol="v", unit="cm/s", description="speed", of_run=lambda run, ctx: run.v)


class Run:
    warnings = 0

    def __init__(self, h, v):
        self.h, self.v = h, v


def body_spec(declared, measured) -> ModelSpec:
    """A MuJoCo-like body: it records whole runs and measures ``measured`` on them."""
    def simulate(batch):
        return [Run(float(i), 2.0 * i) for i in range(batch.n)]
    return ModelSpec(name="toy_body", description="a body", kind="mujoco", time_unit="s", params={},
                     options=ReplayOptions, run=lambda *a: None, build=lambda p: None,
                     stimulus_kinds={"none": StimulusKind.of(NoStimulus)}, default_stimulus={"kind": "none"},
                     default_duration=1.0, metrics=declared, sweep_chunk=4,
                     run_cells=measured_runs(simulate, measured), costly=True)


def test_a_body_whose_runs_omit_a_declared_metric_is_refused_at_registration():
    with pytest.raises(ValueError, match=r"declares metrics \['speed_cm_s'\] that its run_cells does not measure"):
        body_spec((HEIGHT, SPEED), (HEIGHT,))


def test_a_body_that_measures_what_it_declares_runs_its_cells():
    spec = body_spec((HEIGHT, SPEED), (HEIGHT, SPEED))
    batch = CellBatch(n=3, params={}, stimulus=NoStimulus(), duration=1.0, options=ReplayOptions(),
                      metrics=("height_cm", "speed_cm_s"), context=MetricContext(model="toy_body"))
    res = spec.run_cells(batch)
    assert res.values["speed_cm_s"].tolist() == [0.0, 2.0, 4.0]
    assert res.flags["height_cm"].tolist() == [flags.OK] * 3 and res.extra["warnings"].tolist() == [0.0] * 3
    assert spec.records_every_metric


def test_a_metric_needs_exactly_one_computation():
    with pytest.raises(ValueError, match="exactly one of compute"):
        Metric(name="x", symbol="x", unit="1", description="nothing computes it")
    with pytest.raises(ValueError, match="exactly one of compute"):
        Metric(name="x", symbol="x", unit="1", description="two ways", compute=lambda *a: None,
               of_run=lambda *a: None)


def test_recorded_runs_need_per_run_metrics():
    batch_only = Metric(name="b", symbol="b", unit="1", description="batch", compute=lambda *a: None)
    with pytest.raises(ValueError, match="have no of_run"):
        measured_runs(lambda b: [], (batch_only,))


def test_a_sweepable_model_needs_run_cells():
    with pytest.raises(ValueError, match="no run_cells"):
        ModelSpec(name="t", description="", kind="mujoco", time_unit="s", params={}, options=ReplayOptions,
                  run=lambda *a: None, build=lambda p: None, stimulus_kinds={"none": StimulusKind.of(NoStimulus)},
                  default_stimulus={"kind": "none"}, default_duration=1.0, sweep_chunk=4)


def test_the_registry_refuses_a_model_declared_twice_and_a_module_without_a_spec(monkeypatch):
    twice = types.ModuleType("twice_models")
    twice.SPECS = (models.get("single_mtu"), models.get("single_mtu"))
    empty = types.ModuleType("no_models")
    monkeypatch.setitem(sys.modules, "twice_models", twice)
    monkeypatch.setitem(sys.modules, "no_models", empty)
    with pytest.raises(ValueError, match="declared twice"):
        models.collect(["twice_models"])
    with pytest.raises(ValueError, match="exports no ModelSpec"):
        models.collect(["no_models"])
    assert list(models.collect(models.MODULES)) == list(models.MODELS)


def test_every_registered_model_measures_what_it_declares():
    for spec in models.MODELS.values():
        if spec.run_cells is not None:
            assert {m.name for m in spec.metrics} <= {m.name for m in spec.run_cells.metrics}, spec.name
        assert np.all([m.compute is not None or m.of_run is not None for m in spec.metrics])
