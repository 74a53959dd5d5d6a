"""Fig. 7.3 A-D of the reproduction report (sec. 7.2.2): the I -> II boundary of each theta_p2p
map, A the chapter 6 map, B the nondimensional joint driven by the fixed-body optimiser's FeTi
profile, C and D the fixed-body limb driven by the profiles, under each length reading of the
beetle (each with the profile fitted under it, sim.data.PROFILE_FILES)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from sim.analysis.report.rows import Check, verdict, verdict_of_claim, verdict_of_parts
from sim.data import thesis

#: Fig. 7.3D's "higher peak-to-peak amplitudes [...] at low values of η_a": the lowest η_a
#: column's mean θ_p2p above C's by at least this [deg]; less is the free CFe doing nothing.
HIGHER_DEG = 1.0
#: "the regime structure [...] remain[s] largely unchanged": log θ_p2p of D and C correlated
#: above this over the map.
SAME_STRUCTURE = 0.8


def d_verdict(correlation: float, low_gain_deg: float) -> str:
    """Fig. 7.3D against C: "largely unchanged [...] However, in this case, higher peak-to-peak
    amplitudes are observed at low values of η_a". The condition is what sets D apart from C,
    the higher θ_p2p at low η_a (``low_gain_deg`` >= HIGHER_DEG); the unchanged structure
    (``correlation`` > SAME_STRUCTURE) is its baseline, which a D identical to C meets trivially,
    so it alone is never "partly"."""
    return verdict_of_claim(low_gain_deg >= HIGHER_DEG, [correlation > SAME_STRUCTURE])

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


def under(spec, lengths: str):
    """A Fig. 7.3 preset's spec under the length reading ``lengths``: the profile fitted under
    it (B: the stimulus's ``lengths``; C, D: the limb's readings, sim.bodies.fixed_body)."""
    from sim.bodies.fixed_body import PROFILE_READINGS
    if (spec.stimulus or {}).get("kind") == "beetle_profile":
        return dataclasses.replace(spec, stimulus={**spec.stimulus, "lengths": lengths})
    return dataclasses.replace(spec, fixed={**spec.fixed, **PROFILE_READINGS[lengths]})


def fig7_3_maps(small: bool, lengths: str = "rest", a_map=None) -> dict:
    """The four maps of Fig. 7.3 (A the chapter 6 map, or ``a_map`` if given; B the joint driven
    by the profile; C and D the fixed-body limb) under the length reading ``lengths``, on coarse
    grids when ``small``."""
    from sim.analysis import presets, sweeps
    n_nd, n_limb = fig7_3_cells(small)
    maps = {"A": a_map if a_map is not None else sweeps.run_sweep(presets.get("fig6_4B").with_count(n_nd)),
            "B": sweeps.run_sweep(under(presets.get("fig7_3B"), lengths).with_count(n_nd))}
    for panel in ("C", "D"):
        spec = under(presets.get(f"fig7_3{panel}"), lengths)
        if small:
            spec = dataclasses.replace(spec.with_count(n_limb), duration=3.0)
        maps[panel] = sweeps.run_sweep(spec, workers=1)
    return maps


def fig7_3_cells(small: bool) -> tuple[int, int]:
    """Cells per axis of Fig. 7.3's nondimensional (A, B) and limb (C, D) maps."""
    return (8, 5) if small else (32, 12)


_SEC_722 = "sec. 7.2.2, Fig. 7.3"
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
    """Fig. 7.3 A-D under one length reading ``lengths``: the panels, the cells per axis
    (nondimensional, limb), the stored profile (sim.bodies.fixed_body.StoredProfile) and the
    five checks."""

    lengths: str
    panels: dict
    cells: tuple[int, int]
    profile: object
    checks: tuple[Check, ...]


def _fig7_3_checks(panels: dict, maps: dict, lengths: str) -> tuple[Check, ...]:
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
        tag = "" if key == "A" else f" [{lengths} lengths]"  # A has no beetle in it
        return Check(claim=claim + tag, section=_SEC_722, quote=_QUOTE_7_3[key], thesis=claim, ours=ours,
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
              f"the condition: the lowest η_a column at least {HIGHER_DEG:g}° above C's; its baseline: the "
              f"correlation above {SAME_STRUCTURE:g} (partly: higher at low η_a, the structure changed; the "
              "structure alone, which a D identical to C has, is not a part)", d_verdict(c_d, low)))


def fig7_3(small: bool, lengths=("rest", "printed")) -> tuple[Fig73, ...]:
    """Fig. 7.3 A-D under each length reading, each panel's boundary against the thesis's
    statements (sec. 7.2.2); A (no beetle in it) is computed once."""
    from sim.bodies.fixed_body import stored_profile
    out, a_map = [], None
    for conv in lengths:
        maps = fig7_3_maps(small, conv, a_map)
        a_map = maps["A"]
        panels = {p: fig7_3_panel(r, p) for p, r in maps.items()}
        checks = _fig7_3_checks(panels, maps, conv)
        out.append(Fig73(lengths=conv, panels=panels, cells=fig7_3_cells(small), profile=stored_profile(conv),
                         checks=checks if not out else checks[1:]))  # A's check once
    return tuple(out)
