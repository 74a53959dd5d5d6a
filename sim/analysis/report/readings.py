"""The MuJoCo models under their structural readings (docs/model.md 7q): the thesis's tuning
procedure under each length reading, the rule that picks each default, and chapter 7's region
of interest side by side under "rest", "printed" and the set "as printed". Every beetle number
is a median and range over replicates (``replicate`` = 0-4).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from sim.bodies import beetle, controller_tuning, locust
from sim.bodies.locust import LocustFeTi, PhysicsJointOptions

REPLICATES = 5
#: The beetle works (docs/model.md 7q): body within this tilt of level on at least WORKS_OF
#: of REPLICATES replicates of the 1.2 Hz flat walk (10 s).
MAX_TILT_DEG = 30.0
WORKS_OF = 4
#: The locust joint works: back within this of theta_rest, 4 s after its activation fell below
#: DECAYED.
REST_TOL_DEG = 1.0
DECAYED = 0.01
#: The readings in the order the rule takes them, each (parameter, printed choice, other).
BEETLE_READINGS = (("length_convention", "printed", "rest"), ("S_m_unit", "mN_mm", "dyn_cm"),
                   ("mass_scaling", "body_weight", "trunk"), ("stand_height_cm", 0.8, 0.42),
                   ("contact_exclusions", "contralateral", "all_pairs"))
AS_PRINTED = {k: printed for k, printed, _ in BEETLE_READINGS}
#: Chapter 7's region of interest, the points of the issue's table: (f [Hz], S_mass).
POINTS = ((1.2, 1.0), (0.8, 1.0), (2.0, 1.0), (0.8, 10.0), (2.0, 10.0))


def _threads() -> int:
    return os.cpu_count() or 1


@dataclass(frozen=True)
class Spread:
    """A chaotic quantity over replicates: its median, range and the replicates' values."""

    values: tuple[float, ...]

    @property
    def median(self) -> float:
        v = np.asarray(self.values, dtype=float)
        return float(np.nanmedian(v)) if np.isfinite(v).any() else float("nan")

    @property
    def lo(self) -> float:
        return float(np.nanmin(self.values)) if np.isfinite(self.values).any() else float("nan")

    @property
    def hi(self) -> float:
        return float(np.nanmax(self.values)) if np.isfinite(self.values).any() else float("nan")

    def text(self, digits: int = 2) -> str:
        return f"{self.median:.{digits}f} ({self.lo:.{digits}f}-{self.hi:.{digits}f})"


def replicated(params: list[dict], duration: float = 10.0, n: int = REPLICATES) -> list[dict[str, Spread]]:
    """Per parameter set, every metric as a :class:`Spread` over ``n`` replicates (one batch);
    a set the model refuses (e.g. legs that cannot reach the ground) gives None."""
    runnable, out = [], []
    for p in params:
        try:
            from sim.bodies import beetle_body
            beetle_body.compile_model(beetle.setup_flat(p).body)  # e.g. legs that cannot reach the ground
            runnable.append(p)
        except ValueError:
            pass
    cells = [{**p, "replicate": k} for p in runnable for k in range(n)]
    records = beetle.run_records(cells, duration, nthread=_threads()) if cells else []
    it = iter(range(len(runnable)))
    for p in params:
        if p not in runnable:
            out.append(None)
            continue
        i = next(it)
        recs = records[i * n:(i + 1) * n]
        out.append({k: Spread(tuple(float(r[k]) for r in recs)) for k, v in recs[0].items()
                    if isinstance(v, (int, float))})
    return out


def upright(s: dict[str, Spread] | None) -> tuple[bool, int]:
    """(works, replicates upright) by the rule of docs/model.md 7q."""
    if s is None:
        return False, 0
    k = sum(1 for v in s["max_tilt_deg"].values if v <= MAX_TILT_DEG)
    return k >= WORKS_OF and s["max_tilt_deg"].median <= MAX_TILT_DEG, k


# --- the locust joint ---

@dataclass(frozen=True)
class LocustReading:
    """One length reading of the locust joint: Table 5.5's metrics per protocol, and whether the
    joint returns to rest (final angle after its activation decayed)."""

    convention: str
    metrics: dict[str, dict[str, float]]
    final_deg: dict[str, float]

    @property
    def works(self) -> bool:
        return all(abs(v - 90.0) <= REST_TOL_DEG for v in self.final_deg.values())


