"""Plain reference integrators, independent of the JIT engine.

* :func:`simulate_dimensional` integrates the *dimensional* equations 4.5 and 4.7 in
  physical time with numpy (classical RK4, fixed step). It shares no code with the
  nondimensional kernels except the MTU force laws of eqs. 4.1-4.3, so agreement
  between the two is a real test of the nondimensionalisation.
* :func:`euler_antagonistic` is the thesis's method (section 4.5): one trajectory at a
  time, plain Python, explicit Euler at 0.1 ms. The benchmark times it.
"""

from __future__ import annotations

import math

import numpy as np
from dataclasses import dataclass

from sim.joints import antagonistic, single_mtu
from sim.joints.joint import JointCommon, stop_rad
from sim.joints.stimuli import Stimulus, activation_of
from sim.params import Validated, param


@dataclass(frozen=True, kw_only=True)
class ReferenceOptions(Validated):
    """How a dimensional run is integrated and sampled (times in s)."""

    dt_out: float = param(1e-3, symbol="Δt_out", unit="s", lo=0.0, lo_open=True, doc="output interval")
    substeps: int = param(20, symbol="n_sub", lo=1, hi=1000, doc="RK4 steps per output interval")


def simulate_dimensional(q, joint: JointCommon, stimulus: Stimulus, duration_s: float,
                         dt_out_s: float, substeps: int = 10):
    """Integrate a physical joint (:class:`SingleMTUPhysical` or :class:`AntagonisticPhysical`).

    ``joint`` gives the rest angle, initial state (omega0 read as rad/s), length convention
    and range-of-motion stops (perfectly inelastic, applied after every step as in the
    engine); stimulus times are seconds. Returns (t [s], theta [rad], omega [rad/s]).
    """
    n_out = int(round(duration_s / dt_out_s))
    h = dt_out_s / substeps
    t_fine = np.arange(n_out * substeps * 2 + 1) * (h / 2.0)
    a_fl, a_ext = activation_of(stimulus, t_fine, duration_s)
    if isinstance(q, single_mtu.SingleMTUPhysical):
        def accel(k2, th, om):  # k2 indexes the half-step activation grid
            return single_mtu.torque_physical(q, joint, th, om, a_ext[k2]) / q.J
    else:
        def accel(k2, th, om):
            return antagonistic.torque_physical(q, joint, th, om, a_fl[k2], a_ext[k2]) / q.J
    th = math.radians(joint.theta0_deg)
    om = joint.omega0
    lo, hi = stop_rad(joint.theta_min_deg, -1), stop_rad(joint.theta_max_deg, 1)
    out_th = np.empty(n_out + 1)
    out_om = np.empty(n_out + 1)
    out_th[0], out_om[0] = th, om
    for i in range(n_out):
        for j in range(substeps):
            k2 = 2 * (i * substeps + j)
            a1 = accel(k2, th, om)
            a2 = accel(k2 + 1, th + 0.5 * h * om, om + 0.5 * h * a1)
            a3 = accel(k2 + 1, th + 0.5 * h * (om + 0.5 * h * a1), om + 0.5 * h * a2)
            a4 = accel(k2 + 2, th + h * (om + 0.5 * h * a2), om + h * a3)
            th += h / 6.0 * (om + 2 * (om + 0.5 * h * a1) + 2 * (om + 0.5 * h * a2) + (om + h * a3))
            om += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
            if th < lo:
                th, om = lo, max(om, 0.0)
            elif th > hi:
                th, om = hi, min(om, 0.0)
        out_th[i + 1], out_om[i + 1] = th, om
    return np.arange(n_out + 1) * dt_out_s, out_th, out_om


def euler_antagonistic(p: antagonistic.AntagonisticParams, f_hat: float, duration: float,
                       dt: float = 1e-4, amplitude: float = 1.0):
    """One antagonistic trajectory under the offset anti-phase sine, explicit Euler, plain
    Python floats (no numpy in the loop). Returns the angle [rad] at every step."""
    th = math.radians(p.theta0_deg)
    om = p.omega0
    rest = math.radians(p.theta_rest_deg)
    grav = math.radians(p.gravity_zero_deg)
    off_ext = 1.0 - math.cos(rest)
    off_fl = 1.0 + math.cos(rest)
    eta, lmin = p.eta_a, p.lmin_ratio
    n = int(round(duration / dt))
    out = [th]
    for i in range(n):
        t = i * dt
        x = math.sin(2.0 * math.pi * f_hat * t)
        a_ext = min(max(0.5 * amplitude * (1.0 + x), 0.0), 1.0)
        a_fl = min(max(0.5 * amplitude * (1.0 - x), 0.0), 1.0)
        s, c = math.sin(th), math.cos(th)
        L_ext, L_fl = off_ext + c, off_fl - c
        F_ext = a_ext * (eta * (1.0 - a_ext * (1.0 - lmin) - L_ext) + s * om)
        F_fl = a_fl * (eta * (1.0 - a_fl * (1.0 - lmin) - L_fl) - s * om)
        T = (p.mu_c * (F_fl * s - p.mu_m * F_ext * s) - p.eta_j * (th - rest) - om
             - p.gamma * math.sin(th - grav))
        th, om = th + dt * om, om + dt * T / p.J_hat
        out.append(th)
    return out
