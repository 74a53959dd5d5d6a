"""The beetle engine (level 4): N beetles stepped together by MuJoCo's batch API.

A batch is N cells that may differ in every parameter (body: S_mass, passive scale, FeTi
stiffness, armature, contact settings; gait; controller gains and alpha; eta_a; terrain
seed). Each cell's model is compiled on its own (a few ms) and the model fields that differ
between the cells are given per-simulation values (``Batch.expand``), so simulation i runs
on exactly the model a single run of cell i would; cells whose models differ in size (flat
and uneven ground, another number of boxes or another time step) run in separate batches.
MuJoCo steps the simulations on ``nthread`` threads in C, bit-identical to one ``mj_step``
loop per cell at any thread count.

Per 1 ms step the work outside MuJoCo is one JIT-compiled call over (N cells x 18 joints):
gait targets (sim.bodies.controllers), the PD controller and its activation filter (or a
prescribed activation profile, fixed-body mode), the MTU-pair torques of eq. 4.18 (as in the
locust joint, the MTUs' viscous part and their stiffness times the step go to MuJoCo as joint
damping, treated implicitly by its Euler integrator) and the writes of ``ctrl`` and
``dof_damping``. Stance per leg is the normal force of the tibia's ground contacts (a touch
sensor, sim.bodies.beetle_body) above :data:`STANCE_FRACTION` of the beetle's weight at any
step of a record interval, debounced (sim.bodies.gait_analysis). Recordings are decimated
into preallocated arrays.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Sequence

import mujoco
import numpy as np
from mujoco.batch import MODEL_FIELDS, Batch
from numba import njit

from sim.bodies.beetle_body import JOINTS, LEGS, PAIRS, S_M, BeetleParams, compile_model, total_mass
from sim.bodies.controllers import TRIPOD_PHASE, PDMuscleController, TripodGait
from sim.bodies.gait_analysis import debounce, debounce_window, gait_metrics
from sim.bodies.replay import body_replay
from sim.data.thesis import G_CGS
from sim.joints.antagonistic import mtu_pair_torque_hat
from sim.params import ParameterError

#: Stance threshold: a leg stands when its tibia's ground contacts carry more than this
#: fraction of the beetle's weight (1 %: far above contact noise, far below the ~1/3 of the
#: weight a tripod leg carries).
STANCE_FRACTION = 0.01
#: L_min / L_0 of the beetle's MTUs (the thesis gives none): the one-parameter scan of
#: docs/model.md ("L_min/L_0 per model") against the thesis's 1.2 Hz walk chose 0.3.
LMIN_RATIO = 0.3
N_J = len(LEGS) * len(JOINTS)
_PHASES = np.array([TRIPOD_PHASE[leg] for leg in LEGS])
_S = np.array([S_M[PAIRS[int(leg[1]) - 1]][j] for leg in LEGS for j in JOINTS])


class RunCancelled(Exception):
    """A batch stopped because its ``stop()`` said so."""


@dataclass(frozen=True, kw_only=True)
class Cell:
    """One beetle of a batch. ``gait`` gives the targets the PD controller tracks: a
    :class:`TripodGait` (computed in the step) or any object with ``targets(t) -> (6, 3)``
    [rad] (sampled before the run, e.g. the ramps of Fig. 7.4); ``gait=None`` and no
    ``profile``: no activation (passive standing, sec. 7.2.1); ``profile(t) -> (6, 3, 2)``
    activations drive the muscles open-loop instead of the controller (fixed-body mode,
    sec. 7.2.2). ``eta_a`` of every MTU, and of the FeTi MTUs when ``feti_eta_a`` is set."""

    body: BeetleParams = BeetleParams()
    gait: object = TripodGait()
    controller: PDMuscleController = PDMuscleController()
    terrain: object = None
    eta_a: float = 100.0
    feti_eta_a: float | None = None
    lmin_ratio: float = LMIN_RATIO
    profile: Callable | None = None


@dataclass
class BeetleRun:
    """A run: times [s]; joint angles and targets [deg] (T, 6, 3); activations (T, 6, 3, 2)
    (flexor-side, extensor-side); stance (T, 6) booleans; thorax and abdomen centre paths [cm];
    the body's z axis in the world (T, 3); metrics; MuJoCo warnings; optional replay; seconds
    spent inside MuJoCo's step (shared by the cells of a batch)."""

    t: np.ndarray
    q_deg: np.ndarray
    target_deg: np.ndarray
    activation: np.ndarray
    stance: np.ndarray
    path: np.ndarray
    abdomen_path: np.ndarray
    up: np.ndarray
    metrics: dict
    warnings: int
    replay: dict | None = None
    mujoco_s: float = 0.0


