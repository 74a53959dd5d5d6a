"""Chapter 7's beetle under every combination of its structural readings (docs/model.md 7q): an
exploration, not a rule. At each of Fig. 7.6's telling points (:data:`SIGNATURES`: the 1.2 Hz
walk, the region of interest's heavy edge, the P2P collapse, the phase-lag corner and the
slowest frequency) it walks :data:`REPLICATES` replicates per combination and reports which of
the thesis's signatures each combination shows, and what carries the right hind CFe's torque
(the shares of the torque budget, ``torque_budget_share``). It never picks a default: the
defaults are docs/model.md 7q's rule's (:mod:`.readings`).

The readings and their choices are read from their declarations: every parameter of
:data:`sim.analysis.readings.READINGS` and :data:`.readings.BEETLE_READINGS` that the beetle
declares with ``choices`` (:func:`axes`). Beside it, :func:`contacts`: the leg-leg and leg-body
contacts of the 1.2 Hz walk under each contact-exclusion reading (``self_contacts``). A metric a
record does not carry is shown as "n/a".
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

from sim.analysis.presets import FIG7_6_STEADY_STRIDES
from sim.analysis.report import ch7_words as W
from sim.analysis.report.readings import BEETLE_READINGS, MAX_TILT_DEG
from sim.analysis.report.replicates import Spread, Walks, replicated
from sim.data import thesis

#: Replicates per combination and point (the issue's 3: 48 combinations x 5 points x 3 walks).
REPLICATES = 3
#: The joint whose torque budget the table shows: the right hind CFe, the joint whose tracking
#: Fig. 7.5D and 7.6 report.
BUDGET_JOINT = "R3_CFe"
#: The contact-exclusion reading's parameter, whose contacts :func:`contacts` lists.
EXCLUSIONS = "contact_exclusions"
#: The posture reading's parameter: :func:`contacts` lists each posture's contacts too.
POSTURE = "posture"


def _in_band(x: float) -> bool:
    return W.P2P_LOW <= x <= W.P2P_HIGH


@dataclass(frozen=True)
class Signature:
    """One of the thesis's statements at one (f [Hz], S_mass) point, and the test a point's walks
    must pass (on the median and every one of the replicates, :meth:`Spread.holds`)."""

    point: tuple[float, float]
    says: str
    quote: str
    test: Callable[[Walks], bool]


def _accurate(w: Walks) -> bool:
    return (w["cfe_rmse_deg"].holds(lambda x: x < W.EPS) and w["p2p_ratio"].holds(_in_band)
            and w["max_tilt_deg"].holds(lambda x: x <= MAX_TILT_DEG))


def _lag(w: Walks) -> bool:
    lo, hi = thesis.LAG_RMSE_DEG
    return w["cfe_rmse_deg"].holds(lambda x: lo <= x <= hi) and w["p2p_ratio"].holds(_in_band)


#: The points are the issue's (each inside the region a statement names: the ROI's heaviest
#: load S_mass = 10, the P2P collapse at S_mass 10-20 and f 5-10 Hz, the lag at low S_mass and
#: high f, the lowest tested frequency 0.1 Hz).
SIGNATURES = (
    Signature((thesis.WALK_F_HZ, 1.0), f"accurate tracking: ε < {W.EPS:g}°, P2P ≈ 1, upright", W.QUOTE_TRACKING,
              _accurate),
    Signature((thesis.WALK_F_HZ, 10.0), f"still accurate at the region's heaviest load: ε < "
              f"{W.EPS:g}°, P2P ≈ 1, upright", W.QUOTE_ROI, _accurate),
    Signature((8.0, 20.0), f"P2P near zero (< {W.P2P_NEAR_ZERO:g})",
              W.QUOTE_P2P_ZERO, lambda w: w["p2p_ratio"].holds(lambda x: x < W.P2P_NEAR_ZERO)),
    Signature((10.0, 1.0), f"phase lag: ε {thesis.LAG_RMSE_DEG[0]:g}-{thesis.LAG_RMSE_DEG[1]:g}°"
              " with P2P ≈ 1", W.QUOTE_LAG, _lag),
    Signature((0.1, 1.0), f"ε converges to zero (< {W.ZERO_EPS_DEG:g}°)", W.QUOTE_ZERO,
              lambda w: w["cfe_rmse_deg"].holds(lambda x: x < W.ZERO_EPS_DEG)),
)
#: The points (f [Hz], S_mass) of the table: (1.2, 1), (1.2, 10), (8, 20), (10, 1), (0.1, 1).
POINTS = tuple(s.point for s in SIGNATURES)


def axes() -> dict[str, tuple]:
    """The beetle's structural readings and their choices, from their declarations: each
    parameter named by a reading (READINGS, BEETLE_READINGS) that the beetle declares with
    ``choices`` (a numeric reading such as L_min/L_0 or the standing height has none)."""
    from sim.analysis.readings import READINGS
    from sim.bodies import beetle
    infos = beetle.parameter_infos()
    names = dict.fromkeys([name for name, _, _ in BEETLE_READINGS] + [r.param for r in READINGS if r.param])
    return {n: tuple(infos[n].choices) for n in names if n in infos and infos[n].choices}


def defaults() -> dict:
    """The beetle's default choice of each reading of :func:`axes`."""
    from sim.bodies import beetle
    infos = beetle.parameter_infos()
    return {n: infos[n].default for n in axes()}


