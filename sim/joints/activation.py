"""Muscle activation from motor-neuron spikes: thesis eqs. 4.19-4.21 (section 4.8).

Each spike at t_i adds an alpha-kernel response (eq. 4.19)
    U(t) = sum_{t_i < t} ((t - t_i)/tau_s) exp(1 - (t - t_i)/tau_s),
which a leaky integrator with saturation turns into the activation A_m (eq. 4.20)
    C_a dA_m/dt = -g_a A_m + g_u U (A_m,max - A_m).
With ``adaptive=True`` the deactivation gain follows the sigmoid of eq. 4.21,
    g_a(A_m) = g_a,max / (1 + exp(S (A_m - A_m,off))) + g_a,off,
updated only while the muscle is excited (U above ``excitation_threshold`` and A_m
rising) and held at its last value during relaxation.

Time unit: the thesis gives tau_s = 7.1 and C_a = 210 without a unit; C_a / g_a is
said to be a twitch relaxation time of 175-250 ms (section 5.3.3), so the model's time
is in milliseconds (``time_unit_s = 1e-3``). Inputs and outputs of this module are in
seconds; the conversion happens in one place, :func:`activation_trace`.
The four sigmoid constants of eq. 4.21 are not given in the thesis; the defaults
are chosen (docs/model.md) so that g_a stays near 1 after one spike and falls to about
0.3 after five spikes at 20 Hz, the values read off Fig. 5.10A.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from sim.lazy import njit

from sim.data.thesis import TABLE_5_3
from sim.params import ParameterError, Validated, param

#: Most integration steps of one activation trace (its step is tau_s / 50, at most 0.1 ms):
#: 10 million steps keep a trace's four arrays within a few hundred MB.
MAX_STEPS = 1e7


@dataclass(frozen=True, kw_only=True)
class ActivationParams(Validated):
    """Parameters of the spike-to-activation model (Table 5.3 defaults)."""

    C_a: float = param(TABLE_5_3.C_a, symbol="C_a", unit="ms", lo=0.0, lo_open=True,
                       doc="activation capacity constant (Table 5.3)")
    g_a: float = param(1.0, symbol="g_a", unit="1", lo=0.0,
                       doc="deactivation gain when not adaptive; initial gain when adaptive")
    g_u: float = param(TABLE_5_3.g_u, symbol="g_u", unit="1", lo=0.0,
                       doc="neuromuscular transmission gain (Table 5.3)")
    tau_s: float = param(TABLE_5_3.tau_s, symbol="τ_s", unit="ms", lo=0.0, lo_open=True,
                         doc="time scale of the alpha-kernel spike response (Table 5.3)")
    A_max: float = param(1.0, symbol="A_m,max", unit="1", lo=0.0, lo_open=True,
                         doc="saturation level of the activation")
    adaptive: bool = param(False, symbol="adaptive", doc="adaptive deactivation gain (eq. 4.21) on or off")
    g_a_max: float = param(0.72, symbol="g_a,max", unit="1", lo=0.0,
                           doc="adaptive part of the deactivation gain (eq. 4.21)")
    S_ga: float = param(30.0, symbol="S_ga", unit="1", lo=0.0,
                        doc="steepness of the g_a(A_m) sigmoid (eq. 4.21)")
    A_off: float = param(0.68, symbol="A_m,off", unit="1",
                         doc="activation at which g_a drops (eq. 4.21)")
    g_a_off: float = param(0.28, symbol="g_a,off", unit="1", lo=0.0,
                           doc="lower bound of the deactivation gain (eq. 4.21)")
    excitation_threshold: float = param(1e-3, symbol="U_thr", unit="1", lo=0.0,
                                        doc="U above which the muscle counts as excited")
    time_unit_s: float = param(1e-3, symbol="t_unit", unit="s", lo=0.0, lo_open=True,
                               doc="time unit of tau_s and C_a (thesis: ms)")

    @classmethod
    def table_5_3(cls, *, adaptive: bool = True) -> "ActivationParams":
        """Table 5.3 (neuromechanical locust joint), with the adaptive gain of section 5.3.3."""
        return cls(C_a=TABLE_5_3.C_a, g_a=TABLE_5_3.g_a, g_u=TABLE_5_3.g_u, tau_s=TABLE_5_3.tau_s, adaptive=adaptive)

    @classmethod
    def table_5_3_infos(cls) -> dict:
        """The parameters under their own names with Table 5.3's values as defaults: the
        activation of every spiking run (the locust joint, the spikes stimulus)."""
        from sim.params import infos, renamed
        return renamed(infos(cls), defaults=cls.table_5_3().as_dict())

    def gain(self, A):
        """g_a(A_m) of eq. 4.21 (numpy-vectorised)."""
        return self.g_a_max / (1.0 + np.exp(self.S_ga * (np.asarray(A) - self.A_off))) + self.g_a_off


@njit(cache=True)
def _alpha_drive(t, spikes, tau_s):
    u = 0.0
    for ti in spikes:
        if ti < t:
            x = (t - ti) / tau_s
            u += x * math.exp(1.0 - x)
    return u


@njit(cache=True)
def _integrate(t, spikes, C_a, g_a0, g_u, tau_s, A_max, adaptive, g_max, S, A_off, g_off, u_thr):
    n = t.shape[0]
    A = np.zeros(n)
    G = np.zeros(n)
    U = np.zeros(n)
    a = 0.0
    g = g_a0
    G[0] = g
    for i in range(n - 1):
        h = t[i + 1] - t[i]
        # Heun's method: the alpha kernel is smooth and h is a fraction of tau_s.
        u0 = _alpha_drive(t[i], spikes, tau_s)
        u1 = _alpha_drive(t[i + 1], spikes, tau_s)
        U[i] = u0
        k1 = (-g * a + g_u * u0 * (A_max - a)) / C_a
        ap = a + h * k1
        k2 = (-g * ap + g_u * u1 * (A_max - ap)) / C_a
        a_new = a + 0.5 * h * (k1 + k2)
        if adaptive and u1 > u_thr and a_new > a:
            g = g_max / (1.0 + math.exp(S * (a_new - A_off))) + g_off
        a = a_new
        A[i + 1] = a
        G[i + 1] = g
    U[n - 1] = _alpha_drive(t[n - 1], spikes, tau_s)
    return A, G, U


@dataclass(frozen=True)
class ActivationTrace:
    """Activation over time: ``t`` [s], ``A`` [1], gain ``g_a`` [1], drive ``U`` [1]."""

    t: np.ndarray
    A: np.ndarray
    g_a: np.ndarray
    U: np.ndarray


def activation_trace(spike_times_s, duration_s: float, p: ActivationParams = ActivationParams(),
                     dt_s: float | None = None) -> ActivationTrace:
    """Integrate eqs. 4.19-4.21 for spikes at ``spike_times_s`` [s] over ``duration_s`` [s]."""
    unit = p.time_unit_s
    if dt_s is None:
        dt_s = min(p.tau_s * unit / 50.0, 1e-4)
    steps = duration_s / dt_s
    if steps > MAX_STEPS:
        raise ParameterError("tau_s", f"τ_s = {p.tau_s:g} x {unit:g} s asks for steps of {dt_s:.3g} s: "
                                      f"{steps:.3g} steps over {duration_s:g} s, at most {MAX_STEPS:.0e}")
    n = max(2, int(math.ceil(steps)) + 1)
    t = np.linspace(0.0, duration_s, n)
    spikes = np.asarray(spike_times_s, dtype=float) / unit
    A, G, U = _integrate(t / unit, spikes, p.C_a, p.g_a, p.g_u, p.tau_s, p.A_max, p.adaptive,
                         p.g_a_max, p.S_ga, p.A_off, p.g_a_off, p.excitation_threshold)
    return ActivationTrace(t=t, A=A, g_a=G, U=U)


def spike_train(count: int, rate_hz: float, onset_s: float = 0.0) -> np.ndarray:
    """Times [s] of ``count`` spikes at ``rate_hz`` starting at ``onset_s``."""
    if count < 0:
        raise ValueError("count must be >= 0")
    if count > 1 and rate_hz <= 0:
        raise ValueError("rate_hz must be > 0 for more than one spike")
    period = 1.0 / rate_hz if count > 1 else 0.0
    return onset_s + period * np.arange(count)