@njit(cache=True)
def _shaped(phase, k):
    if k <= 1e-6:
        return math.sin(phase)
    return math.tanh(k * math.sin(phase)) / math.tanh(k)


@njit(cache=True)
def _control(time_, h, qpos, qvel, qadr, vadr, aids, gait, phases, mode, prof, kp, kd, a0, w, eta, lmin, S,
             beta0, act, target, ctrl, damping):
    """One step of every cell: targets, activations, MTU torques and damping (see the module).
    ``gait`` (N, 8): f, ThC amplitude, CFe lift, CFe press [deg], FeTi [deg], sharpness, ramp,
    FeTi swing flexion [deg];
    ``mode`` per cell: 0 no activation, 1 PD control of the gait, 2 prescribed activations
    ``prof`` (N, 18, 2), 3 PD control of prescribed targets ``prof[:, :, 0]`` [rad]."""
    deg = math.pi / 180.0
    for b in range(qpos.shape[0]):
        t = time_[b]
        ramp = 1.0 if gait[b, 6] <= 0.0 else min(1.0, t / gait[b, 6])
        lift = 0.0  # the leg's swing phase, set at its CFe and used again at its FeTi
        for j in range(qadr.shape[0]):
            leg, kind = j // 3, j % 3
            if mode[b] == 0:
                tg = 0.0
            elif mode[b] == 3:
                tg = prof[b, j, 0]
            elif kind == 0:
                tg = ramp * (gait[b, 1] * deg) * _shaped(2.0 * math.pi * gait[b, 0] * t + phases[leg], gait[b, 5])
            elif kind == 1:
                lift = _shaped(2.0 * math.pi * gait[b, 0] * t + phases[leg] + math.pi / 2, gait[b, 5])
                tg = ramp * ((gait[b, 2] * max(lift, 0.0) + gait[b, 3] * min(lift, 0.0)) * deg)
            else:
                tg = (gait[b, 4] - ramp * gait[b, 7] * max(lift, 0.0)) * deg
            target[b, j] = tg
            q = qpos[b, qadr[j]]
            qd = qvel[b, vadr[j]]
            if mode[b] == 1 or mode[b] == 3:
                u = kp[b, j] * (tg - q) - kd[b, j] * qd
                goal_fl = min(max(a0[b] - u, 0.0), 1.0)
                goal_ext = min(max(a0[b] + u, 0.0), 1.0)
            elif mode[b] == 2:
                goal_fl = min(max(prof[b, j, 0], 0.0), 1.0)
                goal_ext = min(max(prof[b, j, 1], 0.0), 1.0)
            else:
                goal_fl = act[b, 0, j]
                goal_ext = act[b, 1, j]
            act[b, 0, j] += w[b] * (goal_fl - act[b, 0, j])
            act[b, 1, j] += w[b] * (goal_ext - act[b, 1, j])
            # tau = 1 s: the nondimensional rate equals the physical one [rad/s].
            theta = math.pi / 2 + q
            t0 = mtu_pair_torque_hat(theta, 0.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b], 1.0, 1.0)
            t1 = mtu_pair_torque_hat(theta, 1.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b], 1.0, 1.0)
            td = mtu_pair_torque_hat(theta + 1e-6, 0.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b], 1.0, 1.0)
            c = t0 - t1
            kq = (t0 - td) / 1e-6
            # The muscles' stiffness (up to S_m eta_a, thousands of dyn cm/rad on segments of
            # 1e-4 g cm^2) is unstable explicitly at 1 ms; taken implicitly (backward Euler,
            # q_next = q + h qdot_next) it adds h k to the implicitly integrated damping.
            damping[b, vadr[j]] = beta0[b, j] + S[j] * (c + h * max(kq, 0.0))
            ctrl[b, aids[j]] = t0 * S[j]


