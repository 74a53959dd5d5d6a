"""The beetle's posture solved from the thesis's statements (docs/model.md §10, "The posture as a
reading"): the criteria as measurable numbers, and the solver that finds the leg placement
closest to ours meeting them.

Lengths in cm, angles in degrees, forces in dyn, stiffness in dyn cm/rad (CGS). Every criterion
below is a named constant written in docs/model.md before the first solve.
"""

from __future__ import annotations

import math
from dataclasses import replace

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)
import numpy as np

from sim.bodies import beetle_body as B
from sim.bodies.controllers import TripodGait
from sim.data.thesis import G_CGS, RANGE_DEG, TORSO_COM_HEIGHT_CM
from sim.joints.groups import MN_MM_IN_DYN_CM

# --- criteria (docs/model.md §10) ---

#: 2: passive standing, no activation, for this long [s]; the thorax centre ends within
#: [h - SAG_MAX_CM, h + RISE_MAX_CM], tilt <= SAG_TILT_MAX_DEG, six feet in stance.
SAG_STAND_S = 2.0
SAG_MAX_CM = 0.1 * TORSO_COM_HEIGHT_CM
RISE_MAX_CM = 0.01
SAG_TILT_MAX_DEG = 5.0
#: 2, the static estimate of a leg's drop under W/6 [cm], bounded in the optimiser before the
#: first solve showed it cannot be met (docs/model.md §10); reported, not a constraint.
SAG_ESTIMATE_MAX_CM = 0.5 * SAG_MAX_CM
#: 3: instants per gait cycle, and the least clearance between geoms that may collide [cm].
GAIT_SAMPLES = 96
CLEARANCE_MIN_CM = 0.02
#: 4(a): every gait target this far inside its joint's range [deg]; 4(b): interior angles at rest
#: at least half the range plus this [deg].
RANGE_MARGIN_DEG = 5.0
#: 5: non-tibia geoms at rest at least this far above the ground [cm].
GROUND_CLEARANCE_CM = 0.05
#: 6(a): feet at least this far from the midline [cm] (the abdomen's half-width, Table 4.2).
SPRAWL_MIN_Y_CM = B.ABDOMEN[1] / 2
#: 6(b): the centre of mass's ground projection inside each tripod's triangle by this [cm].
TRIPOD_MARGIN_CM = 0.05
TRIPODS = (("L1", "R2", "L3"), ("R1", "L2", "R3"))

# --- the free variables and the method ---

#: Per pair: (yaw, coxa below horizontal, femur above horizontal) bounds [deg].
BOUNDS_DEG = {pair: ((B.GEOMETRY[pair].yaw_deg - 20.0, B.GEOMETRY[pair].yaw_deg + 20.0), (0.0, 90.0),
                     (-60.0, 40.0)) for pair in B.PAIRS}
SCALE_DEG = 20.0
RHOBEG_DEG = 5.0
TOL_DEG = 1e-3
MAXITER = 4000
BUFFER = 1e-3  # each constraint asked with this buffer in its unit (cm or deg)
RESTARTS, SEED = 8, 0
#: Added after the first solve (every start ended within 0.04 of feasible, none inside): each
#: end is polished by a second COBYLA from it with this larger buffer.
POLISH_BUFFER = 0.02
ROUND_DEG = 2  # stored angles: 0.01 deg


def _vector(geometry: dict) -> np.ndarray:
    return np.array([v for pair in B.PAIRS for v in (geometry[pair].yaw_deg, geometry[pair].coxa_down_deg,
                                                     geometry[pair].femur_up_deg)])


def _geometry(x) -> dict:
    return {pair: replace(B.GEOMETRY[pair], yaw_deg=float(x[3 * i]), coxa_down_deg=float(x[3 * i + 1]),
                          femur_up_deg=float(x[3 * i + 2])) for i, pair in enumerate(B.PAIRS)}


X_OURS = _vector(B.GEOMETRY)
LO = np.array([b[0] for pair in B.PAIRS for b in BOUNDS_DEG[pair]])
HI = np.array([b[1] for pair in B.PAIRS for b in BOUNDS_DEG[pair]])


def _angle_deg(u, v) -> float:
    return math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v)))))))


def gait_targets(gait: TripodGait = TripodGait(), samples: int = GAIT_SAMPLES) -> np.ndarray:
    """(samples, 6, 3) target angles [rad] over one cycle after the ramp."""
    t0 = max(gait.ramp_s, 0.0) + 0.5
    return np.array([gait.targets(t0 + k / (samples * gait.f_hz)) for k in range(samples)])


