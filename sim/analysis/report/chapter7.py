"""Chapter 7 of the reproduction report: the walking beetle (Figs. 7.5, 7.6, 7.8), the Fig. 7.3
regime maps driven by the optimised profiles and the beetle's L_min/L_0 scan, as checks and
table data. Each claim gets our number and a verdict by the criterion stated beside it."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from sim.analysis.report.rows import Check, verdict, verdict_of_parts
from sim.data import thesis

_SEC = "sec. 7.2.3"
_BODY = thesis.BODY_LENGTH_CM
_EPS = thesis.CFE_RMSE_CONTOUR_DEG
_P2P_LOW, _P2P_HIGH = thesis.P2P_RATIO_BAND
_QUOTE_TRACKING = ("Across low mass scales [...] the RMSE(ε) remains small for target frequencies between 0.5 "
                   "and 2 Hz, consistent with the accurate tracking observed at f = 1.2 Hz in Fig. 7.5.")
_QUOTE_UNEVEN = ("By using the unchanged controller and joint passive properties, the model reliably overcome induced "
                 "disturbances in the terrain and maintain a stable walking gait.")
_QUOTE_TRIPOD = ("A gait diagram (Fig. 7.5C) confirms that the model reproduces a tripod gait, with three legs "
                 "in stance phase [...] while the remaining three legs are lifted in swing phase.")
_QUOTE_LINEAR = ("Across low to moderate mass scales, v̄ increases with f and exhibits an approximately linear trend "
                 "between f ≈ 0.1–4 Hz.")
_QUOTE_MASS = "As S_mass increases, v̄ declines because the additional load slows the system"
_QUOTE_BACKWARD = ("Notably, around f ≈ 4 − 5 Hz, d_fwd becomes negative, indicating that the model ends the simulation "
                   "behind its initial position. This does not imply backward walking; instead, the model follows a "
                   "curved trajectory due to the rightward tilt observed earlier in Fig. 7.5B (top panel), and its "
                   "final position lies behind the starting point.")
#: A path that curves back: its heading turned by more than this [deg] (the thesis: negative
#: distances "reflect lateral drift and curved motion rather than backward stepping").
CURVED_BACK_DEG = 90.0
_QUOTE_ROI = ("This region of interest occurs at the intersection roughly between f = 0.8–2 Hz and S_mass = 1–10 "
              "(indicated by cyan dashed lines in Fig. 7.6C and D).")
_QUOTE_EPS = ("To highlight the transition between accurate and degraded tracking, a contour line at RMSE(ε) = 3° "
              "is included (white dashed line).")
_QUOTE_P2P = ("Because the amplitude ratio reaches values close to one at both low and high frequencies for low mass "
              "scales, in subsequent analyses we focus on the parameter region where the amplitude ratio remains "
              "close to one and the error is below 3°.")


def beetles(values: list[dict], duration: float) -> list:
    """Metrics of beetle runs (flat parameters), as one batch on every core."""
    import os

    from sim.bodies import beetle
    return beetle.run_records(values, duration, nthread=os.cpu_count() or 1)


def run_seconds(small: bool) -> float:
    """Seconds per walking run: 4 on small grids, else 10 (Fig. 7.5's ten-second simulation)."""
    return 4.0 if small else 10.0


def _in_band(r: dict) -> bool:
    return _P2P_LOW <= r["p2p_ratio"] <= _P2P_HIGH


@dataclass(frozen=True, kw_only=True)
class Walking:
    """The 1.2 Hz walk (``walk``), the same with K_p,CFe = 10 (``stiff``) and the uneven seeds
    (``rough``): metrics dicts, and their three checks."""

    walk: dict
    stiff: dict
    rough: tuple[dict, ...]
    checks: tuple[Check, ...]


def walking(small: bool) -> Walking:
    """Sec. 7.2.3's walk at 1.2 Hz on flat ground, and the same gait on uneven ground."""
    seeds5 = (0,) if small else tuple(range(5))
    f = thesis.WALK_F_HZ
    w, stiff, *rough = beetles([{"f_hz": f}, {"f_hz": f, "kp_cfe": 10.0}]
                               + [{"terrain": "uneven", "terrain_seed": k} for k in seeds5], run_seconds(small))
    bounds = (w["cfe_rmse_deg"] < _EPS, _in_band(w))
    crossed = [r["forward_distance_cm"] > _BODY for r in rough]
    checks = (
        Check(claim=f"accurate CFe tracking at {f:g} Hz (7.2.3, Fig. 7.5D)", section=_SEC, quote=_QUOTE_TRACKING,
              thesis=f"ε < {_EPS:g}°, P2P/P2P_target ≈ 1",
              ours=f"ε = {w['cfe_rmse_deg']:.2f}°, P2P ratio {w['p2p_ratio']:.2f}, largest tilt "
                   f"{w['max_tilt_deg']:.0f}° (with K_p,CFe = 10 instead of 6: ε = {stiff['cfe_rmse_deg']:.2f}°, "
                   f"P2P ratio {stiff['p2p_ratio']:.2f}, tilt {stiff['max_tilt_deg']:.0f}°)",
              criterion=f"ε < {_EPS:g}° and P2P ratio within {_P2P_LOW:g}-{_P2P_HIGH:g} (partly: one of the two)",
              verdict=verdict_of_parts(bounds)),
        Check(claim="the uneven terrain walked without retuning the controller (7.2.3)", section=_SEC,
              quote=_QUOTE_UNEVEN, thesis="the flat ground's gait and controller cross it",
              ours=f"the same gait and controller: a body length or more on {sum(crossed)} of {len(crossed)} seeds "
                   "(" + ", ".join(f"{r['forward_distance_cm']:.1f}" for r in rough) + " cm)",
              criterion=f"d_fwd over a body length ({_BODY:g} cm) on 80 % of the seeds",
              verdict=verdict(sum(crossed) >= 0.8 * len(crossed))),
        Check(claim="tripod gait (Fig. 7.5C)", section=_SEC, quote=_QUOTE_TRIPOD,
              thesis="L1, R2, L3 in phase, half a cycle from R1, L2, R3",
              ours=f"tripod index {w['tripod_index']:.2f}; phases " + ", ".join(
                  f"{k} {v:.0f}°" for k, v in w["phase_deg"].items()),
              criterion="tripod index above 0.9", verdict=verdict(w["tripod_index"] > 0.9)))
    return Walking(walk=w, stiff=stiff, rough=tuple(rough), checks=checks)


@dataclass(frozen=True, kw_only=True)
class Fig76Grid:
    """Fig. 7.6 on a coarse grid: frequencies ``fs`` [Hz], mass scales ``ss``, seconds per cell
    ``duration``, and its four checks."""

    fs: tuple[float, ...]
    ss: tuple[float, ...]
    duration: float
    checks: tuple[Check, ...]


def _speed_fit(f, v) -> tuple[float, float]:
    """Slope [cm/s per Hz] and R^2 of the straight line through speeds ``v`` over ``f``."""
    slope, icpt = np.polyfit(f, v, 1)
    r2 = 1 - np.sum((v - (slope * np.asarray(f) + icpt)) ** 2) / max(np.sum((v - v.mean()) ** 2), 1e-30)
    return slope, r2


def fig7_6_grid(small: bool) -> Fig76Grid:
    """Fig. 7.6's statements on a coarse (f, S_mass) grid of flat-ground walks."""
    fs = (0.5, 1.2, 4.0) if small else (0.5, 1.0, 2.0, 3.0, 4.0, 5.0)
    ss = (1.0, 10.0) if small else (1.0, 5.0, 10.0)
    T = run_seconds(small)
    grid = [(f, sm) for sm in ss for f in fs]
    m = dict(zip(grid, beetles([{"f_hz": f, "S_mass": sm} for f, sm in grid], T)))
    lin = [f for f in fs if f <= thesis.SPEED_LINEAR_F_HZ[1]]
    slope, r2 = _speed_fit(lin, np.array([m[(f, 1.0)]["mean_speed_cm_s"] for f in lin]))
    slower = sum(m[(f, ss[-1])]["mean_speed_cm_s"] < m[(f, 1.0)]["mean_speed_cm_s"] for f in fs)
    fast = [(f, sm) for sm in ss for f in fs if f >= thesis.BACKWARD_F_HZ[0]]
    curved_back = [(f, sm) for f, sm in fast if m[(f, sm)]["forward_distance_cm"] < 0
                   and abs(m[(f, sm)]["heading_drift_deg"]) > CURVED_BACK_DEG]
    roi = [(f, sm) for f, sm in grid if m[(f, sm)]["cfe_rmse_deg"] < _EPS and _in_band(m[(f, sm)])]
    (f0, f1), (s0, s1) = thesis.ROI_F_HZ, thesis.ROI_S_MASS
    checks = (
        Check(claim="speed roughly linear in f, 0.1-4 Hz (Fig. 7.6C)", section=_SEC, quote=_QUOTE_LINEAR,
              thesis="linear", ours=f"slope {slope:.2f} cm/s per Hz, R² = {r2:.2f} over f = "
                                    f"{', '.join(f'{f:g}' for f in lin)} Hz",
              criterion="a rising line with R² > 0.8", verdict=verdict(slope > 0 and r2 > 0.8)),
        Check(claim="speed falls with S_mass (Fig. 7.6C)", section=_SEC, quote=_QUOTE_MASS, thesis="falls",
              ours=f"S_mass {ss[-1]:g} slower than 1 at {slower} of {len(fs)} frequencies",
              criterion="slower at every frequency", verdict=verdict(slower == len(fs))),
        Check(claim="d_fwd turns negative near 4-5 Hz on a path that curves back (Fig. 7.6D)", section=_SEC,
              quote=_QUOTE_BACKWARD, thesis="behind the start, on a curved path",
              ours=", ".join(f"{m[(f, sm)]['forward_distance_cm']:.2f} cm, heading {m[(f, sm)]['heading_drift_deg']:+.0f}° "
                             f"at ({f:g} Hz, {sm:g})" for f, sm in fast),
              criterion=f"at a grid frequency from 4 Hz and S_mass 1-10: behind the start with the heading turned by "
                        f"more than {CURVED_BACK_DEG:g}° (single walks: a hint, not a median)",
              verdict=verdict(bool(curved_back))),
        Check(claim=f"region of interest f = {f0:g}-{f1:g} Hz, S_mass = {s0:g}-{s1:g} with ε < {_EPS:g}° and "
                    "P2P ≈ 1 (Fig. 7.6)", section=_SEC, quote=_QUOTE_ROI, thesis="inside that region",
              ours=(", ".join(f"({f:g} Hz, {sm:g})" for f, sm in roi) or "no cell")
              + f" of the {len(grid)}-cell grid meets both",
              criterion=f"some cell meets ε < {_EPS:g}° and P2P ratio {_P2P_LOW:g}-{_P2P_HIGH:g}, every such cell "
                        f"at f = {f0:g}-{f1:g} Hz",
              verdict=verdict(bool(roi) and all(f0 <= f <= f1 for f, _ in roi))))
    return Fig76Grid(fs=fs, ss=ss, duration=T, checks=checks)


@dataclass(frozen=True, kw_only=True)
class Fig76Map:
    """Fig. 7.6's statements on a whole saved (f, S_mass) map: its axes ``f`` [Hz] and ``sm``,
    the frequencies [Hz] where a cell turns the body over (tilt > 90 deg) and the checks."""

    f: np.ndarray
    sm: np.ndarray
    overturned: int
    overturned_f: tuple[float, ...]
    checks: tuple[Check, ...]


def _share_criterion(what: str) -> str:
    return f"{what} over more than half of the region's cells (partly: some)"


def _eps_edge(f, sm, eps, roi) -> str:
    """Where the eps = 3 deg contour crosses the region: per region frequency, the largest
    S_mass below which every cell has eps < 3 deg."""
    parts = []
    for k in np.nonzero(roi.any(axis=1))[0]:
        ok = eps[k] < _EPS
        n = int(np.argmin(ok)) if not ok.all() else len(sm)
        parts.append(f"{f[k]:.2g} Hz: " + (f"S_mass ≤ {sm[n - 1]:g}" if n else "none"))
    return "; ε < 3° up to " + ", ".join(parts) if parts else ""


def _map_region_checks(f, sm, eps, p2p, tilt, roi) -> tuple[Check, Check]:
    from sim.analysis.report.rows import share
    below3 = eps < _EPS
    near1 = (p2p >= _P2P_LOW) & (p2p <= _P2P_HIGH)
    i, j = np.unravel_index(np.nanargmin(eps), eps.shape)
    (f0, f1), (s0, s1) = thesis.ROI_F_HZ, thesis.ROI_S_MASS
    eps_row = Check(
        claim="ε = 3° contour encloses the region of interest", section=_SEC, quote=_QUOTE_EPS,
        thesis=f"ε < {_EPS:g}° for f = {f0:g}-{f1:g} Hz, S_mass = {s0:g}-{s1:g}",
        ours=f"{int(below3.sum())} of {eps.size} cells have ε < 3° ({int((below3 & roi).sum())} of the "
             f"{int(roi.sum())} in the region); ε spans {np.nanmin(eps):.2f}-{np.nanmax(eps):.2f}°, least at "
             f"f = {f[i]:.2g} Hz, S_mass = {sm[j]:g}; inside the region {np.nanmin(eps[roi]):.2f}-"
             f"{np.nanmax(eps[roi]):.2f}°" + _eps_edge(f, sm, eps, roi),
        criterion=_share_criterion(f"ε < {_EPS:g}°"), verdict=share((below3 & roi).sum(), roi.sum()))
    rows = np.nonzero(near1)[0]
    p2p_row = Check(
        claim="P2P ratio ≈ 1 in the region of interest", section=_SEC, quote=_QUOTE_P2P,
        thesis="close to one at low S_mass",
        ours=f"P2P ratio {np.nanmin(p2p):.2f}-{np.nanmax(p2p):.2f} on the map ({np.nanmin(p2p[roi]):.2f}-"
             f"{np.nanmax(p2p[roi]):.2f} in the region): the P2P = 1 contour "
             + ("does not exist" if np.nanmax(p2p) < 1 else "exists") + f"; {int(near1.sum())} cells within 0.9-1.1"
             + (f", at f = {f[rows].min():.2g}-{f[rows].max():.2g} Hz, of which "
                f"{int((near1 & (tilt > 90)).sum())} turn the body over" if near1.any() else ""),
        criterion=_share_criterion(f"a P2P ratio within {_P2P_LOW:g}-{_P2P_HIGH:g}"),
        verdict=share((near1 & roi).sum(), roi.sum()))
    return eps_row, p2p_row


def _map_speed_checks(f, sm, v, d) -> tuple[Check, Check, Check]:
    lin = f <= thesis.SPEED_LINEAR_F_HZ[1]
    s1 = int(np.argmin(np.abs(sm - 1.0)))
    slope, icpt = np.polyfit(f[lin], v[lin, s1], 1)
    fit = slope * f[lin] + icpt
    r2 = 1 - np.sum((v[lin, s1] - fit) ** 2) / np.sum((v[lin, s1] - v[lin, s1].mean()) ** 2)
    # speed against S_mass at each f: the sign of the rank correlation
    falls = [np.corrcoef(np.argsort(np.argsort(sm)), np.argsort(np.argsort(v[k])))[0, 1] < 0 for k in range(len(f))]
    band = (f >= 3.5) & (f <= 5.5)
    neg = d < 0
    return (
        Check(claim="speed roughly linear in f, 0.1-4 Hz", section=_SEC, quote=_QUOTE_LINEAR, thesis="linear",
              ours=f"S_mass = {sm[s1]:g}: slope {slope:.2f} cm/s per Hz, R² = {r2:.2f} over {int(lin.sum())} "
                   "frequencies",
              criterion="a rising line with R² > 0.8", verdict=verdict(bool(slope > 0 and r2 > 0.8))),
        Check(claim="speed falls with S_mass", section=_SEC, quote=_QUOTE_MASS, thesis="falls",
              ours=f"speed falls with S_mass (rank correlation < 0) at {sum(falls)} of {len(f)} frequencies",
              criterion="at 80 % of the frequencies", verdict=verdict(sum(falls) >= 0.8 * len(f))),
        Check(claim="d_fwd turns negative near 4-5 Hz", section=_SEC, quote=_QUOTE_BACKWARD, thesis="negative",
              ours=f"{int((neg & band[:, None]).sum())} of {int(band.sum() * len(sm))} cells at f = 3.5-5.5 Hz end "
                   f"behind their start; {int(neg.sum())} on the whole map, at f = "
                   + (", ".join(f"{x:.2g}" for x in np.unique(f[np.nonzero(neg)[0]])) or "none") + " Hz",
              criterion="over half of the cells at f = 3.5-5.5 Hz",
              verdict=verdict(bool((neg & band[:, None]).sum() > 0.5 * band.sum() * len(sm)))))


def fig7_6_map(r) -> Fig76Map:
    """Where Fig. 7.6's contours fall on a whole (f, S_mass) map: ``r`` is the sweep result of
    a ``fig7_6_*`` preset (its metric and the other three as extras)."""
    f, sm = r.axes["f_hz"], r.axes["S_mass"]
    get = {r.spec.metric: r.values, **r.extra}
    eps, p2p, v, d = (np.asarray(get[k]) for k in ("cfe_rmse_deg", "p2p_ratio", "mean_speed_cm_s",
                                                   "forward_distance_cm"))
    tilt = np.asarray(get["max_tilt_deg"])
    (f0, f1), (s0, s1) = thesis.ROI_F_HZ, thesis.ROI_S_MASS
    roi = (f[:, None] >= f0) & (f[:, None] <= f1) & (sm[None, :] >= s0) & (sm[None, :] <= s1)
    over = tilt > 90
    return Fig76Map(f=f, sm=sm, overturned=int(over.sum()), overturned_f=tuple(np.unique(f[np.nonzero(over)[0]])),
                    checks=_map_region_checks(f, sm, eps, p2p, tilt, roi) + _map_speed_checks(f, sm, v, d))


#: Fig. 7.8's conditions: each scale at 0.2x, 1x, 5x of its baseline.
FIG7_8_SCALES = (0.2, 1.0, 5.0)
FIG7_8_BASE = {"eta_j_scale": 1.0, "eta_a": 100.0, "alpha": 1.0}
_FIG7_8_KEYS = ("forward_distance_cm", "heading_drift_deg", "tripod_index", "max_tilt_deg")
_QUOTE_7_8 = {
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
}


@dataclass(frozen=True, kw_only=True)
class Fig78:
    """Fig. 7.8 on uneven ground: ``mean[(name, scale)]`` the metrics averaged over ``seeds``,
    and the five checks."""

    seeds: tuple[int, ...]
    mean: dict
    checks: tuple[Check, ...]


def _fig7_8_claims(d: dict, drift: dict, spread: dict) -> list[tuple[str, str, str, bool]]:
    """(quote key, claim, criterion, holds) of Fig. 7.8's five statements."""
    return [
        ("eta_j5", "η_j 5×: barely moves", "d_fwd below half of 1×'s",
         d[("eta_j_scale", 5.0)] < 0.5 * d[("eta_j_scale", 1.0)]),
        ("eta_j02", "η_j 0.2×: traverses but tilts away", "d_fwd over a body length and a heading drift beyond ±15°",
         d[("eta_j_scale", 0.2)] > _BODY and drift[("eta_j_scale", 0.2)] > 15),
        ("eta_a02", "η_a 0.2×: fails", "d_fwd under a body length", d[("eta_a", 0.2)] < _BODY),
        ("eta_a5", "η_a 5×: traverses, not straight", "d_fwd over a body length and a heading drift beyond ±15°",
         d[("eta_a", 5.0)] > _BODY and drift[("eta_a", 5.0)] > 15),
        ("alpha", "α has the mildest effect", "its d_fwd spread is the smallest of the three",
         spread["alpha"] < min(spread["eta_j_scale"], spread["eta_a"])),
    ]


def fig7_8(small: bool) -> Fig78:
    """Fig. 7.8's nine conditions on uneven ground (one terrain seed on small grids, else two)."""
    seeds = (0,) if small else (0, 1)
    conds = [(name, x) for name in FIG7_8_BASE for x in FIG7_8_SCALES]
    vals = [{"terrain": "uneven", "terrain_seed": sd, name: FIG7_8_BASE[name] * x} for name, x in conds for sd in seeds]
    got = beetles(vals, run_seconds(small))
    mean = {}
    for i, c in enumerate(conds):
        rs = got[i * len(seeds):(i + 1) * len(seeds)]
        mean[c] = {k: float(np.mean([r[k] for r in rs])) for k in _FIG7_8_KEYS}
    d = {c: mean[c]["forward_distance_cm"] for c in conds}
    drift = {c: abs(mean[c]["heading_drift_deg"]) for c in conds}
    spread = {n: max(d[(n, x)] for x in FIG7_8_SCALES) - min(d[(n, x)] for x in FIG7_8_SCALES) for n in FIG7_8_BASE}
    checks = tuple(Check(claim=claim, section=_SEC + ", Fig. 7.8", quote=_QUOTE_7_8[key], thesis=claim,
                         ours=_fig7_8_ours(key, mean), criterion=crit, verdict=verdict(ok))
                   for key, claim, crit, ok in _fig7_8_claims(d, drift, spread))
    return Fig78(seeds=seeds, mean=mean, checks=checks)


def _fig7_8_ours(key: str, mean: dict) -> str:
    """Our numbers behind one Fig. 7.8 verdict (the JSON's ``ours``; the report shows the table)."""
    name = {"eta_j5": "eta_j_scale", "eta_j02": "eta_j_scale", "eta_a02": "eta_a", "eta_a5": "eta_a"}.get(key)
    names = (name,) if name else tuple(FIG7_8_BASE)
    return "; ".join(f"{n} × {x:g}: d_fwd {mean[(n, x)]['forward_distance_cm']:.2f} cm, drift "
                     f"{mean[(n, x)]['heading_drift_deg']:+.1f}°" for n in names for x in FIG7_8_SCALES)


def _grid(r, a_name: str, j_name: str):
    """(eta_a values, eta_j values, map as [eta_a, eta_j]) of a two-axis sweep result."""
    v = np.asarray(r.values)
    return r.axes[a_name], r.axes[j_name], v if r.spec.axes[0].name == a_name else v.T


def boundary(r, a_name: str, j_name: str, fraction: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """The I -> II boundary of an eta_a x eta_j theta_p2p map: per eta_a column, the eta_j at
    which theta_p2p falls to ``fraction`` of its value at the smallest eta_j (the criterion of
    the chapter 6 rows, sim.analysis.regimes.falls_to); returns (eta_a, boundary eta_j)."""
    from sim.analysis.regimes import falls_to
    a, j, v = _grid(r, a_name, j_name)
    return a, np.array([falls_to(j, col, fraction) for col in v])


def boundary_shape(a: np.ndarray, b: np.ndarray) -> dict:
    """The boundary's slopes [decades of eta_j per decade of eta_a] over the lower and the upper
    half (in log eta_a) of the columns that cross, and the smallest eta_a above which no column
    crosses within the map (the boundary leaves it; NaN if it never does)."""
    ok = np.nonzero(np.isfinite(b))[0]
    if ok.size < 4:
        return {"low": float("nan"), "high": float("nan"), "leaves": float("nan")}
    la, lb = np.log10(a[ok]), np.log10(b[ok])
    mid = ok.size // 2
    beyond = a[ok[-1] + 1:] if ok[-1] + 1 < a.size else np.array([])
    return {"low": float(np.polyfit(la[:mid + 1], lb[:mid + 1], 1)[0]),
            "high": float(np.polyfit(la[mid:], lb[mid:], 1)[0]),
            "leaves": float(beyond[0]) if beyond.size and not np.isfinite(b[ok[-1] + 1:]).any() else float("nan")}


def tilt(x: float) -> str:
    """A boundary slope [decades per decade] in words: flat under 0.2, else rising or falling."""
    if not np.isfinite(x):
        return "undefined (under four columns cross)"
    return "flat" if abs(x) < 0.2 else "rising" if x > 0 else "falling"


def half_max_eta_a(r, a_name: str, j_name: str, eta_j: float) -> float:
    """The eta_a at which theta_p2p first reaches half the map's maximum, along the eta_j
    row nearest ``eta_j`` (log interpolation); NaN if it never does."""
    a, j, v = _grid(r, a_name, j_name)
    row = v[:, int(np.argmin(np.abs(np.log10(j / eta_j))))]
    level = 0.5 * np.nanmax(v)
    up = np.nonzero(row >= level)[0]
    if not up.size or up[0] == 0:
        return float("nan")
    i = up[0]
    return float(10 ** np.interp(level, [row[i - 1], row[i]], np.log10([a[i - 1], a[i]])))


def value_at(r, a_name: str, j_name: str, eta_a: float, eta_j: float) -> float:
    """theta_p2p at the map's cell nearest (eta_a, eta_j) in log distance."""
    a, j, v = _grid(r, a_name, j_name)
    return float(v[int(np.argmin(np.abs(np.log10(a / eta_a)))), int(np.argmin(np.abs(np.log10(j / eta_j))))])


#: Fig. 7.3's panels: their axes (eta_a, eta_j names).
FIG7_3_AXES = {"A": ("eta_a", "eta_j"), "B": ("eta_a", "eta_j"), "C": ("feti_eta_a", "feti_eta_j"),
               "D": ("feti_eta_a", "feti_eta_j")}


@dataclass(frozen=True, kw_only=True)
class Fig73Panel:
    """One panel of Fig. 7.3: theta_p2p range [deg], value at the thesis's default point [deg],
    the boundary's shape (:func:`boundary_shape`), the boundary eta_j at the default's eta_a,
    the largest eta_j on the map, whether the 17 deg contour is on it, and the eta_a where
    half the map's maximum is reached at eta_j = 5."""

    low: float
    high: float
    at_default: float
    shape: dict
    boundary_at_default: float
    eta_j_max: float
    contour_17: bool
    half: float


def fig7_3_panel(r, panel: str) -> Fig73Panel:
    an, jn = FIG7_3_AXES[panel]
    default = thesis.FIG7_3_DEFAULTS[panel]
    a, b = boundary(r, an, jn)
    v = np.asarray(r.values)
    c = thesis.FETI_P2P_CONTOUR_DEG
    return Fig73Panel(low=float(np.nanmin(v)), high=float(np.nanmax(v)), at_default=value_at(r, an, jn, *default),
                      shape=boundary_shape(a, b), boundary_at_default=float(b[int(np.argmin(np.abs(np.log10(
                          a / default[0]))))]), eta_j_max=float(r.axes[jn][-1]),
                      contour_17=bool(np.nanmin(v) < c < np.nanmax(v)), half=half_max_eta_a(r, an, jn, 5.0))


def fig7_3_maps(small: bool) -> dict:
    """The four maps of Fig. 7.3 (A the chapter 6 map, B the joint driven by the profiles, C and
    D the fixed-body limb), on coarse grids when ``small``."""
    from sim.analysis import presets, sweeps
    n_nd, n_limb = fig7_3_cells(small)
    maps = {"A": sweeps.run_sweep(presets.get("fig6_4B").with_count(n_nd)),
            "B": sweeps.run_sweep(presets.get("fig7_3B").with_count(n_nd))}
    for panel in ("C", "D"):
        spec = presets.get(f"fig7_3{panel}")
        if small:
            spec = dataclasses.replace(spec.with_count(n_limb), duration=3.0)
        maps[panel] = sweeps.run_sweep(spec, workers=1)
    return maps


def fig7_3_cells(small: bool) -> tuple[int, int]:
    """Cells per axis of Fig. 7.3's nondimensional (A, B) and limb (C, D) maps."""
    return (8, 5) if small else (32, 12)


_SEC_722 = "sec. 7.2.2"
_QUOTE_7_3 = {
    "A": "Under sinusoidal activation, the transition from Regime I to Regime II occurred at an approximately "
         "constant passive stiffness-to-damping ratio (η_j ≈ 10), resulting in an almost horizontal transition "
         "boundary (see dark blue dotted line in Fig. 7.3A).",
    "B": "In contrast, the dung beetle activation profiles produced a diagonally oriented transition boundary (see "
         "dark blue dotted line in Fig. 7.3B), such that increasing η_a shifted the transition from Regime I to "
         "Regime II toward lower values of η_j.",
    "C": "This diagonally oriented transition boundary is also observed, and is even more pronounced, in Fig. 7.3C. "
         "[...] Furthermore, the entire parameter space is shifted by approximately one order of magnitude toward "
         "lower values of η_a.",
    "BCD": "Notably, the default parameter set lies close to the transition boundary between Regime I and Regime II, "
           "and slightly within Regime II across both the nondimensional and physics-based simulations",
    "D": "Overall, the regime structure and transition boundaries remain largely unchanged compared to the single "
         "joint condition (Fig. 7.3C). However, in this case, higher peak-to-peak amplitudes are observed at low "
         "values of η_a",
}


@dataclass(frozen=True, kw_only=True)
class Fig73:
    """Fig. 7.3 A-D: the panels, the cells per axis (nondimensional, limb), the stored profile
    (sim.bodies.fixed_body.StoredProfile) and the five checks."""

    panels: dict
    cells: tuple[int, int]
    profile: object
    checks: tuple[Check, ...]


def _fig7_3_checks(panels: dict, maps: dict) -> tuple[Check, ...]:
    P = panels
    hi = {p: P[p].shape["high"] for p in P}
    a_low = P["A"].shape["low"]
    c_d = np.corrcoef(np.log10(np.clip(np.asarray(maps["C"].values), 1e-3, None)).ravel(),
                      np.log10(np.clip(np.asarray(maps["D"].values), 1e-3, None)).ravel())[0, 1]
    low = np.asarray(maps["D"].values)[0].mean() - np.asarray(maps["C"].values)[0].mean()
    shift = np.log10(P["B"].half / P["C"].half) if np.isfinite(P["B"].half * P["C"].half) else float("nan")
    near = all(np.isfinite(P[p].boundary_at_default) and P[p].boundary_at_default < thesis.FIG7_3_DEFAULTS[p][1]
               < 3 * P[p].boundary_at_default for p in "BCD")

    def at(p):
        b, j = P[p].boundary_at_default, thesis.FIG7_3_DEFAULTS[p][1]
        where = f"boundary at η_j = {b:.3g}" if np.isfinite(b) else f"boundary off the map (η_j > {P[p].eta_j_max:g})"
        return f"{p}: {where} at the default's η_a, against its η_j = {j:g}"

    def check(key, claim, ours, criterion, verdict_):
        return Check(claim=claim, section=_SEC_722, quote=_QUOTE_7_3[key], thesis=claim, ours=ours,
                     criterion=criterion, verdict=verdict_)
    return (
        check("A", "A: the I → II boundary is almost horizontal (η_j ≈ 10)",
              f"{tilt(a_low)} over the lower half of η_a, {tilt(hi['A'])} over the upper ({hi['A']:+.2f})",
              "flat (|slope| < 0.2) over both halves (partly: one)", verdict_of_parts([abs(a_low) < 0.2,
                                                                                        abs(hi["A"]) < 0.2])),
        check("B", "B: the boundary is diagonal, lower η_j at higher η_a",
              f"upper half {tilt(hi['B'])} ({hi['B']:+.2f})" + (": diagonal, but the opposite tilt"
                                                                 if hi["B"] > 0.2 else ""),
              "upper-half slope below −0.2", verdict(hi["B"] < -0.2)),
        check("C", "C: more diagonal than B, shifted about one decade toward lower η_a",
              f"upper half {hi['C']:+.2f} (B {hi['B']:+.2f}); half the map's maximum at η_j = 5 reached at "
              f"η_a = {P['C'].half:.3g} (B: {P['B'].half:.3g}), a shift of {shift:+.2f} decades",
              "C's upper slope below B's, below −0.2, and a shift over 0.5 decades",
              verdict(hi["C"] < hi["B"] < -0.2 and shift > 0.5)),
        check("BCD", "B-D: the default point lies near the I → II boundary, slightly within regime II",
              "; ".join(at(p) for p in "BCD"), "the default's η_j between the boundary's and three times it",
              verdict(near)),
        check("D", "D: the structure of C persists; more θ_p2p at low η_a", f"correlation of log θ_p2p with C "
              f"{c_d:.2f}; lowest η_a column {low:+.1f}° against C",
              "correlation above 0.8 and the lowest column at least 1° above C's (above C's by less: partly)",
              "reproduced" if c_d > 0.8 and low >= 1.0 else ("partly reproduced" if c_d > 0.8 and low > 0
                                                              else "not reproduced")))


def fig7_3(small: bool) -> Fig73:
    """Fig. 7.3 A-D, each panel's boundary against the thesis's statements (sec. 7.2.2)."""
    from sim.bodies.fixed_body import stored_profile
    maps = fig7_3_maps(small)
    panels = {p: fig7_3_panel(r, p) for p, r in maps.items()}
    return Fig73(panels=panels, cells=fig7_3_cells(small), profile=stored_profile(),
                 checks=_fig7_3_checks(panels, maps))


@dataclass(frozen=True, kw_only=True)
class BeetleLminScan:
    """The beetle's L_min/L_0 scan: per value, the flat 1.2 Hz walk's metrics and the uneven
    seeds' forward distances [cm]; the run length [s], the seeds and the model's default."""

    values: tuple[float, ...]
    flat: tuple[dict, ...]
    rough_d: tuple[tuple[float, ...], ...]
    duration: float
    seeds: tuple[int, ...]
    default: float

    @property
    def pick(self) -> float | None:
        """The rule's choice: the smallest value whose walk keeps the body within 20 deg of level."""
        upright = [v for v, r in zip(self.values, self.flat) if r["max_tilt_deg"] < 20.0]
        return min(upright) if upright else None


def beetle_lmin_scan(small: bool) -> BeetleLminScan:
    """A one-parameter scan of the beetle's L_min/L_0 against what the thesis reports of its walk
    at 1.2 Hz, with our design goals beside it (upright, tripod, the uneven ground crossed)."""
    from sim.bodies import beetle_engine
    values = (0.3, 0.5) if small else (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    T, seeds = (4.0, (0,)) if small else (10.0, tuple(range(5)))
    cells = [{"f_hz": thesis.WALK_F_HZ, "lmin_ratio": v} for v in values]
    cells += [{"terrain": "uneven", "terrain_seed": k, "lmin_ratio": v} for v in values for k in seeds]
    got = beetles(cells, T)
    flat, rough = got[:len(values)], got[len(values):]
    rough_d = tuple(tuple(x["forward_distance_cm"] for x in rough[i * len(seeds):(i + 1) * len(seeds)])
                    for i in range(len(values)))
    return BeetleLminScan(values=values, flat=tuple(flat), rough_d=rough_d, duration=T, seeds=seeds,
                          default=beetle_engine.LMIN_RATIO)
