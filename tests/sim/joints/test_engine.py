"""Batched JIT engine: accuracy, batching, stimuli, flags and validation."""

import math

import numpy as np
import pytest

from sim import flags as flag_codes
from sim.joints import engine, stimuli
from sim.joints.activation import ActivationParams, activation_trace, spike_train
from sim.params import ParameterError
from sim.joints.single_mtu import SingleMTUParams
from sim.joints.stimuli import NoStimulus, Pulses, Sampled, Sine, Spikes

REF = {"gamma": 1.0, "J_hat": 0.1, "mu_c": 1.0, "mu_m": 1.0}  # chapter 6 reference point
SINE = Sine(f_hat=1.0)


def _maxdiff_deg(a, b):
    return np.degrees(np.max(np.abs(a.theta - b.theta), axis=1))


def test_rk4_converges_at_fourth_order():
    """Halving the RK4 step shrinks the error ~16x, on cells of Fig. 6.4B where h_max sets the step."""
    p = {**REF, "eta_a": [0.1, 10.0, 100.0], "eta_j": [0.01, 1.0, 1.0]}
    fine = engine.simulate_batch("antagonistic", p, SINE, 5.0, dt_out=1e-2, h_max=1e-4, safety=0.05)
    errs = []
    for h in (1e-2, 5e-3, 2.5e-3, 1.25e-3):
        tr = engine.simulate_batch("antagonistic", p, SINE, 5.0, dt_out=1e-2, h_max=h)
        np.testing.assert_allclose(tr.steps, h)
        errs.append(_maxdiff_deg(tr, fine))
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all(ratios > 12.0) and np.all(ratios < 20.0), ratios


def test_default_step_matches_fine_reference():
    """Default and preset RK4 steps agree with a converged run to 0.05 deg on Fig. 6.4B cells, stiff ones included."""
    p = {**REF, "eta_a": [0.1, 10.0, 1000.0, 1e4, 1e4], "eta_j": [0.01, 1.0, 100.0, 0.01, 100.0]}
    fine = engine.simulate_batch("antagonistic", p, SINE, 5.0, dt_out=5e-3, h_max=1e-4, safety=0.05)
    prev = np.inf
    for h in (5e-3, None, 1e-3):
        tr = engine.simulate_batch("antagonistic", p, SINE, 5.0, dt_out=5e-3, h_max=h)
        err = _maxdiff_deg(tr, fine)
        assert np.all(err < 0.05), (h, err)
        assert np.all(err <= prev * (1 + 1e-6))
        prev = err


def test_euler_at_thesis_step_converges_to_rk4():
    """Explicit Euler at 0.1 ms (= 1e-4 tau, the thesis method) matches RK4 to 0.1 deg on a soft cell."""
    p = {**REF, "eta_a": 10.0, "eta_j": 1.0}
    rk = engine.simulate_batch("antagonistic", p, SINE, 5.0, dt_out=1e-2)
    eu = engine.simulate_batch("antagonistic", p, SINE, 5.0, dt_out=1e-2, scheme="euler", h_max=1e-4)
    np.testing.assert_allclose(eu.steps, 1e-4)
    assert _maxdiff_deg(eu, rk)[0] < 0.1


def test_stiff_euler_cell_is_flagged_not_raised():
    """Table 5.1 (J_hat = 1e-4) under Euler at h = 1e-3 blows up: flagged NONFINITE (or UNBOUNDED), not raised."""
    p = SingleMTUParams.table_5_1().as_dict()
    # The widest declared valid range: the valid range cannot be opened to +-inf, so a run that
    # blows up is flagged whatever the range (unbounded once it passes +-360 deg, or nonfinite).
    widest = {"valid_min_deg": -360.0, "valid_max_deg": 360.0}
    for extra in ({}, widest):
        tr = engine.simulate_batch("single_mtu", {**p, **extra}, Pulses(), 1.0, scheme="euler", h_max=1e-3)
        assert int(tr.flags[0]) in {flag_codes.NONFINITE, flag_codes.UNBOUNDED}
        assert np.isnan(tr.theta[0, -1]) and np.isnan(tr.omega[0, -1])
    rk = engine.simulate_batch("single_mtu", p, Pulses(), 1.0)  # the adaptive RK4 step is stable
    assert rk.flags[0] == flag_codes.OK


