"""Stimuli as the engine sees them: the beetle profile of Fig. 7.3B."""

import numpy as np
import pytest

import sim
from sim.data import optimised_profile
from sim.joints.stimuli import BeetleProfile, activation_of, build


def test_beetle_profile_repeats_the_stored_knots_each_stride():
    knots = np.asarray(optimised_profile()["knots"])[2, 1]  # hind pair, FeTi: (flexor, extensor)
    stim = build("beetle_profile", {"f_hat": 2.0})
    n = knots.shape[-1]
    t = np.r_[np.arange(n) / (n * 2.0), 0.5 + np.arange(n) / (n * 2.0)]  # knot times of two strides
    a_fl, a_ext = activation_of(stim, t, duration=1.0)
    assert a_fl == pytest.approx(np.tile(knots[0], 2), abs=1e-12)
    assert a_ext == pytest.approx(np.tile(knots[1], 2), abs=1e-12)
    half = activation_of(BeetleProfile(amplitude=0.5), t, duration=1.0)
    assert half[1] == pytest.approx(0.5 * activation_of(BeetleProfile(), t, duration=1.0)[1])


def test_the_antagonistic_joint_runs_on_the_profile_and_a_sweep_measures_its_p2p():
    r = sim.run("antagonistic", {"eta_a": 500, "eta_j": 5}, {"kind": "beetle_profile"})
    assert np.ptp(r.theta_deg) > 1.0
    m = sim.run_sweep(sim.preset("fig7_3B").with_count(3))
    assert np.all(np.isfinite(m.values)) and m.values.max() > 1.0
