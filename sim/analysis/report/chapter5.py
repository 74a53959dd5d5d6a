"""Chapter 5 of the reproduction report: the locust FeTi joint (Tables 5.2, 5.4, 5.5, the
adaptive gain of Fig. 5.10A, the stiffness transitions of secs. 5.3.2-5.3.3) and the
diagnostic readings of Table 5.2, as checks and table data. Nothing is tuned to the thesis:
its parameters are Tables 5.1 and 5.3, the choices it leaves open are docs/model.md's."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from sim.joints import measures as metrics
from sim.analysis.report.rows import Check, pct
from sim.data import thesis
from sim.joints import engine
from sim.joints.activation import ActivationParams, activation_trace, spike_train
from sim.joints.groups import physics_joint_groups
from sim.joints.single_mtu import SingleMTUParams
from sim.joints.stimuli import Pulses

_NO_CRITERION = "none: the thesis's value beside ours, with the difference"
_SEC_531 = "sec. 5.3.1, Table 5.2"
_QUOTE_5_2 = ("Table 5.2: Comparison of simulated and experimental joint angle metrics under single-spike and "
              "five-spikes at 20 Hz stimulation conditions for different values of the dimensionless passive "
              "stiffness-to-damping ratio η_p^{ext}.")
_QUOTE_5_4 = ("We use the estimated stiffness and damping coefficients to calculate the dimensionless parameters "
              "η_{pass}, μ_j, γ, and Ĵ. The corresponding values are summarised in Table 5.4.")
_QUOTE_5_5 = ("Table 5.5: Comparison of simulated and experimental joint angle metrics under single-spike and "
              "five-spikes at 20 Hz stimulation conditions for neuromechanical joint model with adaptive time scale.")
_QUOTE_VELOCITY = ("Increasing the number and frequency of spikes slightly increased the extension velocity, from "
                   "810°/s with a single spike to 860°/s with five spikes at 20 Hz.")
_QUOTE_GAIN = ("Under the single-spike condition, the deactivation gain g_a(A_m) remains close to its initial value "
               "of 1 [...]. For the multi-spike condition, on the other hand, g_a(A_m) decreases to approximately 0.3")
_QUOTE_KAPPA = ("Beyond κ_pass ≈ 1, the behaviour becomes primarily stiffness-driven [...]. As reported before, the "
                "transition occurs beyond κ_pass ≈ 10 while here, it occurs around κ_pass ≈ 1.")
PROTOCOL_NAMES = {"1": "1 spike", "5@20": "5 spikes at 20 Hz", "single_spike": "1 spike",
                  "spikes_5_at_20hz": "5 spikes at 20 Hz"}
#: The two protocols of Tables 5.2 and 5.5: one pulse, and five at 20 Hz.
ONE_PULSE = Pulses(width=thesis.PULSE_WIDTH_S, count=1)
FIVE_PULSES = Pulses(width=thesis.PULSE_WIDTH_S, count=5, rate=20.0)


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
    for label, stim in (("1", ONE_PULSE), ("5@20", FIVE_PULSES)):
        tr = engine.simulate_batch("single_mtu", {**p.as_dict(), "theta0_deg": math.degrees(theta_eq)},
                                   stim, 3.0, dt_out=2e-4)
        peak = float(metrics.theta_peak(tr.t, tr.theta)[0])
        tau, flag = metrics.tau_relax(tr.t, tr.theta, theta_eq, start="peak")
        vel = float(metrics.peak_velocity(tr.t, tr.omega)[0])
        out[label] = {"peak": peak, "tau": float(tau[0]), "vel": vel, "flag": int(flag[0])}
    return out


@dataclass(frozen=True, kw_only=True)
class Table52:
    """Table 5.2's checks, and the eta_p = 3 joint's passive equilibrium [deg] and peak angular
    velocity after one pulse [deg/s]."""

    checks: tuple[Check, ...]
    theta_eq_deg: float
    peak_velocity: float


def table_5_2() -> Table52:
    """Table 5.2 against the Table 5.1 joint: per eta_p, protocol and metric, ours with gravity
    as printed and with gravity vanishing at rest."""
    checks, runs = [], {}
    for eta_p, reported in thesis.TABLE_5_2.items():
        runs[eta_p] = r = single_mtu_protocols(eta_p)
        h = single_mtu_protocols(eta_p, gravity_zero_deg=90.0)
        for proto, tt in reported.items():
            for metric, key, val, fmt in (("θ_peak [deg]", "peak", tt.theta_peak, ".2f"),
                                          ("τ_relax [s]", "tau", tt.tau_relax, ".4f")):
                ours = (f"{r[proto][key]:{fmt}}", pct(r[proto][key], val)) if r["theta_eq_deg"] is not None \
                    else ("no rest angle: η_p < γ cannot hold the tibia, it falls to 0°", "n/a")
                checks.append(Check(
                    claim=f"Table 5.2, η_p = {eta_p:g}, {PROTOCOL_NAMES[proto]}: {metric}", section=_SEC_531,
                    quote=_QUOTE_5_2, thesis=f"{val:{fmt}}", ours=ours[0], criterion=_NO_CRITERION, verdict="n/a",
                    details=(("η_p", f"{eta_p:g}"), ("protocol", PROTOCOL_NAMES[proto]), ("metric", metric),
                             ("difference", ours[1]), ("ours, gravity zero at rest (θ_g = 90°)",
                                                       f"{h[proto][key]:{fmt}}"))))
    r3 = runs[3.0]
    return Table52(checks=tuple(checks), theta_eq_deg=r3["theta_eq_deg"], peak_velocity=r3["1"]["vel"])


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


@dataclass(frozen=True, kw_only=True)
class Readings52:
    """Table 5.2's diagnostic readings (not the model), each a pair (theta_peak [deg], tau_relax
    [s]) for one pulse and for five at 20 Hz: A, from 90 deg; B, per pulse width [s]; C, without
    the active velocity term. ``reach_width`` [s]: the pulse at which the single-spike peak
    reaches the thesis's (None if no width from 3 to 300 ms does; then ``max_peak`` [deg])."""

    eta_p: float
    a: tuple[tuple[float, float], tuple[float, float]]
    b: tuple[tuple[float, tuple[float, float], tuple[float, float]], ...]
    c: tuple[tuple[float, float], tuple[float, float]]
    reach_width: float | None
    max_peak: float


