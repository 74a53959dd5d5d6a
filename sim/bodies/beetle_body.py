"""The dung beetle body (level 4): anatomy as data (Tables 4.2, 4.3, 7.1) and its MuJoCo model.

Frame: x forward, y left, z up; CGS (cm, g, s). The body is a thorax and an abdomen
ellipsoid (rigid, no joint between them, sec. 4.7). Each leg is a chain thorax ->
coxa (ellipsoid) -> femur (capsule) -> tibia (capsule) with three hinges:

* ThC, protraction (+) / retraction about the body's vertical axis;
* CFe, elevation (+) / depression about the horizontal axis across the leg;
* FeTi, extension (+) / flexion about the same axis as CFe.

The thesis locks two ThC DoFs and one CFe DoF of its Blender armature; we omit them.
Segment sizes and masses are Table 4.2's; joint positions, segment directions and the
standing posture are ours, placed after a dung beetle's sprawled posture and Fig. 4.5
(``LegGeometry`` below, documented in docs/model.md). Inertia follows from uniform
density (MuJoCo, from the geoms and their masses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)
import numpy as np

from sim.data.thesis import (G_CGS, RANGE_DEG, TABLE_4_2_BODY, TABLE_4_2_LEGS, TABLE_4_3, TABLE_7_1,
                             TORSO_COM_HEIGHT_CM)
from sim.joints.groups import MN_MM_IN_DYN_CM
from sim.params import ParameterError, Validated, param
from sim.bodies.timestep import compiled, timestep_param

LEGS = ("L1", "L2", "L3", "R1", "R2", "R3")  # left/right, front to hind
JOINTS = ("ThC", "CFe", "FeTi")
#: Each joint in words, as a reader names it (the thesis's abbreviations spelt out).
JOINT_WORDS = {"ThC": "thorax-coxa", "CFe": "coxa-femur", "FeTi": "femur-tibia"}
PAIRS = ("front", "middle", "hind")


@dataclass(frozen=True, kw_only=True)
class Segment:
    """A leg segment of Table 4.2: length and width [cm], mass [g]."""

    length: float
    width: float
    mass: float


#: Table 4.2: thorax and abdomen (length, width, height [cm], mass [g]).
THORAX, ABDOMEN = TABLE_4_2_BODY["thorax"], TABLE_4_2_BODY["abdomen"]
#: Table 4.2: coxa, femur, tibia per leg pair.
SEGMENTS = {pair: tuple(Segment(length=l, width=w, mass=m) for l, w, m in segs)
            for pair, segs in TABLE_4_2_LEGS.items()}
#: Table 4.3: torque scale S_m [dyn cm] per joint and pair.
S_M = TABLE_4_3
#: Table 7.1: passive stiffness [mN mm/rad] and damping [mN mm s/rad] per joint and pair.
PASSIVE = TABLE_7_1


@dataclass(frozen=True, kw_only=True)
class LegGeometry:
    """Where a leg attaches and how it sits at rest (our placement, docs/model.md).

    ``attach``: ThC position on the left side in the thorax frame [cm] (mirrored for the
    right); ``yaw_deg``: direction of the leg in the horizontal plane, positive forward of
    lateral; ``coxa_down_deg``: coxa below horizontal; ``femur_up_deg``: femur above
    horizontal. The tibia's rest angle is solved so the foot touches the ground with the
    body at its standing height."""

    attach: tuple[float, float, float]
    yaw_deg: float
    coxa_down_deg: float = 50.0
    femur_up_deg: float = 25.0


GEOMETRY = {"front": LegGeometry(attach=(0.20, 0.17, -0.10), yaw_deg=40.0),
            "middle": LegGeometry(attach=(-0.07, 0.20, -0.12), yaw_deg=-5.0),
            "hind": LegGeometry(attach=(-0.22, 0.16, -0.12), yaw_deg=-40.0, coxa_down_deg=35.0,
                                femur_up_deg=40.0)}
#: The placement solved from the thesis's statements (docs/model.md §10, "The posture as a
#: reading"; re-derived by ``python -m sim.tools.solve_posture``): our attach points, the angles
#: closest to ours that meet the criteria of :mod:`sim.bodies.posture` at 0.8 cm.
GEOMETRY_SOLVED = {
    "front": LegGeometry(attach=(0.20, 0.17, -0.10), yaw_deg=54.75, coxa_down_deg=47.73, femur_up_deg=-21.76),
    "middle": LegGeometry(attach=(-0.07, 0.20, -0.12), yaw_deg=10.31, coxa_down_deg=66.01, femur_up_deg=-18.02),
    "hind": LegGeometry(attach=(-0.22, 0.16, -0.12), yaw_deg=-38.51, coxa_down_deg=47.13, femur_up_deg=15.64)}


@dataclass(frozen=True)
class Posture:
    """A leg placement per pair and the thorax centre's height above flat ground [cm] at rest."""

    geometry: dict
    height_cm: float