def _signature(m: mujoco.MjModel) -> tuple:
    """What must agree for models to share a batch: every size of MjData, and the time step."""
    sizes = tuple(getattr(m, k) for k in dir(m) if k.startswith("n") and isinstance(getattr(m, k, None), int))
    return sizes + (float(m.opt.timestep),)


def _per_simulation(batch: Batch, models: list[mujoco.MjModel]) -> None:
    """Give every model field in which the models differ its per-simulation values."""
    for name in sorted(MODEL_FIELDS):
        if name.startswith("opt."):
            values = [np.asarray(getattr(m.opt, name[4:])) for m in models]
        else:
            values = [getattr(m, name, None) for m in models]
            if not isinstance(values[0], np.ndarray) or values[0].size == 0:
                continue
        if all(np.array_equal(v, values[0], equal_nan=True) for v in values[1:]):
            continue
        per_sim = batch.expand(name)
        per_sim[:] = np.stack([np.asarray(v).reshape(per_sim.shape[1:]) for v in values])


def run(cells: Sequence[Cell], duration: float, *, record_every: int = 10, replay_fps: float | None = None,
        on_frame: Callable[[float, np.ndarray, np.ndarray], None] | None = None, nthread: int = 1,
        stop: Callable[[], bool] | None = None) -> list[BeetleRun]:
    """Run every cell for ``duration`` [s]; one :class:`BeetleRun` per cell, in order.
    ``on_frame(t [s], pos (nb, 3) [cm], quat (nb, 4) wxyz)`` is called at each replay frame of
    the first cell (needs ``replay_fps``), for viewers that stream a run while it simulates;
    ``stop()`` is asked every record interval and ends the batch with :class:`RunCancelled`."""
    if not (math.isfinite(duration) and 0 < duration <= 600):
        raise ParameterError("duration", "must be in (0, 600] s")
    if not cells:
        return []
    models = [compile_model(c.body, c.terrain) for c in cells]
    groups: dict[tuple, list[int]] = {}
    for i, m in enumerate(models):
        groups.setdefault(_signature(m), []).append(i)
    out: list[BeetleRun | None] = [None] * len(cells)
    for idx in groups.values():
        runs = _run_group([cells[i] for i in idx], [models[i] for i in idx], duration, record_every,
                          replay_fps, on_frame if idx[0] == 0 else None, nthread, stop)
        for i, r in zip(idx, runs):
            out[i] = r
    return out


