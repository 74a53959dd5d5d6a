"""Chapter 7 of the reproduction report: the walking beetle (Figs. 7.5, 7.6, 7.8), the
Fig. 7.3 regime maps driven by the optimised profiles, and the beetle's L_min/L_0 scan.
Nothing here is tuned to the thesis's numbers; each claim gets our number and a verdict
by a criterion stated beside it."""

from __future__ import annotations

import numpy as np

from sim.analysis.regimes import falls_to
from sim.tools.report_format import _row, _verdict


def _beetles(values: list[dict], duration: float) -> list:
    """Metrics of beetle runs (flat parameters), as one batch on every core."""
    import os

    from sim.bodies import beetle, beetle_engine
    runs = beetle_engine.run([beetle.cell_of(v) for v in values], duration, nthread=os.cpu_count() or 1)
    return [{**r.metrics, "warnings": float(r.warnings)} for r in runs]


def chapter_7_section(small: bool, fig7_6=None) -> list[str]:
    """Chapter 7's checkable claims against the beetle engine: walking at 1.2 Hz, one gait on
    both grounds, Fig. 7.6 on a coarse (f, S_mass) grid and, given ``fig7_6`` (the sweep result
    of a ``fig7_6_*`` preset), on the whole map; Fig. 7.8's nine conditions on uneven ground (two
    terrain seeds); Fig. 7.3 A-D; the beetle's L_min/L_0 scan."""
    body_cm = 1.41  # thorax + abdomen, Table 4.2
    T = 4.0 if small else 10.0
    L = ["## Chapter 7: the walking dung beetle", "",
         f"Runs of {T:g} s with the documented gait and controller (docs/model.md §10); metrics after "
         "the first 2 s. Walks are chaotic in the numerical sense (docs/model.md, the engine), so a "
         "single run is one sample of a spread" + ("." if small else "; Fig. 7.8 below averages two terrain seeds."),
         ""]
    seeds5 = (0,) if small else tuple(range(5))
    w, stiff, *rough = _beetles([{"f_hz": 1.2}, {"f_hz": 1.2, "kp_cfe": 10.0}]
                                + [{"terrain": "uneven", "terrain_seed": k} for k in seeds5], T)
    bounds = (w["cfe_rmse_deg"] < 3, 0.9 <= w["p2p_ratio"] <= 1.1)
    crossed = [r["forward_distance_cm"] > body_cm for r in rough]
    L += [_row(["claim (section)", "thesis", "ours", "verdict"]), _row(["---"] * 4),
          _row(["accurate CFe tracking at 1.2 Hz (7.2.3, Fig. 7.5D)", "ε < 3°, P2P/P2P_target ≈ 1",
                f"ε = {w['cfe_rmse_deg']:.2f}°, P2P ratio {w['p2p_ratio']:.2f}, largest tilt {w['max_tilt_deg']:.0f}° "
                f"(with K_p,CFe = 10 instead of 6: ε = {stiff['cfe_rmse_deg']:.2f}°, P2P ratio {stiff['p2p_ratio']:.2f}, "
                f"tilt {stiff['max_tilt_deg']:.0f}°)",
                "partly reproduced" if any(bounds) and not all(bounds) else _verdict(all(bounds))]),
          _row(["the uneven terrain walked without retuning the controller (7.2.3)",
                "the flat ground's gait and controller cross it",
                f"the same gait and controller: a body length or more on {sum(crossed)} of {len(crossed)} seeds "
                "(" + ", ".join(f"{r['forward_distance_cm']:.1f}" for r in rough) + " cm)",
                _verdict(sum(crossed) >= 0.8 * len(crossed))]),
          _row(["tripod gait (Fig. 7.5C)", "L1, R2, L3 in phase, half a cycle from R1, L2, R3",
                f"tripod index {w['tripod_index']:.2f}; phases " + ", ".join(
                    f"{k} {v:.0f}°" for k, v in w["phase_deg"].items()), _verdict(w["tripod_index"] > 0.9)])]
    fs = (0.5, 1.2, 4.0) if small else (0.5, 1.0, 2.0, 3.0, 4.0, 5.0)
    ss = (1.0, 10.0) if small else (1.0, 5.0, 10.0)
    grid = [(f, sm) for sm in ss for f in fs]
    m = dict(zip(grid, _beetles([{"f_hz": f, "S_mass": sm} for f, sm in grid], T)))
    lin = [f for f in fs if f <= 4.0]
    v = np.array([m[(f, 1.0)]["mean_speed_cm_s"] for f in lin])
    slope, icpt = np.polyfit(lin, v, 1)
    r2 = 1 - np.sum((v - (slope * np.asarray(lin) + icpt)) ** 2) / max(np.sum((v - v.mean()) ** 2), 1e-30)
    slower = sum(m[(f, ss[-1])]["mean_speed_cm_s"] < m[(f, 1.0)]["mean_speed_cm_s"] for f in fs)
    falls = slower == len(fs)
    fast = [f for f in fs if f >= 4.0]
    back = [f for f in fast if m[(f, 1.0)]["forward_distance_cm"] < 0]
    roi = [(f, sm) for f, sm in grid if m[(f, sm)]["cfe_rmse_deg"] < 3 and 0.9 <= m[(f, sm)]["p2p_ratio"] <= 1.1]
    L += [_row(["speed roughly linear in f, 0.1-4 Hz (Fig. 7.6C)", "linear",
                f"slope {slope:.2f} cm/s per Hz, R² = {r2:.2f} over f = {', '.join(f'{f:g}' for f in lin)} Hz",
                _verdict(slope > 0 and r2 > 0.8)]),
          _row(["speed falls with S_mass (Fig. 7.6C)", "falls",
                f"S_mass {ss[-1]:g} slower than 1 at {slower} of {len(fs)} frequencies",
                _verdict(falls)]),
          _row(["d_fwd turns negative near 4-5 Hz (Fig. 7.6D)", "negative",
                ", ".join(f"{m[(f, 1.0)]['forward_distance_cm']:.2f} cm at {f:g} Hz" for f in fast),
                _verdict(bool(back))]),
          _row(["region of interest f = 0.8-2 Hz, S_mass = 1-10 with ε < 3° and P2P ≈ 1 (Fig. 7.6)",
                "inside that region", (", ".join(f"({f:g} Hz, {sm:g})" for f, sm in roi) or "no cell")
                + f" of the {len(grid)}-cell grid meets both",
                _verdict(bool(roi) and all(0.8 <= f <= 2 for f, _ in roi))])]
    L += ["", f"Fig. 7.6 grid here: f = {', '.join(f'{f:g}' for f in fs)} Hz × S_mass = "
          f"{', '.join(f'{s:g}' for s in ss)}, {T:g} s per cell (the full map is the preset "
          "`fig7_6_*`). The P2P bound fails everywhere at the default gains: docs/model.md §10, "
          "the tuning study, explains why a PD controller on this model cannot meet both bounds "
          "with an upright body.", ""]
    if fig7_6 is not None:
        L += fig7_6_map_rows(fig7_6)
    else:
        L += ["The whole Fig. 7.6 map (400 cells, about 8 minutes on 2 cores) is analysed by "
              "`python -m sim reproduce --fig7-6 MAP.json`, MAP.json a saved result of "
              "`python -m sim sweep fig7_6_cfe_rmse_deg`.", ""]
    seeds = (0,) if small else (0, 1)
    conds = [(name, x) for name in ("eta_j_scale", "eta_a", "alpha") for x in (0.2, 1.0, 5.0)]
    base = {"eta_j_scale": 1.0, "eta_a": 100.0, "alpha": 1.0}
    vals = [{"terrain": "uneven", "terrain_seed": sd, name: base[name] * x} for name, x in conds for sd in seeds]
    got = _beetles(vals, T)
    mean = {}
    for i, c in enumerate(conds):
        rs = got[i * len(seeds):(i + 1) * len(seeds)]
        mean[c] = {k: float(np.mean([r[k] for r in rs])) for k in ("forward_distance_cm", "heading_drift_deg",
                                                                    "tripod_index", "max_tilt_deg")}
    L += [f"### Fig. 7.8: uneven ground, each scale at 0.2×, 1×, 5× (terrain seed{'s' if len(seeds) > 1 else ''} "
          f"{', '.join(map(str, seeds))}{', mean' if len(seeds) > 1 else ''})", "",
          _row(["condition", "d_fwd [cm]", "heading drift [deg]", "tripod index", "largest tilt [deg]"]),
          _row(["---"] * 5)]
    for c in conds:
        r = mean[c]
        L.append(_row([f"{c[0]} × {c[1]:g}", f"{r['forward_distance_cm']:.2f}", f"{r['heading_drift_deg']:+.1f}",
                       f"{r['tripod_index']:.2f}", f"{r['max_tilt_deg']:.0f}"]))
    d = {c: mean[c]["forward_distance_cm"] for c in conds}
    drift = {c: abs(mean[c]["heading_drift_deg"]) for c in conds}
    spread = {n: max(d[(n, x)] for x in (0.2, 1.0, 5.0)) - min(d[(n, x)] for x in (0.2, 1.0, 5.0))
              for n in ("eta_j_scale", "eta_a", "alpha")}
    claims = [
        ("η_j 5×: barely moves", "d_fwd below half of 1×'s", d[("eta_j_scale", 5.0)] < 0.5 * d[("eta_j_scale", 1.0)]),
        ("η_j 0.2×: traverses but tilts away", "d_fwd over a body length and a heading drift beyond ±15°",
         d[("eta_j_scale", 0.2)] > body_cm and drift[("eta_j_scale", 0.2)] > 15),
        ("η_a 0.2×: fails", "d_fwd under a body length", d[("eta_a", 0.2)] < body_cm),
        ("η_a 5×: traverses, not straight", "d_fwd over a body length and a heading drift beyond ±15°",
         d[("eta_a", 5.0)] > body_cm and drift[("eta_a", 5.0)] > 15),
        ("α has the mildest effect", "its d_fwd spread is the smallest of the three",
         spread["alpha"] < min(spread["eta_j_scale"], spread["eta_a"])),
    ]
    L += ["", _row(["thesis (sec. 7.2.3)", "criterion", "verdict"]), _row(["---"] * 3)]
    L += [_row([claim, crit, _verdict(ok)]) for claim, crit, ok in claims]
    L += ["", "A verdict is ours, by the stated criterion; the thesis states these outcomes in words, "
          "from single runs. Each condition's gait diagram and body path (top and side views) are one click "
          "away in the dashboard: the three cells of a `fig7_8_*` map, clicked, overlay their paths as the "
          "thesis's Fig. 7.8 does.", ""]
    L += fig7_3_rows(small)
    L += beetle_lmin_rows(small)
    return L


