"""The locust femur-tibia joint of chapter 5: physical data and the neuromechanical preset.

Section 4.6.1 gives the tibia (22.8 mm, 14.9 mg), the extensor's resting length
(20.52 mm) and maximal damping (20 dyn s/cm) and the time scale tau = 1 s; Table 5.3 gives
the fitted passive joint and activation parameters, Table 5.4 the dimensionless groups.
CGS throughout, except that Table 5.3's stiffness and damping are in mN mm/rad and
mN mm s/rad (docs/model.md, "Units of Table 5.3"), converted here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)
import numpy as np

from sim.data import thesis
from sim.joints.activation import ActivationParams
from sim.joints.groups import MN_MM_IN_DYN_CM, physics_joint_groups
from sim.joints.mtu import LENGTH_CONVENTIONS, active_force_hat
from sim.params import Validated, param
from sim.bodies.timestep import compiled, timestep_param
from sim.joints.stimuli import Pulses, Spikes, Stimulus, activation_of, deactivation_rate_of
from sim.bodies.replay import static_geometry
from sim.bodies import torque_budget


@dataclass(frozen=True, kw_only=True)
class LocustFeTi(Validated):
    """The neuromechanical locust FeTi joint (Tables 5.3 and 5.4, section 4.6.1)."""

    eta_a: float = param(thesis.TABLE_5_3.eta_a, symbol="η_a^ext", unit="1", lo=0.0,
                         doc="extensor active stiffness-to-damping ratio (Table 5.1/5.3)")
    kappa_pass: float = param(thesis.TABLE_5_3.kappa_pass, symbol="κ_pass", unit="mN mm/rad", lo=0.0,
                              doc="passive joint stiffness (Table 5.3)")
    beta_pass: float = param(thesis.TABLE_5_3.beta_pass, symbol="β_pass", unit="mN mm s/rad", lo=0.0, lo_open=True,
                             doc="passive joint damping (Table 5.3)")
    tibia_length: float = param(thesis.TIBIA_LENGTH_CM, symbol="l_tibia", unit="cm", lo=0.0, lo_open=True,
                                doc="tibia length (sec. 4.6.1)")
    tibia_mass: float = param(thesis.TIBIA_MASS_G, symbol="m_tibia", unit="g", lo=0.0, lo_open=True,
                              doc="tibia mass (sec. 4.6.1)")
    L0: float = param(thesis.EXTENSOR_L0_CM, symbol="L_0^ext", unit="cm", lo=0.0, lo_open=True,
                      doc="extensor resting length (sec. 4.6.1)")
    beta_max: float = param(thesis.EXTENSOR_BETA_MAX, symbol="β_max^ext", unit="dyn s/cm", lo=0.0, lo_open=True,
                            doc="extensor maximal damping (sec. 4.6.1)")
    tau: float = param(thesis.TAU_S, symbol="τ", unit="s", lo=0.0, lo_open=True, doc="characteristic time")
    activation: ActivationParams = field(default_factory=lambda: ActivationParams.table_5_3(adaptive=True))

    @classmethod
    def table_5_3(cls) -> "LocustFeTi":
        """Table 5.3: the neuromechanical joint fitted to the single-spike trace."""
        return cls()

    @property
    def kappa_pass_cgs(self) -> float:
        """Passive stiffness [dyn cm/rad]."""
        return self.kappa_pass * MN_MM_IN_DYN_CM

    @property
    def beta_pass_cgs(self) -> float:
        """Passive damping [dyn cm s/rad]."""
        return self.beta_pass * MN_MM_IN_DYN_CM

    @property
    def torque_scale(self) -> float:
        """(L_0^ext)^2 beta_max^ext / tau [dyn cm], eq. 4.17's conversion of T_in_hat."""
        return self.L0 ** 2 * self.beta_max / self.tau

    def groups(self) -> dict:
        """Table 5.4's dimensionless groups (eta_pass, mu_j, gamma, J_hat)."""
        return physics_joint_groups(self.kappa_pass, self.beta_pass, unit="mN mm", m=self.tibia_mass,
                                    l=self.tibia_length, L0=self.L0, beta_max=self.beta_max, tau=self.tau)


