"""Whole-body beetle runs (level 4): body + terrain + MTU actuation + controller.

Each joint carries an antagonistic MTU pair (nondimensional, eq. 4.18: T_phys = T_in_hat
S_m, with eta_a per joint, default 100); as in the physics joint (sec. 4.6) the MTUs'
viscous part is handed to MuJoCo as joint damping, treated implicitly by its Euler
integrator. A PD controller per joint sets the activations (sim.bodies.controllers).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from sim.joints.antagonistic import mtu_pair_torques
from sim.bodies.beetle_body import JOINTS, LEGS, PAIRS, S_M, BeetleParams, compile_model
from sim.bodies.controllers import PDMuscleController, TripodGait
from sim.bodies.replay import body_replay
from sim.bodies.terrain import TERRAINS, UnevenBoxes
from sim.params import ParameterError, Validated, check_flat, infos, param, pick, renamed


@dataclass
class BeetleRun:
    """A run: times [s]; joint angles and targets [deg] (T, 6, 3); activations (T, 6, 3, 2)
    (flexor-side, extensor-side); stance (T, 6) booleans; thorax and abdomen centre paths [cm];
    metrics; MuJoCo warnings; optional replay."""

    t: np.ndarray
    q_deg: np.ndarray
    target_deg: np.ndarray
    activation: np.ndarray
    stance: np.ndarray
    path: np.ndarray
    abdomen_path: np.ndarray
    metrics: dict
    warnings: int
    replay: dict | None = None


def _foot_contacts(d: mujoco.MjData, leg_of_geom: np.ndarray, is_ground: np.ndarray) -> np.ndarray:
    """Which legs' tibias touch the ground now. ``leg_of_geom[g]`` is the leg index of a tibia
    geom (-1 otherwise), ``is_ground[g]`` marks ground geoms."""
    on = np.zeros(len(LEGS), dtype=bool)
    if d.ncon == 0:
        return on
    g = d.contact.geom[: d.ncon]
    a, b = g[:, 0], g[:, 1]
    legs = np.concatenate([leg_of_geom[a][is_ground[b]], leg_of_geom[b][is_ground[a]]])
    on[legs[legs >= 0]] = True
    return on


def simulate(p: BeetleParams = BeetleParams(), gait: TripodGait | None = TripodGait(),
             controller: PDMuscleController = PDMuscleController(), duration: float = 10.0, *,
             terrain=None, eta_a: float = 100.0, record_every: int = 10, replay_fps: float | None = None,
             activation_profile=None, feti_eta_a: float | None = None,
             on_frame: Callable[[float, np.ndarray, np.ndarray], None] | None = None) -> BeetleRun:
    """Run the beetle for ``duration`` [s]. ``gait=None`` with no ``activation_profile``: no
    activation (passive standing, sec. 7.2.1). ``activation_profile(t) -> (6, 3, 2)`` drives
    the muscles open-loop instead of the PD controller (fixed-body mode, sec. 7.2.2).
    ``on_frame(t [s], pos (nb, 3) [cm], quat (nb, 4) wxyz)`` is called at each replay frame
    (needs ``replay_fps``) with the poses of the moving bodies, for viewers that stream a run
    while it simulates."""
    if not (math.isfinite(duration) and 0 < duration <= 600):
        raise ParameterError("duration", "must be in (0, 600] s")
    m = compile_model(p, terrain)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    jids = np.array([m.joint(f"{leg}_{j}").id for leg in LEGS for j in JOINTS])
    qadr = m.jnt_qposadr[jids]
    vadr = m.jnt_dofadr[jids]
    aids = np.array([m.actuator(f"{leg}_{j}").id for leg in LEGS for j in JOINTS])
    S = np.array([S_M[PAIRS[int(leg[1]) - 1]][j] for leg in LEGS for j in JOINTS])
    beta0 = m.dof_damping[vadr].copy()
    eta = np.full(len(jids), float(eta_a))
    if feti_eta_a is not None:
        eta[2::3] = float(feti_eta_a)  # joints are ordered ThC, CFe, FeTi per leg
    mu_m = np.ones(len(jids))
    kp, kd = controller.gains()
    h = m.opt.timestep
    act = np.zeros((2, len(jids)))
    leg_of_geom = np.full(m.ngeom, -1)
    for k_leg, leg in enumerate(LEGS):
        leg_of_geom[m.geom(f"{leg}_tibia").id] = k_leg
    is_ground = m.geom_bodyid == 0
    touching = np.zeros(len(LEGS), dtype=bool)
    thorax, abdomen = m.body("thorax").id, m.body("abdomen").id
    n = int(round(duration / m.opt.timestep))
    nrec = n // record_every + 1
    t_rec = np.zeros(nrec)
    q_rec = np.zeros((nrec, 6, 3))
    tg_rec = np.zeros((nrec, 6, 3))
    a_rec = np.zeros((nrec, 6, 3, 2))
    st_rec = np.zeros((nrec, 6), dtype=bool)
    path = np.zeros((nrec, 3))
    apath = np.zeros((nrec, 3))
    up_rec = np.zeros((nrec, 3))
    frames = []
    stride = max(1, int(round(1.0 / (replay_fps * m.opt.timestep)))) if replay_fps else 0
    k = 0
    for i in range(n + 1):
        q = d.qpos[qadr]
        qd = d.qvel[vadr]
        target = gait.targets(d.time).ravel() if gait is not None else np.zeros(len(jids))
        if activation_profile is not None:
            # Prescribed activations pass through the same low-pass filter as the controller's:
            # a muscle cannot switch within one 1 ms step.
            prof = np.clip(np.asarray(activation_profile(d.time), dtype=float).reshape(len(jids), 2), 0.0, 1.0)
            w = 1.0 if controller.tau_filter <= 0 else min(1.0, h / controller.tau_filter)
            act[0] += w * (prof[:, 0] - act[0])
            act[1] += w * (prof[:, 1] - act[1])
        elif gait is not None:
            controller.step(act, q, qd, target, m.opt.timestep, kp, kd)
        touching |= _foot_contacts(d, leg_of_geom, is_ground)  # stance: any contact within a record interval
        if i % record_every == 0:
            t_rec[k] = d.time
            q_rec[k] = np.degrees(q).reshape(6, 3)
            tg_rec[k] = np.degrees(target).reshape(6, 3)
            a_rec[k] = np.stack([act[0], act[1]], axis=-1).reshape(6, 3, 2)
            st_rec[k] = touching
            touching = np.zeros(len(LEGS), dtype=bool)
            path[k] = d.xipos[thorax]
            apath[k] = d.xipos[abdomen]
            up_rec[k] = d.xmat[thorax].reshape(3, 3)[:, 2]  # the body's z axis in the world
            k += 1
        if stride and i % stride == 0:
            mujoco.mj_kinematics(m, d)
            frames.append((d.time, d.xpos[1:].copy(), d.xquat[1:].copy()))
            if on_frame is not None:
                on_frame(float(d.time), frames[-1][1], frames[-1][2])
        if i == n:
            break
        # tau = 1 s: the nondimensional rate equals the physical one [rad/s].
        T0, c, kq = mtu_pair_torques(np.pi / 2 + q, qd, act[0], act[1], eta, mu_m, 0.5)
        # The muscles' stiffness (up to S_m eta_a, thousands of dyn cm/rad on segments of
        # 1e-4 g cm^2) is unstable explicitly at 1 ms; taken implicitly (backward Euler,
        # q_next = q + h qdot_next) it adds h k to the implicitly integrated damping.
        m.dof_damping[vadr] = beta0 + S * (c + h * np.maximum(kq, 0.0))
        d.ctrl[aids] = T0 * S
        mujoco.mj_step(m, d)
    warnings = int(sum(w.number for w in d.warning))
    metrics = _metrics(t_rec, q_rec, tg_rec, path, apath, p, up_rec)
    replay = None
    if stride:
        replay = body_replay(m, frames)
    return BeetleRun(t=t_rec, q_deg=q_rec, target_deg=tg_rec, activation=a_rec, stance=st_rec, path=path,
                     abdomen_path=apath, metrics=metrics, warnings=warnings, replay=replay)


def _metrics(t, q, tg, path, apath, p: BeetleParams, up=None) -> dict:
    from sim.bodies.beetle_body import total_mass
    steady = t >= min(t[-1] / 2, 2.0)  # steady state: after the first 2 s (or half the run)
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
            "max_tilt_deg": float(np.degrees(np.arccos(np.clip(up[:, 2], -1, 1))).max()) if up is not None else float("nan"),
            "lateral_drift_cm": float(path[-1, 1] - path[0, 1]),
            "feti_p2p_deg": float(np.ptp(q[steady, rh, 2])) if steady.any() else float("nan")}


# --- flat parameters (CLI, HTTP, sweeps) ---

MODES = ("free", "fixed")
DRIVES = ("pd", "sine")
LIMBS = ("feti", "cfe_feti")


@dataclass(frozen=True, kw_only=True)
class BeetleSetup(Validated):
    """How a run is set up beyond the body, gait and controller: ground, body mode, drive and
    the MTUs' active stiffness-to-damping ratio."""

    terrain: str = param("flat", symbol="terrain", choices=tuple(TERRAINS),
                         doc="flat ground, or the uneven boxes of section 7.2.3 (terrain_* parameters)")
    mode: str = param("free", symbol="mode", choices=MODES,
                      doc="free: the body walks; fixed: the body is held (section 7.2.2)")
    drive: str = param("pd", symbol="drive", choices=DRIVES,
                       doc="pd: PD control of the gait targets; sine: open-loop anti-phase sines (Fig. 7.3)")
    limb: str = param("cfe_feti", symbol="limb", choices=LIMBS,
                      doc="joints the sine drive moves (feti: the CFe is locked, Fig. 7.3)")
    eta_a: float = param(100.0, symbol="η_a", lo=0.0, hi=1e5,
                         doc="active stiffness-to-damping ratio of every MTU (sec. 7: 100)")
    feti_eta_a: float | None = param(None, symbol="η_a,FeTi", lo=0.0, hi=1e5, kind="float", optional=True,
                                     doc="eta_a of the FeTi MTUs only (Fig. 7.3); null: eta_a")