def table_5_2_readings(eta_p: float = thesis.TABLE_5_1.eta_p) -> Readings52:
    """What the thesis may have done instead: A, runs started at 90 deg with tau_relax measured
    from 90 deg; B, longer square pulses; C, the active element without its velocity term."""
    p = SingleMTUParams.table_5_1(eta_p=eta_p)

    def run(stim, theta0):
        tr = engine.simulate_batch("single_mtu", {**p.as_dict(), "theta0_deg": theta0}, stim, 3.0, dt_out=2e-4)
        tau, _ = metrics.tau_relax(tr.t, tr.theta, math.radians(theta0), start="peak")
        return float(metrics.theta_peak(tr.t, tr.theta)[0]), float(tau[0])

    a = (run(ONE_PULSE, 90.0), run(FIVE_PULSES, 90.0))
    widths = np.array([thesis.PULSE_WIDTH_S, 0.01, 0.03, 0.1, 0.3])
    b = tuple((float(w), run(Pulses(width=float(w)), 90.0),
               run(Pulses(width=float(min(w, 0.049)), count=5, rate=20.0), 90.0)) for w in widths)
    peaks = np.array([b1[0] for _, b1, _ in b])
    target = thesis.TABLE_5_2[3.0]["1"].theta_peak
    reach = None
    if peaks.max() >= target > peaks.min():
        i = int(np.nonzero(peaks >= target)[0][0])
        reach = float(10 ** np.interp(target, [peaks[i - 1], peaks[i]], np.log10(widths[[i - 1, i]])))
    c = tuple(without_active_velocity_term(p, stim, 90.0) for stim in (ONE_PULSE, FIVE_PULSES))
    return Readings52(eta_p=eta_p, a=a, b=b, c=c, reach_width=reach, max_peak=float(peaks.max()))


def table_5_4() -> tuple[Check, ...]:
    """Table 5.4's groups from Table 5.3's kappa_pass and beta_pass, read in mN mm/rad (the
    check) and in dyn cm/rad (a detail)."""
    t = thesis.TABLE_5_3
    g_mn = physics_joint_groups(t.kappa_pass, t.beta_pass, unit="mN mm")
    g_dc = physics_joint_groups(t.kappa_pass, t.beta_pass, unit="dyn cm")
    symbols = {"eta_pass": "η_pass", "mu_j": "μ_j", "gamma": "γ", "J_hat": "Ĵ"}
    return tuple(Check(claim=symbols[key], section="sec. 5.3.3, Table 5.4", quote=_QUOTE_5_4, thesis=f"{val:g}",
                       ours=f"{g_mn[key]:.4g}", criterion=_NO_CRITERION + " (Table 5.3 read in mN mm/rad)",
                       verdict="n/a", details=(("difference", pct(g_mn[key], val)),
                                               ("ours, read as dyn cm/rad", f"{g_dc[key]:.4g}")))
                 for key, val in thesis.TABLE_5_4.items())


def gain_after(n: int) -> float:
    """The adaptive deactivation gain g_a after ``n`` spikes at 20 Hz (Table 5.3's activation)."""
    tr = activation_trace(spike_train(n, 20.0), 1.5, ActivationParams.table_5_3(adaptive=True))
    return float(tr.g_a[-1])


