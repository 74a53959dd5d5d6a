"""The reproduction report: every number the thesis reports for levels 1-2, ours beside it.

``python -m sim reproduce`` writes docs/reproduction.md. Nothing here is tuned to the
thesis's numbers: parameters are the thesis's tables, and the choices the thesis leaves
open are the documented defaults of docs/model.md.
"""

from __future__ import annotations

import dataclasses
import math
from datetime import date

import numpy as np

from sim import __version__

from sim.analysis import presets, sweeps
from sim.joints import measures as metrics
from sim.analysis.regimes import falls_to

from sim.joints import engine
from sim.joints.activation import ActivationParams, activation_trace, spike_train
from sim.joints.groups import physics_joint_groups
from sim.joints.single_mtu import SingleMTUParams
from sim.joints.stimuli import Pulses
from sim.tools.chapter7 import chapter_7_section
from sim.tools.report_format import _pct, _row


def single_mtu_protocols(eta_p: float, gravity_zero_deg: float = 0.0) -> dict:
    """theta_peak [deg] and tau_relax [s] of the Table 5.1 joint (tau = 1 s) for one 3 ms pulse
    and five at 20 Hz. The joint starts at its passive equilibrium (with gravity as printed,
    90 deg is none), and tau_relax is the time from the peak to 1/e of the peak deviation
    from it. Where the passive spring cannot hold the tibia against gravity (eta_p < gamma as
    printed) there is no rest angle and the result says so (``theta_eq_deg`` None)."""
    p = SingleMTUParams.table_5_1(eta_p=eta_p, gravity_zero_deg=gravity_zero_deg)
    full = engine.pack_params("single_mtu", p.as_dict(), 1)[1]
    theta_eq = float(engine.passive_equilibrium("single_mtu", full)[0])
    g0, rest = math.radians(gravity_zero_deg), math.radians(p.theta_rest_deg)
    if g0 != rest and abs(theta_eq - g0) < 1e-6:
        return {"theta_eq_deg": None}
    out = {"theta_eq_deg": math.degrees(theta_eq)}
    for label, stim in (("1", Pulses(width=0.003, count=1)), ("5@20", Pulses(width=0.003, count=5, rate=20.0))):
        tr = engine.simulate_batch("single_mtu", {**p.as_dict(), "theta0_deg": math.degrees(theta_eq)},
                                   stim, 3.0, dt_out=2e-4)
        peak = float(metrics.theta_peak(tr.t, tr.theta)[0])
        tau, flag = metrics.tau_relax(tr.t, tr.theta, theta_eq, start="peak")
        vel = float(metrics.peak_velocity(tr.t, tr.omega)[0])
        out[label] = {"peak": peak, "tau": float(tau[0]), "vel": vel, "flag": int(flag[0])}
    return out


