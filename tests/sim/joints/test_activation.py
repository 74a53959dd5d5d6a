"""Spike-to-activation model (thesis eqs. 4.19-4.21, sections 4.8 and 5.3.3)."""

import numpy as np
import pytest

from sim.joints.activation import ActivationParams, activation_trace, spike_train

ADAPTIVE = ActivationParams.table_5_3(adaptive=True)


def _relax_time(tr):
    """Time from the activation peak until A falls to 1/e of that peak [s]."""
    i = int(np.argmax(tr.A))
    below = np.nonzero(tr.A[i:] <= tr.A[i] / np.e)[0]
    assert below.size, "activation never relaxed to 1/e"
    return tr.t[i + below[0]] - tr.t[i]


@pytest.fixture(scope="module")
def one_spike():
    return activation_trace(spike_train(1, 20.0), 1.5, ADAPTIVE)


@pytest.fixture(scope="module")
def burst():
    return activation_trace(spike_train(5, 20.0), 2.5, ADAPTIVE)


def test_spike_train_times():
    """N spikes at F Hz are 1/F apart from the onset."""
    np.testing.assert_allclose(spike_train(5, 20.0, onset_s=0.1), [0.1, 0.15, 0.2, 0.25, 0.3])
    assert spike_train(0, 20.0).size == 0
    with pytest.raises(ValueError):
        spike_train(-1, 20.0)


def test_activation_stays_within_saturation_bounds(burst):
    """The leaky integrator with saturation keeps 0 <= A_m <= A_m,max (eq. 4.20)."""
    assert np.all(burst.A >= 0.0)
    assert np.all(burst.A <= ADAPTIVE.A_max)


def test_single_spike_keeps_deactivation_gain_near_one(one_spike):
    """Fig. 5.10A: after one spike g_a stays close to its initial value 1."""
    assert one_spike.g_a[-1] > 0.95


def test_burst_drops_deactivation_gain_to_about_0_3(burst):
    """Fig. 5.10A: five spikes at 20 Hz lower g_a to about 0.3."""
    assert 0.2 < burst.g_a[-1] < 0.4


def test_single_spike_relaxation_is_a_twitch(one_spike):
    """Section 5.3.3: C_a = 210 (ms) with g_a = 1 gives a twitch relaxation time of 175-250 ms."""
    assert 0.175 <= _relax_time(one_spike) <= 0.250


def test_relaxation_is_slower_after_burst(one_spike, burst):
    """The adaptive gain makes relaxation after a 20 Hz burst slower than after one spike."""
    assert _relax_time(burst) > 2.0 * _relax_time(one_spike)


def test_gain_frozen_while_activation_decays(one_spike, burst):
    """g_a is updated only while excited and rising; it is held during relaxation (sec. 4.8)."""
    for tr in (one_spike, burst):
        i = int(np.argmax(tr.A))
        assert np.all(np.diff(tr.A[i:]) <= 0.0)
        assert np.all(tr.g_a[i:] == tr.g_a[i])


def test_free_decay_rate_is_g_a_over_C_a(burst):
    """Without neural input A_m decays exponentially with time constant C_a / g_a (eq. 4.20)."""
    t_last = 0.2  # last spike of 5 at 20 Hz
    m = (burst.t > t_last + 0.4) & (burst.t < t_last + 1.5)
    slope = np.polyfit(burst.t[m], np.log(burst.A[m]), 1)[0]
    expected = -burst.g_a[-1] / (ADAPTIVE.C_a * ADAPTIVE.time_unit_s)
    assert slope == pytest.approx(expected, rel=1e-3)


def test_non_adaptive_gain_is_constant():
    """With adaptive=False the deactivation gain is exactly g_a = 1 throughout."""
    tr = activation_trace(spike_train(5, 20.0), 1.0, ActivationParams.table_5_3(adaptive=False))
    assert np.all(tr.g_a == 1.0)


def test_no_spikes_no_activation():
    """Without spikes the muscle stays inactive."""
    tr = activation_trace([], 0.2, ADAPTIVE)
    assert np.all(tr.A == 0.0)
    assert np.all(tr.U == 0.0)


def test_gain_sigmoid_limits():
    """Eq. 4.21: g_a -> g_a,max + g_a,off at low activation and -> g_a,off at high activation."""
    p = ADAPTIVE
    assert p.gain(-10.0) == pytest.approx(p.g_a_max + p.g_a_off)
    assert p.gain(10.0) == pytest.approx(p.g_a_off)
    assert p.gain(p.A_off) == pytest.approx(p.g_a_max / 2 + p.g_a_off)