def _run_group(cells, models, duration, record_every, replay_fps, on_frame, nthread, stop) -> list[BeetleRun]:
    m = models[0]
    N = len(cells)
    batch = Batch(m, N, nthread)
    _per_simulation(batch, models)
    damping = batch.expand("dof_damping")
    jids = np.array([m.joint(f"{leg}_{j}").id for leg in LEGS for j in JOINTS])
    qadr = m.jnt_qposadr[jids].astype(np.int64)
    vadr = m.jnt_dofadr[jids].astype(np.int64)
    aids = np.array([m.actuator(f"{leg}_{j}").id for leg in LEGS for j in JOINTS], dtype=np.int64)
    beta0 = np.ascontiguousarray(damping[:, vadr])
    h = float(m.opt.timestep)
    # Per cell: gait, mode, gains, filter, eta_a.
    gait = np.zeros((N, 8))
    mode = np.zeros(N, dtype=np.int64)
    kp = np.zeros((N, N_J))
    kd = np.zeros((N, N_J))
    a0 = np.zeros(N)
    w = np.ones(N)
    eta = np.zeros((N, N_J))
    lmin = np.array([c.lmin_ratio for c in cells], dtype=float)
    for b, c in enumerate(cells):
        g = c.gait
        if isinstance(g, TripodGait):
            gait[b] = [g.f_hz, g.thc_amp_deg, g.cfe_lift_deg, g.cfe_press_deg, g.feti_deg, g.sharpness, g.ramp_s,
                       g.feti_swing_deg]
        mode[b] = 2 if c.profile is not None else 0 if g is None else 1 if isinstance(g, TripodGait) else 3
        kp[b], kd[b] = c.controller.gains()
        a0[b] = c.controller.a0
        w[b] = 1.0 if c.controller.tau_filter <= 0 else min(1.0, h / c.controller.tau_filter)
        eta[b] = c.eta_a
        if c.feti_eta_a is not None:
            eta[b, 2::3] = c.feti_eta_a  # joints are ordered ThC, CFe, FeTi per leg
    n = int(round(duration / h))
    # Prescribed activations or targets, sampled at every step before the loop: (steps, N, 18, 2).
    prof = np.zeros((n + 1 if (mode >= 2).any() else 1, N, N_J, 2))
    for b, c in enumerate(cells):
        for i in range(n + 1 if mode[b] >= 2 else 0):
            if mode[b] == 2:
                prof[i, b] = np.asarray(c.profile(i * h), dtype=float).reshape(N_J, 2)
            else:
                prof[i, b, :, 0] = np.asarray(c.gait.targets(i * h), dtype=float).ravel()
    qpos, qvel, ctrl, time_ = batch.bind("qpos"), batch.bind("qvel"), batch.bind("ctrl"), batch.bind("time")
    touch, xipos, xmat = batch.bind("sensordata"), batch.bind("xipos"), batch.bind("xmat")
    touch_ids = np.array([m.sensor(f"{leg}_touch").adr[0] for leg in LEGS])
    threshold = np.array([STANCE_FRACTION * total_mass(c.body) * G_CGS for c in cells])[:, None]
    thorax, abdomen = m.body("thorax").id, m.body("abdomen").id
    act = np.zeros((N, 2, N_J))
    target = np.zeros((N, N_J))
    nrec = n // record_every + 1
    t_rec = np.zeros(nrec)
    q_rec = np.zeros((N, nrec, N_J))
    tg_rec = np.zeros((N, nrec, N_J))
    a_rec = np.zeros((N, nrec, N_J, 2))
    st_rec = np.zeros((N, nrec, len(LEGS)), dtype=bool)
    path = np.zeros((N, nrec, 3))
    apath = np.zeros((N, nrec, 3))
    up = np.zeros((N, nrec, 3))
    heading = np.zeros((N, nrec, 3))
    touching = np.zeros((N, len(LEGS)), dtype=bool)
    frames = []
    stride = max(1, int(round(1.0 / (replay_fps * h)))) if replay_fps else 0
    batch.forward()
    mujoco_s = 0.0
    k = 0
    for i in range(n + 1):
        _control(time_, h, qpos, qvel, qadr, vadr, aids, gait, _PHASES, mode, prof[i if len(prof) > 1 else 0],
                 kp, kd, a0, w, eta, lmin, _S, beta0, act, target, ctrl, damping)
        touching |= touch[:, touch_ids] > threshold  # stance: any step of the record interval
        if i % record_every == 0:
            t_rec[k] = time_[0]
            q_rec[:, k] = np.degrees(qpos[:, qadr])
            tg_rec[:, k] = np.degrees(target)
            a_rec[:, k] = act.transpose(0, 2, 1)
            st_rec[:, k] = touching
            touching[:] = False
            path[:, k] = xipos[:, thorax]
            apath[:, k] = xipos[:, abdomen]
            up[:, k] = xmat[:, thorax, 2::3]  # the body's z axis in the world
            heading[:, k] = xmat[:, thorax, 0::3]  # and its x axis
            k += 1
            if stop is not None and stop():
                raise RunCancelled()
        if stride and i % stride == 0:
            batch.forward(stage=mujoco.mjtStage.mjSTAGE_POS.value)  # poses of the current qpos
            pos, quat = batch.bind("xpos"), batch.bind("xquat")
            frames.append((float(time_[0]), pos[0, 1:].copy(), quat[0, 1:].copy()))
            if on_frame is not None:
                on_frame(*frames[-1])
        if i == n:
            break
        t0 = time.perf_counter()
        batch.step()
        mujoco_s += time.perf_counter() - t0
    warnings = batch.warning[:, :, 1].sum(axis=1)
    runs = []
    for b, c in enumerate(cells):
        q, tg = q_rec[b].reshape(nrec, 6, 3), tg_rec[b].reshape(nrec, 6, 3)
        f_hz = c.gait.f_hz if isinstance(c.gait, TripodGait) else None
        stance = debounce(st_rec[b], record_every * h, debounce_window(f_hz))
        metrics = {**run_metrics(t_rec, q, tg, path[b], apath[b], c.body, up[b]),
                   **gait_metrics(t_rec, stance, f_hz, path[b], heading[b])}
        runs.append(BeetleRun(
            t=t_rec.copy(), q_deg=q, target_deg=tg, activation=a_rec[b].reshape(nrec, 6, 3, 2), stance=stance,
            path=path[b], abdomen_path=apath[b], up=up[b], metrics=metrics, warnings=int(warnings[b]),
            replay=body_replay(m, frames) if (stride and b == 0) else None, mujoco_s=mujoco_s))
    return runs