#: Our placement's standing height [cm]: where GEOMETRY's legs hold the thorax at rest (ours,
#: not the thesis's; the one declaration every layer asks, through POSTURES).
OUR_HEIGHT_CM = 0.42
#: The ``posture`` reading's choices: ours (OUR_HEIGHT_CM), and the one solved from the thesis
#: at sec. 7.2.3's torso height (thesis.TORSO_COM_HEIGHT_CM).
POSTURES = {"ours": Posture(GEOMETRY, OUR_HEIGHT_CM), "solved": Posture(GEOMETRY_SOLVED, TORSO_COM_HEIGHT_CM)}


@dataclass(frozen=True, kw_only=True)
class BeetleParams(Validated):
    """Whole-body model options (CGS)."""

    S_mass: float = param(1.0, symbol="S_mass", unit="1", lo=0.0, lo_open=True, hi=100.0,
                          doc="load scale (sec. 7.2.3); what it scales: \"S_mass of\"")
    mass_scaling: str = param("body_weight", symbol="S_mass of", choices=("trunk", "body_weight", "all_segments"),
                              doc="trunk: S_mass multiplies the thorax and abdomen masses; body_weight: the "
                                  "trunk carries (S_mass - 1) whole-body weights more (Fig. 7.6: 'multiples of "
                                  "the insect body weight'); all_segments: S_mass multiplies every body's mass and "
                                  "inertia, legs included (sec. 7.2.3: 'S_mass x m_body', 'greater gravitational "
                                  "and inertial demands placed on the legs')")
    posture: str = param("solved", symbol="posture", choices=tuple(POSTURES),
                         doc=f"leg placement and standing height: ours ({OUR_HEIGHT_CM:g} cm), or solved from "
                             f"the thesis (the torso's centre at sec. 7.2.3's {TORSO_COM_HEIGHT_CM:g} cm, passive "
                             "support, no self-contact over the 1.2 Hz gait; docs/model.md §10)")
    stand_height_cm: float | None = param(None, symbol="h", unit="cm", lo=0.1, hi=1.0, kind="float", optional=True,
                                          doc="thorax centre above the ground in the rest posture; null: the "
                                              f"posture's own (ours {OUR_HEIGHT_CM:g}, solved "
                                              f"{TORSO_COM_HEIGHT_CM:g})")
    contact_exclusions: str = param("contralateral", symbol="no contact", choices=("all_pairs", "contralateral"),
                                    doc="all_pairs: body and leg segments touch only the ground; contralateral: "
                                        "only contralateral leg-segment pairs never collide (sec. 4.7)")
    timestep: float = timestep_param("MuJoCo time step (1 ms, semi-implicit Euler)")
    friction: float = param(0.5, symbol="μ_s", unit="1", lo=0.0, doc="sliding friction (sec. 4.7)")
    contact_timeconst: float = param(0.004, symbol="solref_0", unit="s", lo=0.0, lo_open=True,
                                     doc="contact time constant: stiff, near-rigid contacts")
    eta_j_scale: float = param(1.0, symbol="S_ηj", unit="1", lo=0.0,
                               doc="multiplies every Table 7.1 stiffness at fixed damping, so every joint's "
                                   "eta_j = kappa / beta tau scales (Fig. 7.8A)")
    passive_scale: float = param(1.0, symbol="S_pass", unit="1", lo=0.0,
                                 doc="multiplies every Table 7.1 stiffness and damping")
    armature: float = param(0.0, symbol="I_a", unit="g cm^2", lo=0.0,
                            doc="added joint inertia (0: the thesis has none)")
    noslip_iterations: int = param(3, symbol="n_noslip", unit="1", lo=0, hi=100,
                                     doc="no-slip solver iterations (sec. 4.7: 3)")
    feti_eta_j: float | None = param(None, symbol="η_j,FeTi", unit="1", lo=0.0, lo_open=True, kind="float",
                                     optional=True,
                                     doc="if set, FeTi stiffness = eta_j beta_FeTi / tau (Fig. 7.3); null: Table 7.1")
    fixed_body: bool = False
    lock_thc: bool = False
    lock_cfe: bool = False

    def __post_init__(self):
        super().__post_init__()
        if self.S_mass < 1 and trunk_scale(self) <= 0:  # body_weight: (S_mass - 1) body weights off a trunk lighter than that
            least = 1.0 - (THORAX[3] + ABDOMEN[3]) / (THORAX[3] + ABDOMEN[3] + _legs_mass())
            raise ParameterError("S_mass", f"must be > {least:.3g} when S_mass scales the body weight: "
                                           "below that the trunk's mass would not be positive")


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def posture_of(p: "BeetleParams") -> Posture:
    """The placement and standing height [cm] of ``p``: its ``posture``, at ``stand_height_cm``
    where that is set."""
    base = POSTURES[p.posture]
    return base if p.stand_height_cm is None else Posture(base.geometry, p.stand_height_cm)