# --- level 3: the MuJoCo femur-tibia joint (sections 4.6.1, 5.3.2-5.3.3) ---


#: The Ache and Matheson protocols (section 5.2.2): (number of spikes, rate in Hz).
PROTOCOLS = {"single_spike": (1, 20.0), "spikes_5_at_7_5hz": (5, 7.5), "spikes_5_at_20hz": (5, 20.0)}
DRIVES = ("pulse", "activation")


@dataclass(frozen=True, kw_only=True)
class Protocol(Validated):
    """An Ache-Matheson protocol by name, resolved against the joint's activation parameters
    when the run starts (see :func:`protocol`)."""

    kind: ClassVar[str] = "protocol"
    name: str = param("single_spike", symbol="protocol", choices=tuple(PROTOCOLS),
                      doc="Ache-Matheson protocol (section 5.2.2): 1 spike, or 5 spikes at 7.5 or 20 Hz")
    drive: str = param("activation", symbol="drive", choices=DRIVES,
                       doc="pulse: 3 ms square pulses at A_m = 1 (sec. 5.3.1); activation: spikes through "
                           "eqs. 4.19-4.21 (sec. 5.3.3)")
    onset: float = param(0.0, symbol="t_on", unit="s", lo=0.0, doc="time of the first spike")

    def resolve(self, activation: "ActivationParams") -> "Stimulus":
        return protocol(self.name, self.drive, activation, self.onset)


def protocol(name: str, drive: str = "activation", activation: ActivationParams | None = None,
             onset_s: float = 0.0) -> Stimulus:
    """An Ache-Matheson protocol as a stimulus: ``drive="pulse"`` gives 3 ms square pulses at
    A_m = 1 (section 5.3.1), ``"activation"`` spikes through eqs. 4.19-4.21 (section 5.3.3)."""
    from sim.params import ParameterError
    if name not in PROTOCOLS:
        raise ParameterError("stimulus", f"unknown protocol {name!r}; known: {', '.join(PROTOCOLS)}")
    if drive not in DRIVES:
        raise ParameterError("drive", f"must be one of {DRIVES}")
    count, rate = PROTOCOLS[name]
    if drive == "pulse":
        return Pulses(amplitude=1.0, width=0.003, count=count, rate=rate, onset=onset_s)
    return Spikes(count=count, rate=rate, onset=onset_s,
                  activation=activation or ActivationParams.table_5_3(adaptive=True))


@dataclass(frozen=True, kw_only=True)
class PhysicsJointOptions(Validated):
    """How the MuJoCo joint is built and stepped (CGS)."""

    timestep: float = timestep_param("MuJoCo time step (sec. 4.6.1: 1 ms, semi-implicit Euler)")
    gravity: float = param(thesis.G_CGS, symbol="g", unit="cm/s^2", lo=0.0, doc="gravity along -z")
    tibia_radius: float = param(0.05, symbol="r_tibia", unit="cm", lo=0.0, lo_open=True,
                                doc="capsule radius of the tibia (geometry only; mass is fixed)")
    theta_rest_deg: float = param(90.0, symbol="θ_rest", unit="deg", lo=0.0, hi=180.0,
                                  doc="rest angle: tibia hanging perpendicular to the femur")
    theta_min_deg: float = param(10.0, symbol="θ_min", unit="deg", lo=0.0, hi=180.0,
                                 doc="full flexion (sec. 5.2.1); theta_max - theta_min = 150 deg")
    theta_max_deg: float = param(160.0, symbol="θ_max", unit="deg", lo=0.0, hi=180.0,
                                 doc="full extension (sec. 5.2.1)")
    theta0_deg: float = param(90.0, symbol="θ_0", unit="deg", lo=0.0, hi=180.0,
                              doc="initial angle (sec. 4.6.1: at rest, 90 deg)")
    lmin_ratio: float = param(0.0, symbol="L_min/L_0", unit="1", lo=0.0, hi=1.0,
                              doc="shortest extensor length at full activation over L_0 (picked by the "
                                  "scan of docs/model.md 7b against Table 5.5's peaks)")
    mtu: bool = param(True, symbol="MTU", doc="drive the joint by the extensor MTU (false: passive joint only)")
    length_convention: str = param("rest", symbol="L_m origin", choices=LENGTH_CONVENTIONS,
                                   doc="rest: lengths measured from the rest length (docs/model.md 7a); printed: "
                                       "L_ext = cos θ as sec. 4.6.1 prints it, the angle measured so that the "
                                       "extensor extends")


