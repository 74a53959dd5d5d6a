"""The beetle's per-step work on MuJoCo Warp: one Warp kernel over (worlds x 18 joints) that does
what :func:`sim.bodies.beetle_engine._control` does between MuJoCo steps, and reads stance.

Gait targets (sim.bodies.controllers), the PD controller and its activation filter or a
prescribed profile, the MTU-pair torques of eq. 4.18 (sim.joints.antagonistic, mu_m = 1) and
the implicit MTU damping, written into ``ctrl`` and the per-world ``dof_damping`` of the Warp
model. The arithmetic is float64, as the CPU engine's, so that the only float32 quantities are
MuJoCo Warp's own state: the finite difference over 1e-6 rad of the MTU torque (its stiffness)
would be noise in float32. Angles [rad], torques [dyn cm], damping [dyn cm s/rad] (CGS).

Importing this module imports ``warp`` (the optional extra ``gpu``).
"""

from __future__ import annotations

import warp as wp

f64 = wp.float64


@wp.func
def _sigma(a: f64) -> f64:
    if a <= f64(0.0):
        return f64(0.0)
    if a >= f64(1.0):
        return f64(1.0)
    return a


@wp.func
def _active_force_hat(a: f64, eta_a: f64, lmin_ratio: f64, L_hat: f64, Ldot_hat: f64) -> f64:
    """sim.joints.mtu.active_force_hat (eq. A.4 / A.11)."""
    s = _sigma(a)
    return s * (eta_a * ((f64(1.0) - s * (f64(1.0) - lmin_ratio)) - L_hat) - Ldot_hat)


@wp.func
def _pair_torque_hat(theta: f64, omega: f64, a_fl: f64, a_ext: f64, eta_a: f64, lmin_ratio: f64, off_ext: f64,
                     off_fl: f64) -> f64:
    """sim.joints.antagonistic.mtu_pair_torque_hat with mu_m = 1 (T_in_hat of eq. 4.18)."""
    s = wp.sin(theta)
    c = wp.cos(theta)
    F_ext = _active_force_hat(a_ext, eta_a, lmin_ratio, off_ext + c, -s * omega)
    F_fl = _active_force_hat(a_fl, eta_a, lmin_ratio, off_fl - c, s * omega)
    return F_fl * s - F_ext * s


@wp.func
def _shaped(phase: f64, k: f64) -> f64:
    if k <= f64(1e-6):
        return wp.sin(phase)
    return wp.tanh(k * wp.sin(phase)) / wp.tanh(k)


@wp.kernel
def advance(step: wp.array(dtype=wp.int32)):
    """The step counter the control kernel reads (kept on the device, so a captured graph of
    several steps needs no host value)."""
    step[0] = step[0] + 1