#: The region of interest of Fig. 7.6 (sec. 7.2.3): f [Hz] and S_mass.
ROI_F_HZ, ROI_S_MASS = (0.8, 2.0), (1.0, 10.0)


def fig7_6_map_rows(r) -> list[str]:
    """Where Fig. 7.6's contours fall on a whole (f, S_mass) map: ``r`` is the sweep result of
    a ``fig7_6_*`` preset (its metric and the other three as extras)."""
    f, sm = r.axes["f_hz"], r.axes["S_mass"]
    get = {r.spec.metric: r.values, **r.extra}
    eps, p2p, v, d = (np.asarray(get[k]) for k in ("cfe_rmse_deg", "p2p_ratio", "mean_speed_cm_s",
                                                   "forward_distance_cm"))
    tilt = np.asarray(get["max_tilt_deg"])
    roi = (f[:, None] >= ROI_F_HZ[0]) & (f[:, None] <= ROI_F_HZ[1]) & (sm[None, :] >= ROI_S_MASS[0]) \
        & (sm[None, :] <= ROI_S_MASS[1])
    below3 = eps < 3.0
    near1 = (p2p >= 0.9) & (p2p <= 1.1)
    i, j = np.unravel_index(np.nanargmin(eps), eps.shape)
    lin = f <= 4.0
    s1 = int(np.argmin(np.abs(sm - 1.0)))
    slope, icpt = np.polyfit(f[lin], v[lin, s1], 1)
    fit = slope * f[lin] + icpt
    r2 = 1 - np.sum((v[lin, s1] - fit) ** 2) / np.sum((v[lin, s1] - v[lin, s1].mean()) ** 2)
    # speed against S_mass at each f: the sign of the rank correlation
    falls = [np.corrcoef(np.argsort(np.argsort(sm)), np.argsort(np.argsort(v[k])))[0, 1] < 0 for k in range(len(f))]
    band = (f >= 3.5) & (f <= 5.5)
    neg = d < 0
    L = [f"### Fig. 7.6 on the whole map ({len(f)} × {len(sm)} cells, f = {f[0]:g}-{f[-1]:g} Hz log, "
         f"S_mass = {sm[0]:g}-{sm[-1]:g}, 10 s each, flat ground)", "",
         _row(["statement (sec. 7.2.3)", "thesis", "ours on the whole map", "verdict"]), _row(["---"] * 4),
         _row(["ε = 3° contour encloses the region of interest", "ε < 3° for f = 0.8-2 Hz, S_mass = 1-10",
               f"{int(below3.sum())} of {eps.size} cells have ε < 3° ({int((below3 & roi).sum())} of the "
               f"{int(roi.sum())} in the region); ε spans {np.nanmin(eps):.2f}-{np.nanmax(eps):.2f}°, least at "
               f"f = {f[i]:.2g} Hz, S_mass = {sm[j]:g}; inside the region {np.nanmin(eps[roi]):.2f}-"
               f"{np.nanmax(eps[roi]):.2f}°" + _eps_edge(f, sm, eps, roi),
               _share((below3 & roi).sum(), roi.sum())]),
         _row(["P2P ratio ≈ 1 in the region of interest", "close to one at low S_mass",
               f"P2P ratio {np.nanmin(p2p):.2f}-{np.nanmax(p2p):.2f} on the map ({np.nanmin(p2p[roi]):.2f}-"
               f"{np.nanmax(p2p[roi]):.2f} in the region): the P2P = 1 contour "
               + ("does not exist" if np.nanmax(p2p) < 1 else "exists") + f"; {int(near1.sum())} cells within 0.9-1.1"
               + (f", at f = {f[np.nonzero(near1)[0]].min():.2g}-{f[np.nonzero(near1)[0]].max():.2g} Hz, of which "
                  f"{int((near1 & (tilt > 90)).sum())} turn the body over" if near1.any() else ""),
               _share((near1 & roi).sum(), roi.sum())]),
         _row(["speed roughly linear in f, 0.1-4 Hz", "linear",
               f"S_mass = {sm[s1]:g}: slope {slope:.2f} cm/s per Hz, R² = {r2:.2f} over {int(lin.sum())} frequencies",
               _verdict(bool(slope > 0 and r2 > 0.8))]),
         _row(["speed falls with S_mass", "falls",
               f"speed falls with S_mass (rank correlation < 0) at {sum(falls)} of {len(f)} frequencies",
               _verdict(sum(falls) >= 0.8 * len(f))]),
         _row(["d_fwd turns negative near 4-5 Hz", "negative",
               f"{int((neg & band[:, None]).sum())} of {int(band.sum() * len(sm))} cells at f = 3.5-5.5 Hz walk "
               f"backward; {int(neg.sum())} on the whole map, at f = "
               + (", ".join(f"{x:.2g}" for x in np.unique(f[np.nonzero(neg)[0]])) or "none") + " Hz",
               _verdict(bool((neg & band[:, None]).sum() > 0.5 * band.sum() * len(sm)))]),
         ""]
    over = tilt > 90
    L += [f"On this map {int(over.sum())} cells turn the body over (tilt > 90°), at f = "
          + (", ".join(f"{x:.2g}" for x in np.unique(f[np.nonzero(over)[0]])) or "none")
          + " Hz; verdicts: more than half of the region's cells for the region's claims (partly: some), R² > 0.8 for "
            "linearity, 80 % of the frequencies for the mass effect, half of the band's cells for "
            "backward walking.", ""]
    return L