def run_metrics(t, q, tg, path, apath, p: BeetleParams, up) -> dict:
    """The metrics of a run (right-hind leg, steady state after the first 2 s or half the run)."""
    steady = t >= min(t[-1] / 2, 2.0)
    rh = LEGS.index("R3")
    err = q[steady, rh, 1] - tg[steady, rh, 1]
    p2p_t = np.ptp(tg[steady, rh, 1]) if steady.any() else float("nan")
    p2p = np.ptp(q[steady, rh, 1]) if steady.any() else float("nan")
    # Speed of the abdomen's centre in the horizontal plane over 0.1 s windows: at the 10 ms
    # record interval the leg-contact vibration of the body would dominate the mean.
    w = max(1, int(round(0.1 / np.median(np.diff(t))))) if len(t) > 1 else 1
    seg = apath[::w, :2]
    v = np.linalg.norm(np.diff(seg, axis=0), axis=1) / (w * np.median(np.diff(t))) if len(seg) > 1 else np.zeros(0)
    return {"total_mass_g": total_mass(p), "forward_distance_cm": float(path[-1, 0] - path[0, 0]),
            "mean_speed_cm_s": float(np.nanmean(v)) if v.size else 0.0,
            "cfe_rmse_deg": float(np.sqrt(np.mean(err ** 2))) if err.size else float("nan"),
            "p2p_ratio": float(p2p / p2p_t) if p2p_t > 0 else float("nan"),
            "min_thorax_height_cm": float(path[:, 2].min()),
            "max_tilt_deg": float(np.degrees(np.arccos(np.clip(up[:, 2], -1, 1))).max()),
            "lateral_drift_cm": float(path[-1, 1] - path[0, 1]),
            "feti_p2p_deg": float(np.ptp(q[steady, rh, 2])) if steady.any() else float("nan")}
