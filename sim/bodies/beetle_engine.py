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

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)
import numpy as np
from sim.lazy import mujoco_batch
from sim.lazy import njit

from sim.bodies.beetle_body import JOINTS, LEGS, PAIRS, S_M, BeetleParams, compile_model, total_mass
from sim.bodies.controllers import TRIPOD_PHASE, PDMuscleController, TripodGait
from sim.bodies import beetle_metrics
from sim.bodies.gait_analysis import debounce, debounce_window
from sim.bodies.replay import body_replay
from sim.bodies.torque_budget import Probe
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
    printed: bool = True  # length_convention "printed" (the default, docs/model.md 7q), else "rest"
    s_m_scale: float = 1.0  # Table 4.3's S_m in dyn cm per its unit (10 for mN mm)
    replicate: int = 0  # > 0: the initial joint angles perturbed by N(0, 1e-6 rad), seeded by it


@dataclass
class BeetleRun:
    """A run: times [s]; joint angles and targets [deg] (T, 6, 3); activations (T, 6, 3, 2)
    (flexor-side, extensor-side); each joint's MTU-pair torque (eq. 4.18) [dyn cm] (T, 6, 3),
    positive in the joint's positive direction; stance (T, 6) booleans; thorax and abdomen centre paths [cm];
    the body's z and x axes in the world (T, 3); the gait's stride frequency [Hz] (None without
    a gait); metrics (:func:`sim.bodies.beetle_metrics.record`); MuJoCo warnings; optional
    replay; seconds spent inside MuJoCo's step (shared by the cells of a batch); with
    ``budget=True`` the torque budget (:mod:`sim.bodies.torque_budget`: part -> (T, 6, 3)
    [dyn cm], positive in the joint's positive direction, parts in the order of its ``PARTS``)
    and the self-contacts (``"<geom1>|<geom2>"``, names sorted -> (T,) booleans: that pair
    touches at the record; only pairs that touch at some record), else None."""

    t: np.ndarray
    q_deg: np.ndarray
    target_deg: np.ndarray
    activation: np.ndarray
    mtu_torque: np.ndarray
    stance: np.ndarray
    path: np.ndarray
    abdomen_path: np.ndarray
    up: np.ndarray
    heading: np.ndarray
    f_hz: float | None
    metrics: dict
    warnings: int
    replay: dict | None = None
    mujoco_s: float = 0.0
    budget: dict[str, np.ndarray] | None = None
    self_contacts: dict[str, np.ndarray] | None = None


@njit(cache=True)
def _shaped(phase, k):
    if k <= 1e-6:
        return math.sin(phase)
    return math.tanh(k * math.sin(phase)) / math.tanh(k)


