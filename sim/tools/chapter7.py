"""Chapter 7 of the reproduction report, written out: the walking beetle (Figs. 7.5, 7.6, 7.8),
the Fig. 7.3 regime maps driven by the optimised profiles, and the beetle's L_min/L_0 scan.
The experiments, criteria and verdicts are :mod:`sim.analysis.report.chapter7`'s; here are the
prose and the tables."""

from __future__ import annotations

import math

from sim.analysis.report import chapter7 as ch7
from sim.data import thesis
from sim.tools.report_format import _row


def _check_rows(checks, header: list[str], cells) -> list[str]:
    """A table of checks: ``header`` and, per check, the row ``cells(check)``."""
    return [_row(header), _row(["---"] * len(header))] + [_row(cells(c)) for c in checks]


def walking_section(w: ch7.Walking, g: ch7.Fig76Grid, small: bool) -> list[str]:
    L = ["## Chapter 7: the walking dung beetle", "",
         f"Runs of {g.duration:g} s with the documented gait and controller (docs/model.md §10); metrics after "
         "the first 2 s. Walks are chaotic in the numerical sense (docs/model.md, the engine), so a "
         "single run is one sample of a spread" + ("." if small else "; Fig. 7.8 below averages two terrain seeds."),
         ""]
    L += _check_rows((*w.checks, *g.checks), ["claim (section)", "thesis", "ours", "verdict"],
                     lambda c: [c.claim, c.thesis, c.ours, c.verdict])
    L += ["", f"Fig. 7.6 grid here: f = {', '.join(f'{f:g}' for f in g.fs)} Hz × S_mass = "
          f"{', '.join(f'{s:g}' for s in g.ss)}, {g.duration:g} s per cell (the full map is the preset "
          "`fig7_6_*`). The P2P bound fails everywhere at the default gains: docs/model.md §10, "
          "the tuning study, explains why a PD controller on this model cannot meet both bounds "
          "with an upright body.", ""]
    return L


def fig7_6_map_section(m: ch7.Fig76Map) -> list[str]:
    f, sm = m.f, m.sm
    L = [f"### Fig. 7.6 on the whole map ({len(f)} × {len(sm)} cells, f = {f[0]:g}-{f[-1]:g} Hz log, "
         f"S_mass = {sm[0]:g}-{sm[-1]:g}, 10 s each, flat ground)", ""]
    L += _check_rows(m.checks, ["statement (sec. 7.2.3)", "thesis", "ours on the whole map", "verdict"],
                     lambda c: [c.claim, c.thesis, c.ours, c.verdict])
    L += ["", f"On this map {m.overturned} cells turn the body over (tilt > 90°), at f = "
          + (", ".join(f"{x:.2g}" for x in m.overturned_f) or "none")
          + " Hz; verdicts: more than half of the region's cells for the region's claims (partly: some), R² > 0.8 for "
            "linearity, 80 % of the frequencies for the mass effect, half of the band's cells for "
            "backward walking.", ""]
    return L


def fig7_6_map_rows(r) -> list[str]:
    """Where Fig. 7.6's contours fall on a whole (f, S_mass) map: ``r`` is the sweep result of
    a ``fig7_6_*`` preset (its metric and the other three as extras)."""
    return fig7_6_map_section(ch7.fig7_6_map(r))


def fig7_8_section(x: ch7.Fig78) -> list[str]:
    seeds = x.seeds
    L = [f"### Fig. 7.8: uneven ground, each scale at 0.2×, 1×, 5× (terrain seed{'s' if len(seeds) > 1 else ''} "
         f"{', '.join(map(str, seeds))}{', mean' if len(seeds) > 1 else ''})", "",
         _row(["condition", "d_fwd [cm]", "heading drift [deg]", "tripod index", "largest tilt [deg]"]),
         _row(["---"] * 5)]
    for c, r in x.mean.items():
        L.append(_row([f"{c[0]} × {c[1]:g}", f"{r['forward_distance_cm']:.2f}", f"{r['heading_drift_deg']:+.1f}",
                       f"{r['tripod_index']:.2f}", f"{r['max_tilt_deg']:.0f}"]))
    L += [""] + _check_rows(x.checks, ["thesis (sec. 7.2.3)", "criterion", "verdict"],
                            lambda c: [c.claim, c.criterion, c.verdict])
    L += ["", "A verdict is ours, by the stated criterion; the thesis states these outcomes in words, "
          "from single runs. Each condition's gait diagram and body path (top and side views) are one click "
          "away in the dashboard: the three cells of a `fig7_8_*` map, clicked, overlay their paths as the "
          "thesis's Fig. 7.8 does.", ""]
    return L


def _panel_row(p: str, q: ch7.Fig73Panel) -> str:
    default, sh = thesis.FIG7_3_DEFAULTS[p], q.shape
    leaves = f"; it leaves the map (η_j > {q.eta_j_max:g}) from η_a = {sh['leaves']:.3g}" \
        if math.isfinite(sh["leaves"]) else ""
    return _row([p, f"{q.low:.1f}-{q.high:.1f}", f"{q.at_default:.1f}° at η_a = {default[0]:g}, η_j = {default[1]:g}",
                 f"{sh['low']:+.2f} / {sh['high']:+.2f} ({ch7.tilt(sh['low'])}, then {ch7.tilt(sh['high'])}){leaves}",
                 "on the map" if q.contour_17 else "not reached"])