def table_5_2_readings(eta_p: float = 3.0) -> list[str]:
    """Diagnostic readings of Table 5.2 (not the model): what the thesis may have done instead.
    A: runs started at 90 deg with tau_relax measured from 90 deg; B: longer square pulses,
    with the pulse length at which the single-spike peak reaches the thesis's 121.81 deg."""
    p = SingleMTUParams.table_5_1(eta_p=eta_p)
    L = [f"### Table 5.2, diagnostic readings (η_p = {eta_p:g}; readings, not the model)", "",
         _row(["reading", "1 spike: θ_peak [deg], τ_relax [s]", "5 spikes at 20 Hz: θ_peak, τ_relax",
               "thesis: 121.81, 0.2064 / 143.59, 0.2274"]), _row(["---"] * 4)]

    def run(stim, theta0):
        tr = engine.simulate_batch("single_mtu", {**p.as_dict(), "theta0_deg": theta0}, stim, 3.0, dt_out=2e-4)
        tau, _ = metrics.tau_relax(tr.t, tr.theta, math.radians(theta0), start="peak")
        return float(metrics.theta_peak(tr.t, tr.theta)[0]), float(tau[0])

    def cell(r):
        return f"{r[0]:.2f}, " + (f"{r[1]:.4f}" if math.isfinite(r[1]) else "undefined")

    a1, a5 = run(Pulses(width=0.003), 90.0), run(Pulses(width=0.003, count=5, rate=20.0), 90.0)
    L.append(_row(["A: start at 90°, τ_relax from 90° (3 ms pulses)", cell(a1), cell(a5),
                   "undefined: gravity as printed pulls the joint away from 90°, it never returns "
                   "within 1/e of the peak deviation"]))
    widths = np.array([0.003, 0.01, 0.03, 0.1, 0.3])
    peaks = []
    for w in widths:
        b1, b5 = run(Pulses(width=float(w)), 90.0), run(Pulses(width=float(min(w, 0.049)), count=5, rate=20.0), 90.0)
        peaks.append(b1[0])
        L.append(_row([f"B: pulses of {w * 1e3:g} ms (5-pulse train: at most 49 ms), start at 90°",
                       cell(b1), cell(b5), ""]))
    peaks = np.array(peaks)
    if peaks.max() >= 121.81 > peaks.min():
        i = int(np.nonzero(peaks >= 121.81)[0][0])
        w = 10 ** np.interp(121.81, [peaks[i - 1], peaks[i]], np.log10(widths[[i - 1, i]]))
        note = f"the single-spike peak reaches the thesis's 121.81° at a pulse of about {w * 1e3:.0f} ms"
    else:
        note = f"no pulse from 3 to 300 ms reaches 121.81° (at most {peaks.max():.1f}°)"
    c1, c5 = (without_active_velocity_term(p, stim, 90.0) for stim in (Pulses(width=0.003),
                                                                      Pulses(width=0.003, count=5, rate=20.0)))
    L.append(_row(["C: active element without its velocity term (f_a = σ η_a (L_t − L), eq. 4.13 read "
                   "without −dL/dt), 3 ms pulses, start at 90°", cell(c1), cell(c5), ""]))
    L += ["", f"Reading B: {note}, against the 3 ms the thesis states. Reading C removes the MTU's active "
          "damping, the term that limits the velocity while the pulse acts. No reading of the printed "
          "equations with the stated 3 ms pulse gives the thesis's peaks.", ""]
    return L


def without_active_velocity_term(p: SingleMTUParams, stim, theta0_deg: float, duration: float = 3.0, *,
                                 keep: bool = False) -> tuple[float, float]:
    """Reading C of Table 5.2: (theta_peak [deg], tau_relax [s]) of the single-MTU joint whose
    active element has no velocity term, f_a = sigma(A) eta_a (L_t - L) (the model keeps
    - dL/dt, eq. A.4), integrated by scipy's Radau (no joint stops); tau_relax from the peak to
    1/e of the peak deviation from ``theta0_deg``. A diagnostic reading, not the model;
    ``keep=True`` keeps the term (the model, to check this integration against the engine)."""
    from scipy.integrate import solve_ivp

    from sim.joints.mtu import sigma
    from sim.joints.single_mtu import torque_hat
    from sim.joints.stimuli import activation_of
    P = engine.pack_params("single_mtu", {**p.as_dict(), "theta0_deg": theta0_deg}, 1)[0][0]
    g0 = P[engine.P_GRAV0]
    dt = 2e-4
    t = np.arange(0.0, duration, dt)
    a_ext = activation_of(stim, t + dt / 2)[1]  # piecewise constant on the output grid

    def rhs(t, y):
        th, om = y
        a = float(a_ext[min(int(t / dt), a_ext.size - 1)])
        T = torque_hat(th, om, a, P[engine.P_ETA_A], P[engine.P_ETA_P], P[engine.P_MU_J], P[engine.P_GAMMA],
                       P[engine.P_LMIN], P[engine.P_OFF_EXT], math.cos(g0), math.sin(g0))
        # the model's torque has -F sin(theta) with F holding -mu_j sigma dL/dt, dL/dt = -sin(theta) omega
        drop = 0.0 if keep else P[engine.P_MU_J] * sigma(a) * math.sin(th) ** 2 * om
        return [om, (T + drop) / P[engine.P_J]]

    sol = solve_ivp(rhs, (0.0, t[-1]), [math.radians(theta0_deg), 0.0], method="Radau", t_eval=t,
                    max_step=dt, rtol=1e-8, atol=1e-10)
    th = sol.y[0][None, :]
    tau, _ = metrics.tau_relax(sol.t, th, math.radians(theta0_deg), start="peak")
    return float(metrics.theta_peak(sol.t, th)[0]), float(tau[0])