def leg_frame(leg: str, geometry: dict = GEOMETRY):
    """(side s = +1 left / -1 right, pair, lateral direction e, across axis a) of a leg."""
    s = 1.0 if leg[0] == "L" else -1.0
    pair = PAIRS[int(leg[1]) - 1]
    psi = math.radians(geometry[pair].yaw_deg)
    e = np.array([math.sin(psi), s * math.cos(psi), 0.0])
    a = np.cross(e, [0.0, 0.0, 1.0])
    a = a if s > 0 else a  # e x z is +x for the left leg and, mirrored, -x for the right
    return s, pair, e, a


def rest_points(leg: str, p: BeetleParams = BeetleParams(), posture: Posture | None = None):
    """ThC, CFe, FeTi and foot positions [cm] in the thorax frame at rest (``posture``: instead
    of ``p``'s, e.g. a candidate of the posture solver)."""
    post = posture or posture_of(p)
    s, pair, e, _ = leg_frame(leg, post.geometry)
    g = post.geometry[pair]
    coxa, femur, tibia = SEGMENTS[pair]
    thc = np.array([g.attach[0], s * g.attach[1], g.attach[2]])
    dc, df = math.radians(g.coxa_down_deg), math.radians(g.femur_up_deg)
    cfe = thc + coxa.length * (math.cos(dc) * e - math.sin(dc) * np.array([0, 0, 1.0]))
    feti = cfe + femur.length * (math.cos(df) * e + math.sin(df) * np.array([0, 0, 1.0]))
    drop = feti[2] + post.height_cm  # the foot must reach z = -height
    if drop > tibia.length:
        raise ParameterError("stand_height_cm", f"the {pair} tibia cannot reach the ground at this height")
    phi = math.asin(max(-1.0, min(1.0, math.sqrt(max(tibia.length ** 2 - drop ** 2, 0.0)) / tibia.length)))
    foot = feti + tibia.length * (math.sin(phi) * e - math.cos(phi) * np.array([0, 0, 1.0]))
    return thc, cfe, feti, foot


def trunk_scale(p: BeetleParams = BeetleParams()) -> float:
    """The factor on Table 4.2's thorax and abdomen masses: S_mass (``mass_scaling="trunk"`` or
    ``"all_segments"``), or the one that adds (S_mass - 1) whole-body masses to the trunk
    (``"body_weight"``)."""
    trunk = THORAX[3] + ABDOMEN[3]
    if p.mass_scaling in ("trunk", "all_segments"):
        return p.S_mass
    return 1.0 + (p.S_mass - 1.0) * (trunk + _legs_mass()) / trunk


def leg_scale(p: BeetleParams = BeetleParams()) -> float:
    """The factor on Table 4.2's leg segment masses: S_mass under ``"all_segments"``, else 1.
    Inertia follows the mass: MuJoCo computes it from each geom at uniform density, so a mass
    S_mass times larger on the same geom has S_mass times its inertia."""
    return p.S_mass if p.mass_scaling == "all_segments" else 1.0


def _legs_mass() -> float:
    return sum(seg.mass for pair in PAIRS for seg in SEGMENTS[pair]) * 2