def _pose(m, d, height: float, q=None) -> None:
    """Body held level with the thorax centre at ``height``; joints at ``q`` (6 x 3) [rad]."""
    d.qpos[:] = 0.0
    d.qpos[:3] = (0.0, 0.0, height)
    d.qpos[3] = 1.0
    if q is not None:
        for i, leg in enumerate(B.LEGS):
            for j, joint in enumerate(B.JOINTS):
                d.qpos[m.joint(f"{leg}_{joint}").qposadr[0]] = q[i, j]
    mujoco.mj_kinematics(m, d)


def collidable_pairs(m) -> list[tuple[int, int]]:
    """Geom pairs (no ground) that MuJoCo may bring into contact: compatible contype/conaffinity,
    not in one body, not parent and child, not excluded."""
    excluded = set(int(s) for s in m.exclude_signature[:m.nexclude])
    out = []
    for g1 in range(m.ngeom):
        for g2 in range(g1 + 1, m.ngeom):
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            if 0 in (b1, b2) or b1 == b2 or m.body_parentid[b1] == b2 or m.body_parentid[b2] == b1:
                continue
            if not (m.geom_contype[g1] & m.geom_conaffinity[g2] or m.geom_contype[g2] & m.geom_conaffinity[g1]):
                continue
            lo, hi = min(b1, b2), max(b1, b2)
            if (lo << 16) + hi in excluded or (hi << 16) + lo in excluded:
                continue
            out.append((g1, g2))
    return out


def gait_clearance(m, height: float, targets=None) -> tuple[float, tuple[str, str]]:
    """Criterion 3: the least distance [cm] between collidable geoms over the gait's target poses
    (body held at ``height``), and the pair closest."""
    d = mujoco.MjData(m)
    pairs = collidable_pairs(m)
    g1s, g2s = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    reach = m.geom_rbound[g1s] + m.geom_rbound[g2s]
    best, which = math.inf, ("", "")
    fromto = np.zeros(6)
    for q in (gait_targets() if targets is None else targets):
        _pose(m, d, height, q)
        gap = np.linalg.norm(d.geom_xpos[g1s] - d.geom_xpos[g2s], axis=1) - reach
        for k in np.flatnonzero(gap < best):  # bounding spheres farther apart than the best: skip
            dist = mujoco.mj_geomDistance(m, d, int(g1s[k]), int(g2s[k]), best if math.isfinite(best) else 1.0,
                                          fromto)
            if dist < best:
                best, which = dist, (m.geom(int(g1s[k])).name, m.geom(int(g2s[k])).name)
    return best, which


def self_contacts(m, height: float, targets=None) -> list[tuple[str, str]]:
    """Criterion 3 by ``mj_forward``: the non-ground contacts at the gait's target poses."""
    d = mujoco.MjData(m)
    out = []
    for q in (gait_targets() if targets is None else targets):
        _pose(m, d, height, q)
        mujoco.mj_forward(m, d)
        for c in d.contact[:d.ncon]:
            if 0 not in (m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]):
                out.append((m.geom(c.geom1).name, m.geom(c.geom2).name))
    return out


def sag_estimate(posture: B.Posture) -> float:
    """Criterion 2, static estimate: the largest leg drop [cm] under W/6 at its foot,
    (W/6) sum r^2 / kappa over CFe and FeTi."""
    load = B.total_mass() * G_CGS / 6
    worst = 0.0
    for leg in B.LEGS:
        _, pair, e, _ = B.leg_frame(leg, posture.geometry)
        _, cfe, feti, foot = B.rest_points(leg, posture=posture)
        c = sum((float(np.dot(foot - j, e))) ** 2 / (B.PASSIVE[pair][name][0] * MN_MM_IN_DYN_CM)
                for j, name in ((cfe, "CFe"), (feti, "FeTi")))
        worst = max(worst, load * c)
    return worst


def interior_angles(posture: B.Posture) -> dict[str, tuple[float, float]]:
    """Criterion 4(b): per pair, (coxa-femur, femur-tibia) interior angles at rest [deg]."""
    out = {}
    for pair, leg in zip(B.PAIRS, ("L1", "L2", "L3")):
        thc, cfe, feti, foot = B.rest_points(leg, posture=posture)
        out[pair] = (_angle_deg(thc - cfe, feti - cfe), _angle_deg(cfe - feti, foot - feti))
    return out


def ground_clearance(m, height: float) -> float:
    """Criterion 5: the least height [cm] above the ground of a non-tibia geom at rest."""
    d = mujoco.MjData(m)
    _pose(m, d, height)
    floor = next(g for g in range(m.ngeom) if m.geom_bodyid[g] == 0)
    fromto = np.zeros(6)
    return min(mujoco.mj_geomDistance(m, d, g, floor, 10.0, fromto) for g in range(m.ngeom)
               if m.geom_bodyid[g] != 0 and not m.geom(g).name.endswith("tibia"))