def gain_after(n: int) -> float:
    tr = activation_trace(spike_train(n, 20.0), 1.5, ActivationParams.table_5_3(adaptive=True))
    return float(tr.g_a[-1])


def regime_I_to_II(n: int, eta_a: float, fraction: float = 0.5, fixed: dict | None = None) -> float:
    """eta_j at which theta_p2p (Fig. 6.4B set-up, f_hat = 1, with ``fixed`` parameters
    changed) falls to ``fraction`` of its low-eta_j value, at active ratio ``eta_a``; eta_j is
    searched from 0.01 to 10^4 (sim.analysis.regimes.falls_to)."""
    base = presets.get("fig6_4B")
    spec = dataclasses.replace(base, fixed={**base.fixed, **(fixed or {})},
                               axes=(sweeps.Axis(name="eta_a", start=eta_a, stop=eta_a, count=1),
                                     sweeps.Axis(name="eta_j", start=1e-2, stop=1e4, count=n)))
    r = sweeps.run_sweep(spec)
    return falls_to(r.axes["eta_j"], r.values[0], fraction)


def antagonistic_lmin_rows(small: bool) -> list[str]:
    """A one-parameter scan of the antagonistic joint's L_min/L_0 against Fig. 6.4B's statement
    that the I -> II boundary sits at an approximately constant eta_j ~ 10, with the cells it
    leaves flagged (unbounded, not periodic) on the chapter 6 maps, and Fig. 7.3B's 17 deg."""
    values = (0.1, 0.5) if small else (0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7)
    n, m = (9, 6) if small else (33, 12)
    L = ["### L_min/L_0 of the antagonistic joint: a one-parameter scan against Fig. 6.4B", "",
         f"The I → II boundary (half criterion) at η_a = 1, 10, 100, 1000 from {n}-cell η_j scans; flagged "
         f"cells of Figs. 6.4C, 6.4D and 6.6A on {m}² grids; the largest θ_p2p of Fig. 7.3B.", "",
         _row(["L_min/L_0", "boundary η_j at η_a = 1 / 10 / 100 / 1000", "spread [decades]",
               "flagged cells 6.4C / 6.4D / 6.6A (γ = 1)", "Fig. 7.3B largest θ_p2p [deg]"]), _row(["---"] * 5)]
    rows = []
    for v in values:
        b = np.array([regime_I_to_II(n, eta_a, fixed={"lmin_ratio": v}) for eta_a in (1.0, 10.0, 100.0, 1000.0)])
        spread = np.nanmax(np.log10(b)) - np.nanmin(np.log10(b)) if np.isfinite(b).any() else float("nan")

        def at_v(name):  # the preset at m cells per axis under this L_min/L_0
            base = presets.get(name).with_count(m)
            return sweeps.run_sweep(dataclasses.replace(base, fixed={**base.fixed, "lmin_ratio": v}))
        flagged = [int(np.sum(at_v(name).flags != 0)) for name in ("fig6_4C", "fig6_4D", "fig6_6A_gamma1")]
        top = np.nanmax(at_v("fig7_3B").values)
        rows.append((v, spread, top))
        L.append(_row([f"{v:g}" + (" (default)" if v == 0.5 else ""), " / ".join(f"{x:.3g}" for x in b),
                       f"{spread:.2f}", " / ".join(map(str, flagged)), f"{top:.1f}"]))
    spreads = {v: sp for v, sp, _ in rows}
    reach = [v for v, _, top in rows if top >= 17.0]
    best = min(spreads, key=lambda v: spreads[v] if np.isfinite(spreads[v]) else np.inf)
    L += ["", f"The boundary is most nearly constant at L_min/L_0 = {best:g} (a spread of {spreads[best]:.2f} "
              f"decades over three decades of η_a, against {spreads.get(0.5, float('nan')):.2f} at 0.5): no value "
              "makes it constant, and the small values that narrow it flag more cells of the chapter 6 maps "
              "(unbounded or not periodic). We keep 0.5 for the antagonistic joint. Fig. 7.3B reaches the "
              "thesis's 17° contour at L_min/L_0 = " + (", ".join(f"{v:g}" for v in reach) or "none of these")
          + ". One value need not fit every figure; we report this rather than choose per figure.", ""]
    return L


