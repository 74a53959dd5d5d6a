"""Chapter 7 of the reproduction report on flat ground and the terrain (sec. 7.2.3): the walk at
1.2 Hz and on uneven ground, the fixed-body profiles on a free body, Fig. 7.6 on a coarse
(f, S_mass) grid with the paths of Fig. 7.6E-F, what limits fast tracking, and the beetle's
L_min/L_0 scan, each under the length readings of :data:`LENGTHS` (the other readings at their
defaults). Every number is a median and range over replicates (:mod:`.replicates`), and a
verdict holds only if the median and four fifths of the replicates satisfy its criterion.
The whole saved maps are :mod:`.fig7_6_map`'s, Fig. 7.8 :mod:`.fig7_8`'s, Fig. 7.3
:mod:`.fig7_3`'s."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.analysis.report import ch7_words as W
from sim.analysis.report.readings import MAX_TILT_DEG
from sim.analysis.report.replicates import REPLICATES, Spread, Walks, replicated, works_of
from sim.analysis.report.fig7_8 import beyond
from sim.analysis.report.rows import Check, share, verdict, verdict_of_claim, verdict_of_parts
from sim.data import thesis

#: The length readings chapter 7 runs under, side by side (docs/model.md 7q).
LENGTHS = ("rest", "printed")
#: Terrain seeds of the uneven-ground walk (the issue's 10).
UNEVEN_SEEDS = 10
#: The body "collapses onto the ground": its thorax falls below this share of its standing height.
COLLAPSED = 0.5
#: A "slight" tilt of the path: the heading turns by less than this [deg] over the steady walk.
SLIGHT_DEG = 30.0


def run_seconds(small: bool) -> float:
    """Seconds per walking run: 4 on small grids, else 10 (Fig. 7.5's ten-second simulation)."""
    return 4.0 if small else 10.0


def replicates(small: bool) -> int:
    return 2 if small else REPLICATES


def _in_band(x: float) -> bool:
    return W.P2P_LOW <= x <= W.P2P_HIGH


def tracking_verdict(eps: Spread, p2p: Spread, tilt: Spread) -> str:
    """Fig. 7.5D's "accurate tracking" at 1.2 Hz: its two stated parts are ε < 3 deg and a P2P
    ratio ≈ 1 (reproduced: both; partly: one of them). The body within MAX_TILT_DEG of level is
    our precondition for a walk to be judged at all, not a part of the thesis's claim: a walk
    that tips over is "not reproduced", and an upright body alone is never "partly"."""
    if not tilt.holds(lambda x: x <= MAX_TILT_DEG):
        return "not reproduced"
    return verdict_of_parts([eps.holds(lambda x: x < W.EPS), p2p.holds(_in_band)])


def tilt_right_verdict(lateral: Spread, heading: Spread) -> str:
    """Fig. 7.5B's "tilts slightly to the right": the condition is the direction (lateral drift
    < 0, +y being left, on the median and four fifths of the replicates); "slightly" (|heading
    drift| under SLIGHT_DEG) only qualifies it. A path that drifts left is not reproduced, however
    slight; one that drifts right but turns by more is partly."""
    return verdict_of_claim(lateral.holds(lambda x: x < 0), [heading.holds(lambda x: abs(x) < SLIGHT_DEG)])


def falls_along(cells, st: dict, axis: int) -> bool:
    """The median straightness falls along ``cells`` as their coordinate ``axis`` (0: f, 1:
    S_mass) rises: a negative rank correlation."""
    x = [c[axis] for c in cells]
    r = np.corrcoef(np.argsort(np.argsort(x)), np.argsort(np.argsort([st[c].median for c in cells])))[0, 1]
    return bool(r < 0)


def paths_verdict(st: dict, cross: tuple, e_cells, f_cells) -> str:
    """Fig. 7.6E-F: "increasingly erratic and curved trajectories as frequency rises or load
    increases, whereas [...] (f = 1 Hz and S_mass = 1) exhibits a stable locomotor path". The
    statement is a contrast with the blue cross, so the cross's path being the straightest
    (its median straightness above every other cell's of E and F) is its condition; "increasingly"
    along E (f) and along F (S_mass) are its qualifiers, judged over the cells beyond the cross
    (with the cross, the straightest, at one end a fall would be implied). A cross less straight
    than a faster or heavier walk is not reproduced, whatever the trends."""
    best = all(st[cross].median > st[c].median for c in st if c != cross)
    return verdict_of_claim(best, [falls_along([c for c in e_cells if c != cross], st, 0),
                                   falls_along([c for c in f_cells if c != cross], st, 1)])


def rise_verdict(eps: dict, knee: float) -> str:
    """Sec. 7.2.3's "At frequencies above 3 Hz, the error increases": the condition is the rise,
    ε at every frequency above ``knee`` [Hz] beyond (fig7_8.beyond) ε at every one at or below
    it; its baseline is the accurate tracking below the knee that the sentence contrasts with
    (ε < 3 deg, the thesis's contour, at each frequency at or below it). A rise from an already
    inaccurate baseline is partly; no rise is not, however accurate the baseline."""
    lo, hi = [f for f in eps if f <= knee], [f for f in eps if f > knee]
    rises = bool(hi and lo) and all(beyond(eps[f], eps[g], above=True) for f in hi for g in lo)
    return verdict_of_claim(rises, [all(eps[g].holds(lambda x: x < W.EPS) for g in lo)])


def _stand_height_cm() -> float:
    from sim.bodies.beetle_body import BeetleParams, posture_of
    return posture_of(BeetleParams()).height_cm


@dataclass(frozen=True, kw_only=True)
class Walking:
    """Under one length reading: the 1.2 Hz flat walk (``walk``), the uneven ground's seeds
    (``rough``), the fixed-body profiles driving the free body (``free_profile``), and checks."""

    lengths: str
    walk: Walks
    rough: Walks
    free_profile: Walks
    checks: tuple[Check, ...]


def _walking_checks(lengths: str, w: Walks, rough: Walks, free: Walks) -> tuple[Check, ...]:
    tag = f" [{lengths} lengths]"
    n = len(w)
    eps, p2p, tilt = w["cfe_rmse_deg"], w["p2p_ratio"], w["max_tilt_deg"]
    upright = tilt.holds(lambda x: x <= MAX_TILT_DEG)
    rh = Spread(tuple(r["joint_rmse_deg"]["R3"]["FeTi"] - max(r["joint_rmse_deg"]["R3"]["ThC"],
                                                               r["joint_rmse_deg"]["R3"]["CFe"]) for r in w.records))
    per_joint = {j: Spread(tuple(r["joint_rmse_deg"]["R3"][j] for r in w.records)) for j in ("ThC", "CFe", "FeTi")}
    h = _stand_height_cm()
    low = lambda x: x < COLLAPSED * h  # noqa: E731
    crit = f"median and ≥ {works_of(n)} of {n} replicates"
    return (
        Check(claim=f"accurate CFe tracking at {thesis.WALK_F_HZ:g} Hz (Fig. 7.5D){tag}", section=W.SEC,
              quote=W.QUOTE_TRACKING, thesis=f"ε < {W.EPS:g}°, P2P/P2P_target ≈ 1",
              ours=f"ε {eps.text()}°, P2P ratio {p2p.text()}, largest tilt {tilt.text(0)}°",
              criterion=f"{crit}: ε < {W.EPS:g}° and P2P ratio within {W.P2P_LOW:g}-{W.P2P_HIGH:g} (partly: one of "
                        f"the two), the body within {MAX_TILT_DEG:g}° of level for the walk to count at all "
                        f"({'upright' if upright else 'it is not'})",
              verdict=tracking_verdict(eps, p2p, tilt)),
        Check(claim=f"the uneven terrain walked without retuning the controller{tag}", section=W.SEC,
              quote=W.QUOTE_UNEVEN, thesis="the flat ground's gait and controller cross it",
              ours=f"d_fwd {rough['forward_distance_cm'].text(1)} cm over {len(rough)} terrain seeds, "
                   f"{rough['forward_distance_cm'].count(lambda x: x > W.BODY)} over a body length",
              criterion=f"d_fwd over a body length ({W.BODY:g} cm) on the median and ≥ {works_of(len(rough))} of "
                        f"{len(rough)} seeds", verdict=verdict(rough["forward_distance_cm"].holds(lambda x: x > W.BODY))),
        Check(claim=f"tripod gait (Fig. 7.5C){tag}", section=W.SEC, quote=W.QUOTE_TRIPOD,
              thesis="L1, R2, L3 in phase, half a cycle from R1, L2, R3",
              ours=f"tripod index {w['tripod_index'].text()}", criterion=f"{crit}: tripod index above 0.9",
              verdict=verdict(w["tripod_index"].holds(lambda x: x > 0.9))),
        Check(claim=f"the path tilts slightly to the right (Fig. 7.5B){tag}", section="Fig. 7.5B",
              quote=W.QUOTE_TILT_RIGHT, thesis="to the right, slightly",
              ours=f"lateral drift {w['lateral_drift_cm'].text(2)} cm (+ left) over d_fwd "
                   f"{w['forward_distance_cm'].text(1)} cm; heading drift {w['heading_drift_deg'].text(1)}°",
              criterion=f"{crit}: lateral drift to the right (< 0), the condition; |heading drift| under "
                        f"{SLIGHT_DEG:g}° (\"slightly\") qualifies it (partly: to the right, not slightly); "
                        f"{w['lateral_drift_cm'].count(lambda x: x < 0)} of {n} replicates drift right",
              verdict=tilt_right_verdict(w["lateral_drift_cm"], w["heading_drift_deg"])),
        Check(claim=f"the largest tracking deviations at the FeTi (Fig. 7.5D){tag}", section="Fig. 7.5D",
              quote=W.QUOTE_FETI, thesis="FeTi deviates most",
              ours="right hind RMSE " + ", ".join(f"{j} {s.text(2)}°" for j, s in per_joint.items()),
              criterion=f"{crit}: the right hind FeTi's RMSE above its ThC's and CFe's",
              verdict=verdict(rh.holds(lambda x: x > 0))),
        Check(claim=f"the fixed-body profiles on a free body: it collapses onto the ground{tag}", section="sec. 7.2.3",
              quote=W.QUOTE_COLLAPSE, thesis="the body collapses",
              ours=f"lowest thorax height {free['min_thorax_height_cm'].text(2)} cm under the profiles, "
                   f"{w['min_thorax_height_cm'].text(2)} cm in the PD walk; standing height {h:g} cm",
              criterion=f"{crit}: under the profiles the thorax falls below {COLLAPSED:g} of its standing height, "
                        "and in the PD walk it does not",
              verdict=verdict(free["min_thorax_height_cm"].holds(low)
                              and w["min_thorax_height_cm"].holds(lambda x: not low(x)))),
    )


def walking(small: bool) -> tuple[Walking, ...]:
    """Sec. 7.2.3's walk at 1.2 Hz on flat ground, the same gait on uneven ground and the
    fixed-body profiles on a free body, under each length reading."""
    T, n = run_seconds(small), replicates(small)
    seeds = 2 if small else UNEVEN_SEEDS
    out = []
    for conv in LENGTHS:
        base = {"length_convention": conv, "f_hz": thesis.WALK_F_HZ}
        walk, free = replicated([base, {**base, "drive": "profile"}], T, n)
        (rough,) = replicated([{**base, "terrain": "uneven"}], T, seeds)
        out.append(Walking(lengths=conv, walk=walk, rough=rough, free_profile=free,
                           checks=_walking_checks(conv, walk, rough, free)))
    return tuple(out)


def _speed_fit(f, v) -> tuple[float, float]:
    """Slope [cm/s per Hz] and R^2 of the straight line through speeds ``v`` over ``f``."""
    slope, icpt = np.polyfit(f, v, 1)
    r2 = 1 - np.sum((v - (slope * np.asarray(f) + icpt)) ** 2) / max(np.sum((v - v.mean()) ** 2), 1e-30)
    return slope, r2



@dataclass(frozen=True, kw_only=True)
class Fig76Grid:
    """Fig. 7.6 on a coarse grid under one length reading: frequencies ``fs`` [Hz], mass
    scales ``ss``, the walks per (f, S_mass) (with Fig. 7.6E-F's cells), seconds per walk and
    the checks."""

    lengths: str
    fs: tuple[float, ...]
    ss: tuple[float, ...]
    cells: dict
    duration: float
    checks: tuple[Check, ...]


def _per_replicate(walks: list[Walks], key: str) -> list[np.ndarray]:
    """The values of ``key`` of each replicate k across the given cells."""
    n = min(len(w) for w in walks)
    return [np.array([w.records[k][key] for w in walks], dtype=float) for k in range(n)]


def _grid_checks(lengths: str, fs, ss, m: dict, ef: tuple) -> tuple[Check, ...]:
    tag = f" [{lengths} lengths]"
    n = len(next(iter(m.values())))
    lin = [f for f in fs if f <= thesis.SPEED_LINEAR_F_HZ[1]]
    fits = [_speed_fit(lin, v) for v in _per_replicate([m[(f, 1.0)] for f in lin], "mean_speed_cm_s")]
    r2 = Spread(tuple(r if s > 0 else -np.inf for s, r in fits))
    slope = Spread(tuple(s for s, _ in fits))
    slower = [f for f in fs if Spread(tuple(np.subtract(*[[r["mean_speed_cm_s"] for r in m[(f, s)].records]
                                                          for s in (ss[-1], 1.0)]))).holds(lambda x: x < 0)]
    band = [(f, s) for s in ss for f in fs if thesis.BACKWARD_F_HZ[0] <= f <= thesis.BACKWARD_F_HZ[1]]
    back = [c for c in band if sum(1 for r in m[c].records if r["forward_distance_cm"] < 0
                                   and abs(r["heading_drift_deg"]) > W.CURVED_BACK_DEG) >= works_of(n)]
    (f0, f1), (s0, s1) = thesis.ROI_F_HZ, thesis.ROI_S_MASS
    roi = [(f, s) for s in ss for f in fs if f0 <= f <= f1 and s0 <= s <= s1]
    good = [c for c in roi if m[c]["cfe_rmse_deg"].holds(lambda x: x < W.EPS) and m[c]["p2p_ratio"].holds(_in_band)]
    e_cells, f_cells = ef
    st = {c: m[c]["straightness"] for c in (*e_cells, *f_cells)}
    cross = (thesis.FIG7_6_BLUE_CROSS["f_hz"], thesis.FIG7_6_BLUE_CROSS["S_mass"])
    return (
        Check(claim=f"speed roughly linear in f, 0.1-4 Hz (Fig. 7.6C){tag}", section=W.SEC, quote=W.QUOTE_LINEAR,
              thesis="linear", ours=f"slope {slope.text(2)} cm/s per Hz, R² {r2.text(2)} over f = "
                                    f"{', '.join(f'{f:g}' for f in lin)} Hz at S_mass = 1 (one fit per replicate)",
              criterion="a rising line with R² > 0.8 on the median and four fifths of the replicates",
              verdict=verdict(r2.holds(lambda x: x > 0.8))),
        Check(claim=f"speed falls with S_mass (Fig. 7.6C){tag}", section=W.SEC, quote=W.QUOTE_MASS, thesis="falls",
              ours=f"S_mass {ss[-1]:g} slower than 1 at {len(slower)} of {len(fs)} frequencies",
              criterion="slower (median and four fifths of the replicates) at every frequency",
              verdict=verdict(len(slower) == len(fs))),
        Check(claim=f"d_fwd negative near 4-5 Hz, on a path that curves back (Fig. 7.6D){tag}", section=W.SEC,
              quote=W.QUOTE_BACKWARD, thesis="behind the start, on a curved path, at S_mass ≈ 1-10",
              ours="; ".join(f"({f:g} Hz, {s:g}): d_fwd {m[(f, s)]['forward_distance_cm'].text(1)} cm, heading "
                             f"{m[(f, s)]['heading_drift_deg'].text(0)}°" for f, s in band),
              criterion=f"a cell qualifies when four fifths of its replicates end behind the start with the heading "
                        f"turned by more than {W.CURVED_BACK_DEG:g}°; over half of the cells at f = 4-5 Hz, "
                        "S_mass 1-10 (partly: some)", verdict=share(len(back), len(band))),
        Check(claim=f"the region of interest f = {f0:g}-{f1:g} Hz, S_mass = {s0:g}-{s1:g}: ε < {W.EPS:g}° and "
                    f"P2P ≈ 1 (Fig. 7.6){tag}", section=W.SEC, quote=W.QUOTE_ROI, thesis="inside that region",
              ours="; ".join(f"({f:g} Hz, {s:g}): ε {m[(f, s)]['cfe_rmse_deg'].text(2)}°, P2P "
                             f"{m[(f, s)]['p2p_ratio'].text(2)}" for f, s in roi),
              criterion=f"ε < {W.EPS:g}° and a P2P ratio within {W.P2P_LOW:g}-{W.P2P_HIGH:g} (median and four fifths) "
                        "in over half of the region's grid cells (partly: some)", verdict=share(len(good), len(roi))),
        Check(claim=f"paths curve more as f or the load rises; (1 Hz, 1) walks straight (Fig. 7.6E-F){tag}",
              section="Fig. 7.6E-F", quote=W.QUOTE_PATHS, thesis="erratic, curved paths outside the region",
              ours="straightness (net over travelled distance, 1 straight): " + "; ".join(
                  f"({f:g} Hz, {s:g}) {st[(f, s)].text(2)}" for f, s in st),
              criterion="the condition: (1 Hz, 1) the straightest median path of E and F (the contrast the "
                        "statement makes); its qualifiers: beyond the cross, the medians fall with f along E and with "
                        "S_mass along F (rank correlation < 0) (partly: the cross straightest, not both falls)",
              verdict=paths_verdict(st, cross, e_cells, f_cells)),
    )


def fig7_6_grid(small: bool) -> tuple[Fig76Grid, ...]:
    """Fig. 7.6's statements on a coarse (f, S_mass) grid of flat-ground walks with the paths of
    Fig. 7.6E (S_mass = 1) and F (f = 1 Hz), under each length reading."""
    fs = (0.5, 1.2, 4.0) if small else (0.5, 1.0, 2.0, 3.0, 4.0, 5.0)
    ss = (1.0, 10.0) if small else (1.0, 5.0, 10.0)
    e_f, f_s = ((1.0, 4.0), (1.0, 10.0)) if small else (thesis.FIG7_6E_F_HZ, thesis.FIG7_6F_S_MASS)
    e_cells, f_cells = tuple((f, 1.0) for f in e_f), tuple((1.0, s) for s in f_s)
    grid = list(dict.fromkeys([(f, s) for s in ss for f in fs] + list(e_cells) + list(f_cells)))
    T, n = run_seconds(small), replicates(small)
    out = []
    for conv in LENGTHS:
        walks = replicated([{"length_convention": conv, "f_hz": f, "S_mass": s} for f, s in grid], T, n)
        m = dict(zip(grid, walks))
        out.append(Fig76Grid(lengths=conv, fs=fs, ss=ss, cells=m, duration=T,
                             checks=_grid_checks(conv, fs, ss, m, (e_cells, f_cells))))
    return tuple(out)


@dataclass(frozen=True, kw_only=True)
class FastTracking:
    """What limits fast tracking (sec. 7.2.3): the right hind CFe's ε and P2P ratio with the
    body held (no load), per stride frequency, as modelled and with the activation filter off."""

    fs: tuple[float, ...]
    walks: dict  # (f, tau_filter) -> Walks
    tau_filter: float
    checks: tuple[Check, ...]


def fast_tracking(small: bool) -> FastTracking:
    """The thesis: above 3 Hz "the system is unable to generate the rapid torque changes
    required". With the body held, only the chain target -> PD -> activation filter -> MTU ->
    joint is left; switching off the filter (the one stage with a time constant of its own,
    whose value the thesis does not give) tells whether it is the limit."""
    from sim.bodies.controllers import PDMuscleController
    tau = PDMuscleController().tau_filter
    fs = (1.0, 5.0) if small else (1.0, 3.0, 5.0, 8.0)
    conds = [(f, t) for f in fs for t in (tau, 0.0)]
    got = replicated([{"mode": "fixed", "f_hz": f, "tau_filter": t} for f, t in conds], run_seconds(small),
                     replicates(small))
    walks = dict(zip(conds, got))
    eps = {f: walks[(f, tau)]["cfe_rmse_deg"] for f in fs}
    ours = "; ".join(f"{f:g} Hz: ε {walks[(f, tau)]['cfe_rmse_deg'].text(2)}° (filter off: "
                     f"{walks[(f, 0.0)]['cfe_rmse_deg'].text(2)}°), P2P {walks[(f, tau)]['p2p_ratio'].text(2)}"
                     for f in fs)
    check = Check(claim="with the body held, the CFe's error rises above 3 Hz", section=W.SEC, quote=W.QUOTE_TORQUE,
                  thesis="ε rises above 3 Hz", ours=ours,
                  criterion=f"the condition: ε at every frequency above {thesis.ERROR_RISES_F_HZ:g} Hz beyond ε at "
                            "every one at or below it (its median above their range, four fifths of its replicates "
                            f"above their median); the baseline it rises from: ε < {W.EPS:g}° at and below "
                            f"{thesis.ERROR_RISES_F_HZ:g} Hz (partly: a rise from an inaccurate baseline)",
                  verdict=rise_verdict(eps, thesis.ERROR_RISES_F_HZ))
    return FastTracking(fs=fs, walks=walks, tau_filter=tau, checks=(check,))


#: §7b's beetle rule (docs/model.md): the values of L_min/L_0 it scans, and the largest tilt [deg]
#: its 1.2 Hz flat walk may reach (median and four fifths of the replicates).
LMIN_VALUES = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
LMIN_MAX_TILT_DEG = 20.0


def tuned_gains(lmin_ratio: float, convention: str | None = None) -> dict:
    """The flat K_p parameters the tuning procedure (docs/model.md §10) gives at ``lmin_ratio``
    under ``convention`` (default: the default length reading)."""
    from sim.bodies import beetle, controller_tuning
    conv = convention or beetle.BeetleSetup().length_convention
    kp = controller_tuning.tune(conv, lmin_ratio=lmin_ratio, nthread=_threads()).kp
    return dict(zip(("kp_thc", "kp_cfe", "kp_feti"), kp))


def _threads() -> int:
    import os
    return os.cpu_count() or 1


@dataclass(frozen=True, kw_only=True)
class BeetleLminScan:
    """The beetle's L_min/L_0 scan under the default readings: per value, the gains the tuning
    procedure gives there, the flat 1.2 Hz walk's replicates and the uneven seeds' walks; the
    run length [s] and the default."""

    values: tuple[float, ...]
    flat: tuple[Walks, ...]
    rough: tuple[Walks, ...]
    duration: float
    default: float
    gains: tuple[dict, ...] = ()

    @property
    def pick(self) -> float | None:
        """The rule's choice: the smallest value whose walk keeps the body within
        :data:`LMIN_MAX_TILT_DEG` of level (median and four fifths of the replicates); None if none does."""
        return lmin_pick(self.values, self.flat)


def lmin_pick(values, flat) -> float | None:
    upright = [v for v, w in zip(values, flat) if w is not None
               and w["max_tilt_deg"].holds(lambda x: x < LMIN_MAX_TILT_DEG)]
    return min(upright) if upright else None


def lmin_rule_walks(values=LMIN_VALUES, duration: float = 10.0, n: int = REPLICATES,
                    rough: bool = True) -> tuple[tuple[dict, ...], list, list]:
    """§7b's rule's walks: per value its tuned gains, the flat 1.2 Hz walk's ``n`` replicates
    and (``rough``) the uneven seeds' walks, all at the other defaults."""
    gains = tuple(tuned_gains(v) for v in values)
    flat_cells = [{"f_hz": thesis.WALK_F_HZ, "terrain": "flat", "lmin_ratio": v, **g} for v, g in zip(values, gains)]
    rough_cells = [{"terrain": "uneven", "lmin_ratio": v, **g} for v, g in zip(values, gains)] if rough else []
    got = replicated(flat_cells + rough_cells, duration, n)
    return gains, got[:len(values)], got[len(values):]


def beetle_lmin_scan(small: bool) -> BeetleLminScan:
    """A one-parameter scan of the beetle's L_min/L_0 against what the thesis reports of its walk
    at 1.2 Hz, with our design goals beside it (upright, tripod, the uneven ground crossed)."""
    from sim.bodies import beetle_engine
    values = (0.3, 0.5) if small else LMIN_VALUES
    T, n = run_seconds(small), replicates(small)
    gains, flat, rough = lmin_rule_walks(values, T, n)
    return BeetleLminScan(values=values, flat=tuple(flat), rough=tuple(rough), duration=T,
                          default=beetle_engine.LMIN_RATIO, gains=gains)