def sprawl(m, posture: B.Posture) -> tuple[float, float]:
    """Criterion 6: (least |y| of a foot [cm], least margin [cm] of the centre of mass's ground
    projection inside a tripod's foot triangle; negative: outside)."""
    feet = {leg: B.rest_points(leg, posture=posture)[3] for leg in B.LEGS}
    d = mujoco.MjData(m)
    _pose(m, d, posture.height_cm)
    mujoco.mj_comPos(m, d)
    com = d.subtree_com[m.body("thorax").id][:2]
    margin = math.inf
    for tri in TRIPODS:
        pts = [feet[leg][:2] for leg in tri]
        centre = np.mean(pts, axis=0)
        for a, b in zip(pts, pts[1:] + pts[:1]):
            n = np.array([b[1] - a[1], a[0] - b[0]])
            n /= np.linalg.norm(n)
            if np.dot(centre - a, n) < 0:
                n = -n  # inward normal
            margin = min(margin, float(np.dot(com - a, n)))
    return min(abs(f[1]) for f in feet.values()), margin


def range_margin_deg(targets=None) -> float:
    """Criterion 4(a): the least distance [deg] of a gait target from its joint's limit (ranges
    centred on the rest posture)."""
    q = np.degrees(np.abs(gait_targets() if targets is None else targets)).max(axis=0)
    return min(RANGE_DEG[B.PAIRS[int(leg[1]) - 1]][joint] / 2 - q[i, j]
               for i, leg in enumerate(B.LEGS) for j, joint in enumerate(B.JOINTS))


def measure(posture: B.Posture, targets=None) -> dict:
    """Every kinematic criterion's value for ``posture`` (criterion 2 as its estimate)."""
    m = B.compile_model(B.BeetleParams(contact_exclusions="contralateral"), posture=posture)
    clear, pair = gait_clearance(m, posture.height_cm, targets)
    min_y, tri = sprawl(m, posture)
    return {"sag_estimate_cm": sag_estimate(posture), "clearance_cm": clear, "closest_pair": pair,
            "interior_deg": interior_angles(posture), "ground_cm": ground_clearance(m, posture.height_cm),
            "foot_min_y_cm": min_y, "tripod_margin_cm": tri, "range_margin_deg": range_margin_deg(targets)}


def reach_cm(geometry: dict, height: float = TORSO_COM_HEIGHT_CM) -> dict[str, float]:
    """Criterion 1's condition per pair: tibia length minus the drop from FeTi to the ground [cm]
    (negative: the foot cannot reach the ground from ``height``)."""
    out = {}
    for pair in B.PAIRS:
        g, (coxa, femur, tibia) = geometry[pair], B.SEGMENTS[pair]
        z = g.attach[2] - coxa.length * math.sin(math.radians(g.coxa_down_deg)) \
            + femur.length * math.sin(math.radians(g.femur_up_deg))
        out[pair] = tibia.length - (z + height)
    return out


def _constraints(x, targets, buffer: float = BUFFER) -> np.ndarray:
    """g(x) >= 0 for criterion 1's reach and criteria 3, 4(b), 5, 6 (not 2's estimate: docs/model.md
    §10, changed after the first solve), each with
    BUFFER; where a foot cannot reach the ground, the others take the worst shortfall less 1."""
    geometry = _geometry(x)
    reach = np.array(list(reach_cm(geometry).values())) - buffer
    if reach.min() < 0:
        return np.concatenate([reach, np.full(len(CONSTRAINT_NAMES) - 3, reach.min() - 1.0)])
    v = measure(B.Posture(geometry, TORSO_COM_HEIGHT_CM), targets)
    inner = [a - (RANGE_DEG[pair]["CFe"] / 2 + RANGE_MARGIN_DEG) for pair, (a, _) in v["interior_deg"].items()]
    inner += [b - (RANGE_DEG[pair]["FeTi"] / 2 + RANGE_MARGIN_DEG) for pair, (_, b) in v["interior_deg"].items()]
    return np.concatenate([reach, np.array([v["clearance_cm"] - CLEARANCE_MIN_CM, *inner,
                                            v["ground_cm"] - GROUND_CLEARANCE_CM,
                                            v["foot_min_y_cm"] - SPRAWL_MIN_Y_CM,
                                            v["tripod_margin_cm"] - TRIPOD_MARGIN_CM]) - buffer])