def best_eta_j_under_asymmetry(n: int, mu_m: float, gamma: float) -> float:
    """eta_j maximising theta_p2p at asymmetry mu_m (Fig. 6.6B/D, eta_a^eff = 1000)."""
    spec = presets.get(f"fig6_6B_gamma{gamma:g}")
    spec = dataclasses.replace(spec, axes=(sweeps.Axis(name="mu_m", start=mu_m, stop=mu_m, count=1),
                                           sweeps.Axis(name="eta_j", start=1e-2, stop=1e2, count=n)))
    r = sweeps.run_sweep(spec)
    v = r.values[0]
    return float(r.axes["eta_j"][int(np.nanargmax(v))]) if np.isfinite(v).any() else float("nan")


def report(small: bool = False, fig7_6=None) -> str:
    """The report; ``fig7_6``: a saved whole Fig. 7.6 map to analyse (sim.tools.chapter7)."""
    n = 9 if small else 41  # cells along each scanned axis
    L = ["# Reproduction report", "",
         f"Generated by `python -m sim reproduce` (sim {__version__}, {date.today().isoformat()}"
         f"{', small grids' if small else ''}). Thesis values are quoted from the text; ours are "
         "computed with the thesis's parameters and the documented defaults of docs/model.md "
         "(L_min/L_0 = 0.5, lengths measured from rest, gravity −γ sin θ as printed). "
         "Nothing is tuned to match.", ""]

    L += ["## Table 5.2: single-MTU joint (Table 5.1 parameters), square pulses of 3 ms at A_m = 1", "",
          _row(["η_p", "protocol", "metric", "thesis (simulated)", "ours (gravity as printed)", "difference",
                "ours, gravity zero at rest (θ_g = 90°)"]),
          _row(["---"] * 7)]
    thesis = {3.0: {"1": (121.81, 0.2064), "5@20": (143.59, 0.2274)},
              0.05: {"1": (125.63, 0.4898), "5@20": (154.93, 0.3614)}}
    runs = {}
    for eta_p in (3.0, 0.05):
        runs[eta_p] = r = single_mtu_protocols(eta_p)
        h = single_mtu_protocols(eta_p, gravity_zero_deg=90.0)
        for proto in ("1", "5@20"):
            tp, tt = thesis[eta_p][proto]
            name = "1 spike" if proto == "1" else "5 spikes at 20 Hz"
            for metric, key, val, fmt in (("θ_peak [deg]", "peak", tp, ".2f"), ("τ_relax [s]", "tau", tt, ".4f")):
                ours = (f"{r[proto][key]:{fmt}}", _pct(r[proto][key], val)) if r["theta_eq_deg"] is not None \
                    else ("no rest angle: η_p < γ cannot hold the tibia, it falls to 0°", "n/a")
                L.append(_row([f"{eta_p:g}", name, metric, f"{val:{fmt}}", *ours, f"{h[proto][key]:{fmt}}"]))
    r3 = runs[3.0]
    L += ["", f"Our runs start at the passive equilibrium {r3['theta_eq_deg']:.1f}° (η_p = 3; gravity γ = 0.4 "
          f"sags the joint from 90°), peak angular velocity {r3['1']['vel']:.0f} deg/s after one pulse "
          "(Ache and Matheson measured 810 deg/s).", "",
          "**Gap.** Our peaks are far below the thesis's. With Ĵ = 10⁻⁴ the joint is overdamped on the "
          "pulse's time scale: it moves at the terminal velocity set by the active force and the MTU "
          "damping (1 + μ_j) only while the 3 ms pulse lasts, which gives a few degrees per pulse; the "
          "thesis's 31.8° after one pulse would need a velocity of about 10⁴ deg/s. Within the printed "
          "equations no choice we could make changes this: L_min/L_0 = 0 (the strongest possible "
          "muscle) still gives under 10° per pulse (docs/model.md, L_min/L_0). The thesis also reports "
          "integrating with explicit Euler at 0.1 ms, which is unstable for these parameters "
          "(h·λ ≈ −5 during the pulse); its numbers may reflect an implementation detail that the text "
          "does not give. A pulse long enough to reach the full-activation equilibrium gives about "
          "119.5° (cos θ = (μ_j η_a (L_min/L_0 − 1) + γ)/(μ_j η_a + η_p)), close to the thesis's "
          "single-spike peak, which suggests its pulse acted for longer than 3 ms of model time. "
          "The relaxation times at η_p = 3 are of the thesis's order. The η_p = 0.05 refit has no "
          "rest angle with gravity as printed (the passive spring cannot hold the tibia against "
          "γ = 0.4); with gravity vanishing at rest it relaxes in about 2.2 s, against the "
          "thesis's 0.49 s.", ""]

    L += table_5_2_readings()
    L += ["## Table 5.4: dimensionless groups of the physics-based locust joint from Table 5.3", "",
          "κ_pass = 0.001, β_pass = 0.29 (Table 5.3, no unit printed); tibia 14.9 mg, 2.28 cm, "
          "J = m l²/3; L_0 = 2.052 cm, β_max = 20 dyn s/cm, τ = 1 s (section 4.6.1).", "",
          _row(["group", "thesis", "ours, Table 5.3 in mN mm/rad", "difference", "ours, read as dyn cm/rad"]),
          _row(["---"] * 5)]
    g_mn = physics_joint_groups(0.001, 0.29, unit="mN mm")
    g_dc = physics_joint_groups(0.001, 0.29, unit="dyn cm")
    for key, sym, val in (("eta_pass", "η_pass", 0.003), ("mu_j", "μ_j", 29.0), ("gamma", "γ", 6.0),
                          ("J_hat", "Ĵ", 0.01)):
        L.append(_row([sym, f"{val:g}", f"{g_mn[key]:.4g}", _pct(g_mn[key], val), f"{g_dc[key]:.4g}"]))
    L += ["", "Read in mN mm/rad (1 mN mm = 10 dyn cm, the unit Table 7.1 states), Table 5.3 reproduces "
          "Table 5.4 to its printed precision (the thesis rounds to one significant figure); read in "
          "dyn cm the groups are ten times off. We therefore take Table 5.3 as mN mm/rad.", ""]

    g1, g5 = gain_after(1), gain_after(5)
    L += ["## Adaptive deactivation (Fig. 5.10A)", "",
          _row(["quantity", "thesis", "ours", "difference"]), _row(["---"] * 4),
          _row(["g_a after one spike", "≈ 1", f"{g1:.3f}", f"{g1 - 1:+.3f}"]),
          _row(["g_a after 5 spikes at 20 Hz", "≈ 0.3", f"{g5:.3f}", f"{g5 - 0.3:+.3f}"]),
          "", "The four constants of eq. 4.21 are not given in the thesis; ours were chosen to give "
          "these two values, so this row checks the implementation, not an independent prediction.", ""]

    L += ["## Regime boundaries of section 6.2", "",
          _row(["statement", "thesis", "ours", "note"]), _row(["---"] * 4)]
    bounds = {}
    for eta_a in (0.1, 1.0, 3.0, 10.0, 30.0, 100.0, 1000.0):
        x, x90 = regime_I_to_II(n, eta_a), regime_I_to_II(n, eta_a, 0.9)
        bounds[eta_a] = x
        L.append(_row([f"regime I → II under sinusoidal input (Fig. 6.4B set-up, η_a = {eta_a:g}, f̂ = 1)",
                       "η_j ≈ 10", f"η_j = {x:.3g} (half); {x90:.3g} (90 %)",
                       "where θ_p2p falls to half, or to 90 %, of its low-η_j value (two criteria, stated)"]))
    flat = [a for a, x in bounds.items() if abs(math.log10(x / bounds[1.0])) < math.log10(2.0)]
    for g in (1.0, 100.0):
        for mu_m in (0.2, 5.0):
            b = best_eta_j_under_asymmetry(n, mu_m, g)
            inside = "inside" if 1.0 <= b <= 10.0 else "outside"
            L.append(_row([f"best η_j under asymmetry μ_m = {mu_m:g}, γ = {g:g} (Fig. 6.6B/D)",
                           "1 < η_j < 10", f"η_j = {b:.3g}", f"{inside} the thesis's range"]))
    for g, eff in ((1, 1000.0), (100, 1000.0), (1, 100.0), (100, 100.0), (1, 10.0), (100, 10.0)):
        spec = presets.get(f"fig6_6B_gamma{g}")
        spec = dataclasses.replace(spec, fixed={**spec.fixed, "eta_a_eff": eff},
                                   axes=(sweeps.Axis(name="mu_m", start=0.1, stop=10.0, count=3),
                                         sweeps.Axis(name="eta_j", start=1.0, stop=1.0, count=1)))
        p2p = sweeps.run_sweep(spec).values[:, 0]
        L.append(_row([f"θ_p2p falls as μ_m leaves 1 (Fig. 6.6, η_a^eff = {eff:g}, η_j = 1, f̂ = 1, γ = {g})",
                       "largest at μ_m = 1", f"{p2p[0]:.1f}° / {p2p[1]:.1f}° / {p2p[2]:.1f}° at μ_m = 0.1 / 1 / 10",
                       "falls" if p2p[1] > max(p2p[0], p2p[2]) else "does not fall"]))
    L += ["", f"Grids of {n} cells along η_j, log spaced (0.01 to 10⁴ for the boundary, 0.01 to 100 "
          "for the optimum). The chapter 6 maps themselves are the sweep presets "
          "(`python -m sim presets`). The boundary (half criterion) is flat, within a factor 2 of its "
          f"value at η_a = 1, for η_a = {', '.join(f'{a:g}' for a in flat)}; above it rises with η_a. "
          "Fig. 6.6's rows are given at η_a^eff = 10, 100 and 1000 (the thesis's 1000), to show how "
          "the asymmetry's effect depends on it.", "",
          "**Gap.** In our model the I → II boundary moves with η_a (it sits where the passive "
          "stiffness η_j matches the active stiffness μ_c η_a), so it is near η_j ≈ 10 only for "
          "η_a ≈ 10; at large η_a each muscle drives the joint to its own length-equilibrium "
          "(θ = arccos(±(L_min/L_0 − 1)), 60° and 120° for L_min/L_0 = 0.5), θ_p2p saturates at "
          "about 60° and the passive joint barely matters up to η_j = 100. Under asymmetry we find "
          "the largest excursion at the smallest η_j, not in 1 < η_j < 10, and asymmetry does not "
          "shrink the excursion: with η_a^eff = 1000 even the weaker muscle (η_a ≥ 180) reaches its "
          "own length-equilibrium. We report these as they "
          "come; reconciling them needs the thesis's implementation details (amplitude of the "
          "sinusoid, L_min/L_0) that the text does not give.", "",
          ]
    L += antagonistic_lmin_rows(small)
    L += physics_section(n)
    L += chapter_7_section(small, fig7_6)
    L += ["## Not reproduced here", "",
          "The RMSE values of Figs. 5.5, 5.8 and 5.9 need the experimental traces, which we do not "
          "have: the RMSE maps run on any trace a user supplies. Fig. 7.2's profiles are the thesis's "
          "own optimiser runs on digitised kinematics it does not publish; ours are fitted to the "
          "targets stated in docs/model.md.", ""]
    return "\n".join(L)