def total_mass(p: BeetleParams = BeetleParams()) -> float:
    """Table 4.2's mass [g] with the trunk (:func:`trunk_scale`) and legs (:func:`leg_scale`) scaled."""
    return trunk_scale(p) * (THORAX[3] + ABDOMEN[3]) + leg_scale(p) * _legs_mass()


def build_spec(p: BeetleParams = BeetleParams(), terrain=None, posture: Posture | None = None) -> mujoco.MjSpec:
    """The beetle as an MjSpec on ``terrain`` (a callable adding ground geoms to the world
    body; default a flat plane). One motor per joint, named ``<leg>_<joint>``. ``posture``:
    instead of ``p``'s (the posture solver's candidates)."""
    posture = posture or posture_of(p)
    spec = mujoco.MjSpec()
    spec.modelname = "dung_beetle"
    spec.compiler.degree = False
    o = spec.option
    o.timestep = p.timestep
    o.integrator = mujoco.mjtIntegrator.mjINT_EULER
    o.gravity = [0.0, 0.0, -G_CGS]
    o.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    o.noslip_iterations = int(p.noslip_iterations)
    friction = [p.friction, 0.005, 0.0001]
    solref = [p.contact_timeconst, 1.0]
    world = spec.worldbody
    if terrain is None:
        from sim.bodies.terrain import Flat
        terrain = Flat()
    terrain(world, friction=friction, solref=solref)
    # Start above the highest ground under the body (uneven ground), then settle.
    z0 = posture.height_cm + 0.005 + getattr(terrain, "h_max", 0.0)
    body = world.add_body(name="thorax", pos=[0, 0, z0])
    if p.fixed_body:
        body.pos = [0, 0, z0 + 0.5]
    else:
        body.add_freejoint(name="root")
    lt, wt, ht, mt = THORAX
    body.add_geom(name="thorax", type=mujoco.mjtGeom.mjGEOM_ELLIPSOID, size=[lt / 2, wt / 2, ht / 2],
                  mass=mt * trunk_scale(p), contype=2, conaffinity=_affinity(p), condim=6, friction=friction,
                  solref=solref, rgba=[0.25, 0.22, 0.3, 1])
    la, wa, ha, ma = ABDOMEN
    abdomen = body.add_body(name="abdomen", pos=[-(lt / 2 + la / 2) + 0.05, 0, 0.02])
    abdomen.add_geom(name="abdomen", type=mujoco.mjtGeom.mjGEOM_ELLIPSOID, size=[la / 2, wa / 2, ha / 2],
                     mass=ma * trunk_scale(p), contype=2, conaffinity=_affinity(p), condim=6, friction=friction,
                     solref=solref, rgba=[0.2, 0.3, 0.45, 1])
    for leg in LEGS:
        _add_leg(spec, body, leg, p, friction, solref, posture)
    if p.contact_exclusions == "contralateral":
        _exclude_contralateral(spec)
    return spec


def _affinity(p: BeetleParams) -> int:
    """Body and leg geoms have contype 2; the ground contype 1. Affinity 1 lets them touch the
    ground only; 3 also each other (then the excluded pairs are listed)."""
    return 1 if p.contact_exclusions == "all_pairs" else 3


def _exclude_contralateral(spec) -> None:
    """Sec. 4.7: contralateral leg-segment pairs never collide (parents and children never do in
    MuJoCo; each coxa and the thorax are excluded with the leg)."""
    segments = ("coxa", "femur", "tibia")
    for left in (leg for leg in LEGS if leg[0] == "L"):
        for right in (leg for leg in LEGS if leg[0] == "R"):
            for a in segments:
                for b in segments:
                    spec.add_exclude(bodyname1=f"{left}_{a}", bodyname2=f"{right}_{b}")


#: The touch site's radius over the tibia capsule's: large enough to hold every contact point
#: of the capsule with the ground (they lie within the penetration depth of its surface).
TOUCH_SITE_SCALE = 1.5


