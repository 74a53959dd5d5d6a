"""Fig. 7.6 on a whole saved (f, S_mass) map (sec. 7.2.3): where its contours fall, the speed's
trends and the failure statements, each a check over the map's cells. A saved map holds one
walk per cell (a 20 x 20 map of replicates would be 2000 walks): its verdicts pool the cells of
a region, which stand in for replicates there; the coarse grid of :mod:`.chapter7` has five
replicates per cell."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from sim.analysis.report import ch7_words as W
from sim.analysis.report.rows import Check, share, verdict
from sim.data import thesis


@dataclass(frozen=True, kw_only=True)
class Fig76Map:
    """Fig. 7.6's statements on a whole saved (f, S_mass) map: its axes ``f`` [Hz] and ``sm``,
    the frequencies [Hz] where a cell turns the body over (tilt > 90 deg) and the checks."""

    lengths: str
    readings: str  # the saved map's structural readings in words (length reading first)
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
        ok = eps[k] < W.EPS
        n = int(np.argmin(ok)) if not ok.all() else len(sm)
        parts.append(f"{f[k]:.2g} Hz: " + (f"S_mass ≤ {sm[n - 1]:g}" if n else "none"))
    return "; ε < 3° up to " + ", ".join(parts) if parts else ""


def _map_region_checks(f, sm, eps, p2p, tilt, roi) -> tuple[Check, Check]:
    below3 = eps < W.EPS
    near1 = (p2p >= W.P2P_LOW) & (p2p <= W.P2P_HIGH)
    (f0, f1), (s0, s1) = thesis.ROI_F_HZ, thesis.ROI_S_MASS
    if not np.isfinite(eps).any():  # no cell keeps its body upright: nothing tracks
        none = "no cell keeps the body within 30° of level, so no cell's tracking counts"
        return (Check(claim="ε = 3° contour encloses the region of interest", section=W.SEC_FIG7_6, quote=W.QUOTE_EPS,
                      thesis=f"ε < {W.EPS:g}° for f = {f0:g}-{f1:g} Hz, S_mass = {s0:g}-{s1:g}", ours=none,
                      criterion=_share_criterion(f"ε < {W.EPS:g}°"), verdict=share(0, roi.sum())),
                Check(claim="P2P ratio ≈ 1 in the region of interest", section=W.SEC_FIG7_6, quote=W.QUOTE_P2P,
                      thesis="close to one at low S_mass", ours=none,
                      criterion=_share_criterion(f"a P2P ratio within {W.P2P_LOW:g}-{W.P2P_HIGH:g}"),
                      verdict=share(0, roi.sum())))
    i, j = np.unravel_index(np.nanargmin(eps), eps.shape)
    eps_row = Check(
        claim="ε = 3° contour encloses the region of interest", section=W.SEC_FIG7_6, quote=W.QUOTE_EPS,
        thesis=f"ε < {W.EPS:g}° for f = {f0:g}-{f1:g} Hz, S_mass = {s0:g}-{s1:g}",
        ours=f"{int(below3.sum())} of {eps.size} cells have ε < 3° ({int((below3 & roi).sum())} of the "
             f"{int(roi.sum())} in the region); ε spans {np.nanmin(eps):.2f}-{np.nanmax(eps):.2f}°, least at "
             f"f = {f[i]:.2g} Hz, S_mass = {sm[j]:g}; inside the region {_span(eps, roi)}°"
             + _eps_edge(f, sm, eps, roi),
        criterion=_share_criterion(f"ε < {W.EPS:g}°"), verdict=share((below3 & roi).sum(), roi.sum()))
    rows = np.nonzero(near1)[0]
    p2p_row = Check(
        claim="P2P ratio ≈ 1 in the region of interest", section=W.SEC_FIG7_6, quote=W.QUOTE_P2P,
        thesis="close to one at low S_mass",
        ours=f"P2P ratio {_span(p2p, np.ones_like(roi))} on the map ({_span(p2p, roi)} in the region; upright "
             "cells only): the P2P = 1 contour "
             + ("does not exist" if not (np.nanmax(p2p) >= 1) else "exists") + f"; {int(near1.sum())} cells within 0.9-1.1"
             + (f", at f = {f[rows].min():.2g}-{f[rows].max():.2g} Hz, of which "
                f"{int((near1 & (tilt > 90)).sum())} turn the body over" if near1.any() else ""),
        criterion=_share_criterion(f"a P2P ratio within {W.P2P_LOW:g}-{W.P2P_HIGH:g}"),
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
        Check(claim="speed roughly linear in f, 0.1-4 Hz", section=W.SEC_FIG7_6, quote=W.QUOTE_LINEAR, thesis="linear",
              ours=f"S_mass = {sm[s1]:g}: slope {slope:.2f} cm/s per Hz, R² = {r2:.2f} over {int(lin.sum())} "
                   "frequencies",
              criterion="a rising line with R² > 0.8", verdict=verdict(bool(slope > 0 and r2 > 0.8))),
        Check(claim="speed falls with S_mass", section=W.SEC_FIG7_6, quote=W.QUOTE_MASS, thesis="falls",
              ours=f"speed falls with S_mass (rank correlation < 0) at {sum(falls)} of {len(f)} frequencies",
              criterion="at 80 % of the frequencies", verdict=verdict(sum(falls) >= 0.8 * len(f))),
        Check(claim="d_fwd turns negative near 4-5 Hz", section=W.SEC_FIG7_6, quote=W.QUOTE_BACKWARD, thesis="negative",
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
    # A cell's tracking counts only where its body stays within MAX_TILT_DEG of level, as for the
    # replicated walks (chapter7.tracking_verdict; docs/model.md 7r): a walk on its back tracks
    # its targets in the air.
    from sim.analysis.report.readings import MAX_TILT_DEG
    fallen = ~(tilt <= MAX_TILT_DEG)
    eps, p2p = np.where(fallen, np.nan, eps), np.where(fallen, np.nan, p2p)
    checks = (_map_region_checks(f, sm, eps, p2p, tilt, roi) + _map_speed_checks(f, sm, v, d)
              + _map_failure_checks(f, sm, eps, p2p, v, d))
    words = readings_of(r)
    tag = f" [whole map, {words}]"
    return Fig76Map(lengths=lengths_of(r), readings=words, f=f, sm=sm, overturned=int(over.sum()),
                    overturned_f=tuple(np.unique(f[np.nonzero(over)[0]])),
                    checks=tuple(dataclasses.replace(c, claim=c.claim + tag) for c in checks))


def readings_of(r) -> str:
    """The saved map's readings in words: its length reading, then every other structural
    reading it fixes (docs/model.md 7q), e.g. "printed lengths, mass_scaling = all_segments"."""
    from sim.analysis.report.readings import BEETLE_READINGS
    fixed = r.spec.fixed or {}
    others = [f"{n} = {fixed[n]}" for n, _, _ in BEETLE_READINGS if n != "length_convention" and n in fixed]
    return ", ".join([f"{lengths_of(r)} lengths", *others])


def lengths_of(r) -> str:
    """The length reading a saved beetle map ran under (its fixed value, else the default)."""
    from sim.bodies.beetle import BeetleSetup
    return (r.spec.fixed or {}).get("length_convention", BeetleSetup().length_convention)


def _cells(mask) -> str:
    return f"{int(mask.sum())} cells"


def _span(x, mask, digits: int = 2) -> str:
    """"lo-hi" of ``x`` over the cells of ``mask`` ("none" where the map has no such cell)."""
    v = x[mask]
    return f"{np.nanmin(v):.{digits}f}-{np.nanmax(v):.{digits}f}" if np.isfinite(v).any() else "none"


def _map_failure_checks(f, sm, eps, p2p, v, d) -> tuple[Check, ...]:
    """The thesis's statements on where and how the walk degrades (sec. 7.2.3), each over the
    map's cells of the region it names."""
    F, S = np.meshgrid(f, sm, indexing="ij")
    low_f = F == f.min()
    lag = (F >= 5.0) & (S <= 3.0)  # "low mass scales and high frequencies"
    zero = (F >= thesis.P2P_ZERO_F_HZ[0]) & (S >= thesis.P2P_ZERO_S_MASS[0])
    heavy = S > thesis.SUPPRESS_S_MASS
    lo, hi = thesis.LAG_RMSE_DEG
    in_lag = (eps >= lo) & (eps <= hi)
    near1 = (p2p >= W.P2P_LOW) & (p2p <= W.P2P_HIGH)
    stalled = d < W.BODY
    moving = sm <= 10.0
    fastest = f[np.nanargmax(v, axis=0)]  # per S_mass column
    f8 = thesis.FASTEST_F_HZ[0] - 0.5  # the map's 7.8 and 10 Hz columns are "f ≈ 8–10 Hz"
    fast_cols = fastest[moving] >= f8
    return (
        Check(claim="ε converges to zero at the lowest frequency", section=W.SEC_FIG7_6, quote=W.QUOTE_ZERO,
              thesis=f"ε → 0 at f = {f.min():g} Hz",
              ours=f"ε {_span(eps, low_f)}° along f = {f.min():.2g} Hz "
                   f"({int((eps[low_f] < W.ZERO_EPS_DEG).sum())} of {int(low_f.sum())} cells under "
                   f"{W.ZERO_EPS_DEG:g}°)",
              criterion=f"ε under {W.ZERO_EPS_DEG:g}° in more than half of the lowest frequency's cells "
                        "(partly: some)",
              verdict=share(int((eps[low_f] < W.ZERO_EPS_DEG).sum()), int(low_f.sum()))),
        Check(claim="at low S_mass and high f: ε of 15-20° with the amplitude kept (phase lag)", section=W.SEC_FIG7_6,
              quote=W.QUOTE_LAG, thesis=f"ε {lo:g}-{hi:g}°, P2P ≈ 1 at f ≥ 5 Hz, S_mass ≤ 3",
              ours=f"ε {_span(eps, lag)}°, P2P {_span(p2p, lag)} over the {_cells(lag)} at f ≥ 5 Hz, S_mass ≤ 3; "
                   f"{int((in_lag & near1 & lag).sum())} with both",
              criterion=f"ε within {lo:g}-{hi:g}° and P2P within {W.P2P_LOW:g}-{W.P2P_HIGH:g} in more than half of "
                        "those cells (partly: some)", verdict=share(int((in_lag & near1 & lag).sum()), int(lag.sum()))),
        Check(claim="P2P ratio near zero at high S_mass and high f", section=W.SEC_FIG7_6, quote=W.QUOTE_P2P_ZERO,
              thesis="P2P/P2P_target → 0 at S_mass 10-20, f 5-10 Hz",
              ours=f"P2P {_span(p2p, zero)} over the {_cells(zero)} there; "
                   f"{int((p2p[zero] < W.P2P_NEAR_ZERO).sum())} under {W.P2P_NEAR_ZERO:g}",
              criterion=f"P2P ratio under {W.P2P_NEAR_ZERO:g} in more than half of those cells (partly: some)",
              verdict=share(int((p2p[zero] < W.P2P_NEAR_ZERO).sum()), int(zero.sum()))),
        Check(claim="beyond S_mass ≈ 5 the load stops forward progression", section=W.SEC_FIG7_6, quote=W.QUOTE_SUPPRESS,
              thesis="almost no forward progression at S_mass > 5",
              ours=f"{int((stalled & heavy).sum())} of the {_cells(heavy)} at S_mass > 5 end less than a body length "
                   f"({W.BODY:g} cm) ahead (at S_mass ≤ 5: {int((stalled & ~heavy).sum())} of "
                   f"{int((~heavy).sum())})",
              criterion="d_fwd under a body length in more than half of the cells at S_mass > 5 (partly: some)",
              verdict=share(int((stalled & heavy).sum()), int(heavy.sum()))),
        Check(claim="the speed is highest at f ≈ 8-10 Hz", section=W.SEC_FIG7_6, quote=W.QUOTE_FASTEST,
              thesis="fastest at f ≈ 8-10 Hz",
              ours=f"the fastest frequency of each S_mass ≤ 10 column: " + ", ".join(f"{x:.2g}" for x in fastest[moving])
                   + f" Hz ({int(fast_cols.sum())} of {int(moving.sum())} at f ≥ {f8:g} Hz)",
              criterion=f"in more than half of the S_mass ≤ 10 columns (\"across low to moderate mass scales\") the "
                        f"speed peaks at f ≥ {f8:g} Hz (partly: in some of them)",
              verdict=share(int(fast_cols.sum()), int(moving.sum()))),
    )