def _share(hits: int, cells: int) -> str:
    """Verdict on a region: reproduced over half its cells, partly for fewer, not for none."""
    return "reproduced" if hits > 0.5 * cells else "partly reproduced" if hits else "not reproduced"


def _eps_edge(f, sm, eps, roi) -> str:
    """Where the eps = 3 deg contour crosses the region: per region frequency, the largest
    S_mass below which every cell has eps < 3 deg."""
    parts = []
    for k in np.nonzero(roi.any(axis=1))[0]:
        ok = eps[k] < 3.0
        n = int(np.argmin(ok)) if not ok.all() else len(sm)
        parts.append(f"{f[k]:.2g} Hz: " + (f"S_mass ≤ {sm[n - 1]:g}" if n else "none"))
    return "; ε < 3° up to " + ", ".join(parts) if parts else ""


def _grid(r, a_name: str, j_name: str):
    """(eta_a values, eta_j values, map as [eta_a, eta_j]) of a two-axis sweep result."""
    v = np.asarray(r.values)
    return r.axes[a_name], r.axes[j_name], v if r.spec.axes[0].name == a_name else v.T


def boundary(r, a_name: str, j_name: str, fraction: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """The I -> II boundary of an eta_a x eta_j theta_p2p map: per eta_a column, the eta_j at
    which theta_p2p falls to ``fraction`` of its value at the smallest eta_j (the criterion of
    the chapter 6 rows, sim.analysis.regimes.falls_to); returns (eta_a, boundary eta_j)."""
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


def _tilt(x: float) -> str:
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


def fig7_3_rows(small: bool) -> list[str]:
    """Fig. 7.3 A-D: the chapter 6 map, the nondimensional joint and the fixed-body limb driven by
    the optimised profiles (sim.data), each checked against the thesis's statements."""
    import dataclasses

    from sim.analysis import presets, sweeps
    from sim.bodies.fixed_body import stored_profile
    n_nd, n_limb = (8, 5) if small else (32, 12)
    maps = {"A": sweeps.run_sweep(presets.get("fig6_4B").with_count(n_nd)),
            "B": sweeps.run_sweep(presets.get("fig7_3B").with_count(n_nd))}
    for panel in ("C", "D"):
        spec = presets.get(f"fig7_3{panel}")
        if small:
            spec = dataclasses.replace(spec.with_count(n_limb), duration=3.0)
        maps[panel] = sweeps.run_sweep(spec, workers=1)
    names = {"A": ("eta_a", "eta_j"), "B": ("eta_a", "eta_j"), "C": ("feti_eta_a", "feti_eta_j"),
             "D": ("feti_eta_a", "feti_eta_j")}
    default = {"A": (1000.0, 1.0), "B": (500.0, 5.0), "C": (100.0, 5.0), "D": (100.0, 5.0)}
    prof = stored_profile()
    L = ["### Fig. 7.3: regimes of FeTi motion under the optimised profiles", "",
         f"The profiles: the fixed-body optimiser (nevergrad {prof.settings['optimiser'].split()[1]} OnePlusOne, "
         f"{prof.settings['budget']} simulations, {prof.settings['knots']} knots per muscle and stride) tracks "
         f"the fixed-body targets (the walking gait's CFe, the FeTi flexing 17° in swing; docs/model.md) with "
         f"an RMSE of {prof.best_rmse_deg:.2f}° (from {prof.initial_rmse_deg:.2f}° at its initial guess). "
         "B drives the nondimensional joint with the hind legs' FeTi profile at f̂ = 1; C (CFe locked) and D "
         "(CFe free) drive the fixed-body limb at 1.2 Hz; the map shows the right hind FeTi. Maps of "
         f"{n_nd}² (A, B) and {n_limb}² (C, D) cells.", "",
         _row(["panel", "θ_p2p range [deg]", "at the default point (thesis's cross)",
               "I → II boundary: slope over its lower / upper half", "17° contour"]), _row(["---"] * 5)]
    shape, half, at_default = {}, {}, {}
    for p, r in maps.items():
        an, jn = names[p]
        a, b = boundary(r, an, jn)
        shape[p] = boundary_shape(a, b)
        at_default[p] = float(b[int(np.argmin(np.abs(np.log10(a / default[p][0]))))])
        half[p] = half_max_eta_a(r, an, jn, 5.0)
        v = np.asarray(r.values)
        sh = shape[p]
        leaves = f"; it leaves the map (η_j > {r.axes[jn][-1]:g}) from η_a = {sh['leaves']:.3g}" \
            if np.isfinite(sh["leaves"]) else ""
        L.append(_row([p, f"{np.nanmin(v):.1f}-{np.nanmax(v):.1f}",
                       f"{value_at(r, an, jn, *default[p]):.1f}° at η_a = {default[p][0]:g}, η_j = {default[p][1]:g}",
                       f"{sh['low']:+.2f} / {sh['high']:+.2f} ({_tilt(sh['low'])}, then {_tilt(sh['high'])}){leaves}",
                       "on the map" if np.nanmin(v) < 17 < np.nanmax(v) else "not reached"]))
    c_d = np.corrcoef(np.log10(np.clip(np.asarray(maps["C"].values), 1e-3, None)).ravel(),
                      np.log10(np.clip(np.asarray(maps["D"].values), 1e-3, None)).ravel())[0, 1]
    low = np.asarray(maps["D"].values)[0].mean() - np.asarray(maps["C"].values)[0].mean()
    shift = np.log10(half["B"] / half["C"]) if np.isfinite(half["B"] * half["C"]) else float("nan")
    hi = {p: shape[p]["high"] for p in shape}
    flat_a = [abs(shape["A"]["low"]) < 0.2, abs(shape["A"]["high"]) < 0.2]
    L += ["", _row(["thesis (sec. 7.2.2)", "ours", "verdict"]), _row(["---"] * 3),
          _row(["A: the I → II boundary is almost horizontal (η_j ≈ 10)",
                f"{_tilt(shape['A']['low'])} over the lower half of η_a, {_tilt(shape['A']['high'])} over the upper "
                f"({hi['A']:+.2f})", "partly reproduced" if any(flat_a) and not all(flat_a) else _verdict(all(flat_a))]),
          _row(["B: the boundary is diagonal, lower η_j at higher η_a",
                f"upper half {_tilt(hi['B'])} ({hi['B']:+.2f})" + (": diagonal, but the opposite tilt"
                                                                  if hi["B"] > 0.2 else ""),
                _verdict(hi["B"] < -0.2)]),
          _row(["C: more diagonal than B, shifted about one decade toward lower η_a",
                f"upper half {hi['C']:+.2f} (B {hi['B']:+.2f}); half the map's maximum at η_j = 5 reached at "
                f"η_a = {half['C']:.3g} (B: {half['B']:.3g}), a shift of {shift:+.2f} decades",
                _verdict(hi["C"] < hi["B"] < -0.2 and shift > 0.5)]),
          _row(["B-D: the default point lies near the I → II boundary, slightly within regime II",
                "; ".join(f"{p}: " + (f"boundary at η_j = {at_default[p]:.3g}" if np.isfinite(at_default[p]) else
                                      f"boundary off the map (η_j > {maps[p].axes[names[p][1]][-1]:g})")
                          + f" at the default's η_a, against its η_j = {default[p][1]:g}" for p in "BCD"),
                _verdict(all(np.isfinite(at_default[p]) and at_default[p] < default[p][1] < 3 * at_default[p]
                             for p in "BCD"))]),
          _row(["D: the structure of C persists; more θ_p2p at low η_a", f"correlation of log θ_p2p with C "
                f"{c_d:.2f}; lowest η_a column {low:+.1f}° against C", _verdict(c_d > 0.8 and low > 0)]),
          "", "The boundary: per η_a column, where θ_p2p falls to half its value at the smallest η_j (the "
              "chapter 6 criterion); its slopes are fitted over the lower and the upper half (in η_a) of the columns "
              "that cross, flat meaning under 0.2 decades of η_j per decade of η_a. A verdict is ours, by "
              "the stated criterion; the thesis states these outcomes in words.", ""]
    return L


def beetle_lmin_rows(small: bool) -> list[str]:
    """A one-parameter scan of the beetle's L_min/L_0 against what the thesis reports of its walk
    at 1.2 Hz (accurate CFe tracking, eps < 3 deg and P2P ratio near 1) with our design goals
    beside it (an upright body, the tripod, crossing the uneven ground with the same gait)."""
    from sim.bodies import beetle_engine
    values = (0.3, 0.5) if small else (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    T, seeds = (4.0, (0,)) if small else (10.0, tuple(range(5)))
    cells = [{"f_hz": 1.2, "lmin_ratio": v} for v in values]
    cells += [{"terrain": "uneven", "terrain_seed": k, "lmin_ratio": v} for v in values for k in seeds]
    got = _beetles(cells, T)
    flat, rough = got[:len(values)], got[len(values):]
    L = ["### L_min/L_0 of the beetle: a one-parameter scan against the 1.2 Hz walk", "",
         f"Flat ground at 1.2 Hz and uneven seeds {', '.join(map(str, seeds))} with the same gait and "
         f"controller, {T:g} s each. The thesis: accurate CFe tracking at 1.2 Hz (ε < 3°, P2P ratio ≈ 1, "
         "Fig. 7.5D); ours to keep: the body within 20° of level, the tripod.", "",
         _row(["L_min/L_0", "ε_CFe [deg]", "P2P ratio", "largest tilt [deg]", "tripod index", "d_fwd [cm]",
               f"uneven: seeds over a body length (of {len(seeds)})"]), _row(["---"] * 7)]
    for i, v in enumerate(values):
        r = flat[i]
        ds = [x["forward_distance_cm"] for x in rough[i * len(seeds):(i + 1) * len(seeds)]]
        tag = " (chosen)" if v == beetle_engine.LMIN_RATIO else " (before)" if v == 0.5 else ""
        L.append(_row([f"{v:g}{tag}", f"{r['cfe_rmse_deg']:.2f}", f"{r['p2p_ratio']:.2f}", f"{r['max_tilt_deg']:.0f}",
                       f"{r['tripod_index']:.2f}", f"{r['forward_distance_cm']:.1f}",
                       f"{sum(d > 1.41 for d in ds)} ({', '.join(f'{d:.1f}' for d in ds)})"]))
    upright = [v for v, r in zip(values, flat) if r["max_tilt_deg"] < 20.0]
    pick = min(upright) if upright else None
    L += ["", f"The rule (the smallest L_min/L_0 whose 1.2 Hz walk keeps the body within 20° of level: a "
              "shorter L_min lets a muscle pull further, so ε and the P2P shortfall fall with it, and the tilt "
              f"grows) picks {pick if pick is not None else 'none'} on this scan; the beetle's default is "
              f"{beetle_engine.LMIN_RATIO:g}, chosen by the same rule on an ensemble (docs/model.md). No value "
              "brings the P2P ratio to 0.9: the P controller's settled error remains (docs/model.md §10).", ""]
    return L
