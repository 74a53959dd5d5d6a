"""Chapter 7 of the reproduction report, written out: the walking beetle (Figs. 7.5, 7.6, 7.8),
the Fig. 7.3 regime maps driven by the optimised profiles, and the beetle's L_min/L_0 scan.
The experiments, criteria and verdicts are :mod:`sim.analysis.report.chapter7`'s; here are the
prose and the tables."""

from __future__ import annotations

import math

from sim.analysis.report import chapter7 as ch7
from sim.analysis.report import fig7_3, fig7_6_map
from sim.analysis.report.fig7_8 import WORDS, undefined_tripod
from sim.analysis.report.replicates import Spread
from sim.data import thesis
from sim.tools.report_format import _row


def _check_rows(checks, header: list[str], cells) -> list[str]:
    """A table of checks: ``header`` and, per check, the row ``cells(check)``."""
    return [_row(header), _row(["---"] * len(header))] + [_row(cells(c)) for c in checks]


def _checks_table(checks) -> list[str]:
    return _check_rows(checks, ["claim (section)", "thesis", "ours: median (range) over replicates", "criterion",
                                "verdict"], lambda c: [c.claim, c.thesis, c.ours, c.criterion, c.verdict])


def walking_section(ws, gs, fast: ch7.FastTracking, small: bool) -> list[str]:
    g = gs[0]
    n = len(ws[0].walk)
    L = ["## Chapter 7: the walking dung beetle", "",
         f"Runs of {g.duration:g} s with the documented gait and controller (docs/model.md §10); metrics after "
         "the first 2 s. A walk is chaotic, so every number here is the median and range over replicates: "
         f"{n} seeded perturbations of the initial posture (N(0, 10⁻⁶ rad), `replicate` = 0-{n - 1}) on flat "
         f"ground, {len(ws[0].rough)} terrain seeds on uneven ground, and a verdict holds only if the median and "
         "four fifths of the replicates satisfy its criterion. Each claim is run under both length readings "
         "(docs/model.md 7q: `rest` and `printed`, the default), the other readings at their defaults.", ""]
    L += _checks_table([c for w, gg in zip(ws, gs) for c in (*w.checks, *gg.checks)])
    L += [""] + flat_walk_table(ws)
    L += ["", f"Fig. 7.6 grid here: f = {', '.join(f'{f:g}' for f in g.fs)} Hz × S_mass = "
          f"{', '.join(f'{s:g}' for s in g.ss)}, with Fig. 7.6E's paths (S_mass = 1, f = "
          f"{', '.join(f'{c[0]:g}' for c in g.cells if c[1] == 1.0 and c[0] not in g.fs)} Hz beside the grid's) and "
          "F's (f = 1 Hz, S_mass up to 20); the whole map is the preset `fig7_6_*`, analysed below from saved "
          "maps.", ""]
    L += fast_tracking_section(fast)
    return L


def flat_walk_table(ws) -> list[str]:
    """The 1.2 Hz flat walk under each length reading: what docs/model.md §10 cites for the walk
    (distance, tilt, tripod index, duty factors), so that it is written once, here."""
    legs = list(ws[0].walk.records[0]["duty_factor"])
    L = [f"#### The {thesis.WALK_F_HZ:g} Hz flat walk (median (range) over the replicates)", "",
         _row(["lengths", "d_fwd [cm]", "largest tilt [deg]", "tripod index"] + [f"duty factor {leg}" for leg in legs]),
         _row(["---"] * (4 + len(legs)))]
    for w in ws:
        duty = {leg: Spread(tuple(float(r["duty_factor"][leg]) for r in w.walk.records)) for leg in legs}
        L.append(_row([w.lengths, w.walk["forward_distance_cm"].text(1), w.walk["max_tilt_deg"].text(0),
                       w.walk["tripod_index"].text(2)] + [duty[leg].text(2) for leg in legs]))
    return L + [""]