def _seg_geom(parent, name, kind, start, end, width, mass, friction, solref, rgba, affinity: int = 1):
    start, end = np.asarray(start), np.asarray(end)
    if kind == "capsule":
        r = width / 2
        d = _unit(end - start)
        parent.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[r, 0, 0],
                        fromto=[*(start + r * d), *(end - r * d)], mass=mass, contype=2, conaffinity=affinity,
                        condim=6, friction=friction, solref=solref, rgba=rgba)
    else:  # ellipsoid along the segment
        d = end - start
        length = float(np.linalg.norm(d))
        z = d / length
        x = _unit(np.cross([0, 0, 1.0], z)) if abs(z[2]) < 0.99 else np.array([1.0, 0, 0])
        y = np.cross(z, x)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.column_stack([x, y, z]).ravel())
        parent.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_ELLIPSOID, size=[width / 2, width / 2, length / 2],
                        pos=(start + end) / 2, quat=quat, mass=mass, contype=2, conaffinity=affinity, condim=6,
                        friction=friction, solref=solref, rgba=rgba)


def _add_leg(spec, thorax, leg, p: BeetleParams, friction, solref, posture: Posture):
    s, pair, e, a = leg_frame(leg, posture.geometry)
    thc, cfe, feti, foot = rest_points(leg, p, posture)
    coxa_seg, femur_seg, tibia_seg = SEGMENTS[pair]
    axes = {"ThC": [0.0, 0.0, -s], "CFe": list(a), "FeTi": list(a)}
    colours = {"coxa": [0.55, 0.35, 0.2, 1], "femur": [0.75, 0.5, 0.25, 1], "tibia": [0.9, 0.65, 0.3, 1]}
    parent, origin = thorax, np.zeros(3)
    points = {"ThC": thc, "CFe": cfe, "FeTi": feti}
    ends = {"ThC": cfe, "CFe": feti, "FeTi": foot}
    names = {"ThC": "coxa", "CFe": "femur", "FeTi": "tibia"}
    segs = {"ThC": coxa_seg, "CFe": femur_seg, "FeTi": tibia_seg}
    for joint in JOINTS:
        b = parent.add_body(name=f"{leg}_{names[joint]}", pos=list(points[joint] - origin))
        k, c = PASSIVE[pair][joint]
        if joint == "FeTi" and p.feti_eta_j is not None:
            k = p.feti_eta_j * c  # tau = 1 s
        half = math.radians(RANGE_DEG[pair][joint]) / 2
        locked = (p.lock_thc and joint == "ThC") or (p.lock_cfe and joint == "CFe")
        b.add_joint(name=f"{leg}_{joint}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axes[joint],
                    range=[-half, half] if not locked else [-1e-6, 1e-6], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                    stiffness=[k * MN_MM_IN_DYN_CM * p.passive_scale * p.eta_j_scale, 0, 0],
                    damping=c * MN_MM_IN_DYN_CM * p.passive_scale, armature=p.armature,
                    solref_limit=[2 * p.timestep, 1.0])
        seg = segs[joint]
        _seg_geom(b, f"{leg}_{names[joint]}", "ellipsoid" if joint == "ThC" else "capsule",
                  np.zeros(3), ends[joint] - points[joint], seg.width, seg.mass * leg_scale(p), friction, solref,
                  colours[names[joint]], _affinity(p))
        spec.add_actuator(name=f"{leg}_{joint}", target=f"{leg}_{joint}", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        if joint == "FeTi":
            # Stance is read from the normal force of the tibia's ground contacts: a touch sensor
            # on a site enclosing the tibia capsule (sensors do not change the dynamics).
            r = TOUCH_SITE_SCALE * seg.width / 2
            d = _unit(ends[joint] - points[joint])
            end = ends[joint] - points[joint]
            b.add_site(name=f"{leg}_foot", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[r, 0, 0],
                       fromto=[*(seg.width / 2 * d), *(end - seg.width / 2 * d)], rgba=[0, 0, 0, 0])
            spec.add_sensor(name=f"{leg}_touch", type=mujoco.mjtSensor.mjSENS_TOUCH,
                            objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"{leg}_foot")
        parent, origin = b, points[joint]
    # Neighbouring segments touch at their joints; they never collide (and legs only touch
    # the ground, by contype/conaffinity).
    spec.add_exclude(bodyname1="thorax", bodyname2=f"{leg}_coxa")


def compile_model(p: BeetleParams = BeetleParams(), terrain=None, posture: Posture | None = None) -> mujoco.MjModel:
    return compiled(build_spec(p, terrain, posture))


def to_mjcf(p: BeetleParams = BeetleParams(), terrain=None) -> str:
    return build_spec(p, terrain).to_xml()
