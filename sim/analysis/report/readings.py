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

from sim.analysis.readings import READINGS
from sim.analysis.report.replicates import REPLICATES, Walks, replicated, works_of
from sim.analysis.report.rows import Check, verdict
from sim.bodies import beetle, controller_tuning, locust, locust_model
from sim.bodies.controllers import TUNED_KP, PDMuscleController
from sim.bodies.locust import LocustFeTi, PhysicsJointOptions
from sim.data import thesis

#: The beetle works (docs/model.md 7q): body within this tilt of level on at least WORKS_OF
#: of REPLICATES replicates of the 1.2 Hz flat walk (10 s).
MAX_TILT_DEG = 30.0
WORKS_OF = works_of(REPLICATES)
#: The locust joint works: back within this of theta_rest, 4 s after its activation fell below
#: DECAYED.
REST_TOL_DEG = 1.0
DECAYED = 0.01
#: The readings in the order the rule takes them, each (parameter, printed choice, other): the
#: declared readings (sim.analysis.readings.READINGS) of the beetle's parameters that name a
#: printed choice, the other being the reading's first choice.
BEETLE_READINGS = tuple((r.param, r.printed, r.choices[0]) for r in READINGS
                        if r.printed is not None and r.concerns(beetle.SPEC))
AS_PRINTED = {k: printed for k, printed, _ in BEETLE_READINGS}
#: Chapter 7's region of interest, the points of the issue's table, then Fig. 7.6's failure
#: corners (fast and heavy, fast and light, the slowest stride): (f [Hz], S_mass).
POINTS = ((1.2, 1.0), (0.8, 1.0), (2.0, 1.0), (0.8, 10.0), (2.0, 10.0), (8.0, 20.0), (10.0, 1.0), (0.1, 1.0))


def _threads() -> int:
    return os.cpu_count() or 1


def upright(s: Walks | None) -> tuple[bool, int]:
    """(works, replicates upright) by the rule of docs/model.md 7q."""
    if s is None:
        return False, 0
    ok = lambda v: v <= MAX_TILT_DEG  # noqa: E731
    return s["max_tilt_deg"].holds(ok), s["max_tilt_deg"].count(ok)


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
    p = LocustFeTi.table_5_3()
    out = []
    for v in values:
        o = PhysicsJointOptions(length_convention=convention, lmin_ratio=v)
        out.append((v, {name: locust_model.run_metrics(locust.simulate(p, locust.protocol(name), 2.0, o), o)
                        for name in ("single_spike", "spikes_5_at_20hz")}))
    return out


# --- the beetle ---

def ramp_tuning(convention: str) -> tuple[tuple[float, float, float], dict]:
    """The gains the tuning procedure (docs/model.md §10, :func:`controller_tuning.tune`) gives
    under ``convention``, rerun here, and the ramp responses with them (per joint: overshoot %,
    settling s, settled error deg)."""
    kp = controller_tuning.tune(convention, lmin_ratio=beetle.beetle_engine.LMIN_RATIO, nthread=_threads()).kp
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


def beetle_rule(duration: float = 10.0) -> list[RuleStep]:
    """docs/model.md 7q's rule, reading by reading in its order: each printed choice walks the
    1.2 Hz flat gait (5 replicates) beside the other, with the choices kept so far."""
    kept: dict = {}
    steps = []
    before = {n: o for n, _, o in BEETLE_READINGS}  # the choices the rule started from (docs/model.md 7q)
    for name, printed, other in BEETLE_READINGS:
        base = {"f_hz": 1.2, "terrain": "flat", **before, **kept}
        walk_p, walk_o = replicated([{**base, name: printed}, {**base, name: other}], duration)
        chosen = printed if upright(walk_p)[0] else other
        kept[name] = chosen
        steps.append(RuleStep(name, printed, other, walk_p, walk_o, chosen))
    return steps


@dataclass(frozen=True)
class SetWalk:
    """One candidate of :func:`closest_working_set`: its choices, how many are not the printed
    one, its walk (None: the model refuses it) and whether it works."""

    choices: dict
    non_printed: tuple[str, ...]
    walk: Walks | None
    works: bool


