"""Fig. 7.8 of the reproduction report (sec. 7.2.3): the walk on uneven ground with one of the
joints' stiffness scale (eta_j), the MTUs' eta_a or the controller's alpha at 0.2x, 1x and 5x
of its baseline, five terrain seeds per condition, under each length reading.

A verdict must separate the condition from its baseline (the 1x walk on the same seeds): a
quantity is *beyond* the baseline when the condition's median lies outside the baseline's
range and at least four fifths of its replicates lie past the baseline's median
(:func:`beyond`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.analysis.report import ch7_words as W
from sim.analysis.report.replicates import REPLICATES, Spread, Walks, replicated, works_of
from sim.analysis.report.rows import Check, verdict, verdict_of_claim, verdict_of_parts

#: Fig. 7.8's conditions: each scale at 0.2x, 1x, 5x of its baseline.
SCALES = (0.2, 1.0, 5.0)
BASE = {"eta_j_scale": 1.0, "eta_a": 100.0, "alpha": 1.0}
#: Each condition's name as the thesis's caption writes it ("η_j = 5×"): the report and the
#: page show these, not the parameters' names.
WORDS = {"eta_j_scale": "η_j", "eta_a": "η_a", "alpha": "α"}
#: A body tilted past this [deg] has turned over: it walks on its back, and its heading is
#: no longer a walking direction.
OVERTURNED_DEG = 90.0
#: A "broadly tripod-like coordination pattern": a tripod index above this (1 perfect, 0 none).
TRIPOD_LIKE = 0.5
QUOTES = {
    "eta_j5": "Under the stiff condition (η_j = 5×), the model barely moves",
    "eta_j02": "Under the compliant condition (η_j = 0.2×), the actuators retain sufficient power to produce a stable "
               "gait, but the reduced passive stiffness makes the joints more unstable, causing the model to "
               "progressively tilt away from the forward direction as it walks.",
    "eta_a02": "As a consequence, the model fails to properly perform the tripod gait and is unable to traverse the "
               "uneven terrain.",
    "eta_a5": "Despite this rigidity, the model in this condition is able to successfully traverse the uneven "
              "terrain, although not in a straight forward direction.",
    "alpha": "Feedback gain, in comparison, has the mildest effect of the three parameters on both gait structure and "
             "heading stability",
    "alpha_drift": "The low-feedback condition closely tracks the baseline trajectory, whereas the high-feedback "
                   "condition produces a moderate but consistent lateral drift, smaller in magnitude than the drift "
                   "observed under increased active stiffness in Fig. 7.8A-B.",
    "tripod": "Notably, in all conditions tested, including the failure cases, the model preserves a broadly "
              "tripod-like coordination pattern",
}


def _abs(s: Spread) -> Spread:
    return Spread(tuple(abs(v) for v in s.values))


def beyond(cond: Spread, base: Spread, above: bool) -> bool:
    """The condition's median outside the baseline's range (above it, or below), and at least
    four fifths of its replicates past the baseline's median."""
    if not (cond.finite and base.finite):
        return False
    past = (lambda v: v > base.median) if above else (lambda v: v < base.median)
    outside = cond.median > base.hi if above else cond.median < base.lo
    return outside and cond.count(past) >= works_of(len(cond.values))


def within(cond: Spread, base: Spread) -> bool:
    """The condition's median inside the baseline's range ("closely tracks the baseline")."""
    return bool(cond.finite and base.finite) and base.lo <= cond.median <= base.hi


def traversed(w: Walks, body: float = W.BODY) -> Spread:
    """Per replicate, d_fwd [cm] where the body stayed on its feet (largest tilt at most
    OVERTURNED_DEG), undefined where it turned over: a walk on its back does not "traverse"."""
    return Spread(tuple(float(r["forward_distance_cm"]) if r["max_tilt_deg"] <= OVERTURNED_DEG else float("nan")
                        for r in w.records))