def lmin_scan(p, o, values=(0.05, 0.1, 0.2, 0.3, 0.4, 0.5)) -> list[str]:
    """A one-parameter scan of L_min/L_0 (the thesis gives none) against Table 5.5's own peaks."""
    import dataclasses as dc

    from sim.bodies import locust, locust_model
    L = ["### L_min/L_0 of the locust joint: a one-parameter scan against Table 5.5", "",
         _row(["L_min/L_0", "θ_peak, 1 spike [deg] (thesis 121.71)", "τ_relax, 1 spike [s] (0.2190)",
               "θ_peak, 5 spikes [deg] (155.9)", "τ_relax, 5 spikes [s] (0.4980)"]), _row(["---"] * 5)]
    peaks = []
    for v in values:
        ov = dc.replace(o, lmin_ratio=v)
        a = locust_model.run_metrics(locust.simulate(p, locust.protocol("single_spike"), 2.0, ov), ov)
        b = locust_model.run_metrics(locust.simulate(p, locust.protocol("spikes_5_at_20hz"), 2.0, ov), ov)
        peaks.append(a["theta_peak"])
        L.append(_row([f"{v:g}" + (" (default)" if v == o.lmin_ratio else ""), f"{a['theta_peak']:.2f}",
                       f"{a['tau_relax']:.4f}", f"{b['theta_peak']:.2f}", f"{b['tau_relax']:.4f}"]))
    reach = max(peaks) >= 121.71
    L += ["", ("Some value reaches the thesis's single-spike peak." if reach else
               f"**No value in [{min(values):g}, {max(values):g}] reaches the thesis's single-spike peak**: it "
               f"rises by about {(peaks[0] - peaks[-1]) / (values[-1] - values[0]) / 10:.1f}° per 0.1 of "
               f"L_min/L_0 and stays at {max(peaks):.1f}° at {min(values):g}, a muscle that shortens to "
               "nearly nothing.") + " So L_min/L_0 cannot be chosen from Table 5.5; the default stays "
          "0.5 for every model (docs/model.md 7b), and this finding is the reason.", ""]
    return L