def _same_model(name: str, a, b, base: dict) -> bool:
    """Whether two choices of reading ``name`` build the same beetle at ``base``: every array of
    the compiled MuJoCo models equal (masses, inertias, geometry, contact filters, ...) and the
    engine's cells equal otherwise. Then the rule's walk cannot tell them apart."""
    from sim.bodies import beetle_body
    ca, cb = beetle.cell_of({**base, name: a}), beetle.cell_of({**base, name: b})
    if {**vars(ca), "body": None} != {**vars(cb), "body": None}:
        return False
    ma, mb = beetle_body.compile_model(ca.body), beetle_body.compile_model(cb.body)
    for k in dir(ma):
        va = getattr(ma, k, None)
        if isinstance(va, np.ndarray) and not np.array_equal(va, getattr(mb, k), equal_nan=True):
            return False
    return True


def closest_working_set(duration: float = 10.0) -> tuple[dict | None, list[SetWalk]]:
    """docs/model.md 7q's rule over whole sets: every combination of :data:`BEETLE_READINGS`
    (printed or other choice) walks the 1.2 Hz flat gait (replicates 0-4, each set with its
    length reading's tuned gains); the chosen set is the working one with the fewest non-printed
    choices, ties going to the set whose non-printed choices stand latest in the table. Returns
    (the chosen choices or None, every candidate in the order of preference)."""
    import itertools
    base = {"f_hz": 1.2, "terrain": "flat"}
    tested = [(n, p, o) for n, p, o in BEETLE_READINGS if not _same_model(n, p, o, {**base, **AS_PRINTED})]
    fixed = {n: p for n, p, _ in BEETLE_READINGS}
    sets = []
    for flips in itertools.product((False, True), repeat=len(tested)):
        choices = {**fixed, **{n: (o if f else p) for (n, p, o), f in zip(tested, flips)}}
        # preference: fewer non-printed choices, then non-printed ones later in the table
        rank = (sum(flips), tuple(flips))
        sets.append((rank, choices, tuple(n for (n, _, _), f in zip(tested, flips) if f)))
    sets.sort(key=lambda x: x[0])
    walks = replicated([{**base, **c} for _, c, _ in sets], duration)
    out = [SetWalk(c, non, w, upright(w)[0]) for (_, c, non), w in zip(sets, walks)]
    chosen = next((s.choices for s in out if s.works), None)
    return chosen, out


def region(readings: dict[str, dict], points=POINTS, duration: float = 10.0) -> dict[str, list]:
    """The region-of-interest points (flat, 5 replicates) under each named set of readings."""
    from sim.analysis.presets import FIG7_6_STEADY_STRIDES
    # each walk holds FIG7_6_STEADY_STRIDES steady strides, as in the Fig. 7.6 maps (32 s at 0.1 Hz)
    return {label: replicated([{**r, "f_hz": f, "S_mass": s, "terrain": "flat",
                                "min_steady_strides": FIG7_6_STEADY_STRIDES} for f, s in points], duration)
            for label, r in readings.items()}


@dataclass(frozen=True)
class Readings:
    locust: tuple[LocustReading, ...]
    locust_lmin: dict[str, list]
    tuning: dict[str, tuple]
    rule: tuple[RuleStep, ...]
    region: dict[str, list]
    chosen_set: dict | None = None  # closest_working_set's choice (None: no set works)
    sets: tuple[SetWalk, ...] = ()
    points: tuple = POINTS
    duration: float = 10.0


def compute(small: bool = False) -> Readings:
    """Everything above; ``small``: 4 s walks and only the 1.2 Hz point (the rule's walks are
    10 s in the full report, which set the defaults)."""
    convs = ("rest", "printed")
    duration, points = (4.0, POINTS[:1]) if small else (10.0, POINTS)
    sets = {"rest": {"length_convention": "rest"}, "printed": {"length_convention": "printed"}, "as printed": AS_PRINTED}
    chosen, candidates = closest_working_set(duration)
    return Readings(locust=tuple(locust_reading(c) for c in convs),
                    locust_lmin={c: locust_lmin_scan(c) for c in convs},
                    tuning={c: ramp_tuning(c) for c in convs}, rule=tuple(beetle_rule(duration)),
                    region=region(sets, points, duration), points=points, duration=duration,
                    chosen_set=chosen, sets=tuple(candidates))



