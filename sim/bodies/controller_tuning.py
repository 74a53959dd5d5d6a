"""Tuning the PD muscle controller as the thesis did (sec. 7.2.3, Fig. 7.4): ramps of the right
hind ThC, CFe and FeTi with the body fixed, and how the response approaches its target.

Each response is measured after the ramp ends: ``overshoot_pct`` (beyond the settled angle,
in % of the commanded step), ``settle_s`` (from the ramp's end until the angle stays within
2 % of the step of its settled value) and ``error_deg`` (settled angle minus target: a P
controller on these muscles leaves one, because a muscle at activation A pulls only to its
length equilibrium). A grid of gains runs as one batch of the engine.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sim.bodies import beetle_engine
from sim.bodies.beetle_body import JOINTS, LEGS, BeetleParams
from sim.bodies.controllers import PDMuscleController

R3 = LEGS.index("R3")

# --- the tuning procedure's criterion (docs/model.md §10), fixed before its first run ---
#: The settling band [share of the commanded step]: the settled error, the overshoot and the
#: settling time are all judged against it (control engineering's default 2 % band).
SETTLE_BAND = 0.02
#: The proportional gains [1/rad] the procedure chooses among, per joint.
TUNING_KP_GRID = (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 16.0, 20.0, 25.0)
#: The derivative gain [s/rad] on every joint during (and after) tuning; not tuned.
TUNING_KD = 0.02
#: Ramp run length and the final window whose mean is the settled angle [s].
TUNING_DURATION_S = 1.5
HOLD_S = 0.2
#: Where no gain converges: settled errors within this share of the step count as equal.
TIE_SHARE = 0.001
#: Ramp goals [deg] of Fig. 7.4's test: a protraction, an elevation and a flexion of the right
#: hind leg within its ranges of motion.
GOALS_DEG = {"ThC": 30.0, "CFe": 25.0, "FeTi": -40.0}


@dataclass(frozen=True)
class Ramp:
    """Targets: every joint at rest except one joint of the right hind leg, ramped to ``goal_deg``
    over ``ramp_s`` and held."""

    joint: int
    goal_deg: float
    ramp_s: float = 0.3

    def targets(self, t: float) -> np.ndarray:
        out = np.zeros((len(LEGS), len(JOINTS)))
        out[R3, self.joint] = np.radians(self.goal_deg) * min(1.0, t / self.ramp_s)
        return out


def response(t: np.ndarray, q: np.ndarray, goal: float, ramp_s: float, hold_s: float = HOLD_S) -> dict:
    """Overshoot [% of the step], settling time [s] and settled error [deg] of ``q`` [deg]."""
    after = t >= ramp_s
    final = float(q[t >= t[-1] - hold_s].mean())
    sign = np.sign(goal) or 1.0
    overshoot = 100.0 * max(0.0, float(np.max(sign * q[after])) - sign * final) / abs(goal)
    outside = np.flatnonzero(after & (np.abs(q - final) > SETTLE_BAND * abs(goal)))
    settle = float(t[outside[-1]] - ramp_s) if outside.size else 0.0
    return {"overshoot_pct": overshoot, "settle_s": settle, "error_deg": final - goal}


def ramp_responses(controllers: list[PDMuscleController], duration: float = TUNING_DURATION_S, nthread: int = 1,
                   lmin_ratio: float = beetle_engine.LMIN_RATIO, printed: bool = False) -> list[dict]:
    """For each controller, each joint's ramp response: {joint: response}. All ramps of all
    controllers run as one batch; ``printed``: the printed length reading (docs/model.md 7q)."""
    # The ramps isolate one joint's controller: no other segment touches the moving leg.
    body = BeetleParams(fixed_body=True, contact_exclusions="all_pairs")
    cells = [beetle_engine.Cell(body=body, gait=Ramp(j, GOALS_DEG[name]), controller=c, lmin_ratio=lmin_ratio,
                                printed=printed)
             for c in controllers for j, name in enumerate(JOINTS)]
    runs = beetle_engine.run(cells, duration, record_every=2, nthread=nthread)
    out = []
    for i, _ in enumerate(controllers):
        row = {}
        for j, name in enumerate(JOINTS):
            r, ramp = runs[3 * i + j], cells[3 * i + j].gait
            row[name] = response(r.t, r.q_deg[:, R3, j], ramp.goal_deg, ramp.ramp_s)
        out.append(row)
    return out


def gain_scan(kps=(2.0, 4.0, 6.0, 10.0, 16.0, 25.0), kds=(0.0, 0.02, 0.1), base=PDMuscleController(),
              nthread: int = 1, lmin_ratio: float = beetle_engine.LMIN_RATIO,
              printed: bool = False) -> list[tuple[float, float, dict]]:
    """Ramp responses with the same K_p and K_d on every joint, over a grid: (K_p, K_d, row)."""
    grid = [(kp, kd) for kp in kps for kd in kds]
    controllers = [replace(base, kp_thc=kp, kp_cfe=kp, kp_feti=kp, kd_thc=kd, kd_cfe=kd, kd_feti=kd)
                   for kp, kd in grid]
    rows = ramp_responses(controllers, nthread=nthread, lmin_ratio=lmin_ratio, printed=printed)
    return [(kp, kd, row) for (kp, kd), row in zip(grid, rows)]


def meets(resp: dict, goal_deg: float, duration: float = TUNING_DURATION_S, ramp_s: float = Ramp(0, 0.0).ramp_s) -> bool:
    """The procedure's criterion on one ramp response (docs/model.md §10): settled error and
    overshoot within :data:`SETTLE_BAND` of the step, settled before the final window."""
    step = abs(goal_deg)
    return (abs(resp["error_deg"]) <= SETTLE_BAND * step and resp["overshoot_pct"] <= 100.0 * SETTLE_BAND
            and resp["settle_s"] <= duration - ramp_s - HOLD_S)


@dataclass(frozen=True)
class Tuning:
    """What :func:`tune` chose: ``kp`` (ThC, CFe, FeTi) [1/rad], whether each joint's pick met
    the criterion (``converged``), and the grid's responses ``rows`` (K_p, {joint: response})."""

    convention: str
    lmin_ratio: float
    kp: tuple[float, float, float]
    converged: tuple[bool, bool, bool]
    rows: tuple