def combinations(small: bool = False) -> list[dict]:
    """Every combination of :func:`axes`' choices; ``small``: the defaults and, beside them,
    the first reading's other choices (a tiny table for the report's fast path)."""
    ax = axes()
    if small:
        base = defaults()
        first = next(iter(ax))
        return [base] + [{**base, first: c} for c in ax[first] if c != base[first]]
    return [dict(zip(ax, combo)) for combo in itertools.product(*ax.values())]


def walk_seconds(params: dict, small: bool = False) -> float:
    """A walk's length [s]: the beetle's default duration, lengthened by its rule for slow
    strides (:func:`sim.bodies.beetle.walk_seconds`, ``min_steady_strides`` in ``params``, which
    :func:`compute` sets as the Fig. 7.6 maps do); 4 s when ``small``."""
    if small:
        return 4.0
    from sim.bodies import beetle
    from sim.models import MODELS
    return beetle.walk_seconds(params, float(MODELS["beetle"].default_duration))


def _batches(params: list[dict], small: bool, n: int) -> list[Walks | None]:
    """``replicated`` per distinct walk length, results in the order of ``params``."""
    by_t: dict[float, list[int]] = {}
    for i, p in enumerate(params):
        by_t.setdefault(walk_seconds(p, small), []).append(i)
    out: list = [None] * len(params)
    for t, idx in by_t.items():
        for i, w in zip(idx, replicated([params[i] for i in idx], t, n)):
            out[i] = w
    return out


def budget_shares(w: Walks | None, joint: str = BUDGET_JOINT) -> dict[str, Spread] | None:
    """Per term of the torque budget, its share of ``joint``'s torque RMS over the replicates;
    None where the records carry no budget."""
    if w is None:
        return None
    got = [r.get("torque_budget_share", {}).get(joint) for r in w.records]
    if not got or any(g is None for g in got):
        return None
    terms = list(dict.fromkeys(k for g in got for k in g))
    return {k: Spread(tuple(float(g.get(k, float("nan"))) for g in got)) for k in terms}


def leading_term(shares: dict[str, Spread] | None) -> str:
    """The budget term with the largest median share ("n/a" without a budget)."""
    if not shares:
        return "n/a"
    return max(shares, key=lambda k: shares[k].median if shares[k].finite else -1.0)


@dataclass(frozen=True, kw_only=True)
class Exploration:
    """Per combination (a dict of reading choices) and point, the walks; the signatures met."""

    axes: dict
    combos: tuple[dict, ...]
    points: tuple[tuple[float, float], ...]
    walks: dict  # (combo index, point) -> Walks | None (None: the model refuses the set)
    replicates: int
    durations: dict  # point -> walk length [s]

    def shows(self, i: int) -> list[Signature]:
        """The signatures combination ``i`` shows."""
        return [s for s in SIGNATURES if s.point in self.points and self.walks[(i, s.point)] is not None
                and s.test(self.walks[(i, s.point)])]