def fast_tracking_section(x: ch7.FastTracking) -> list[str]:
    L = ["### What limits fast tracking: the CFe with the body held", "",
         "The thesis explains the error above 3 Hz by the system being \"unable to generate the rapid torque "
         "changes required\" (sec. 7.2.3). With the body held (no load, no balance), only the chain target → PD → "
         f"activation filter (τ_f = {x.tau_filter * 1e3:g} ms; \"the changes in the activation profiles are filtered\", "
         "sec. 7.2.3, no time constant given) → MTU (eq. 4.18) → joint is left. Switching the filter off tells "
         "whether it is what limits the torque's rate of change.", "",
         _row(["f [Hz]", "ε_CFe [deg], filter on", "ε_CFe [deg], filter off", "P2P ratio, filter on",
               "P2P ratio, filter off"]), _row(["---"] * 5)]
    tau = x.tau_filter
    for f in x.fs:
        on, off = x.walks[(f, tau)], x.walks[(f, 0.0)]
        L.append(_row([f"{f:g}", on["cfe_rmse_deg"].text(2), off["cfe_rmse_deg"].text(2), on["p2p_ratio"].text(2),
                       off["p2p_ratio"].text(2)]))
    L += [""] + _checks_table(x.checks) + [""]
    return L


def fig7_6_map_section(m: fig7_6_map.Fig76Map) -> list[str]:
    f, sm = m.f, m.sm
    L = [f"### Fig. 7.6 on the whole map, {m.readings} ({len(f)} × {len(sm)} cells, f = {f[0]:g}-{f[-1]:g} "
         f"Hz log, S_mass = {sm[0]:g}-{sm[-1]:g}, flat ground, one walk per cell, each holding 3 steady strides: "
         "10 s, up to 32 s at 0.1 Hz)", "",
         f"A cell's ε and P2P count only where its body stays within 30° of level (docs/model.md 7r); "
         f"{m.overturned} cells of this map turn the body over.", ""]
    L += _check_rows(m.checks, ["statement (sec. 7.2.3)", "thesis", "ours on the whole map", "criterion", "verdict"],
                     lambda c: [c.claim, c.thesis, c.ours, c.criterion, c.verdict])
    L += ["", f"On this map {m.overturned} cells turn the body over (tilt > 90°), at f = "
          + (", ".join(f"{x:.2g}" for x in m.overturned_f) or "none") + " Hz.", ""]
    return L


def fig7_6_map_rows(r) -> list[str]:
    """Where Fig. 7.6's contours fall on a whole (f, S_mass) map: ``r`` is the sweep result of
    a ``fig7_6_*`` preset (its metric and the other three as extras)."""
    return fig7_6_map_section(fig7_6_map.fig7_6_map(r))


def fig7_8_section(xs) -> list[str]:
    x0 = xs[0]
    L = [f"### Fig. 7.8: uneven ground, each scale at 0.2×, 1×, 5× (terrain seeds "
         f"{x0.seeds[0]}-{x0.seeds[-1]}, median (range))", "",
         _row(["lengths", "condition", "d_fwd [cm]", "heading drift [deg]", "lateral drift [cm]", "tripod index",
               "largest tilt [deg]"]), _row(["---"] * 7)]
    for x in xs:
        for (name, scale), w in x.walks.items():
            why = undefined_tripod(w)
            L.append(_row([x.lengths, f"{WORDS[name]} × {scale:g}", w["forward_distance_cm"].text(2),
                           w["heading_drift_deg"].text(1), w["lateral_drift_cm"].text(2),
                           w["tripod_index"].text(2) + (f" (undefined: {why})" if why else ""),
                           w["max_tilt_deg"].text(0)]))
    L += [""] + _checks_table([c for x in xs for c in x.checks])
    L += ["", "A criterion separates a condition from its baseline (the 1× walk on the same seeds): \"beyond the "
          "baseline\" means the condition's median lies outside the baseline's range and four fifths of its "
          "replicates past the baseline's median. A tripod index is undefined where a leg never steps (down or "
          "up throughout the steady walk): its stance signal has no component at the stride frequency to take a "
          "phase of. The thesis states these outcomes in words, from single runs; the dashboard's `fig7_8_*` maps "
          "draw each condition's paths and gait diagrams.", ""]
    return L


def _panel_row(p: str, q: fig7_3.Fig73Panel) -> str:
    default, sh = thesis.FIG7_3_DEFAULTS[p], q.shape
    leaves = f"; it leaves the map (η_j > {q.eta_j_max:g}) from η_a = {sh['leaves']:.3g}" \
        if math.isfinite(sh["leaves"]) else ""
    return _row([p, f"{q.low:.1f}-{q.high:.1f}", f"{q.at_default:.1f}° at η_a = {default[0]:g}, η_j = {default[1]:g}",
                 f"{sh['low']:+.2f} / {sh['high']:+.2f} ({fig7_3.tilt(sh['low'])}, then {fig7_3.tilt(sh['high'])}){leaves}",
                 "on the map" if q.contour_17 else "not reached"])