def traverses_not_straight(cond: Walks, base: Walks) -> str:
    """"traverses [...] although not in a straight forward direction" (η_a 5x) and "a stable
    gait [...] progressively tilt away from the forward direction" (η_j 0.2x): the condition is
    the traverse (d_fwd over a body length, upright, on the median and four fifths of the seeds),
    the heading is its qualifier (|heading drift| beyond the baseline's). A walk that does not
    traverse (or ends on its back, where a heading is no walking direction) is not reproduced,
    however much it turns."""
    d = "heading_drift_deg"
    return verdict_of_claim(traversed(cond).holds(lambda x: x > W.BODY),
                            [beyond(_abs(cond[d]), _abs(base[d]), above=True)])


def undefined_tripod(w: Walks) -> str:
    """Why a replicate's tripod index is undefined: the legs that never stepped (in stance
    throughout, or never down), which leave no stride-frequency component to take a phase of."""
    out = []
    for r in w.records:
        if math.isfinite(r["tripod_index"]):
            continue
        still = [f"{leg} {'down' if d >= 0.999 else 'up'} throughout" for leg, d in r["duty_factor"].items()
                 if d >= 0.999 or d <= 0.001]
        out.append(", ".join(still) or "no stride component")
    return "; ".join(out)


@dataclass(frozen=True, kw_only=True)
class Fig78:
    """Fig. 7.8 under one length reading: ``walks[(name, scale)]`` the replicates of each
    condition (the 1x walks shared by the three scales), the seeds, and the checks."""

    lengths: str
    seeds: tuple[int, ...]
    walks: dict
    checks: tuple[Check, ...]


def _checks(w: dict, lengths: str) -> tuple[Check, ...]:
    base = w[("alpha", 1.0)]
    d, drift, lat, tri = "forward_distance_cm", "heading_drift_deg", "lateral_drift_cm", "tripod_index"
    body = W.BODY

    def stuck(c):
        return w[c][d].holds(lambda x: x < body)

    def effect(name, key):
        """The largest change of a median from the baseline's over 0.2x and 5x."""
        ref = _abs(base[key]).median if key == drift else base[key].median
        vals = [(_abs(w[(name, x)][key]) if key == drift else w[(name, x)][key]).median for x in (0.2, 5.0)]
        return max(abs(v - ref) for v in vals)

    eff_tri = {n: effect(n, tri) for n in BASE}
    eff_drift = {n: effect(n, drift) for n in BASE}
    conds = [(n, x) for n in BASE for x in SCALES]
    defined = [c for c in conds if w[c][tri].holds(lambda x: x > TRIPOD_LIKE)]
    rows = [
        ("eta_j5", "η_j 5×: barely moves, fails to traverse",
         f"d_fwd under a body length ({body:g} cm) and below the baseline's (beyond it)",
         verdict(stuck(("eta_j_scale", 5.0)) and beyond(w[("eta_j_scale", 5.0)][d], base[d], above=False))),
        ("eta_j02", "η_j 0.2×: traverses but tilts away from the forward direction",
         f"the condition: d_fwd over a body length with the body upright (tilt ≤ {OVERTURNED_DEG:g}°); its "
         "qualifier: |heading drift| beyond the baseline's (partly: traverses, straight)",
         traverses_not_straight(w[("eta_j_scale", 0.2)], base)),
        ("eta_a02", "η_a 0.2×: fails the tripod gait and the terrain",
         "d_fwd under a body length and below the baseline's; tripod index below the baseline's (partly: one)",
         verdict_of_parts([stuck(("eta_a", 0.2)) and beyond(w[("eta_a", 0.2)][d], base[d], above=False),
                           beyond(w[("eta_a", 0.2)][tri], base[tri], above=False)])),
        ("eta_a5", "η_a 5×: traverses, not straight",
         f"the condition: d_fwd over a body length with the body upright (tilt ≤ {OVERTURNED_DEG:g}°); its "
         "qualifier: |heading drift| beyond the baseline's (partly: traverses, straight)",
         traverses_not_straight(w[("eta_a", 5.0)], base)),
        ("alpha", "α has the mildest effect on gait structure and heading",
         "α's largest change of the median tripod index and of the median |heading drift| from the baseline's the "
         "smallest of the three scales (partly: one)",
         verdict_of_parts([eff_tri["alpha"] < min(eff_tri["eta_j_scale"], eff_tri["eta_a"]),
                           eff_drift["alpha"] < min(eff_drift["eta_j_scale"], eff_drift["eta_a"])])),
        ("alpha_drift", "α 0.2× tracks the baseline path; α 5× drifts sideways, less than η_a 5×",
         "α 0.2×'s median |lateral drift| within the baseline's range; α 5×'s beyond the baseline's and its median "
         "below η_a 5×'s (partly: some)",
         verdict_of_parts([within(_abs(w[("alpha", 0.2)][lat]), _abs(base[lat])),
                           beyond(_abs(w[("alpha", 5.0)][lat]), _abs(base[lat]), above=True),
                           _abs(w[("alpha", 5.0)][lat]).median < _abs(w[("eta_a", 5.0)][lat]).median])),
        ("tripod", "tripod-like coordination in every condition, the failures included",
         f"tripod index above {TRIPOD_LIKE:g} on the median and four fifths of the replicates, in every condition "
         "(partly: some)",
         "reproduced" if len(defined) == len(conds) else "partly reproduced" if defined else "not reproduced"),
    ]
    return tuple(Check(claim=f"{claim} [{lengths} lengths]", section=W.SEC + ", Fig. 7.8", quote=QUOTES[key],
                       thesis=QUOTES[key], ours=_ours(key, w), criterion=crit, verdict=v)
                 for key, claim, crit, v in rows)