def fig7_3_section(x: ch7.Fig73) -> list[str]:
    prof, (n_nd, n_limb) = x.profile, x.cells
    contour = f"{thesis.FETI_P2P_CONTOUR_DEG:g}°"
    L = ["### Fig. 7.3: regimes of FeTi motion under the optimised profiles", "",
         f"The profiles: the fixed-body optimiser (nevergrad {prof.settings['optimiser'].split()[1]} OnePlusOne, "
         f"{prof.settings['budget']} simulations, {prof.settings['knots']} knots per muscle and stride) tracks "
         f"the fixed-body targets (the walking gait's CFe, the FeTi flexing 17° in swing; docs/model.md) with "
         f"an RMSE of {prof.best_rmse_deg:.2f}° (from {prof.initial_rmse_deg:.2f}° at its initial guess). "
         "B drives the nondimensional joint with the hind legs' FeTi profile at f̂ = 1; C (CFe locked) and D "
         "(CFe free) drive the fixed-body limb at 1.2 Hz; the map shows the right hind FeTi. Maps of "
         f"{n_nd}² (A, B) and {n_limb}² (C, D) cells.", "",
         _row(["panel", "θ_p2p range [deg]", "at the default point (thesis's cross)",
               "I → II boundary: slope over its lower / upper half", f"{contour} contour"]), _row(["---"] * 5)]
    L += [_panel_row(p, q) for p, q in x.panels.items()]
    L += [""] + _check_rows(x.checks, ["thesis (sec. 7.2.2)", "ours", "verdict"],
                            lambda c: [c.claim, c.ours, c.verdict])
    L += ["", "The boundary: per η_a column, where θ_p2p falls to half its value at the smallest η_j (the "
              "chapter 6 criterion); its slopes are fitted over the lower and the upper half (in η_a) of the columns "
              "that cross, flat meaning under 0.2 decades of η_j per decade of η_a. A verdict is ours, by "
              "the stated criterion; the thesis states these outcomes in words.", ""]
    return L


def beetle_lmin_section(s: ch7.BeetleLminScan) -> list[str]:
    seeds, body = s.seeds, thesis.BODY_LENGTH_CM
    L = ["### L_min/L_0 of the beetle: a one-parameter scan against the 1.2 Hz walk", "",
         f"Flat ground at 1.2 Hz and uneven seeds {', '.join(map(str, seeds))} with the same gait and "
         f"controller, {s.duration:g} s each. The thesis: accurate CFe tracking at 1.2 Hz (ε < 3°, P2P ratio ≈ 1, "
         "Fig. 7.5D); ours to keep: the body within 20° of level, the tripod.", "",
         _row(["L_min/L_0", "ε_CFe [deg]", "P2P ratio", "largest tilt [deg]", "tripod index", "d_fwd [cm]",
               f"uneven: seeds over a body length (of {len(seeds)})"]), _row(["---"] * 7)]
    for v, r, ds in zip(s.values, s.flat, s.rough_d):
        tag = " (chosen)" if v == s.default else " (before)" if v == 0.5 else ""
        L.append(_row([f"{v:g}{tag}", f"{r['cfe_rmse_deg']:.2f}", f"{r['p2p_ratio']:.2f}", f"{r['max_tilt_deg']:.0f}",
                       f"{r['tripod_index']:.2f}", f"{r['forward_distance_cm']:.1f}",
                       f"{sum(d > body for d in ds)} ({', '.join(f'{d:.1f}' for d in ds)})"]))
    pick = s.pick
    L += ["", f"The rule (the smallest L_min/L_0 whose 1.2 Hz walk keeps the body within 20° of level: a "
              "shorter L_min lets a muscle pull further, so ε and the P2P shortfall fall with it, and the tilt "
              f"grows) picks {pick if pick is not None else 'none'} on this scan; the beetle's default is "
              f"{s.default:g}, chosen by the same rule on an ensemble (docs/model.md). No value "
              "brings the P2P ratio to 0.9: the P controller's settled error remains (docs/model.md §10).", ""]
    return L


def chapter_7_section(r) -> list[str]:
    """Chapter 7 of a :class:`sim.analysis.report.Results`: walking at 1.2 Hz, one gait on both
    grounds, Fig. 7.6 on a coarse (f, S_mass) grid and, if one was given, on a whole saved map;
    Fig. 7.8's nine conditions on uneven ground; Fig. 7.3 A-D; the beetle's L_min/L_0 scan."""
    L = walking_section(r.walking, r.fig7_6_grid, r.small)
    if r.fig7_6_map is not None:
        L += fig7_6_map_section(r.fig7_6_map)
        for title, m in r.fig7_6_more:
            L += [f"Beside it, the saved map \"{title}\":", ""] + fig7_6_map_section(m)
    else:
        L += ["The whole Fig. 7.6 map (400 cells, about 8 minutes on 2 cores) is analysed by "
              "`python -m sim reproduce --fig7-6 MAP.json`, MAP.json a saved result of "
              "`python -m sim sweep fig7_6_cfe_rmse_deg`.", ""]
    return L + fig7_8_section(r.fig7_8) + fig7_3_section(r.fig7_3) + beetle_lmin_section(r.beetle_lmin)
