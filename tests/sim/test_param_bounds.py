"""The declared ranges refuse values whose products overflow the engine (sim.params'
engine bounds): every numeric parameter, option and stimulus parameter of every model has a
finite range, the issue's overflowing requests are refused naming their field, and each
parameter alone at either end of its range (the others at their defaults) leaves the joint
engines' arithmetic finite: their step size and step count, the torque and the activation.
Combinations of several values at their bounds can still overflow; those runs are flagged
(tests/sim/joints/test_overflow.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim import models
from sim.joints import engine
from sim.joints.stimuli import activation_of, kernel_inputs
from sim.params import MAGNITUDE_MAX, POSITIVE_MIN, ParameterError
from sim.requests import Limits, RunRequest

INT64_MAX = 2 ** 63 - 1


def _declared(spec):
    """(where, name, info) of every numeric declaration a request to ``spec`` can set."""
    out = [("params", k, i) for k, i in spec.params.items()]
    out += [("options", k, i) for k, i in spec.option_infos.items()]
    out += [(f"stimulus {kind}", k, i) for kind in spec.stimuli for k, i in spec.stimulus_infos(kind).items()]
    return [(w, k, i) for w, k, i in out if i.numeric]


@pytest.mark.parametrize("name", list(models.MODELS))
def test_every_numeric_declaration_has_a_finite_range(name):
    for where, k, info in _declared(models.MODELS[name]):
        if info.allow_inf:  # an angle limit: infinity means "no limit", and it only compares
            continue
        assert math.isfinite(info.lo) and math.isfinite(info.hi), (where, k, info.lo, info.hi)
        assert -MAGNITUDE_MAX <= info.lo <= info.hi <= MAGNITUDE_MAX, (where, k)
        assert not (info.lo_open and info.lo == 0), (where, k)  # strictly positive: >= POSITIVE_MIN
        public = info.public()
        assert public["min"] == info.lo and public["max"] == info.hi  # what /api/models lists


@pytest.mark.parametrize("body, field", [
    ({"params": {"eta_a": 1e308, "eta_j": 1}, "stimulus": {"kind": "sine", "f_hat": 1}}, "params.eta_a"),
    ({"params": {"eta_a": 1, "eta_j": 1}, "stimulus": {"kind": "sine", "f_hat": 1e308}}, "stimulus.f_hat"),
    ({"params": {"J_hat": 1e-300}, "stimulus": {"kind": "sine", "f_hat": 1}}, "params.J_hat"),
])
def test_the_issues_overflowing_requests_are_refused_naming_the_field(body, field):
    with pytest.raises(ParameterError) as e:
        RunRequest.parse({"model": "antagonistic", "duration": 5, **body}, Limits())
    assert e.value.field == field
    assert e.value.reason.startswith((f"must be <= {MAGNITUDE_MAX:g}", f"must be >= {POSITIVE_MIN:g}")), e.value.reason


def _extremes(spec, kinds):
    """(params, stimulus kind, stimulus values) with one declaration at one end of its range."""
    for k, info in spec.params.items():
        if info.numeric and not info.allow_inf:
            for v in (info.lo, info.hi):
                yield {k: v}, "sine", {}
    for kind in kinds:
        for k, info in spec.stimulus_infos(kind).items():
            if info.numeric:
                for v in (info.lo, info.hi):
                    yield {}, kind, {k: v}


def _engine_case(model, params, kind, stim_values):
    """(the stimulus, the full parameter arrays), or None where a whole-set rule refuses them."""
    try:
        stimulus = models.MODELS[model].build_stimulus(kind, stim_values)
        _, full = engine.pack_params(model, params, 1)
    except ParameterError:
        return None
    return stimulus, full


@pytest.mark.parametrize("model", ["single_mtu", "antagonistic"])
def test_one_value_at_its_bound_leaves_the_engines_arithmetic_finite(model):
    """The engine's step h = min(h_max, safety / rho) and its count per output sample, and the
    torque and activation at the initial state, for each declaration at each end of its range:
    no step count past a 64-bit integer, no torque past float64."""
    duration, dt_out = 5.0, 1e-3
    checked = 0
    with np.errstate(over="raise", invalid="raise"):
        for params, kind, stim_values in _extremes(models.MODELS[model], ("sine", "pulse")):
            case = _engine_case(model, params, kind, stim_values)
            if case is None:
                continue
            stimulus, full = case
            code, S, samp_t, _ = kernel_inputs(stimulus, 1, duration)
            n_sub, h = engine.step_sizes(model, full, S, code, samp_t, dt_out, "rk4",
                                         engine.H_MAX_DEFAULT, engine.SAFETY_DEFAULT)
            where = (params, kind, stim_values)
            assert np.all(np.isfinite(h) & (h > 0)), where
            assert 1 <= int(n_sub[0]) and float(n_sub[0]) * round(duration / dt_out) < INT64_MAX, where
            t = np.array([0.0, 0.5 * duration])
            _, a_ext = activation_of(stimulus, t, duration)
            theta = np.radians(np.full(2, float(np.atleast_1d(full["theta0_deg"])[0])))
            torque = engine.net_torque(model, params, theta, np.zeros(2), np.ones(2), np.ones(2))
            assert np.all(np.isfinite(torque)) and np.all(np.isfinite(a_ext)), where
            checked += 1
    assert checked >= 38  # every parameter and stimulus parameter at both ends (none refused as a set)


@pytest.mark.parametrize("model", ["single_mtu_dimensional", "antagonistic_dimensional"])
def test_one_physical_value_at_its_bound_leaves_the_torque_finite(model):
    """The dimensional joints: the physical torque (eqs. 4.5, 4.7) at the initial angle with
    full activation, and the link's inertia, for each parameter at each end of its range."""
    from sim.joints import antagonistic, single_mtu
    spec = models.MODELS[model]
    checked = 0
    with np.errstate(over="raise", invalid="raise"):
        for params, _, _ in _extremes(spec, ()):
            try:
                q, joint = spec.build(params)
            except ParameterError:
                continue
            theta = np.radians(np.array([joint.theta0_deg]))
            if model == "single_mtu_dimensional":
                torque = single_mtu.torque_physical(q, joint, theta, np.zeros(1), np.ones(1))
            else:
                torque = antagonistic.torque_physical(q, joint, theta, np.zeros(1), np.ones(1), np.ones(1))
            assert np.all(np.isfinite(torque)) and math.isfinite(q.J) and q.J > 0, params
            checked += 1
    assert checked >= 20
