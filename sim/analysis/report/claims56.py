"""Further checkable claims of chapters 5 and 6, as report rows (issue 18's "claims the report
does not cover"):

1. sec. 5.2.3: under five spikes at 20 Hz the tibia "maintained that position for approximately
   250 ms" (:func:`plateau_20hz`, the Table 5.3 MuJoCo joint);
2. Fig. 5.9B: the green cross extends and flexes "slightly faster" than the red
   (:func:`fig5_9_crosses`);
3. Figs. 6.2-6.3: larger gamma accelerates passive returns; flexion from 140 deg and extension
   from 40 deg are "directionally symmetric" (:func:`relaxation_maps`);
4. Fig. 6.5: the mu_c shift of the amplitude maps and its three example traces
   (:func:`mu_c_shift`, :func:`fig6_5_traces`);
5. sec. 6.3: "symmetric configurations consistently outperform asymmetric ones, independent of
   activation frequency" (:func:`symmetry_outperforms`).

Each criterion is stated in its row; the readings it needs (a plateau band, "slightly", a level
of "comparable excursions", a tie margin) are docs/model.md 7s, which says where a first coarse
run was seen before a value was fixed. Parameters are the thesis's (Tables 5.3, the chapter 6 reference point and
presets); nothing is tuned. Times of the MuJoCo joint are in s, of the antagonistic joint in tau.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from sim.analysis import presets, regimes, sweeps
from sim.analysis.report.chapter5 import SENSITIVITY_LMIN
from sim.analysis.report.rows import Check, share, verdict, verdict_of_parts
from sim.data import thesis
from sim.flags import FLAGS, OK
from sim.joints import measures

# ---------- the thesis's words, each quoted once ----------

_QUOTE_PLATEAU = ("At a higher stimulation frequency of 20 Hz (Fig. 5.1C), the tibia reached a full extension and "
                  "maintained that position for approximately 250 ms before passively returning to its starting "
                  "angle.")
_QUOTE_CROSSES = ("However, the motion generated with values of κ_pass = 2.0, β_pass = 0.1 (green cross) exhibit "
                  "slightly faster extension and flexion phases than the trajectory with κ_pass = 0.001, "
                  "β_pass = 0.29 (red cross).")
_QUOTE_GAMMA = ("Variations in the gravitational-to-viscous force ratio γ shift these contours across the parameter "
                "space. Larger values of γ strengthen the gravitational restoring torque, thus accelerating passive "
                "returns over much of the plane")
_QUOTE_SYMMETRIC = ("The close agreement between the flexion and extension cases confirms that the passive joint "
                    "response is directionally symmetric and governed by the same nondimensional viscoelastic "
                    "parameters.")
_QUOTE_MU_C = ("As μ_c increases, active muscle input becomes progressively more effective at overcoming passive "
               "resistance, such that comparable joint excursions are achieved at lower values of η_a. "
               "Consequently, the boundary between the dynamical regimes I and III is displaced, expanding the "
               "region in which active dynamics dominate and therefore, compressing the regime where passive "
               "mechanics limit motion.")
_QUOTE_BLANK = ("Blank regions appearing for μ_c > 1 indicate parameter combinations in which MTU-generated torque "
                "becomes sufficiently large to produce unbounded joint excursions or torque saturation, preventing "
                "stable periodic motion.")
_QUOTE_TRACES = ("A strongly active-driven response characteristic of regime I is illustrated for η_a = 100 and "
                 "η_p = 0.1 (see green circle). Regime II, corresponding to balanced active-passive dynamics, is "
                 "represented by η_a = 100 and η_p = 10 (see magenta circle). Finally, a heavily attenuated response "
                 "characteristic of regime III is shown for η_a = 1 and η_p = 10 (see red circle). These examples "
                 "illustrate the progressive attenuation of joint dynamic range as the system transitions across the "
                 "dynamical regimes.")
_QUOTE_OUTPERFORM = ("Across the explored parameter space, symmetric configurations consistently outperform "
                     "asymmetric ones, independent of activation frequency.")

# ---------- our readings (docs/model.md 7s), each stated once ----------

#: The plateau band: theta within this fraction of the peak excursion (theta_peak - theta_0) of the peak.
PLATEAU_BAND = 0.1
#: "approximately 250 ms": reproduced within this fraction of it, partly within a factor of 2.
PLATEAU_TOLERANCE = 0.2
#: "slightly faster": green's time over red's in [SLIGHTLY, 1).
SLIGHTLY = 0.5
#: The level [deg] of "comparable joint excursions" whose eta_a the mu_c shift compares.
COMPARABLE_P2P_DEG = 10.0
#: The eta_j [1] at which the mu_c shift is read along eta_a.
SHIFT_ETA_J = (0.1, 1.0, 10.0)
#: Ratio within which the extension map's tau_relax agrees with the flexion map's ("symmetric").
SYMMETRY_RTOL = 0.1
#: A tie margin [deg]: the symmetric theta_p2p must exceed every asymmetric one by more than the
#: periodicity tolerance of theta_p2p (docs/model.md 7g), or it does not "outperform".
OUTPERFORM_MARGIN_DEG = 0.05
#: The grids of sec. 6.3's check: mu_m (1 and three asymmetries either side, log) and f_hat.
OUTPERFORM_MU_M = tuple(float(v) for v in np.logspace(-1.0, 1.0, 7))
OUTPERFORM_F_HAT = tuple(float(v) for v in np.logspace(-1.0, 1.0, 5))

_FLAG = {f.code: f for f in FLAGS}
_SEC_523 = "sec. 5.2.3 (Fig. 5.1C)"
_SEC_533 = "sec. 5.3.3 (Fig. 5.9B)"
_SEC_621 = "sec. 6.2.1 (Figs. 6.2-6.3)"
_SEC_622 = "sec. 6.2.2 (Fig. 6.5)"
_SEC_63 = "sec. 6.3"
#: The regime rule of sim.analysis.regimes, as the rows state it.
_REGIME_RULE = (f"r = θ_p2p / the largest: I where r ≥ {regimes.UPPER:g}, II where {regimes.LOWER:g} ≤ r < "
                f"{regimes.UPPER:g}, III where r < {regimes.LOWER:g} (sim.analysis.regimes, unflagged cells)")


def map_cells(small: bool) -> int:
    """Cells per axis of the chapter 6 maps these checks read (the presets at a coarser grid)."""
    return 9 if small else 17


# ---------- 1. the 20 Hz plateau ----------

def plateau(t: np.ndarray, theta_deg: np.ndarray, theta0_deg: float, band: float = PLATEAU_BAND):
    """The plateau around the peak: (start, end) [unit of t] of the contiguous stretch around the
    largest theta in which theta >= theta_peak - band (theta_peak - theta0_deg), the crossings
    linearly interpolated; NaN, NaN if the run ends or starts inside it."""
    th = np.asarray(theta_deg, dtype=float)
    i = int(np.nanargmax(th))
    level = th[i] - band * (th[i] - theta0_deg)
    below = th < level
    left = np.nonzero(below[:i])[0]
    right = np.nonzero(below[i:])[0]
    if not left.size or not right.size:
        return float("nan"), float("nan")
    a, b = left[-1], i + right[0]  # the last sample below before the peak, the first after it

    def cross(j, k):
        return float(t[j] + (level - th[j]) / (th[k] - th[j]) * (t[k] - t[j]))
    return cross(a, a + 1), cross(b - 1, b)


@dataclass(frozen=True, kw_only=True)
class Plateau:
    """The 20 Hz plateau of one run: its start and end [s], peak [deg] and the last spike [s]."""

    start: float
    end: float
    peak: float
    last_spike: float

    @property
    def duration(self) -> float:
        return self.end - self.start


def plateau_run(lmin_ratio: float | None = None, band: float = PLATEAU_BAND) -> Plateau:
    """The Table 5.3 MuJoCo joint (adaptive activation) under five spikes at 20 Hz for 2 s: its
    plateau (:func:`plateau`), at the default L_min/L_0 or at ``lmin_ratio``."""
    from sim.bodies import locust
    o = locust.PhysicsJointOptions()
    if lmin_ratio is not None:
        o = dataclasses.replace(o, lmin_ratio=lmin_ratio)
    run = locust.simulate(locust.LocustFeTi.table_5_3(), locust.protocol("spikes_5_at_20hz"), 2.0, o)
    th = np.degrees(run.theta)
    start, end = plateau(run.t, th, o.theta0_deg, band)
    count, rate = locust.PROTOCOLS["spikes_5_at_20hz"]
    return Plateau(start=start, end=end, peak=float(measures.theta_peak(run.t, run.theta)[0]),
                   last_spike=(count - 1) / rate)


def plateau_20hz() -> tuple[Check, ...]:
    """Sec. 5.2.3's 250 ms plateau against the neuromechanical joint, with a narrower band and
    SENSITIVITY_LMIN as details."""
    target = thesis.PLATEAU_20HZ_S
    p, narrow = plateau_run(), plateau_run(band=PLATEAU_BAND / 2)
    alt = plateau_run(SENSITIVITY_LMIN)
    d = p.duration
    close = abs(d - target) <= PLATEAU_TOLERANCE * target
    within2 = target / 2 <= d <= 2 * target
    v = "reproduced" if close else "partly reproduced" if within2 else "not reproduced"
    ms = lambda x: f"{x * 1e3:.0f} ms"  # noqa: E731
    return (Check(
        claim="20 Hz plateau: how long the joint holds its extension (5 spikes at 20 Hz, Table 5.3 MuJoCo joint, "
              "adaptive activation)",
        section=_SEC_523, quote=_QUOTE_PLATEAU, thesis=f"≈ {ms(target)} (measured, Ache and Matheson)",
        ours=f"{ms(d)}: θ within {PLATEAU_BAND:.0%} of its excursion from {ms(p.start)} to {ms(p.end)}, "
             f"peak {p.peak:.1f}°",
        criterion=f"time θ stays ≥ θ_peak − {PLATEAU_BAND:g} (θ_peak − θ_0): reproduced within "
                  f"±{PLATEAU_TOLERANCE:.0%} of {ms(target)}, partly within a factor 2, else not",
        verdict=v,
        details=((f"band {PLATEAU_BAND / 2:.0%} of the excursion", ms(narrow.duration)),
                 ("after the last spike", f"{ms(p.end - p.last_spike)} (last spike at {ms(p.last_spike)})"),
                 (f"L_min/L_0 = {SENSITIVITY_LMIN:g}", f"{ms(alt.duration)}, peak {alt.peak:.1f}°"))),)


# ---------- 2. Fig. 5.9B's crosses ----------

def phase_times(kappa_pass: float, beta_pass: float) -> dict:
    """The single-spike run of the Table 5.3 joint at (kappa_pass [mN mm/rad], beta_pass
    [mN mm s/rad]): ``extension`` (onset to peak [s]), ``flexion`` (tau_relax from the peak to 1/e
    of the peak deviation from theta_0 [s], sec. 5.3.1), ``peak`` [deg] and ``velocity`` (the
    largest |omega| [deg/s]), over 2 s."""
    from sim.bodies import locust
    p = dataclasses.replace(locust.LocustFeTi.table_5_3(), kappa_pass=kappa_pass, beta_pass=beta_pass)
    o = locust.PhysicsJointOptions()
    run = locust.simulate(p, locust.protocol("single_spike"), 2.0, o)
    tau, _ = measures.tau_relax(run.t, run.theta, math.radians(o.theta0_deg), start="peak")
    return {"extension": float(measures.time_of_peak(run.t, run.theta)[0]), "flexion": float(tau[0]),
            "peak": float(measures.theta_peak(run.t, run.theta)[0]),
            "velocity": float(measures.peak_velocity(run.t, run.omega)[0])}


def fig5_9_crosses() -> tuple[Check, ...]:
    """Fig. 5.9B: the green cross's extension and flexion against the red's."""
    (kg, bg), (kr, br) = thesis.FIG5_9_CROSSES["green"], thesis.FIG5_9_CROSSES["red"]
    g, r = phase_times(kg, bg), phase_times(kr, br)
    parts = {k: SLIGHTLY <= g[k] / r[k] < 1.0 for k in ("extension", "flexion")}
    return (Check(
        claim=f"green cross (κ_pass = {kg:g}, β_pass = {bg:g}) against red ({kr:g}, {br:g}): extension and flexion "
              "times, single spike, activation model",
        section=_SEC_533, quote=_QUOTE_CROSSES, thesis="green slightly faster in both phases",
        ours=f"time to peak {g['extension'] * 1e3:.1f} / {r['extension'] * 1e3:.1f} ms (ratio "
             f"{g['extension'] / r['extension']:.3f}); τ_relax {g['flexion']:.4f} / {r['flexion']:.4f} s "
             f"(ratio {g['flexion'] / r['flexion']:.3f}), green / red",
        criterion=f"each phase: green's time / red's in [{SLIGHTLY:g}, 1) (faster, and 'slightly': by less than "
                  "half); both phases: reproduced, one: partly",
        verdict=verdict_of_parts(parts.values()),
        details=(("θ_peak green / red", f"{g['peak']:.2f}° / {r['peak']:.2f}°"),
                 ("peak velocity green / red", f"{g['velocity']:.0f} / {r['velocity']:.0f} deg/s"))),)


# ---------- 3. the tau_relax maps of Figs. 6.2-6.3 ----------

def relaxation_map(fig: str, gamma: str, m: int, gravity_zero_deg: float | None = None) -> sweeps.SweepResult:
    """The ``fig6_2``/``fig6_3`` preset at ``gamma`` (its name's tag) on m x m cells, with the
    gravity zero changed if ``gravity_zero_deg`` is given (docs/model.md 7i)."""
    spec = presets.get(f"fig{fig}_gamma{gamma}").with_count(m)
    if gravity_zero_deg is not None:
        spec = dataclasses.replace(spec, fixed={**spec.fixed, "gravity_zero_deg": gravity_zero_deg})
    return sweeps.run_sweep(spec)


def agreeing(a: np.ndarray, b: np.ndarray, rtol: float = SYMMETRY_RTOL) -> tuple[int, int]:
    """(cells where |b/a - 1| <= rtol, cells where both are defined)."""
    both = np.isfinite(a) & np.isfinite(b) & (a > 0)
    return int(np.sum(np.abs(b[both] / a[both] - 1.0) <= rtol)), int(np.sum(both))


def faster(slow: np.ndarray, fast: np.ndarray) -> tuple[int, int]:
    """(cells where ``fast`` < ``slow``, cells where both are defined)."""
    both = np.isfinite(slow) & np.isfinite(fast)
    return int(np.sum(fast[both] < slow[both])), int(np.sum(both))


_GAMMAS = ("0.1", "1", "100")


def relaxation_maps(m: int) -> tuple[Check, ...]:
    """Figs. 6.2-6.3 on m x m grids: tau_relax falling as gamma rises (each step, each direction),
    and flexion from 140 deg against extension from 40 deg per gamma, with the printed gravity
    (theta_g = 0) as a detail."""
    maps = {(f, g): relaxation_map(f, g, m).values for f in ("6_2", "6_3") for g in _GAMMAS}
    start = {f: presets.get(f"fig{f}_gamma1").fixed["theta0_deg"] for f in ("6_2", "6_3")}
    out = []
    for f, direction in (("6_2", f"flexion from {start['6_2']:g}°"), ("6_3", f"extension from {start['6_3']:g}°")):
        for lo, hi in zip(_GAMMAS, _GAMMAS[1:]):
            hits, cells = faster(maps[f, lo], maps[f, hi])
            out.append(Check(
                claim=f"τ_relax falls as γ rises {lo} → {hi} (passive {direction}, η_j × Ĵ, {m}² cells)",
                section=_SEC_621, quote=_QUOTE_GAMMA, thesis="larger γ: faster passive returns over much of the plane",
                ours=f"shorter in {hits} of {cells} cells",
                criterion="shorter τ_relax at the larger γ in over half the cells (both defined): reproduced; in "
                          "fewer: partly; in none: not", verdict=share(hits, cells)))
    for g in _GAMMAS:
        hits, cells = agreeing(maps["6_2", g], maps["6_3", g])
        p_hits, p_cells = agreeing(relaxation_map("6_2", g, m, 0.0).values, relaxation_map("6_3", g, m, 0.0).values)
        v = verdict(True) if cells and hits == cells else ("partly reproduced" if hits else verdict(False))
        out.append(Check(
            claim=f"passive flexion from {start['6_2']:g}° and extension from {start['6_3']:g}° relax alike "
                  f"(γ = {g}, {m}² cells)",
            section=_SEC_621, quote=_QUOTE_SYMMETRIC, thesis="directionally symmetric: the maps agree",
            ours=f"within {SYMMETRY_RTOL:.0%} in {hits} of {cells} cells",
            criterion=f"τ_relax(extension) / τ_relax(flexion) within 1 ± {SYMMETRY_RTOL:g} in every cell (both "
                      "defined): reproduced; in some: partly; in none: not (gravity restoring to rest, θ_g = 90°, "
                      "docs/model.md 7i)",
            verdict=v, details=(("under the printed −γ sin θ (θ_g = 0)",
                                 f"within {SYMMETRY_RTOL:.0%} in {p_hits} of {p_cells} cells defined in both"),)))
    return tuple(out)


# ---------- 4. Fig. 6.5: the mu_c shift and its traces ----------

_MU_C = ("0.5", "5", "50")


def rises_to(x: np.ndarray, y: np.ndarray, level: float) -> float:
    """Where ``y`` (along a log axis ``x``) first reaches ``level``, interpolated in log x; NaN if
    it never does, or starts at or above it."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    above = np.nonzero(np.isfinite(y) & (y >= level))[0]
    if not above.size or above[0] == 0:
        return float("nan")
    i = above[0]
    return float(10 ** np.interp(level, [y[i - 1], y[i]], np.log10([x[i - 1], x[i]])))


def eta_a_reaching(mu_c: str, eta_j: float, n: int, level: float = COMPARABLE_P2P_DEG,
                   lmin_ratio: float | None = None) -> float:
    """The eta_a at which theta_p2p of the Fig. 6.5 preset at ``mu_c`` (its name's tag) first
    reaches ``level`` [deg] at ``eta_j``, on an n-cell eta_a scan over the preset's range (at the
    default L_min/L_0 or at ``lmin_ratio``)."""
    base = presets.get(f"fig6_5_mu_c{mu_c}")
    if lmin_ratio is not None:
        base = dataclasses.replace(base, fixed={**base.fixed, "lmin_ratio": lmin_ratio})
    a = next(ax for ax in base.axes if ax.name == "eta_a")
    spec = dataclasses.replace(base, axes=(dataclasses.replace(a, count=n),
                                           sweeps.Axis(name="eta_j", start=eta_j, stop=eta_j, count=1)))
    r = sweeps.run_sweep(spec)
    v = np.where(r.flags[:, 0] == OK, r.values[:, 0], np.nan)
    return rises_to(r.axes["eta_a"], v, level)


def p2p_at(preset: str, **at: float) -> tuple[float, int]:
    """theta_p2p [deg] and flag of one cell of ``preset`` at the axis values ``at``."""
    base = presets.get(preset)
    spec = dataclasses.replace(base, axes=tuple(sweeps.Axis(name=ax.name, start=at[ax.name], stop=at[ax.name],
                                                            count=1) for ax in base.axes))
    r = sweeps.run_sweep(spec)
    return float(r.values.ravel()[0]), int(r.flags.ravel()[0])


def _falls(values) -> bool:
    v = list(values)
    return all(np.isfinite(v)) and all(b < a for a, b in zip(v, v[1:]))


def mu_c_shift(n: int, m: int) -> tuple[Check, ...]:
    """Fig. 6.5's shift with mu_c (0.5, 5, 50): the eta_a of a comparable excursion at each of
    :data:`SHIFT_ETA_J` (n-cell scans), the regime I and III areas of the m x m maps
    (sim.analysis.regimes) and their flagged ("blank") cells."""
    out = []
    for j in SHIFT_ETA_J:
        xs = [eta_a_reaching(mu, j, n) for mu in _MU_C]
        out.append(Check(
            claim=f"comparable excursions at lower η_a as μ_c rises (η_j = {j:g}, f̂ = 1)",
            section=_SEC_622, quote=_QUOTE_MU_C, thesis="η_a of a given θ_p2p falls as μ_c rises",
            ours=" / ".join(f"{x:.3g}" for x in xs) + f" at μ_c = {' / '.join(_MU_C)}",
            criterion=f"the η_a where θ_p2p first reaches {COMPARABLE_P2P_DEG:g}° ({n}-cell η_a scan) falls with "
                      "each rise of μ_c", verdict=verdict(_falls(xs))))
    runs = {mu: sweeps.run_sweep(presets.get(f"fig6_5_mu_c{mu}").with_count(m)) for mu in _MU_C}
    cls = {mu: regimes.classify(r.values, r.flags == OK) for mu, r in runs.items()}
    i_cells, iii_cells = ([int(np.sum(c == k)) for c in cls.values()] for k in (0, 2))
    grows = all(b > a for a, b in zip(i_cells, i_cells[1:]))
    shrinks = all(b < a for a, b in zip(iii_cells, iii_cells[1:]))
    out.append(Check(
        claim=f"regime I expands and regime III compresses as μ_c rises (η_a × η_j, {m}² cells)",
        section=_SEC_622, quote=_QUOTE_MU_C, thesis="active region expands, passive-limited region compresses",
        ours=f"regime I {' / '.join(map(str, i_cells))}, III {' / '.join(map(str, iii_cells))} cells at "
             f"μ_c = {' / '.join(_MU_C)}",
        criterion=f"regimes by {_REGIME_RULE}, per map; reproduced if I grows and III shrinks at each rise of μ_c, "
                  "partly if one of them", verdict=verdict_of_parts((grows, shrinks))))
    blank = {mu: int(np.sum(r.flags != OK)) for mu, r in runs.items()}
    out.append(Check(
        claim=f"blank (unbounded or not periodic) regions for μ_c > 1 (η_a × η_j, {m}² cells)",
        section=_SEC_622, quote=_QUOTE_BLANK, thesis="blank regions at μ_c = 5 and 50",
        ours=f"flagged cells {' / '.join(str(blank[mu]) for mu in _MU_C)} at μ_c = {' / '.join(_MU_C)}",
        criterion="flagged cells on the μ_c = 5 map and on the μ_c = 50 map: both reproduced, one partly, none not",
        verdict=verdict_of_parts((blank["5"] > 0, blank["50"] > 0))))
    return tuple(out)


_TRACE_WORDS = {"I": "strongly active-driven (regime I)", "II": "balanced active-passive (regime II)",
                "III": "heavily attenuated (regime III)"}


def fig6_5_traces(m: int) -> tuple[Check, ...]:
    """Fig. 6.5A's three circles (mu_c = 5): each trace's theta_p2p classed by sim.analysis.regimes
    against the largest theta_p2p of the m x m mu_c = 5 map and the traces, and their order."""
    top_map = sweeps.run_sweep(presets.get("fig6_5_mu_c5").with_count(m))
    runs = {k: p2p_at("fig6_5_mu_c5", eta_a=a, eta_j=j) for k, (a, j) in thesis.FIG6_5_CIRCLES.items()}
    finite = [v for v, f in runs.values() if f == OK]
    ok_map = top_map.values[(top_map.flags == OK) & np.isfinite(top_map.values)]
    top = float(max([*ok_map, *finite])) if (ok_map.size or finite) else float("nan")
    out = []
    for k, (a, j) in thesis.FIG6_5_CIRCLES.items():
        v, f = runs[k]
        c = int(regimes.classify(np.array([v, top]), np.array([f == OK, True]))[0])
        out.append(Check(
            claim=f"Fig. 6.5A trace at (η_a, η_j) = ({a:g}, {j:g}), μ_c = 5, f̂ = 1",
            section=_SEC_622, quote=_QUOTE_TRACES, thesis=_TRACE_WORDS[k],
            ours=f"θ_p2p = {v:.1f}° ({v / top:.2f} of the largest, {top:.1f}°): "
                 + (f"regime {regimes.NAMES[c]}" if c >= 0 else "flagged"),
            criterion=f"regime {k} by {_REGIME_RULE}, the largest over the {m}² μ_c = 5 map and the "
                      "three traces", verdict=verdict(c >= 0 and regimes.NAMES[c] == k)))
    vals = [runs[k][0] for k in ("I", "II", "III")]
    out.append(Check(
        claim="Fig. 6.5A traces: progressive attenuation I → II → III", section=_SEC_622, quote=_QUOTE_TRACES,
        thesis="amplitude falls from I to II to III",
        ours=" > ".join(f"{v:.1f}°" for v in vals) if _falls(vals) else " / ".join(f"{v:.1f}°" for v in vals),
        criterion="θ_p2p(I) > θ_p2p(II) > θ_p2p(III)", verdict=verdict(_falls(vals))))
    return tuple(out)


# ---------- 5. sec. 6.3: symmetric against asymmetric ----------

def p2p_by_asymmetry(gamma: str) -> sweeps.SweepResult:
    """theta_p2p over :data:`OUTPERFORM_MU_M` x :data:`OUTPERFORM_F_HAT` (Fig. 6.6A's set-up,
    eta_a^eff = 1000, eta_j = 1, at ``gamma``, its preset's tag)."""
    base = presets.get(f"fig6_6A_gamma{gamma}")
    axes = (sweeps.Axis(name="mu_m", start=OUTPERFORM_MU_M[0], stop=OUTPERFORM_MU_M[-1], count=len(OUTPERFORM_MU_M),
                        scale="log"),
            sweeps.Axis(name="f_hat", start=OUTPERFORM_F_HAT[0], stop=OUTPERFORM_F_HAT[-1],
                        count=len(OUTPERFORM_F_HAT), scale="log"))
    return sweeps.run_sweep(dataclasses.replace(base, axes=axes))


def symmetric_margin(mu_m: np.ndarray, p2p: np.ndarray, flags: np.ndarray) -> float:
    """theta_p2p at mu_m = 1 minus the largest unflagged asymmetric theta_p2p [deg], along one
    column; NaN if the symmetric cell is flagged or no asymmetric cell is unflagged."""
    sym = np.isclose(mu_m, 1.0)
    ok = (flags == OK) & np.isfinite(p2p)
    if not (ok & sym).any() or not (ok & ~sym).any():
        return float("nan")
    return float(p2p[ok & sym][0] - p2p[ok & ~sym].max())


def symmetry_outperforms() -> tuple[Check, ...]:
    """Sec. 6.3, per gamma of Fig. 6.6 (1, and 100 of its dashed lines): at each f_hat, does
    mu_m = 1 give the largest theta_p2p?"""
    out = []
    asym = _values(v for v in OUTPERFORM_MU_M if not math.isclose(v, 1.0))
    for g in ("1", "100"):
        r = p2p_by_asymmetry(g)
        mu, fh = r.axes["mu_m"], r.axes["f_hat"]
        margins = [symmetric_margin(mu, r.values[:, k], r.flags[:, k]) for k in range(fh.size)]
        defined = [f for f, d in zip(fh, margins) if math.isfinite(d)]
        held = [f for f, d in zip(fh, margins) if math.isfinite(d) and d > OUTPERFORM_MARGIN_DEG]
        sym = int(np.nonzero(np.isclose(mu, 1.0))[0][0])
        flagged = [(f, _FLAG[int(r.flags[sym, k])].name) for k, (f, d) in enumerate(zip(fh, margins))
                   if not math.isfinite(d)]
        ours = f"at f̂ = {_values(held) or 'none'} of {_values(defined)}"
        if flagged:
            ours += " (" + "; ".join(f"f̂ = {f:.3g}: symmetric cell {name}" for f, name in flagged) + ")"
        out.append(Check(
            claim=f"symmetric (μ_m = 1) outperforms asymmetric at every f̂ (θ_p2p, η_a^eff = "
                  f"{thesis.FIG6_6_ETA_A_EFF:g}, η_j = {r.spec.fixed['eta_j']:g}, γ = {g})",
            section=_SEC_63, quote=_QUOTE_OUTPERFORM, thesis="μ_m = 1 largest θ_p2p at every f̂", ours=ours,
            criterion=f"at each f̂, θ_p2p(μ_m = 1) exceeds every unflagged asymmetric μ_m's ({asym}) by more than "
                      f"{OUTPERFORM_MARGIN_DEG:g}°; all f̂: reproduced, some: partly, none: not",
            verdict=verdict_of_parts([f in held for f in defined]) if defined else "n/a",
            details=(("margin per f̂ [deg]", ", ".join(f"{f:.3g}: {d:+.2f}" if math.isfinite(d) else f"{f:.3g}: —"
                                                      for f, d in zip(fh, margins))),)))
    return tuple(out)


def _values(xs) -> str:
    return ", ".join(f"{x:.3g}" for x in xs)


# ---------- all of them ----------

@dataclass(frozen=True, kw_only=True)
class Claims56:
    """The checks of this module in the report's order, and the grids they ran on: ``n`` cells
    along a scan, ``m`` per axis of a map."""

    n: int
    m: int
    checks: tuple[Check, ...]


def compute(small: bool, n: int) -> Claims56:
    """Every check of this module; ``n``: cells along the eta_a scans (the report's per-axis count)."""
    m = map_cells(small)
    return Claims56(n=n, m=m, checks=(*plateau_20hz(), *fig5_9_crosses(), *relaxation_maps(m), *mu_c_shift(n, m),
                                      *fig6_5_traces(m), *symmetry_outperforms()))