def fig7_3_section(xs) -> list[str]:
    L = []
    for x in xs:
        L += _fig7_3_one(x)
    return L


def _fig7_3_one(x: fig7_3.Fig73) -> list[str]:
    prof, (n_nd, n_limb) = x.profile, x.cells
    contour = f"{thesis.FETI_P2P_CONTOUR_DEG:g}°"
    L = [f"### Fig. 7.3: regimes of FeTi motion under the optimised profiles ({x.lengths} lengths)", "",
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
    body = thesis.BODY_LENGTH_CM
    n = len(s.rough[0])
    L = ["### L_min/L_0 of the beetle: a one-parameter scan against the 1.2 Hz walk", "",
         f"Flat ground at 1.2 Hz ({len(s.flat[0])} replicates) and uneven ground ({n} terrain seeds) with the same "
         f"gait, {s.duration:g} s each, default readings, each value with the gains the tuning procedure gives "
         "at it (docs/model.md §10); median (range). The thesis: accurate CFe "
         "tracking at 1.2 Hz (ε < 3°, P2P ratio ≈ 1, Fig. 7.5D); ours to keep: the body within 20° of level, "
         "the tripod.", "",
         _row(["L_min/L_0", "K_p (ThC/CFe/FeTi) [1/rad]", "ε_CFe [deg]", "P2P ratio", "largest tilt [deg]",
               "tripod index", "d_fwd [cm]", f"uneven: d_fwd [cm], seeds over a body length (of {n})"]),
         _row(["---"] * 8)]
    for k, (v, w, r) in enumerate(zip(s.values, s.flat, s.rough)):
        tag = " (default)" if v == s.default else ""
        d = r["forward_distance_cm"]
        g = s.gains[k] if k < len(s.gains) else {}
        kp = "/".join(f"{g[x]:g}" for x in ("kp_thc", "kp_cfe", "kp_feti")) if g else "TUNED_KP"
        L.append(_row([f"{v:g}{tag}", kp, w["cfe_rmse_deg"].text(2), w["p2p_ratio"].text(2), w["max_tilt_deg"].text(0),
                       w["tripod_index"].text(2), w["forward_distance_cm"].text(1),
                       f"{d.text(1)}; {d.count(lambda x: x > body)}"]))
    pick = s.pick
    L += ["", f"The rule (docs/model.md 7b: the smallest value whose 1.2 Hz walk keeps the body within "
              f"{ch7.LMIN_MAX_TILT_DEG:g}° of level on the median and four fifths of the replicates) picks "
              f"{pick if pick is not None else 'none'} on this scan at the default readings"
              + (f"; picking none, it leaves the default {s.default:g} (§10)." if pick is None else
                 f" (the default: {s.default:g})."), ""]
    return L


def chapter_7_section(r) -> list[str]:
    """Chapter 7 of a :class:`sim.analysis.report.Results`: walking at 1.2 Hz, one gait on both
    grounds, Fig. 7.6 on a coarse (f, S_mass) grid and, if one was given, on a whole saved map;
    Fig. 7.8's nine conditions on uneven ground; Fig. 7.3 A-D; the beetle's L_min/L_0 scan."""
    L = walking_section(r.walking, r.fig7_6_grid, r.fast_tracking, r.small)
    if r.fig7_6_map is not None:
        L += fig7_6_map_section(r.fig7_6_map)
        for title, m in r.fig7_6_more:
            L += [f"Beside it, the saved map \"{title}\":", ""] + fig7_6_map_section(m)
        L += ["Each saved map holds one walk per cell (a map of five replicates would be 2000 walks); its verdicts "
              "pool the cells of the region a statement names, which stand in for replicates there. The maps are "
              "analysed from the saved files in docs/data (regenerated by `python -m sim sweep fig7_6_cfe_rmse_deg`, "
              "and the others by `python -m sim sweep SPEC.json` with the preset's spec and the reading in its "
              "`fixed`; each file holds its spec).", ""]
    else:
        L += ["The whole Fig. 7.6 map (400 cells, about 8 minutes on 2 cores) is analysed by "
              "`python -m sim reproduce --fig7-6 MAP.json`, MAP.json a saved result of "
              "`python -m sim sweep fig7_6_cfe_rmse_deg`.", ""]
    return L + fig7_8_section(r.fig7_8) + fig7_3_section(r.fig7_3) + beetle_lmin_section(r.beetle_lmin)