def test_batch_equals_separate_runs():
    """Cells are independent: a batch of 5 different cells equals 5 single-cell runs exactly."""
    cells = {"eta_a": [0.5, 10.0, 100.0, 1000.0, 50.0], "eta_j": [0.1, 1.0, 10.0, 0.5, 3.0],
             "mu_m": [1.0, 0.5, 2.0, 1.0, 1.0], "theta0_deg": [90.0, 100.0, 80.0, 120.0, 60.0],
             "J_hat": [0.1, 0.01, 1.0, 0.1, 0.3]}
    batch = engine.simulate_batch("antagonistic", {**REF, **cells}, SINE, 2.0)
    for i in range(5):
        one = engine.simulate_batch("antagonistic", {**REF, **{k: v[i] for k, v in cells.items()}}, SINE, 2.0)
        assert one.steps[0] == batch.steps[i]
        np.testing.assert_array_equal(one.theta[0], batch.theta[i])
        np.testing.assert_array_equal(one.omega[0], batch.omega[i])


def test_stimulus_axis_batch_equals_separate_runs():
    """A stimulus field given per cell (f_hat array) runs each cell at its own frequency."""
    f = np.array([0.3, 1.0, 3.0])
    batch = engine.simulate_batch("antagonistic", REF, Sine(f_hat=f), 1.0)
    for i in range(3):
        one = engine.simulate_batch("antagonistic", REF, Sine(f_hat=float(f[i])), 1.0)
        np.testing.assert_array_equal(one.theta[0], batch.theta[i])


def test_engine_activation_matches_numpy_stimulus():
    """The JIT kernel's activation equals stimuli.activation_of (the dimensional reference's) for pulses and sines."""
    t = np.random.default_rng(0).uniform(0, 2, 400)
    for stim in (Pulses(amplitude=0.7, width=0.07, count=3, rate=4.0, onset=0.2),
                 Pulses(width=0.1, count=2, rate=3.0, target="fl"),
                 Sine(amplitude=0.8, f_hat=1.7, phase=0.4, onset=0.3),
                 Sine(f_hat=2.0, shape="rectified")):
        kind, S, samp_t, samp_a = stimuli.kernel_inputs(stim, 1, 2.0)
        a_fl, a_ext = stimuli.activation_of(stim, t)
        got = np.array([engine._activation(kind, S[0], x, samp_t, samp_a, 0) for x in t])
        np.testing.assert_allclose(got[:, 0], a_fl, atol=1e-12)
        np.testing.assert_allclose(got[:, 1], a_ext, atol=1e-12)


@pytest.mark.parametrize("scheme", ["rk4", "imex"])
def test_a_sine_from_t0_advanced_by_rotation_equals_the_sine_evaluated_each_step(scheme):
    """A sine that starts at t = 0 does not go through _activation in the kernel: it is advanced
    by rotation (the test above covers _activation only). The same sine, started an
    indistinguishable 1e-300 later, is evaluated afresh at each step: both runs agree."""
    # L_min/L_0 = 0.5 keeps the fastest, strongest drive inside [0, 180] deg (at the default
    # 0.05 it overshoots past full extension and the run is cut off): a bounded run to compare.
    p = {**REF, "eta_a": [1.0, 30.0, 100.0], "lmin_ratio": 0.5}
    f = np.array([0.3, 1.7, 3.0])
    rotated = engine.simulate_batch("antagonistic", p, Sine(f_hat=f, shape="rectified"), 3.0, scheme=scheme)
    evaluated = engine.simulate_batch("antagonistic", p, Sine(f_hat=f, shape="rectified", onset=1e-300), 3.0,
                                      scheme=scheme)
    assert list(rotated.flags) == [engine.OK] * 3 and np.ptp(rotated.theta_deg, axis=1).min() > 10.0  # driven
    np.testing.assert_allclose(rotated.theta, evaluated.theta, rtol=0, atol=1e-10)
    assert not np.array_equal(rotated.theta, evaluated.theta)  # two paths, not one


def test_spikes_stimulus_is_its_activation_trace():
    """A Spikes stimulus drives the extensor with the activation of eqs. 4.19-4.21."""
    act = ActivationParams.table_5_3()
    p = SingleMTUParams.table_5_1().as_dict()
    a = engine.simulate_batch("single_mtu", p, Spikes(count=2, rate=20.0, activation=act), 0.3)
    tr = activation_trace(spike_train(2, 20.0), 0.3, act)
    b = engine.simulate_batch("single_mtu", p, Sampled(t=tr.t, a_ext=tr.A), 0.3)
    np.testing.assert_array_equal(a.theta, b.theta)
    assert np.ptp(a.theta_deg) > 1.0


def test_range_of_motion_stops_hold_the_joint():
    """Inelastic stops at theta_min/theta_max keep the angle inside them."""
    tr = engine.simulate_batch("antagonistic", {**REF, "theta_min_deg": 75.0, "theta_max_deg": 100.0}, SINE, 3.0)
    assert tr.flags[0] == flag_codes.OK
    assert tr.theta_deg.max() == pytest.approx(100.0) and tr.theta_deg.min() == pytest.approx(75.0)


