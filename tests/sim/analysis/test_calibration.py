"""Calibration: trace parsing rejects bad files; the differential-evolution fit recovers known
parameters from a noisy trace the model itself generated."""

import numpy as np
import pytest

from sim.analysis import calibration as C
from sim.params import ParameterError
from sim.joints.stimuli import Pulses

TRUTH = {"eta_a": 60.0, "eta_p": 2.5, "mu_j": 5.0, "gamma": 0.5, "J_hat": 1e-3}
STIM = Pulses(width=0.03)


@pytest.fixture(scope="module")
def noisy_trace():
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 0.8, 2e-3)
    clean = C.simulate_at(t, TRUTH, STIM)[0]
    return C.Trace(t=t, theta_deg=clean + rng.normal(0.0, 0.1, t.size))


@pytest.mark.slow
def test_fit_recovers_known_parameters(noisy_trace):
    """With the thesis's DE settings and a seed, the fit reaches the noise floor and recovers
    eta_p, gamma and J_hat. A pulse response identifies eta_a and mu_j only through the
    active drive eta_a mu_j / (1 + mu_j) (the terminal-velocity balance), which is checked."""
    fit = C.fit_single_mtu(noisy_trace, STIM, seed=3)
    assert fit.rmse < 0.12  # the added noise is 0.1 deg
    p = fit.params
    assert p["eta_p"] == pytest.approx(TRUTH["eta_p"], rel=0.02)
    assert p["gamma"] == pytest.approx(TRUTH["gamma"], rel=0.02)
    assert p["J_hat"] == pytest.approx(TRUTH["J_hat"], rel=0.15)
    drive = lambda q: q["eta_a"] * q["mu_j"] / (1 + q["mu_j"])  # noqa: E731
    assert drive(p) == pytest.approx(drive(TRUTH), rel=0.02)


@pytest.mark.slow
def test_fit_is_reproducible_with_a_seed_and_ensemble_keeps_the_best(noisy_trace):
    """The same seed gives the same answer; an ensemble of two keeps the better member."""
    kw = dict(maxiter=15, polish=False)
    a = C.fit_single_mtu(noisy_trace, STIM, seed=7, **kw)
    b = C.fit_single_mtu(noisy_trace, STIM, seed=7, **kw)
    assert a.params == b.params and a.sse == b.sse
    e = C.fit_single_mtu(noisy_trace, STIM, seed=7, ensemble=2, **kw)
    assert len(e.members) == 2 and e.sse == min(m[2] for m in e.members)


def test_rmse_against_the_generating_parameters_is_the_noise(noisy_trace):
    """RMSE (eq. 5.1) of the true model against the noisy trace is the noise level."""
    sim = C.simulate_at(noisy_trace.t, TRUTH, STIM)[0]
    assert np.sqrt(np.mean((sim - noisy_trace.theta_deg) ** 2)) == pytest.approx(0.1, rel=0.15)


@pytest.mark.parametrize("text,why", [
    ("time,angle\n", "two rows"),
    ("0,90\n0.1\n", "2 columns"),
    ("0,90\n0.1,abc\n", "not numbers"),
    ("0,90\n0,91\n", "increasing"),
    ("0,90\n0.1,nan\n", "finite"),
    (b"\xff\xfe", "UTF-8"),
    ("0,1\n" * 300_000, "larger than"),
])
def test_bad_traces_are_rejected_with_a_reason(text, why):
    with pytest.raises(ParameterError, match=why):
        C.load_trace_csv(text)


def test_trace_with_header_parses():
    tr = C.load_trace_csv("time_s,angle_deg\n0,90\n0.01,91.5\n0.02,92\n")
    np.testing.assert_allclose(tr.t, [0, 0.01, 0.02])
    np.testing.assert_allclose(tr.theta_deg, [90, 91.5, 92])