def sine_profile(f_hz: float, joints=(1, 2), amplitude: float = 1.0):
    """Open-loop anti-phase activations (offset sines, as in chapter 6) at the stride frequency
    on the given joints (0 ThC, 1 CFe, 2 FeTi), tripod-phased: the drive of the Fig. 7.3 limb
    maps here (the thesis used its optimised profiles, which are not published)."""
    from sim.bodies.controllers import TRIPOD_PHASE
    phases = np.array([TRIPOD_PHASE[leg] for leg in LEGS])

    def profile(t):
        x = np.sin(2 * np.pi * f_hz * t + phases)
        out = np.zeros((len(LEGS), 3, 2))
        for j in joints:
            out[:, j, 0] = 0.5 * amplitude * (1 - x)
            out[:, j, 1] = 0.5 * amplitude * (1 + x)
        return out
    return profile


def parameter_infos() -> dict:
    """Every parameter of a beetle run under its flat name: body, gait, controller, setup and
    the uneven terrain's as ``terrain_<name>``."""
    return {**infos(BeetleParams), **infos(TripodGait), **infos(PDMuscleController),
            **renamed(infos(UnevenBoxes), prefix="terrain_"), **infos(BeetleSetup)}


@dataclass(frozen=True)
class FlatSetup:
    """The objects a flat parameter set makes (:func:`setup_flat`)."""

    body: BeetleParams
    gait: TripodGait
    controller: PDMuscleController
    terrain: UnevenBoxes | None
    setup: BeetleSetup