@njit(cache=True)
def _control(time_, h, qpos, qvel, qadr, vadr, aids, gait, phases, mode, prof, kp, kd, a0, w, eta, lmin, S,
             printed, beta0, act, target, ctrl, damping, mtu):
    """One step of every cell: targets, activations, MTU torques and damping (see the module).
    ``mtu`` (N, 18) receives each MTU pair's torque of eq. 4.18 at the step's state [dyn cm]
    (S_m (T_hat(omega = 0) - c omega)); it is only read for the record, never fed back.
    ``gait`` (N, 8): f, ThC amplitude, CFe lift, CFe press [deg], FeTi [deg], sharpness, ramp,
    FeTi swing flexion [deg]; ``S`` (N, 18) the torque scale S_m [dyn cm]; ``printed`` per
    cell, the length reading (1: printed, 0: rest);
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
            # The pair's torque in the joint's direction (eq. 4.18's T_in_hat) at omega = 0 and 1
            # and at theta + 1e-6: rest lengths (offsets 1 at theta_rest = 90 deg), or the
            # printed lengths with the angle measured as theta' = pi - theta, so that the
            # extensor extends (docs/model.md 7q).
            if printed[b] != 0:
                tp = math.pi - theta
                t0 = -mtu_pair_torque_hat(tp, 0.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b], 0.0, 0.0)
                t1 = -mtu_pair_torque_hat(tp, -1.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b], 0.0, 0.0)
                td = -mtu_pair_torque_hat(tp - 1e-6, 0.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b],
                                          0.0, 0.0)
            else:
                t0 = mtu_pair_torque_hat(theta, 0.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b], 1.0, 1.0)
                t1 = mtu_pair_torque_hat(theta, 1.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b], 1.0, 1.0)
                td = mtu_pair_torque_hat(theta + 1e-6, 0.0, act[b, 0, j], act[b, 1, j], eta[b, j], 1.0, lmin[b],
                                         1.0, 1.0)
            c = t0 - t1
            kq = (t0 - td) / 1e-6
            # The muscles' stiffness (up to S_m eta_a, thousands of dyn cm/rad on segments of
            # 1e-4 g cm^2) is unstable explicitly at 1 ms; taken implicitly (backward Euler,
            # q_next = q + h qdot_next) it adds h k to the implicitly integrated damping.
            damping[b, vadr[j]] = beta0[b, j] + S[b, j] * (c + h * max(kq, 0.0))
            ctrl[b, aids[j]] = t0 * S[b, j]
            mtu[b, j] = S[b, j] * (t0 - c * qd)


def _signature(m: mujoco.MjModel) -> tuple:
    """What must agree for models to share a batch: every size of MjData, and the time step."""
    sizes = tuple(getattr(m, k) for k in dir(m) if k.startswith("n") and isinstance(getattr(m, k, None), int))
    return sizes + (float(m.opt.timestep),)


def _per_simulation(batch: Batch, models: list[mujoco.MjModel]) -> None:
    """Give every model field in which the models differ its per-simulation values."""
    for name in sorted(mujoco_batch.MODEL_FIELDS):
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
        on_frame: OnFrame | None = None, nthread: int = 1,
        stop: Callable[[], bool] | None = None, budget: bool = False) -> list[BeetleRun]:
    """Run every cell for ``duration`` [s]; one :class:`BeetleRun` per cell, in order.
    ``on_frame(t [s], pos (nb, 3) [cm], quat (nb, 4) wxyz, stance (6,) bool)`` is called at each
    replay frame of the first cell (needs ``replay_fps``), for viewers that stream a run while it
    simulates; ``stance`` is :func:`live_stance` of the records so far;
    ``stop()`` is asked every record interval and ends the batch with :class:`RunCancelled`;
    ``budget``: record each run's torque budget and self-contacts (:class:`BeetleRun`), one
    more forward pass per cell and record."""
    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError("duration", "must be a positive finite number [s]")
    if not cells:
        return []
    models = [compile_model(c.body, c.terrain) for c in cells]
    groups: dict[tuple, list[int]] = {}
    for i, m in enumerate(models):
        groups.setdefault(_signature(m), []).append(i)
    out: list[BeetleRun | None] = [None] * len(cells)
    for idx in groups.values():
        runs = _run_group([cells[i] for i in idx], [models[i] for i in idx], duration, record_every,
                          replay_fps, on_frame if idx[0] == 0 else None, nthread, stop, budget)
        for i, r in zip(idx, runs):
            out[i] = r
    return out


def _initial_poses(batch: Batch, models: list[mujoco.MjModel]) -> None:
    """Each simulation starts from its own model's initial pose (``qpos0``: its standing height,
    its uneven ground's highest box). The batch's data are made from the first model, so without
    this every cell started at the first cell's height, and a 0.8 cm posture batched behind a
    0.42 cm one started with its legs in the ground and turned over."""
    batch.bind("qpos")[:] = np.stack([m.qpos0 for m in models])


def _per_cell_controls(cells, h: float) -> dict:
    """Per cell: the gait's numbers, the drive mode, PD gains, the activation filter's weight
    per step, eta_a per joint and L_min/L_0 (arrays over the batch, as :func:`_control` takes them)."""
    N = len(cells)
    out = {"gait": np.zeros((N, 8)), "mode": np.zeros(N, dtype=np.int64), "kp": np.zeros((N, N_J)),
           "kd": np.zeros((N, N_J)), "a0": np.zeros(N), "w": np.ones(N), "eta": np.zeros((N, N_J)),
           "lmin": np.array([c.lmin_ratio for c in cells], dtype=float),
           "S": np.array([_S * c.s_m_scale for c in cells], dtype=float),
           "printed": np.array([1 if c.printed else 0 for c in cells], dtype=np.int64)}
    for b, c in enumerate(cells):
        g = c.gait
        if isinstance(g, TripodGait):
            out["gait"][b] = [g.f_hz, g.thc_amp_deg, g.cfe_lift_deg, g.cfe_press_deg, g.feti_deg, g.sharpness,
                              g.ramp_s, g.feti_swing_deg]
        out["mode"][b] = 2 if c.profile is not None else 0 if g is None else 1 if isinstance(g, TripodGait) else 3
        out["kp"][b], out["kd"][b] = c.controller.gains("printed" if c.printed else "rest")
        out["a0"][b] = c.controller.a0
        out["w"][b] = 1.0 if c.controller.tau_filter <= 0 else min(1.0, h / c.controller.tau_filter)
        out["eta"][b] = c.eta_a
        if c.feti_eta_a is not None:
            out["eta"][b, 2::3] = c.feti_eta_a  # joints are ordered ThC, CFe, FeTi per leg
    return out


#: Standard deviation of a replicate's initial joint angles [rad]: far below anything the
#: model resolves, so replicates differ only by the walk's chaos.
REPLICATE_SIGMA_RAD = 1e-6


def _perturb(batch: Batch, cells, qadr: np.ndarray) -> None:
    """Replicates (``Cell.replicate`` > 0): the 18 joint angles' initial values moved by
    N(0, REPLICATE_SIGMA_RAD), seeded by the replicate number; replicate 0 is unperturbed."""
    qpos = batch.bind("qpos")
    for b, cell in enumerate(cells):
        if cell.replicate > 0:
            qpos[b, qadr] += np.random.default_rng(cell.replicate).normal(0.0, REPLICATE_SIGMA_RAD, len(qadr))


def _prescribed(cells, mode: np.ndarray, n: int, h: float) -> np.ndarray:
    """Prescribed activations or targets, sampled at every step before the loop: (steps, N, 18, 2)
    (one step of zeros when no cell has any)."""
    prof = np.zeros((n + 1 if (mode >= 2).any() else 1, len(cells), N_J, 2))
    for b, c in enumerate(cells):
        for i in range(n + 1 if mode[b] >= 2 else 0):
            if mode[b] == 2:
                prof[i, b] = np.asarray(c.profile(i * h), dtype=float).reshape(N_J, 2)
            else:
                prof[i, b, :, 0] = np.asarray(c.gait.targets(i * h), dtype=float).ravel()
    return prof


def stance_of_frames(frame_t: np.ndarray, t: np.ndarray, stance: np.ndarray) -> dict:
    """A replay's stance marks: per frame, each leg's (debounced) stance at the record at or
    before the frame's time [s] (``stance`` (T, 6) at times ``t``), and the body whose foot
    shows it (the tibia), so that viewers can mark the feet on the ground."""
    k = np.clip(np.searchsorted(t, np.asarray(frame_t, dtype=float) + 1e-4, side="right") - 1, 0, len(t) - 1)
    return {"stance": np.asarray(stance, dtype=bool)[k], "stance_body": np.array([f"{leg}_tibia" for leg in LEGS])}


#: ``on_frame(t [s], pos (nb, 3) [cm], quat (nb, 4) wxyz, stance (6,) bool)``: a replay frame
#: of a run that is still simulating (see :func:`run`).
OnFrame = Callable[[float, np.ndarray, np.ndarray, np.ndarray], None]


def live_stance(rec: "_Recorder") -> np.ndarray:
    """Each leg's stance (6,) at the latest record of the first cell: its foot pressed above
    the threshold during that record interval. This is the raw stance the finished run's
    ``stance`` debounces (:func:`sim.bodies.gait_analysis.debounce` needs the samples after a
    record too, so a run still simulating can only show the raw one)."""
    return rec.stance[0, max(rec.k - 1, 0)].copy()


class _Recorder:
    """What a batch records every ``record_every`` steps: time, joint angles and targets [deg],
    activations, the MTU pairs' torques [dyn cm], stance (any step of the interval above the threshold), the thorax's and
    abdomen's centres [cm] and the thorax's z and x axes in the world."""

    def __init__(self, N: int, n: int, record_every: int):
        self.k = 0
        nrec = self.nrec = n // record_every + 1
        self.t = np.zeros(nrec)
        self.q, self.tg = np.zeros((N, nrec, N_J)), np.zeros((N, nrec, N_J))
        self.a = np.zeros((N, nrec, N_J, 2))
        self.tq = np.zeros((N, nrec, N_J))
        self.stance = np.zeros((N, nrec, len(LEGS)), dtype=bool)
        self.path, self.apath = np.zeros((N, nrec, 3)), np.zeros((N, nrec, 3))
        self.up, self.heading = np.zeros((N, nrec, 3)), np.zeros((N, nrec, 3))
        self.touching = np.zeros((N, len(LEGS)), dtype=bool)

    def record(self, t, q_deg, target_deg, act, mtu, xipos, xmat, thorax: int, abdomen: int) -> None:
        k = self.k
        self.t[k] = t
        self.q[:, k], self.tg[:, k] = q_deg, target_deg
        self.a[:, k] = act.transpose(0, 2, 1)
        self.tq[:, k] = mtu
        self.stance[:, k] = self.touching
        self.touching[:] = False
        self.path[:, k], self.apath[:, k] = xipos[:, thorax], xipos[:, abdomen]
        self.up[:, k] = xmat[:, thorax, 2::3]  # the body's z axis in the world
        self.heading[:, k] = xmat[:, thorax, 0::3]  # and its x axis
        self.k += 1

    def runs(self, cells, m, h: float, record_every: int, warnings, frames, stride: int,
             mujoco_s: float, probe: Probe | None = None) -> list[BeetleRun]:
        out = []
        nrec = self.nrec
        for b, c in enumerate(cells):
            f_hz = c.gait.f_hz if isinstance(c.gait, TripodGait) else None
            stance = debounce(self.stance[b], record_every * h, debounce_window(f_hz))
            replay = None
            if stride and b == 0:
                replay = body_replay(m, frames)
                replay.update(stance_of_frames(replay["t"], self.t, stance))
            run = BeetleRun(
                t=self.t.copy(), q_deg=self.q[b].reshape(nrec, 6, 3), target_deg=self.tg[b].reshape(nrec, 6, 3),
                activation=self.a[b].reshape(nrec, 6, 3, 2), mtu_torque=self.tq[b].reshape(nrec, 6, 3),
                stance=stance, path=self.path[b], abdomen_path=self.apath[b], up=self.up[b],
                heading=self.heading[b], f_hz=f_hz, metrics={}, warnings=int(warnings[b]), replay=replay,
                mujoco_s=mujoco_s)
            if probe is not None:
                run.budget, run.self_contacts = probe.of_cell(b, (nrec, 6, 3))
            run.metrics.update(beetle_metrics.record(run, total_mass(c.body)))
            out.append(run)
        return out


def _run_group(cells, models, duration, record_every, replay_fps, on_frame, nthread, stop,
               budget: bool = False) -> list[BeetleRun]:
    m = models[0]
    N = len(cells)
    batch = mujoco_batch.Batch(m, N, nthread)
    _per_simulation(batch, models)
    _initial_poses(batch, models)
    damping = batch.expand("dof_damping")
    jids = np.array([m.joint(f"{leg}_{j}").id for leg in LEGS for j in JOINTS])
    qadr = m.jnt_qposadr[jids].astype(np.int64)
    vadr = m.jnt_dofadr[jids].astype(np.int64)
    aids = np.array([m.actuator(f"{leg}_{j}").id for leg in LEGS for j in JOINTS], dtype=np.int64)
    beta0 = np.ascontiguousarray(damping[:, vadr])
    h = float(m.opt.timestep)
    _perturb(batch, cells, qadr)
    c = _per_cell_controls(cells, h)
    n = int(round(duration / h))
    prof = _prescribed(cells, c["mode"], n, h)
    qpos, qvel, ctrl, time_ = batch.bind("qpos"), batch.bind("qvel"), batch.bind("ctrl"), batch.bind("time")
    touch, xipos, xmat = batch.bind("sensordata"), batch.bind("xipos"), batch.bind("xmat")
    # Bound before the first forward like the others: bound later, the first read gave zeros
    # (every body at the origin in a replay's first frame).
    xpos, xquat = batch.bind("xpos"), batch.bind("xquat")
    touch_ids = np.array([m.sensor(f"{leg}_touch").adr[0] for leg in LEGS])
    threshold = np.array([STANCE_FRACTION * total_mass(cell.body) * G_CGS for cell in cells])[:, None]
    thorax, abdomen = m.body("thorax").id, m.body("abdomen").id
    act = np.zeros((N, 2, N_J))
    target = np.zeros((N, N_J))
    mtu = np.zeros((N, N_J))
    rec = _Recorder(N, n, record_every)
    probe = Probe(models, vadr, beta0, rec.nrec) if budget else None
    warmstart = batch.bind("qacc_warmstart")
    frames = []
    stride = max(1, int(round(1.0 / (replay_fps * h)))) if replay_fps else 0
    batch.forward()
    mujoco_s = 0.0
    for i in range(n + 1):
        _control(time_, h, qpos, qvel, qadr, vadr, aids, c["gait"], _PHASES, c["mode"], prof[i if len(prof) > 1 else 0],
                 c["kp"], c["kd"], c["a0"], c["w"], c["eta"], c["lmin"], c["S"], c["printed"], beta0, act, target,
                 ctrl, damping, mtu)
        rec.touching |= touch[:, touch_ids] > threshold  # stance: any step of the record interval
        if i % record_every == 0:
            if probe is not None:
                probe.record(rec.k, qpos, qvel, ctrl, damping, mtu, time_, warmstart)
            rec.record(time_[0], np.degrees(qpos[:, qadr]), np.degrees(target), act, mtu, xipos, xmat, thorax, abdomen)
            if stop is not None and stop():
                raise RunCancelled()
        if stride and i % stride == 0:
            batch.forward(stage=mujoco.mjtStage.mjSTAGE_POS.value)  # poses of the current qpos
            frames.append((float(time_[0]), xpos[0, 1:].copy(), xquat[0, 1:].copy()))
            if on_frame is not None:
                on_frame(*frames[-1], live_stance(rec))
        if i == n:
            break
        t0 = time.perf_counter()
        batch.step()
        mujoco_s += time.perf_counter() - t0
    return rec.runs(cells, m, h, record_every, batch.warning[:, :, 1].sum(axis=1), frames, stride, mujoco_s,
                    probe)