def locust_reading(convention: str) -> LocustReading:
    from sim.bodies import locust_model
    p = LocustFeTi.table_5_3()
    o = PhysicsJointOptions(length_convention=convention)
    metrics, final = {}, {}
    for name in ("single_spike", "spikes_5_at_20hz"):
        run = locust.simulate(p, locust.protocol(name), 2.0, o)
        metrics[name] = locust_model.run_metrics(run, o)
        long = locust.simulate(p, locust.protocol(name), 20.0, o)
        decayed = np.flatnonzero(long.a >= DECAYED)
        t_end = (long.t[decayed[-1]] if decayed.size else 0.0) + 4.0
        final[name] = math.degrees(long.theta[min(len(long.t) - 1, int(round(t_end / o.timestep)))])
    return LocustReading(convention, metrics, final)


def locust_lmin_scan(convention: str, values=(0.0, 0.05, 0.1, 0.2, 0.3, 0.5)) -> list[tuple[float, dict]]:
    """Table 5.5's peaks and relaxation times over L_min/L_0, from 0."""
    from sim.bodies import locust_model
    p = LocustFeTi.table_5_3()
    out = []
    for v in values:
        o = PhysicsJointOptions(length_convention=convention, lmin_ratio=v)
        out.append((v, {name: locust_model.run_metrics(locust.simulate(p, locust.protocol(name), 2.0, o), o)
                        for name in ("single_spike", "spikes_5_at_20hz")}))
    return out


# --- the beetle ---

def ramp_tuning(convention: str) -> tuple[tuple[float, float, float], dict]:
    """The gains the Fig. 7.4 procedure gives under ``convention`` and the ramp responses with
    them (per joint: overshoot %, settling s, settled error deg)."""
    from sim.bodies.controllers import PDMuscleController, TUNED_KP
    kp = TUNED_KP[convention]
    c = PDMuscleController(kp_thc=kp[0], kp_cfe=kp[1], kp_feti=kp[2])
    row = controller_tuning.ramp_responses([c], nthread=_threads(), lmin_ratio=beetle.beetle_engine.LMIN_RATIO,
                                           printed=convention == "printed")[0]
    return kp, row


@dataclass(frozen=True)
class RuleStep:
    """One reading as the rule takes it: the printed choice's walk (and the other's), and the choice kept."""

    param: str
    printed: object
    other: object
    printed_walk: dict | None
    other_walk: dict | None
    chosen: object


def beetle_rule() -> list[RuleStep]:
    """docs/model.md 7q's rule, reading by reading in its order: each printed choice walks the
    1.2 Hz flat gait (5 replicates) beside the other, with the choices kept so far."""
    kept: dict = {}
    steps = []
    for name, printed, other in BEETLE_READINGS:
        base = {"f_hz": 1.2, "terrain": "flat", **kept}
        walk_p, walk_o = replicated([{**base, name: printed}, {**base, name: other}])
        chosen = printed if upright(walk_p)[0] else other
        kept[name] = chosen
        steps.append(RuleStep(name, printed, other, walk_p, walk_o, chosen))
    return steps


def region(readings: dict[str, dict]) -> dict[str, list[dict[str, Spread] | None]]:
    """The five region-of-interest points (10 s, flat, 5 replicates) under each named set of readings."""
    return {label: replicated([{**r, "f_hz": f, "S_mass": s, "terrain": "flat"} for f, s in POINTS])
            for label, r in readings.items()}


@dataclass(frozen=True)
class Readings:
    locust: tuple[LocustReading, ...]
    locust_lmin: dict[str, list]
    tuning: dict[str, tuple]
    rule: tuple[RuleStep, ...]
    region: dict[str, list]


def compute(small: bool = False) -> Readings:
    convs = ("rest", "printed")
    return Readings(locust=tuple(locust_reading(c) for c in convs),
                    locust_lmin={c: locust_lmin_scan(c) for c in convs},
                    tuning={c: ramp_tuning(c) for c in convs},
                    rule=tuple(beetle_rule()),
                    region=region({"rest": {"length_convention": "rest"},
                                   "printed": {"length_convention": "printed"}, "as printed": AS_PRINTED}))

