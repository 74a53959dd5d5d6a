"""Metrics of chapters 5 and 6 on analytic traces."""

import math

import numpy as np
import pytest

from sim import flags as flag_codes
from sim.joints import measures as metrics

from sim.joints import engine

AMP = math.radians(30.0)


def sampled_sine(dt=0.01, phase=0.123, f=1.0, duration=3.0, offset=math.pi / 2):
    t = np.arange(0.0, duration + dt / 2, dt)
    return t, offset + AMP * np.sin(2 * np.pi * f * t + phase)


def test_theta_peak_refines_between_samples():
    """The parabolic refinement finds a sine peak lying between samples to 1e-4 deg (the raw maximum is off more)."""
    phase = 2 * np.pi * 0.0155  # first peak at t = 0.2345, midway between samples
    t, th = sampled_sine(dt=0.01, phase=phase)
    exact = math.degrees(math.pi / 2 + AMP)
    assert abs(math.degrees(th.max()) - exact) > 1e-2
    assert metrics.theta_peak(t, th)[0] == pytest.approx(exact, abs=1e-4)
    t_peak = 0.2345
    assert metrics.time_of_peak(t, th)[0] % 1.0 == pytest.approx(t_peak, abs=1e-4)  # any period


def test_peak_velocity_of_sine():
    """Largest |omega| of A sin(2 pi f t) is 2 pi f A (in deg per time unit)."""
    t = np.arange(0.0, 2.0, 0.005)
    omega = 2 * np.pi * 2.0 * AMP * np.cos(2 * np.pi * 2.0 * t + 0.3)
    assert metrics.peak_velocity(t, omega)[0] == pytest.approx(math.degrees(4 * np.pi * AMP), rel=1e-6)


def test_extremes_and_p2p_of_steady_sine():
    """theta_p2p of a steady sine is 2A with extremes rest +/- A; the cell is periodic (OK)."""
    t, th = sampled_sine(dt=0.005, f=2.0, duration=3.0)
    p2p, ext, fl, flags = metrics.theta_p2p(t, th, 0.5)
    assert flags[0] == flag_codes.OK
    assert p2p[0] == pytest.approx(60.0, abs=1e-4)
    assert ext[0] == pytest.approx(120.0, abs=1e-4) and fl[0] == pytest.approx(60.0, abs=1e-4)
    e2, f2 = metrics.extremes(t, th, start=1.0)
    assert e2[0] == pytest.approx(ext[0]) and f2[0] == pytest.approx(fl[0])


def test_growing_oscillation_is_not_periodic():
    """A still-growing oscillation is NOT_PERIODIC; a run shorter than the analysed cycles is UNDEFINED."""
    t = np.arange(0.0, 4.0, 0.005)
    th = math.pi / 2 + 0.1 * t * np.sin(2 * np.pi * t)
    assert metrics.theta_p2p(t, th, 1.0)[3][0] == flag_codes.NOT_PERIODIC
    assert metrics.theta_p2p(t, th, 3.0)[3][0] == flag_codes.UNDEFINED


def test_rmse_against_itself_and_shifted_trace():
    """RMSE (eq. 5.1) of a trace against itself is 0 and against a copy shifted by c degrees is |c|."""
    t, th = sampled_sine()
    deg = np.degrees(th)
    assert metrics.rmse(t, th, t, deg)[0] == pytest.approx(0.0, abs=1e-12)
    assert metrics.rmse(t, th, t, deg + 2.5)[0] == pytest.approx(2.5, rel=1e-12)
    # reference samples outside the simulated time are ignored
    assert metrics.rmse(t, th, np.append(t, 99.0), np.append(deg, 1e6))[0] == pytest.approx(0.0, abs=1e-12)


def test_tau_relax_of_exponential_is_its_time_constant():
    """For theta_rest + d exp(-t/T) the 1/e relaxation time is T, from the start or from the peak."""
    T = 0.37
    t = np.arange(0.0, 3.0, 1e-3)
    th = np.stack([1.0 + 0.5 * np.exp(-t / T), 1.0 - 0.2 * np.exp(-t / 0.8)])
    tau, flags = metrics.tau_relax(t, th, 1.0)
    assert np.all(flags == flag_codes.OK)
    np.testing.assert_allclose(tau, [T, 0.8], rtol=1e-5)
    # a rise before the decay: measured from the peak deviation
    rise = np.where(t < 0.5, 1.0 + t, 1.5 * np.ones_like(t))
    decay = np.where(t < 0.5, rise, 1.0 + 0.5 * np.exp(-(t - 0.5) / T))
    tau_p, _ = metrics.tau_relax(t, decay, 1.0, start="peak")
    assert tau_p[0] == pytest.approx(T, rel=1e-4)


def test_tau_relax_settle_counts_ringing():
    """mode='settle' is the last time the deviation exceeds 1/e (ringing counts); mode='first' the first crossing."""
    t = np.arange(0.0, 10.0, 1e-3)
    th = np.exp(-t / 3.0) * np.cos(2 * np.pi * t)
    first, _ = metrics.tau_relax(t, th, 0.0, mode="first")
    settle, flags = metrics.tau_relax(t, th, 0.0, mode="settle")
    assert flags[0] == flag_codes.OK
    assert first[0] < 0.25 < 2.5 < settle[0] <= 3.0


def test_tau_relax_undefined_when_level_never_reached():
    """A deviation that never decays to 1/e gives NaN and the UNDEFINED flag."""
    t = np.arange(0.0, 1.0, 1e-3)
    th = np.stack([1.2 + 0.0 * t, 1.0 + 0.5 * np.exp(-t / 10.0)])
    tau, flags = metrics.tau_relax(t, th, 1.0)
    assert np.all(np.isnan(tau))
    assert np.all(flags == flag_codes.UNDEFINED)


def test_nan_samples_are_ignored_by_extremes():
    """Cells stopped by the engine (NaN after the stop) still report extremes of what was run."""
    t, th = sampled_sine(dt=0.005)
    th = th.copy()
    th[len(t) // 2:] = np.nan
    # the 1.5 s run holds a whole period: its peak is the sine's, rest + A, refined between samples
    peak = metrics.theta_peak(t, th)[0]
    assert peak == pytest.approx(math.degrees(math.pi / 2 + AMP), abs=1e-3)
    assert peak >= math.degrees(np.nanmax(th))
    lower = th.copy()
    lower[: len(t) // 2] = math.pi / 2 + 0.5 * (lower[: len(t) // 2] - math.pi / 2)  # half the amplitude
    assert metrics.theta_peak(t, lower)[0] == pytest.approx(math.degrees(math.pi / 2 + AMP / 2), abs=1e-3)
    assert np.isnan(metrics.theta_peak(t, np.full_like(t, np.nan))[0])