def test_unstable_cells_are_flagged_with_nan_trajectories():
    """Strongly driven cells (mu_c = 50, eta_a = 1e4) leaving the valid angles are flagged, end in NaN, don't raise."""
    # With L_min = 0 the MTU can pull past 180 deg; with L_min/L_0 = 0.5 the same cells stay bounded.
    p = {**REF, "mu_c": 50.0, "eta_a": 1e4, "eta_j": [0.01, 0.1, 0.01, 0.1], "lmin_ratio": [0.0, 0.0, 0.5, 0.5]}
    tr = engine.simulate_batch("antagonistic", p, SINE, 3.0, dt_out=5e-3, h_max=5e-3)
    assert set(tr.flags.tolist()) <= set(flag_codes.FLAG_NAMES)
    assert np.any(tr.flags == flag_codes.UNBOUNDED)
    bad = np.isin(tr.flags, (flag_codes.NONFINITE, flag_codes.UNBOUNDED))
    assert np.all(np.isnan(tr.theta[bad, -1]))
    assert np.all(np.isfinite(tr.theta[~bad]))
    # before the exit every sample of a flagged cell lies in the valid range
    for row in tr.theta_deg[bad]:
        inside = row[np.isfinite(row)][:-1]
        assert np.all((inside >= 0.0) & (inside <= 180.0))


@pytest.mark.parametrize("params,field", [
    ({"eta_j": -1.0}, "eta_j"),
    ({"eta_a": math.nan}, "eta_a"),
    ({"J_hat": 0.0}, "J_hat"),
    ({"mu_m": [1.0, -2.0]}, "mu_m"),
    ({"stiffness": 1.0}, "stiffness"),
    ({"theta_min_deg": 100.0, "theta_max_deg": 90.0}, "theta_min_deg"),
    ({"eta_a": [1.0, 2.0], "eta_j": [1.0, 2.0, 3.0]}, "params"),
    ({"length_convention": "sideways"}, "length_convention"),
])
def test_invalid_parameters_raise_named_error(params, field):
    """Out-of-range, NaN, unknown or mismatched parameters raise ParameterError naming the field."""
    with pytest.raises(ParameterError) as e:
        engine.simulate_batch("antagonistic", params, SINE, 0.1)
    assert e.value.field == field


def test_invalid_run_settings_raise_named_error():
    """Unknown model or scheme and non-positive durations are refused, not run."""
    for kwargs, field in (({"model": "tripod"}, "model"), ({"scheme": "leapfrog"}, "scheme"),
                          ({"duration": -1.0}, "duration"), ({"dt_out": 0.0}, "dt_out")):
        args = {"model": "antagonistic", "duration": 1.0, **kwargs}
        model, duration = args.pop("model"), args.pop("duration")
        with pytest.raises(ParameterError) as e:
            engine.simulate_batch(model, {}, NoStimulus(), duration, **args)
        assert e.value.field == field
    with pytest.raises(ParameterError) as e:
        Sine(f_hat=0.0)
    assert e.value.field == "f_hat"


def test_imex_converges_to_rk4_at_first_order():
    """The semi-implicit scheme converges to RK4 at first order under a smooth drive, and stays
    stable for J_hat = 1e-5 at the thesis's 1e-4 step, where explicit Euler blows up."""
    from sim.joints.stimuli import Sine
    p = {"J_hat": 1e-3, "eta_p": 3.0, "gamma": 0.4}
    ref = engine.simulate_batch("single_mtu", p, Sine(f_hat=2.0, amplitude=0.8), 1.0, dt_out=1e-3)
    errs = []
    for h in (2e-4, 1e-4, 5e-5):
        im = engine.simulate_batch("single_mtu", p, Sine(f_hat=2.0, amplitude=0.8), 1.0, dt_out=1e-3,
                                   scheme="imex", h_max=h)
        errs.append(np.abs(im.theta - ref.theta).max())
    assert errs[0] > errs[1] > errs[2]
    assert 1.6 < errs[0] / errs[1] < 2.5 and 1.6 < errs[1] / errs[2] < 2.5
    stiff = {"J_hat": 1e-5, "mu_j": 20.0}
    im = engine.simulate_batch("single_mtu", stiff, Sine(f_hat=2.0), 0.5, scheme="imex", h_max=1e-4)
    eu = engine.simulate_batch("single_mtu", stiff, Sine(f_hat=2.0), 0.5, scheme="euler", h_max=1e-4)
    assert im.flags[0] == flag_codes.OK and eu.flags[0] != flag_codes.OK