# --- the checks ---

_QUOTE_7_4 = ("Note that the error consistently converges to zero once the commanded position is reached, which "
              "indicates accurate and stable tracking.")
_QUOTE_GAINS = ("The K_p and K_d gains were tuned to produce smooth responses approaching critically damped behaviour, "
                "ensuring that the joints reached their targets without excessive overshoot or oscillation.")
_QUOTE_5_5 = "Table 5.5: Comparison of simulated and experimental joint angle metrics"
#: A settled ramp error within this share of the commanded step counts as converged, and an
#: overshoot within it as smooth: the tuning procedure's band (docs/model.md §10; 5 % before
#: issue 27).
CONVERGED_SHARE = controller_tuning.SETTLE_BAND
MAX_OVERSHOOT_PCT = 100.0 * controller_tuning.SETTLE_BAND
#: The length readings whose gains this same band picked: every reading's since issue 27
#: (TUNED_KP is the output of the procedure, controller_tuning.tune, with this band), so there
#: the ramp check cannot fail and its pass is only "partly".
GAINS_FROM_THE_BAND = tuple(TUNED_KP)


def ramp_verdict(converged: bool, smooth: bool, gains_from_the_band: bool) -> str:
    """Fig. 7.4's "the error consistently converges to zero once the commanded position is
    reached": reproduced if every ramp settles within the band without overshoot, unless the
    band is the one that chose the gains, where a pass holds by construction and is partly
    (the part that holds is the implementation's agreement with its own tuning rule)."""
    ok = converged and smooth
    return "partly reproduced" if ok and gains_from_the_band else verdict(ok)


def tuning_checks(r: Readings) -> list:
    out = []
    for conv, (kp, row) in r.tuning.items():
        goals = controller_tuning.GOALS_DEG
        converged = all(abs(row[j]["error_deg"]) <= CONVERGED_SHARE * abs(goals[j]) for j in row)
        smooth = all(row[j]["overshoot_pct"] <= MAX_OVERSHOOT_PCT for j in row)
        committed = tuple(kp) == tuple(TUNED_KP[conv])  # the procedure reruns to the committed gains
        ours = ", ".join(f"{j} {row[j]['error_deg']:+.2f}° ({row[j]['overshoot_pct']:.1f} % overshoot)" for j in row)
        out.append(Check(claim=f"Fig. 7.4 ramp errors converge, {conv} lengths (K_p = {'/'.join(f'{k:g}' for k in kp)})",
                         section="sec. 7.2.3, Fig. 7.4", quote=_QUOTE_7_4, thesis="0 once reached", ours=ours,
                         criterion=f"every joint's settled error within {CONVERGED_SHARE:.0%} of its step, "
                                   f"overshoot ≤ {MAX_OVERSHOOT_PCT:g} %, with the gains the procedure reruns to "
                                   f"({'the committed TUNED_KP' if committed else 'NOT the committed TUNED_KP'})"
                                   + ("; partly: the band is the one that chose the gains, so it cannot fail here"
                                      if conv in GAINS_FROM_THE_BAND else ""),
                         verdict=ramp_verdict(converged and committed, smooth, conv in GAINS_FROM_THE_BAND)))
    return out


def locust_checks(r: Readings) -> list:
    out = []
    for lr in r.locust:
        for name, tt in thesis.TABLE_5_5.items():
            ours = lr.metrics[name]["theta_peak"]
            out.append(Check(claim=f"Table 5.5 θ_peak, {name.replace('_', ' ')}, {lr.convention} lengths",
                             section="sec. 5.3.3, Table 5.5", quote=_QUOTE_5_5, thesis=f"{tt.theta_peak:.2f}°",
                             ours=f"{ours:.2f}°", criterion="within 5 % of the thesis's peak",
                             verdict=verdict(abs(ours - tt.theta_peak) <= 0.05 * tt.theta_peak)))
    return out


def checks(r: Readings) -> list:
    return [*tuning_checks(r), *locust_checks(r)]