def _ours(key: str, w: dict) -> str:
    """Our numbers behind one verdict (median (range) over the seeds)."""
    names = {"eta_j5": ("eta_j_scale",), "eta_j02": ("eta_j_scale",), "eta_a02": ("eta_a",), "eta_a5": ("eta_a",),
             "alpha_drift": ("alpha", "eta_a")}.get(key, tuple(BASE))
    turned = ("forward_distance_cm", "heading_drift_deg", "max_tilt_deg")
    keys = {"eta_j02": turned, "eta_a5": turned, "alpha_drift": ("lateral_drift_cm",), "tripod": ("tripod_index",),
            "alpha": ("tripod_index", "heading_drift_deg")}.get(key, ("forward_distance_cm", "heading_drift_deg",
                                                                       "tripod_index"))
    return "; ".join(f"{WORDS[n]} × {x:g}: " + ", ".join(f"{_LABEL[k]} {w[(n, x)][k].text(_DIGITS[k])}" for k in keys)
                     for n in names for x in SCALES)


_LABEL = {"forward_distance_cm": "d_fwd [cm]", "heading_drift_deg": "heading drift [deg]",
          "tripod_index": "tripod index", "max_tilt_deg": "largest tilt [deg]",
          "lateral_drift_cm": "lateral drift [cm]"}
#: Decimals each quantity is written with: angles in whole degrees (a heading wound up over
#: turns reaches thousands of degrees; a hundredth of one says nothing over 5 seeds).
_DIGITS = {"forward_distance_cm": 2, "heading_drift_deg": 0, "tripod_index": 2, "max_tilt_deg": 0,
           "lateral_drift_cm": 2}


def fig7_8(small: bool, lengths=("rest", "printed")) -> tuple[Fig78, ...]:
    """Fig. 7.8's seven distinct conditions on uneven ground under each length reading, on
    ``REPLICATES`` terrain seeds (2 seeds of 4 s on small grids)."""
    n, T = (2, 4.0) if small else (REPLICATES, 10.0)
    conds = [("alpha", 1.0)] + [(name, x) for name in BASE for x in SCALES if x != 1.0]
    out = []
    for conv in lengths:
        got = replicated([{"terrain": "uneven", "length_convention": conv, name: BASE[name] * x}
                          for name, x in conds], T, n)
        walks = dict(zip(conds, got))
        for name in BASE:
            walks[(name, 1.0)] = walks[("alpha", 1.0)]
        walks = {(name, x): walks[(name, x)] for name in BASE for x in SCALES}
        out.append(Fig78(lengths=conv, seeds=tuple(range(n)), walks=walks, checks=_checks(walks, conv)))
    return tuple(out)