def adaptive_gain() -> tuple[Check, ...]:
    """Fig. 5.10A: g_a after one spike and after five at 20 Hz."""
    out = []
    for n, label in ((1, "g_a after one spike"), (5, "g_a after 5 spikes at 20 Hz")):
        g, val = gain_after(n), thesis.ADAPTIVE_GAIN_AFTER[n]
        out.append(Check(claim=label, section="sec. 5.3.3, Fig. 5.10A", quote=_QUOTE_GAIN, thesis=f"≈ {val:g}",
                         ours=f"{g:.3f}", criterion="none: the constants of eq. 4.21 were chosen to give these "
                                                    "values, so this checks the implementation",
                         verdict="n/a", details=(("difference", f"{g - val:+.3f}"),)))
    return tuple(out)


def _locust_metrics(name: str, lmin_ratio: float | None = None) -> dict:
    """Metrics of the Table 5.3 MuJoCo joint under protocol ``name`` for 2 s, at the default
    L_min/L_0 or at ``lmin_ratio``."""
    from sim.bodies import locust, locust_model
    p, o = locust.LocustFeTi.table_5_3(), locust.PhysicsJointOptions()
    if lmin_ratio is not None:
        o = dataclasses.replace(o, lmin_ratio=lmin_ratio)
    return locust_model.run_metrics(locust.simulate(p, locust.protocol(name), 2.0, o), o)


#: The L_min/L_0 of Table 5.5's sensitivity column: the classical 0.5 (a sarcomere-limited muscle
#: shortens to about half its rest length), the default before docs/model.md 7b's scan over [0, 1].
SENSITIVITY_LMIN = 0.5
SENSITIVITY_LABEL = f"sensitivity: L_min/L_0 = {SENSITIVITY_LMIN:g}"


def table_5_5() -> tuple[Check, ...]:
    """Table 5.5 and the measured peak velocities against the MuJoCo joint (Table 5.3, adaptive
    activation), with the SENSITIVITY_LMIN sensitivity as a detail."""
    out = []
    for name, tt in thesis.TABLE_5_5.items():
        ours, alt = _locust_metrics(name), _locust_metrics(name, SENSITIVITY_LMIN)
        label = PROTOCOL_NAMES[name]
        measured = thesis.MEASURED_PEAK_VELOCITY_DEG_S[name]
        for metric, key, val, text, fmt, quote in (
                ("θ_peak [deg]", "theta_peak", tt.theta_peak, f"{tt.theta_peak:.2f}", ".2f", _QUOTE_5_5),
                ("τ_relax [s]", "tau_relax", tt.tau_relax, f"{tt.tau_relax:.4f}", ".4f", _QUOTE_5_5),
                ("peak velocity [deg/s]", "peak_velocity", measured,
                 f"{measured:.0f} (measured, Ache and Matheson)", ".0f", _QUOTE_VELOCITY)):
            out.append(Check(claim=f"Table 5.5, {label}: {metric}", section="sec. 5.3.3, Table 5.5", quote=quote,
                             thesis=text, ours=f"{ours[key]:{fmt}}", criterion=_NO_CRITERION, verdict="n/a",
                             details=(("protocol", label), ("metric", metric), ("difference", pct(ours[key], val)),
                                      (SENSITIVITY_LABEL, f"{alt[key]:{fmt}}"))))
    return tuple(out)


def kappa_transition(drive: str, n: int, beta_pass: float = thesis.TABLE_5_3.beta_pass) -> float:
    """kappa_pass [mN mm/rad] where the single-spike excursion (theta_peak - 90 deg) of the
    MuJoCo joint falls to 90% of its low-stiffness value, at ``beta_pass`` [mN mm s/rad]:
    the end of the damping-dominated regime (sections 5.3.2-5.3.3)."""
    from sim.bodies import locust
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


def stiffness_transitions(n: int) -> tuple[Check, ...]:
    """Secs. 5.3.2-5.3.3: the damping- to stiffness-dominated transition under the 3 ms pulse
    and under the activation model, on ``n``-cell kappa_pass scans."""
    beta = thesis.TABLE_5_3.beta_pass
    out = []
    for drive, label, criterion in (
            ("pulse", "3 ms square pulse",
             f"single-spike excursion falls to 90% of its low-κ value, β_pass = {beta:g}"),
            ("activation", "activation model", "same criterion")):
        k = kappa_transition(drive, n)
        out.append(Check(claim=label, section="secs. 5.3.2-5.3.3", quote=_QUOTE_KAPPA,
                         thesis=f"κ_pass ≈ {thesis.KAPPA_TRANSITION[drive]:g} mN mm/rad", ours=f"κ_pass = {k:.3g}",
                         criterion=criterion, verdict="n/a"))
    return tuple(out)