def setup_flat(values: dict) -> FlatSetup:
    """Body, gait, controller, terrain and setup from flat names (:func:`parameter_infos`)."""
    values = check_flat(values, parameter_infos(), "beetle")
    setup = BeetleSetup(**pick(values, BeetleSetup))
    sine = setup.drive == "sine"
    body = BeetleParams(**pick(values, BeetleParams), fixed_body=(setup.mode == "fixed"),
                        lock_thc=sine and setup.mode == "fixed", lock_cfe=sine and setup.limb == "feti")
    uneven = setup.terrain == "uneven"
    terrain = UnevenBoxes(**{k[8:]: v for k, v in values.items() if k.startswith("terrain_")}) if uneven else None
    gait = (TripodGait.uneven if uneven else TripodGait)(**pick(values, TripodGait))
    return FlatSetup(body, gait, PDMuscleController(**pick(values, PDMuscleController)), terrain, setup)


def run_flat(values: dict, duration: float, *, replay_fps: float | None = None,
             on_frame: Callable[[float, np.ndarray, np.ndarray], None] | None = None) -> BeetleRun:
    """A beetle run from flat names (:func:`parameter_infos`); ``on_frame`` as in :func:`simulate`."""
    f = setup_flat(values)
    profile = (sine_profile(f.gait.f_hz, joints=(2,) if f.setup.limb == "feti" else (1, 2))
               if f.setup.drive == "sine" else None)
    return simulate(f.body, f.gait, f.controller, duration, terrain=f.terrain, eta_a=f.setup.eta_a,
                    replay_fps=replay_fps, activation_profile=profile, feti_eta_a=f.setup.feti_eta_a,
                    on_frame=on_frame)


def run_cells(cells: list[dict], duration: float) -> list[dict]:
    """Metrics of one beetle run per flat parameter set (a sweep worker's job)."""
    out = []
    for values in cells:
        run = run_flat(values, duration)
        out.append({**run.metrics, "warnings": float(run.warnings)})
    return out