@wp.kernel
def control(step: wp.array(dtype=wp.int32), prof_base: wp.array(dtype=wp.int32), h: f64,
            qpos: wp.array2d(dtype=wp.float32), qvel: wp.array2d(dtype=wp.float32),
            sensordata: wp.array2d(dtype=wp.float32), qadr: wp.array(dtype=wp.int32),
            vadr: wp.array(dtype=wp.int32), aids: wp.array(dtype=wp.int32), touch_adr: wp.array(dtype=wp.int32),
            gait: wp.array2d(dtype=f64), phases: wp.array(dtype=f64), mode: wp.array(dtype=wp.int32),
            prof: wp.array4d(dtype=f64), kp: wp.array2d(dtype=f64), kd: wp.array2d(dtype=f64),
            a0: wp.array(dtype=f64), w: wp.array(dtype=f64), eta: wp.array2d(dtype=f64), lmin: wp.array(dtype=f64),
            S: wp.array2d(dtype=f64), printed: wp.array(dtype=wp.int32), beta0: wp.array2d(dtype=f64),
            threshold: wp.array(dtype=f64),
            act: wp.array3d(dtype=f64), target: wp.array2d(dtype=f64), ctrl: wp.array2d(dtype=wp.float32),
            damping: wp.array2d(dtype=wp.float32), touching: wp.array2d(dtype=wp.int32),
            mtu: wp.array2d(dtype=f64)):
    """One step of world ``b``, joint ``j`` (the arrays as beetle_engine._control takes them;
    ``prof`` holds the prescribed values of steps prof_base[0] .. on; ``mtu`` receives the MTU
    pair's torque of eq. 4.18 at the step's state [dyn cm], as the CPU engine records it)."""
    b, j = wp.tid()
    deg = f64(3.141592653589793) / f64(180.0)
    two_pi = f64(6.283185307179586)
    half_pi = f64(1.5707963267948966)
    t = f64(step[0]) * h
    k = step[0] - prof_base[0]
    if k >= prof.shape[0] or k < 0:
        k = 0  # no prescribed values this run (a single step of zeros)
    ramp = f64(1.0)
    if gait[b, 6] > f64(0.0):
        ramp = wp.min(f64(1.0), t / gait[b, 6])
    leg = j // 3
    kind = j % 3
    m = mode[b]
    lift = _shaped(two_pi * gait[b, 0] * t + phases[leg] + half_pi, gait[b, 5])
    tg = f64(0.0)
    if m == 3:
        tg = prof[k, b, j, 0]
    elif m != 0:
        if kind == 0:
            tg = ramp * (gait[b, 1] * deg) * _shaped(two_pi * gait[b, 0] * t + phases[leg], gait[b, 5])
        elif kind == 1:
            tg = ramp * ((gait[b, 2] * wp.max(lift, f64(0.0)) + gait[b, 3] * wp.min(lift, f64(0.0))) * deg)
        else:
            tg = (gait[b, 4] - ramp * gait[b, 7] * wp.max(lift, f64(0.0))) * deg
    target[b, j] = tg
    q = f64(qpos[b, qadr[j]])
    qd = f64(qvel[b, vadr[j]])
    goal_fl = act[b, 0, j]
    goal_ext = act[b, 1, j]
    if m == 1 or m == 3:
        u = kp[b, j] * (tg - q) - kd[b, j] * qd
        goal_fl = wp.min(wp.max(a0[b] - u, f64(0.0)), f64(1.0))
        goal_ext = wp.min(wp.max(a0[b] + u, f64(0.0)), f64(1.0))
    elif m == 2:
        goal_fl = wp.min(wp.max(prof[k, b, j, 0], f64(0.0)), f64(1.0))
        goal_ext = wp.min(wp.max(prof[k, b, j, 1], f64(0.0)), f64(1.0))
    a_fl = act[b, 0, j] + w[b] * (goal_fl - act[b, 0, j])
    a_ext = act[b, 1, j] + w[b] * (goal_ext - act[b, 1, j])
    act[b, 0, j] = a_fl
    act[b, 1, j] = a_ext
    theta = half_pi + q
    eps = f64(1e-6)
    t0 = f64(0.0)
    t1 = f64(0.0)
    td = f64(0.0)
    if printed[b] != 0:
        tp = f64(3.141592653589793) - theta
        t0 = -_pair_torque_hat(tp, f64(0.0), a_fl, a_ext, eta[b, j], lmin[b], f64(0.0), f64(0.0))
        t1 = -_pair_torque_hat(tp, f64(-1.0), a_fl, a_ext, eta[b, j], lmin[b], f64(0.0), f64(0.0))
        td = -_pair_torque_hat(tp - eps, f64(0.0), a_fl, a_ext, eta[b, j], lmin[b], f64(0.0), f64(0.0))
    else:
        t0 = _pair_torque_hat(theta, f64(0.0), a_fl, a_ext, eta[b, j], lmin[b], f64(1.0), f64(1.0))
        t1 = _pair_torque_hat(theta, f64(1.0), a_fl, a_ext, eta[b, j], lmin[b], f64(1.0), f64(1.0))
        td = _pair_torque_hat(theta + eps, f64(0.0), a_fl, a_ext, eta[b, j], lmin[b], f64(1.0), f64(1.0))
    c = t0 - t1
    kq = (t0 - td) / eps
    # Backward Euler of the muscles' stiffness: h k joins the implicitly integrated damping.
    damping[b, vadr[j]] = wp.float32(beta0[b, j] + S[b, j] * (c + h * wp.max(kq, f64(0.0))))
    ctrl[b, aids[j]] = wp.float32(t0 * S[b, j])
    mtu[b, j] = S[b, j] * (t0 - c * qd)
    if kind == 2 and f64(sensordata[b, touch_adr[leg]]) > threshold[b]:
        touching[b, leg] = 1  # stance: any step of the record interval