def compute(small: bool = False) -> Exploration:
    """Every combination at every point (``small``: :func:`combinations`' tiny set at the 1.2 Hz
    point, one replicate of 4 s)."""
    combos = combinations(small)
    points = POINTS[:1] if small else POINTS
    n = 1 if small else REPLICATES
    cells = [(i, pt) for i in range(len(combos)) for pt in points]
    # as in the Fig. 7.6 maps: each walk holds FIG7_6_STEADY_STRIDES steady strides (32 s at 0.1 Hz)
    params = [{**combos[i], "f_hz": f, "S_mass": s, "terrain": "flat", "min_steady_strides": FIG7_6_STEADY_STRIDES}
              for i, (f, s) in cells]
    walks = dict(zip(cells, _batches(params, small, n)))
    durations = {pt: walk_seconds({**combos[0], "f_hz": pt[0], "S_mass": pt[1],
                                   "min_steady_strides": FIG7_6_STEADY_STRIDES}, small) for pt in points}
    return Exploration(axes=axes(), combos=tuple(combos), points=points, walks=walks, replicates=n,
                       durations=durations)


# --- contacts of the 1.2 Hz walk under each exclusion reading ---

def _is_leg(geom: str) -> bool:
    from sim.bodies.beetle_body import LEGS
    return any(geom.startswith(f"{leg}_") for leg in LEGS)


def pair_kind(pair: str) -> str:
    """"leg-leg", "leg-body" or "body-body" for a ``"geomA|geomB"`` key of ``self_contacts``."""
    a, b = pair.split("|", 1)
    legs = _is_leg(a) + _is_leg(b)
    return ("body-body", "leg-body", "leg-leg")[legs]


@dataclass(frozen=True, kw_only=True)
class Contacts:
    """Per exclusion choice, the 1.2 Hz flat walk's replicates (other readings at defaults)."""

    walks: dict  # choice -> Walks | None
    duration: float

    def pairs(self, choice) -> dict[str, Spread] | None:
        """Per geom pair, the fraction of the steady walk in contact over the replicates
        (a pair a replicate never touched: 0); None where the records carry no contacts."""
        w = self.walks[choice]
        if w is None or any("self_contacts" not in r for r in w.records):
            return None
        keys = sorted(dict.fromkeys(k for r in w.records for k in r["self_contacts"]))
        return {k: Spread(tuple(float(r["self_contacts"].get(k, 0.0)) for r in w.records)) for k in keys}

    def fraction(self, choice) -> Spread | None:
        """The scalar ``self_contact_fraction`` over the replicates (None: not recorded)."""
        w = self.walks[choice]
        if w is None or any("self_contact_fraction" not in r for r in w.records):
            return None
        return w["self_contact_fraction"]


def contacts(small: bool = False) -> Contacts:
    """The 1.2 Hz flat walk under each choice of the contact-exclusion reading, and under each
    posture (the placement decides which segments meet), with chapter 7's replicates and walk
    length (2 of 4 s when ``small``); keyed "<exclusions>" under the default posture, else
    "<exclusions>, posture = <choice>"."""
    from sim.analysis.report.chapter7 import replicates, run_seconds
    from sim.bodies.beetle import parameter_infos
    choices = axes().get(EXCLUSIONS, ())
    default = parameter_infos()[POSTURE].default
    postures = [default, *(p for p in axes().get(POSTURE, ()) if p != default)]
    sets = [(c if p == default else f"{c}, {POSTURE} = {p}", {EXCLUSIONS: c, POSTURE: p})
            for p in postures for c in choices]
    T = run_seconds(small)
    got = replicated([{**s, "f_hz": thesis.WALK_F_HZ, "terrain": "flat"} for _, s in sets], T, replicates(small))
    return Contacts(walks=dict(zip((label for label, _ in sets), got)), duration=T)


__all__ = ["SIGNATURES", "POINTS", "REPLICATES", "axes", "combinations", "compute", "contacts",
           "budget_shares", "leading_term", "pair_kind", "Exploration", "Contacts"]
