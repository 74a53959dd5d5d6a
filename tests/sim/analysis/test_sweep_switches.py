"""The switches a sweep takes, once in sim for HTTP and the CLI: a reference trace maps the
model's trace metric (SweepSpec.with_trace), a reading sets its parameter (with_reading); the
iso line a map draws is the one its metric declares (Metric.iso_option)."""

from __future__ import annotations

import numpy as np
import pytest

from sim import models
from sim.analysis import presets, readings
from sim.analysis.sweeps import SweepSpec, run_sweep
from sim.analysis.sweeps.spec import traced
from sim.params import ParameterError

TRACE = {"t": [0.0, 0.5, 1.0], "theta_deg": [90.0, 95.0, 92.0]}


def test_a_trace_maps_the_models_trace_metric():
    spec = presets.get("fig6_4B").with_count(2)
    traced_spec = spec.with_trace(TRACE)
    want = [m.name for m in spec.model_spec.metrics if m.needs_trace]
    assert want and traced_spec.metric == want[0]
    assert traced_spec.trace() is not None and np.allclose(traced_spec.trace()[1], TRACE["theta_deg"])
    assert traced_spec.axes == spec.axes and traced_spec.fixed == spec.fixed
    # the dict form HTTP checks afterwards is the same switch
    assert SweepSpec.from_dict(traced(spec.to_dict(), TRACE)).metric == traced_spec.metric


def test_a_model_without_a_trace_metric_refuses_a_trace():
    name = next((n for n, s in models.MODELS.items() if s.sweepable and not any(m.needs_trace for m in s.metrics)),
                None)
    assert name is not None
    with pytest.raises(ParameterError) as e:
        traced({"model": name, "metric": "x"}, TRACE)
    assert e.value.field == "metric"


def test_an_unknown_model_is_left_to_the_specs_own_check():
    with pytest.raises(ParameterError) as e:
        SweepSpec.from_dict(traced({"model": "no_such_model", "metric": "x", "axes": []}, TRACE))
    assert e.value.field == "model"


def test_a_reading_sets_its_parameter_or_is_refused_by_name():
    spec = presets.get("fig6_4B").with_count(2)
    r = readings.BY_NAME["L_min/L_0"]
    assert spec.with_reading(r.name, 0.25).fixed[r.param] == 0.25
    with pytest.raises(ParameterError) as e:
        spec.with_reading(r.name, 7.0)
    assert e.value.field.startswith("reading.choice")
    with pytest.raises(ParameterError) as e:
        spec.with_reading("posture", "ours")  # a beetle parameter: the joint has none
    assert e.value.field == "reading.name"


def test_the_iso_line_is_the_declared_metrics_at_its_options_level():
    declared = [m for m in models.get("locust_joint").metrics if m.iso_option]
    assert [m.name for m in declared] == ["theta_peak"]
    spec = presets.get("fig6_4B").with_count(6)
    peak = [m for m in spec.model_spec.metrics if m.iso_option][0]
    spec = SweepSpec.from_dict({**spec.to_dict(), "metric": peak.name,
                                "metric_options": {peak.iso_option: 100.0}})
    out = run_sweep(spec).to_json()
    assert out["iso_line"]["metric"] == peak.name and out["iso_line"]["level"] == 100.0
    unset = run_sweep(SweepSpec.from_dict({**spec.to_dict(), "metric_options": {}})).to_json()
    assert "iso_line" not in unset


def test_a_metric_option_a_metric_declares_must_exist():
    from sim.contract import Metric
    with pytest.raises(ValueError, match="iso_option"):
        Metric(name="m", symbol="m", unit="1", description="d", iso_option="no_such_option",
               of_run=lambda run, ctx: 0.0)