def passive_stand(posture: B.Posture) -> tuple[float, float, bool]:
    """Criterion 2's simulation: (thorax centre height [cm] after SAG_STAND_S of standing with no
    activation, largest tilt [deg], all six feet in stance at the end)."""
    from sim.bodies import beetle
    stored = B.POSTURES["solved"]
    B.POSTURES["solved"] = posture  # the engine builds its model from the params' posture name
    try:
        run = beetle.simulate(B.BeetleParams(posture="solved"), gait=None, duration=SAG_STAND_S)
    finally:
        B.POSTURES["solved"] = stored
    return float(run.path[-1, 2]), float(run.metrics["max_tilt_deg"]), bool(run.stance[-1].all())


def _stand_constraints(x, buffer: float = BUFFER) -> np.ndarray:
    """g(x) >= 0 for criterion 2's simulation (height band, tilt, six feet)."""
    h = TORSO_COM_HEIGHT_CM
    z, tilt, six = passive_stand(B.Posture(_geometry(x), h))
    return np.array([z - (h - SAG_MAX_CM), h + RISE_MAX_CM - z, SAG_TILT_MAX_DEG - tilt, 1.0 if six else -1.0]) - buffer


STAND_NAMES = ("sag", "rise", "standing tilt", "six feet")
CONSTRAINT_NAMES = ("front reach", "middle reach", "hind reach", "gait clearance", "front CFe angle",
                    "middle CFe angle", "hind CFe angle", "front FeTi angle", "middle FeTi angle", "hind FeTi angle", "ground clearance",
                    "foot lateral", "tripod margin")


def solve(verbose: bool = False) -> B.Posture:
    """The placement closest to ours meeting the criteria (docs/model.md §10): COBYLA from ours,
    then, if that ends infeasible, from RESTARTS seeded points, on the kinematic criteria; then,
    where the kinematic solution does not stand within criterion 2, COBYLA from it with the
    passive-standing simulation as well; angles rounded to 0.01 deg."""
    from scipy.optimize import minimize

    targets = gait_targets()
    cons = [{"type": "ineq", "fun": lambda x: _constraints(x, targets)},
            {"type": "ineq", "fun": lambda x: x - LO}, {"type": "ineq", "fun": lambda x: HI - x}]
    objective = lambda x: float(np.sum(((x - X_OURS) / SCALE_DEG) ** 2))  # noqa: E731
    starts = [X_OURS] + list(np.random.default_rng(SEED).uniform(LO, HI, size=(RESTARTS, len(LO))))
    best = None
    for k, x0 in enumerate(starts):
        x = x0
        for buffer in (BUFFER, POLISH_BUFFER):
            cons[0] = {"type": "ineq", "fun": lambda x, b=buffer: _constraints(x, targets, b)}
            r = minimize(objective, x, method="COBYLA", constraints=cons,
                         options={"rhobeg": RHOBEG_DEG, "tol": TOL_DEG, "maxiter": MAXITER})
            x = np.clip(r.x, LO, HI)
        x = np.round(x, ROUND_DEG)
        g = _constraints(x, targets, 0.0)
        feasible = bool(np.all(g >= 0))
        if verbose:
            print(f"start {k}: objective {objective(x):.4f}, feasible {feasible}, nfev {r.nfev}, "
                  f"worst {CONSTRAINT_NAMES[int(np.argmin(g))]} {g.min():+.4f}", flush=True)
        if feasible and (best is None or objective(x) < objective(best)):
            best = x
        if best is not None and k == 0:
            break
    if best is None:
        raise RuntimeError("no placement meets the criteria; the last start's worst: "
                           f"{CONSTRAINT_NAMES[int(np.argmin(g))]} ({g.min():+.4f})")
    # Stage 3 (added after the second solve, whose posture sagged 0.092 cm): from the kinematic
    # solution, criterion 2's simulation joins the constraints.
    stand = {"type": "ineq", "fun": lambda x: _stand_constraints(x)}
    cons[0] = {"type": "ineq", "fun": lambda x: _constraints(x, targets)}
    if np.any(_stand_constraints(best, 0.0) < 0):
        r = minimize(objective, best, method="COBYLA", constraints=[*cons, stand],
                     options={"rhobeg": RHOBEG_DEG, "tol": TOL_DEG, "maxiter": MAXITER})
        x = np.round(np.clip(r.x, LO, HI), ROUND_DEG)
        g = np.concatenate([_constraints(x, targets, 0.0), _stand_constraints(x, 0.0)])
        names = (*CONSTRAINT_NAMES, *STAND_NAMES)
        if verbose:
            print(f"stage 3: objective {objective(x):.4f}, nfev {r.nfev}, worst {names[int(np.argmin(g))]} "
                  f"{g.min():+.4f}", flush=True)
        if g.min() < 0:
            raise RuntimeError("no placement meets the criteria with passive standing: "
                               f"{names[int(np.argmin(g))]} ({g.min():+.4f})")
        best = x
    return B.Posture(_geometry(best), TORSO_COM_HEIGHT_CM)