def pick(rows, goals=GOALS_DEG) -> tuple[tuple[float, ...], tuple[bool, ...]]:
    """Per joint, the smallest K_p of ``rows`` [(K_p, {joint: response})] meeting the criterion;
    where none does, the K_p with the smallest settled error share (ties within
    :data:`TIE_SHARE` of the step to the smaller K_p)."""
    rows = sorted(rows, key=lambda r: r[0])
    kp, ok = [], []
    for name in JOINTS:
        passing = [k for k, row in rows if meets(row[name], goals[name])]
        if passing:
            kp.append(passing[0])
            ok.append(True)
            continue
        share = {k: abs(row[name]["error_deg"]) / abs(goals[name]) for k, row in rows}
        least = min(share.values())
        kp.append(min(k for k, v in share.items() if v <= least + TIE_SHARE))
        ok.append(False)
    return tuple(kp), tuple(ok)


def tune(convention: str, lmin_ratio: float = beetle_engine.LMIN_RATIO, grid=TUNING_KP_GRID,
         nthread: int = 1) -> Tuning:
    """The tuning procedure of docs/model.md §10 under the length reading ``convention``: Fig.
    7.4's ramps for every K_p of ``grid`` (the same K_p on every joint in a run, each ramp moving
    one joint, K_d = :data:`TUNING_KD`) in one batch, then :func:`pick` per joint."""
    controllers = [PDMuscleController(kp_thc=k, kp_cfe=k, kp_feti=k, kd_thc=TUNING_KD, kd_cfe=TUNING_KD,
                                      kd_feti=TUNING_KD) for k in grid]
    rows = ramp_responses(controllers, nthread=nthread, lmin_ratio=lmin_ratio, printed=convention == "printed")
    pairs = tuple(zip(grid, rows))
    kp, ok = pick(pairs)
    return Tuning(convention, lmin_ratio, kp, ok, pairs)