def kappa_transition(drive: str, n: int, beta_pass: float = 0.29) -> float:
    """kappa_pass [mN mm/rad] where the single-spike excursion (theta_peak - 90 deg) of the
    MuJoCo joint falls to 90% of its low-stiffness value, at ``beta_pass`` [mN mm s/rad]:
    the end of the damping-dominated regime (sections 5.3.2-5.3.3)."""
    from sim.bodies import locust, locust_model
    ks = np.logspace(-4, 2, n)
    exc = np.array([math.degrees(locust.simulate(locust.LocustFeTi(kappa_pass=k, beta_pass=beta_pass),
                                                 locust.protocol("single_spike", drive), 1.0).theta.max()) - 90.0
                    for k in ks])
    below = np.nonzero(exc < 0.9 * exc[0])[0]
    if not below.size:
        return float("nan")
    i = below[0]
    x = np.interp(0.9 * exc[0], [exc[i], exc[i - 1]], [math.log10(ks[i]), math.log10(ks[i - 1])])
    return float(10 ** x)


def physics_section(n: int) -> list[str]:
    """Table 5.5 and the stiffness transitions of the MuJoCo locust joint."""
    import dataclasses as dc

    from sim.bodies import locust, locust_model
    p, o = locust.LocustFeTi.table_5_3(), locust.PhysicsJointOptions()
    thesis = {"single_spike": (121.71, 0.2190), "spikes_5_at_20hz": (155.9, 0.4980)}
    L = ["## Table 5.5: neuromechanical MuJoCo joint (Table 5.3, adaptive activation)", "",
         "MuJoCo femur-tibia joint of section 4.6.1, extensor MTU with η_a = 66, κ_pass = 0.001 "
         "mN mm/rad, β_pass = 0.29 mN mm s/rad, activation C_a = 210, g_u = 9.8, τ_s = 7.1 ms with "
         "the adaptive g_a. τ_relax: from the peak to 1/e of the peak deviation from 90°.", "",
         _row(["protocol", "metric", "thesis (simulated)", "ours (L_min/L_0 = 0.5)", "difference",
               "sensitivity: L_min/L_0 = 0.1"]), _row(["---"] * 6)]
    for name, (tp, tt) in thesis.items():
        ours = locust_model.run_metrics(locust.simulate(p, locust.protocol(name), 2.0, o), o)
        o1 = dc.replace(o, lmin_ratio=0.1)
        alt = locust_model.run_metrics(locust.simulate(p, locust.protocol(name), 2.0, o1), o1)
        label = "1 spike" if name == "single_spike" else "5 spikes at 20 Hz"
        L.append(_row([label, "θ_peak [deg]", f"{tp:.2f}", f"{ours['theta_peak']:.2f}",
                       _pct(ours["theta_peak"], tp), f"{alt['theta_peak']:.2f}"]))
        L.append(_row([label, "τ_relax [s]", f"{tt:.4f}", f"{ours['tau_relax']:.4f}",
                       _pct(ours["tau_relax"], tt), f"{alt['tau_relax']:.4f}"]))
        measured = 810.0 if name == "single_spike" else 860.0
        L.append(_row([label, "peak velocity [deg/s]", f"{measured:.0f} (measured, Ache and Matheson)",
                       f"{ours['peak_velocity']:.0f}", _pct(ours["peak_velocity"], measured),
                       f"{alt['peak_velocity']:.0f}"]))
    L += ["", "**Gap.** With L_min/L_0 = 0.5 a fully active extensor cannot pull the tibia past 120° "
          "(docs/model.md, L_min/L_0), so both peaks fall short; the thesis's 155.9° after five "
          "spikes needs L_min/L_0 ≤ 0.09. The sensitivity column (not a fit, one round value) shows "
          "that a shorter L_min brings the single-spike relaxation time and peak velocity to the "
          "thesis's and the measured values; we keep the documented default and report both.", ""]
    L += lmin_scan(p, o)
    k_pulse, k_act = kappa_transition("pulse", n), kappa_transition("activation", n)
    L += ["## Damping- to stiffness-dominated transition (sections 5.3.2-5.3.3)", "",
          _row(["drive", "thesis", "ours", "note"]), _row(["---"] * 4),
          _row(["3 ms square pulse", "κ_pass ≈ 10 mN mm/rad", f"κ_pass = {k_pulse:.3g}",
                "single-spike excursion falls to 90% of its low-κ value, β_pass = 0.29"]),
          _row(["activation model", "κ_pass ≈ 1 mN mm/rad", f"κ_pass = {k_act:.3g}", "same criterion"]),
          "", "**Gap.** The pulse transition is within a factor of a few of the thesis's; the "
          "activation transition is not: in our model the activation drive moves it to higher "
          "stiffness, not lower. The activation model keeps the extensor active for about 200 ms, "
          "during which the muscle's own stiffness (η_a L_0² β_max σ², thousands of dyn cm/rad) holds "
          "the joint, so the joint spring must be stiffer to limit the excursion than against a 3 ms "
          "pulse. The thesis reads its transitions off RMSE maps against the experimental traces, "
          "which we cannot recompute.", ""]
    g5 = gain_after(5)
    L += [f"After five spikes at 20 Hz the joint's activation model leaves g_a = {g5:.3f} "
          "(thesis: about 0.3; see the adaptive deactivation section above).", ""]
    return L