def build_spec(p: LocustFeTi = LocustFeTi(), o: PhysicsJointOptions = PhysicsJointOptions()) -> mujoco.MjSpec:
    """The joint as an MjSpec: a fixed horizontal femur along -x, a tibia capsule hanging along
    -z at rest, a hinge about -y (positive = extension) with passive stiffness and damping,
    and one torque motor. The hinge coordinate q is theta - theta_rest [rad]."""
    spec = mujoco.MjSpec()
    spec.modelname = "locust_feti"
    spec.compiler.degree = False
    spec.option.timestep = o.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    spec.option.gravity = [0.0, 0.0, -o.gravity]
    r, l = o.tibia_radius, p.tibia_length
    femur = spec.worldbody.add_body(name="femur")
    femur.add_geom(name="femur", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[1.5 * r, 0, 0],
                   fromto=[-l, 0, 0, -1.5 * r, 0, 0], mass=0.0, contype=0, conaffinity=0,
                   rgba=[0.55, 0.6, 0.7, 1.0])
    tibia = femur.add_body(name="tibia")
    rest = math.radians(o.theta_rest_deg)
    tibia.add_joint(name="FeTi", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, -1, 0],
                    range=[math.radians(o.theta_min_deg) - rest, math.radians(o.theta_max_deg) - rest],
                    limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                    stiffness=[p.kappa_pass_cgs, 0, 0], damping=p.beta_pass_cgs, springref=0.0,
                    solref_limit=[2.0 * o.timestep, 1.0])  # stiff stops: the muscle is strong
    # The capsule spans exactly [0, l] from the joint: its caps are inside the segment.
    tibia.add_geom(name="tibia", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[r, 0, 0],
                   fromto=[0, 0, -r, 0, 0, -(l - r)], mass=p.tibia_mass, contype=0, conaffinity=0,
                   rgba=[0.85, 0.45, 0.2, 1.0])
    spec.worldbody.add_geom(name="joint_marker", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[2 * r, 0, 0],
                            contype=0, conaffinity=0, rgba=[0.8, 0.1, 0.1, 1.0])
    spec.add_actuator(name="extensor", target="FeTi", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    return spec


def compile_model(p: LocustFeTi = LocustFeTi(), o: PhysicsJointOptions = PhysicsJointOptions()) -> mujoco.MjModel:
    return compiled(build_spec(p, o))


def to_mjcf(p: LocustFeTi = LocustFeTi(), o: PhysicsJointOptions = PhysicsJointOptions()) -> str:
    """The joint as MJCF text."""
    return build_spec(p, o).to_xml()


def extensor_torque(p: LocustFeTi, theta: float, omega: float, a: float, lmin_ratio: float,
                    theta_rest: float, printed: bool = False) -> float:
    """Physical extensor torque [dyn cm] at angle ``theta`` [rad], rate ``omega`` [rad/s] and
    activation ``a``: eq. 4.16 (T_in_hat = F_ext_hat r_ext_hat, F from eq. 4.13 with sigma)
    converted by eq. 4.17 (times L_0^2 beta_max / tau).

    ``printed``: sec. 4.6.1's L_ext = cos θ', r_ext = -sin θ' with θ' = π - θ, the angle measured
    from the side that makes the extensor extend (docs/model.md 7a); in θ that is
    L = -cos θ and a moment +sin θ. Otherwise the rest convention L = 1 + cos θ - cos θ_rest."""
    s = math.sin(theta)
    if printed:
        F = active_force_hat(a, p.eta_a, lmin_ratio, -math.cos(theta), s * omega * p.tau)
        return F * s * p.torque_scale
    L = 1.0 + math.cos(theta) - math.cos(theta_rest)
    F = active_force_hat(a, p.eta_a, lmin_ratio, L, -s * omega * p.tau)
    return F * (-s) * p.torque_scale


def extensor_damping(p: LocustFeTi, theta: float, a: float) -> float:
    """The velocity part of :func:`extensor_torque`, as a rotational damping [dyn cm s/rad]:
    -dT/domega = sigma(A) sin^2(theta) L_0^2 beta_max (the -dL/dt term of eq. 4.13)."""
    s = math.sin(theta)
    return min(max(a, 0.0), 1.0) * s * s * p.L0 ** 2 * p.beta_max


@dataclass
class PhysicsRun:
    """A run of the physics joint: ``t`` [s], ``theta`` [rad], ``omega`` [rad/s], activation
    ``a`` [1], extensor torque [dyn cm] (eq. 4.17, viscous part included), ``warnings`` (MuJoCo warning counters) and an optional
    replay; ``g_a`` [1], the deactivation rate of eq. 4.21 behind ``a`` (None when the
    stimulus prescribes the activation, e.g. square pulses); ``budget`` (with ``budget=True``):
    the joint's torque budget, part -> (T,) [dyn cm] (:mod:`sim.bodies.torque_budget`;
    ``mtu_implicit`` and ``contact`` are zero: the extensor's stiffness is explicit and the
    tibia touches nothing)."""

    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    a: np.ndarray
    torque: np.ndarray
    warnings: int
    replay: dict | None = None
    g_a: np.ndarray | None = None
    budget: dict[str, np.ndarray] | None = None


def simulate(p: LocustFeTi = LocustFeTi(), stimulus: Stimulus | None = None, duration: float = 1.0,
             o: PhysicsJointOptions = PhysicsJointOptions(), *, replay_fps: float | None = None,
             model: mujoco.MjModel | None = None, budget: bool = False) -> PhysicsRun:
    """Step the MuJoCo joint for ``duration`` [s] under ``stimulus`` (times in s; default one
    3 ms pulse). Each step the extensor torque is computed from the current state and applied
    to the motor. With ``replay_fps`` the tibia pose is recorded at that frame rate; with
    ``budget`` the joint's torque budget at every sample (the forward pass of each step, and
    one more at the last sample, whose motor is off as its ``torque`` is 0)."""
    stimulus = stimulus if stimulus is not None else protocol("single_spike", "pulse")
    if isinstance(stimulus, Protocol):
        stimulus = stimulus.resolve(p.activation)
    m = model if model is not None else compile_model(p, o)
    d = mujoco.MjData(m)
    rest = math.radians(o.theta_rest_deg)
    d.qpos[0] = math.radians(o.theta0_deg) - rest
    mujoco.mj_forward(m, d)
    n = int(round(duration / m.opt.timestep))
    t = np.arange(n + 1) * m.opt.timestep
    _, a_ext = activation_of(stimulus, t, duration)
    if not o.mtu:
        a_ext = np.zeros_like(a_ext)
    theta = np.empty(n + 1)
    omega = np.empty(n + 1)
    torque = np.zeros(n + 1)
    frames = []
    stride = max(1, int(round(1.0 / (replay_fps * m.opt.timestep)))) if replay_fps else 0
    tibia = m.body("tibia").id
    lmin = o.lmin_ratio
    printed = o.length_convention == "printed"
    beta0 = float(m.dof_damping[0])
    parts = np.zeros((n + 1, len(torque_budget.PARTS), 1)) if budget else None
    if budget:
        torque_budget.check_model(m)
    dof, beta = np.zeros(1, dtype=np.int64), np.array([beta0])
    for i in range(n + 1):
        th, om = d.qpos[0] + rest, d.qvel[0]
        theta[i], omega[i] = th, om
        if stride and i % stride == 0:
            mujoco.mj_kinematics(m, d)  # poses of the current qpos (mj_step leaves them one step old)
            frames.append((d.time, *d.xpos[tibia], *d.xquat[tibia], th))
        if i == n:
            if parts is not None:
                d.ctrl[0] = 0.0
                m.dof_damping[0] = beta0
                mujoco.mj_forward(m, d)
                torque_budget.split(m, d, dof, d.qvel[:1].copy(), torque[i:i + 1], d.ctrl[:1], beta, parts[i])
            break
        if a_ext[i] > 0.0:
            # The MTU's viscous term is handed to MuJoCo as joint damping, which its Euler
            # integrator treats implicitly; applied explicitly through the motor it would be
            # unstable at 1 ms (rate L_0^2 beta_max / J = 3300/s). The motor gets the rest.
            c = extensor_damping(p, th, a_ext[i])
            tq = extensor_torque(p, th, om, a_ext[i], lmin, rest, printed) + c * om
            m.dof_damping[0] = beta0 + c
            torque[i] = tq - c * om
        else:
            tq = 0.0
            m.dof_damping[0] = beta0
        d.ctrl[0] = tq
        mujoco.mj_step(m, d)
        if parts is not None:  # mj_step's forward pass is sample i's state
            torque_budget.split(m, d, dof, omega[i:i + 1], torque[i:i + 1], d.ctrl[:1], beta, parts[i])
    m.dof_damping[0] = beta0
    warnings = int(sum(w.number for w in d.warning))
    rep = None
    if stride:
        f = np.asarray(frames, dtype=np.float32)
        rep = {**static_geometry(m), "fps": np.float32(replay_fps), "t": f[:, 0],
               "body": np.array(["tibia"]), "pos": f[:, 1:4][:, None, :], "quat": f[:, 4:8][:, None, :],
               "theta_deg": np.degrees(f[:, 8])}
    g_a = deactivation_rate_of(stimulus, t, duration) if o.mtu else None
    bud = None if parts is None else {p: parts[:, k, 0] for k, p in enumerate(torque_budget.PARTS)}
    return PhysicsRun(t=t, theta=theta, omega=omega, a=a_ext, torque=torque, warnings=warnings, replay=rep, g_a=g_a,
                      budget=bud)


# --- flat parameter names (CLI, sweeps, HTTP) ---

def parameter_infos() -> dict:
    """Every parameter of the physics joint under its flat name: the joint (LocustFeTi), the
    MuJoCo build (PhysicsJointOptions) and the activation model (Table 5.3, adaptive)."""
    from sim.params import infos
    return {**infos(LocustFeTi), **infos(PhysicsJointOptions), **ActivationParams.table_5_3_infos()}


def from_flat(values: dict) -> tuple[LocustFeTi, PhysicsJointOptions]:
    """Build the joint and its options from flat names (see :func:`parameter_infos`)."""
    from sim.params import ParameterError, check_flat, pick
    values = check_flat(values, parameter_infos(), "locust_joint")
    act = ActivationParams(**{**ActivationParams.table_5_3().as_dict(), **pick(values, ActivationParams)})
    joint = LocustFeTi(**pick(values, LocustFeTi), activation=act)
    opts = PhysicsJointOptions(**pick(values, PhysicsJointOptions))
    if opts.theta_min_deg >= opts.theta_max_deg:
        raise ParameterError("theta_min_deg", "must be below theta_max_deg")
    return joint, opts
