"""Sweep presets: every regime map of chapters 5 and 6, as data.

Axis ranges: the thesis draws its maps on log axes with dashed lines at 1 but prints
no ranges. eta_j and J_hat span two decades either side of 1, f_hat and mu_m one decade,
eta_a 0.1 to 10^4 so that the star at eta_a = 1000 of Fig. 6.4 is inside. theta_p2p is
measured over the last two periods of the drive; with 30 time units the slowest drive
(f_hat = 0.1) has one period of transient before them, the f_hat = 1 maps (5 time units)
three. Cells that have not settled keep their value and are flagged not_periodic. The
choices are listed in docs/model.md ("Sweep presets").
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping

from sim import models
from sim.bodies.fixed_body import PROFILE_READINGS
from sim.analysis.sweeps import Axis, SweepSpec
from sim.data.thesis import CHAPTER_6_REFERENCE, FIG6_6_ETA_A_EFF, TABLE_5_2_EXPERIMENTAL

N = 64  # default cells per axis
#: Steady strides every Fig. 7.6 walk holds (the beetle's ``min_steady_strides``, docs/model.md §10).
FIG7_6_STEADY_STRIDES = 3
# Chapter 6 reference point. Chapter 6 describes gravity as a torque *restoring* the joint to
# rest that makes passive flexion and extension identical (section 6.2.1), which holds only
# when the gravity torque vanishes at theta_rest: theta_g = 90 deg (docs/model.md, gravity).
REF = CHAPTER_6_REFERENCE.as_dict()
SINE = {"kind": "sine", "f_hat": 1.0, "amplitude": 1.0}


def _log(name, start, stop, n=N):
    return Axis(name=name, start=start, stop=stop, count=n, scale="log")


def _fixed(values: dict, axes) -> dict:
    """The fixed parameters of a map: ``values`` less its axes (the chapter 6 reference holds
    J_hat and mu_m, which some maps sweep; a sweep refuses a fixed value for an axis)."""
    names = {a.name for a in axes}
    return {k: v for k, v in values.items() if k not in names}


def _passive(fig: str, gamma: float, theta0: float, n: int = 48) -> SweepSpec:
    direction = "flexion from 140°" if theta0 > 90 else "extension from 40°"
    axes = (_log("eta_j", 1e-2, 1e2, n), _log("J_hat", 1e-2, 1e2, n))
    return SweepSpec(
        title=f"Fig. {fig}: τ_relax over η_j × Ĵ, γ = {gamma:g}, passive {direction}",
        model="antagonistic", metric="tau_relax",
        fixed=_fixed({**REF, "gamma": gamma, "theta0_deg": theta0}, axes),
        axes=axes,
        stimulus={"kind": "none"}, duration=100.0, dt_out=5e-3, h_max=5e-3,
        metric_options={"reference": "equilibrium", "start": "initial", "mode": "first"})


def _p2p(title, fixed, axes, duration, stimulus=None) -> SweepSpec:
    """A theta_p2p map: the sine of Fig. 6.4 unless ``stimulus`` replaces it (its kind and
    fields; a kind of its own replaces the sine's fields)."""
    # Step and output interval by measured error (docs/benchmarks.md): 1e-2 at f_hat = 1
    # (1.6e-3 deg from the converged reference), and at least 20 samples per period of the
    # fastest drive on an f_hat axis.
    f_max = max([a.stop for a in axes if a.name == "f_hat"] + [SINE["f_hat"]])
    dt = min(1e-2, 1.0 / (20.0 * f_max))
    return SweepSpec(title=title, model="antagonistic", metric="theta_p2p", fixed=_fixed({**REF, **fixed}, axes),
                     axes=axes, stimulus=stimulus if stimulus and "kind" in stimulus else {**SINE, **(stimulus or {})},
                     duration=duration,
                     dt_out=dt, h_max=dt, metric_options={"cycles": 2})


def _build() -> dict[str, SweepSpec]:
    p = {}
    for g in (0.1, 1.0, 100.0):
        tag = f"{g:g}"
        p[f"fig6_2_gamma{tag}"] = _passive("6.2", g, 140.0)
        p[f"fig6_3_gamma{tag}"] = _passive("6.3", g, 40.0)
    p["fig6_4B"] = _p2p("Fig. 6.4B: θ_p2p over η_a × η_j (f̂ = 1)", {},
                        (_log("eta_a", 1e-1, 1e4), _log("eta_j", 1e-2, 1e2)), 5.0)
    p["fig6_4C"] = _p2p("Fig. 6.4C: θ_p2p over η_a × f̂ (η_j = 1)", {"eta_j": 1.0},
                        (_log("eta_a", 1e-1, 1e4), _log("f_hat", 1e-1, 1e1)), 30.0)
    p["fig6_4D"] = _p2p("Fig. 6.4D: θ_p2p over η_j × f̂ (η_a = 1000)", {"eta_a": 1000.0},
                        (_log("eta_j", 1e-2, 1e2), _log("f_hat", 1e-1, 1e1)), 30.0)
    for mu_c in (0.5, 5.0, 50.0):
        p[f"fig6_5_mu_c{mu_c:g}"] = _p2p(f"Fig. 6.5: θ_p2p over η_a × η_j, μ_c = {mu_c:g}",
                                          {"mu_c": mu_c},
                                          (_log("eta_a", 1e-1, 1e4), _log("eta_j", 1e-2, 1e2)), 5.0)
    for g in (1.0, 100.0):
        p[f"fig6_6A_gamma{g:g}"] = _p2p(
            f"Fig. 6.6A: θ_p2p over μ_m × f̂, η_a^eff = 1000, γ = {g:g} (η_j = 1)",
            {"eta_a_eff": FIG6_6_ETA_A_EFF, "eta_j": 1.0, "gamma": g},
            (_log("mu_m", 1e-1, 1e1), _log("f_hat", 1e-1, 1e1)), 30.0)
        p[f"fig6_6B_gamma{g:g}"] = _p2p(
            f"Fig. 6.6B: θ_p2p over μ_m × η_j, η_a^eff = 1000, γ = {g:g} (f̂ = 1)",
            {"eta_a_eff": FIG6_6_ETA_A_EFF, "gamma": g},
            (_log("mu_m", 1e-1, 1e1), _log("eta_j", 1e-2, 1e2)), 5.0)
    p.update(_chapter_5())
    p.update(_chapter_7())
    # Fig. 7.3A is Fig. 6.4B adopted (its caption: "adopted from Fig. 6.4"): the same map under
    # its own figure and caption (sim.analysis.thesis_claims).
    p["fig7_3A"] = dataclasses.replace(p["fig6_4B"], title="Fig. 7.3A: θ_p2p over η_a × η_j, sinusoidal activation "
                                                            "(Fig. 6.4B adopted, f̂ = 1)")
    return p


def _chapter_7() -> dict[str, SweepSpec]:
    """The maps of chapter 7: Fig. 7.3 B-D (sec. 7.2.2), the nondimensional joint and the
    fixed-body limb driven by the optimised activation profiles; the beetle maps of sec. 7.2.3:
    Fig. 7.6 over target frequency f (0.1-10 Hz, log) and body mass scale S_mass (1-20), 10 s
    per cell on flat ground, longer where the gait is slow (every walk's steady part holds
    :data:`FIG7_6_STEADY_STRIDES` strides: 32.01 s at 0.1 Hz); Fig. 7.8's passive and active scales on
    uneven ground (0.2x to 5x): eta_j (joint stiffness at fixed damping), the MTUs' eta_a and
    the controller's alpha."""
    from sim.bodies import beetle, gait_analysis
    base = dict(model="beetle", stimulus={"kind": "none"}, duration=10.0)
    # Every Fig. 7.6 walk's steady part holds this many strides (the thesis's 0.1 Hz row is a
    # steady-state statement); below slow_hz [Hz] a 10 s walk is lengthened to hold them.
    steady = {"min_steady_strides": FIG7_6_STEADY_STRIDES}
    slow_hz = FIG7_6_STEADY_STRIDES / (base["duration"] - gait_analysis.TRANSIENT_S)
    walks = (f"{base['duration']:g} s, longer below {slow_hz:.2g} Hz: {FIG7_6_STEADY_STRIDES} strides after the "
             f"{gait_analysis.TRANSIENT_S:g} s transient, "
             f"{beetle.walk_seconds({'f_hz': 0.1, **steady}, base['duration']):g} s at 0.1 Hz")
    p = {}
    p["fig7_3B"] = _p2p("Fig. 7.3B: θ_p2p over η_a × η_j, driven by the beetle's optimised FeTi profile (f̂ = 1)",
                        {}, (_log("eta_a", 1e-1, 1e4), _log("eta_j", 1e-2, 1e2)), 5.0,
                        stimulus={"kind": "beetle_profile", "f_hat": 1.0})
    for limb, panel, driven in (("feti", "C", "the FeTi alone (CFe locked)"), ("cfe_feti", "D", "CFe and FeTi")):
        p[f"fig7_3{panel}"] = SweepSpec(
            title=f"Fig. 7.3{panel}: FeTi θ_p2p over η_a × η_j, fixed body, {driven} driven "
                  f"by the optimised activation profiles at 1.2 Hz "
                  f"({beetle.walk_seconds({'f_hz': 1.2, **steady}, 4.0):g} s: {FIG7_6_STEADY_STRIDES} strides after "
                  "the 2 s transient)",
            metric="feti_p2p_deg", axes=(_log("feti_eta_a", 1.0, 1e4, 12), _log("feti_eta_j", 0.1, 100.0, 12)),
            fixed={"mode": "fixed", "drive": "profile", "limb": limb, **PROFILE_READINGS["rest"], **steady},
            model="beetle",
            stimulus={"kind": "none"}, duration=4.0)
    symbol = {m.name: m.symbol for m in models.get("beetle").metrics}
    for metric in ("cfe_rmse_deg", "p2p_ratio", "mean_speed_cm_s", "forward_distance_cm"):
        p[f"fig7_6_{metric}"] = SweepSpec(
            title=f"Fig. 7.6: {symbol[metric]} over f × S_mass (beetle, flat ground, {walks})", metric=metric,
            axes=(_log("f_hz", 0.1, 10.0, 20), Axis(name="S_mass", start=1.0, stop=20.0, count=20, scale="linear")),
            fixed={"terrain": "flat", **steady}, **base)
    for name, what in (("eta_j_scale", "the joints' stiffness (η_j)"), ("eta_a", "the MTUs' η_a"),
                       ("alpha", "the controller's α")):
        start, stop = (0.2, 5.0) if name != "eta_a" else (20.0, 500.0)
        p[f"fig7_8_{name}"] = SweepSpec(
            title=f"Fig. 7.8: forward distance at 0.2×, 1×, 5× {what} (uneven ground, 10 s)",
            metric="forward_distance_cm", axes=(Axis(name=name, start=start, stop=stop, count=3, scale="log"),),
            fixed={"terrain": "uneven"}, **base)
    return p


#: The experimental single-spike peak of Table 5.2 [deg], the default target of the
#: equal-peak contour of the chapter 5 maps.
TARGET_PEAK_DEG = TABLE_5_2_EXPERIMENTAL["1"].theta_peak


def _physics(title, fixed, axes, drive, adaptive=False) -> SweepSpec:
    return SweepSpec(title=title, model="locust_joint", metric="theta_peak",
                     fixed={"adaptive": adaptive, **fixed}, axes=axes,
                     stimulus={"kind": "protocol", "name": "single_spike", "drive": drive},
                     duration=1.0, metric_options={"target_peak_deg": TARGET_PEAK_DEG})


def _chapter_5() -> dict[str, SweepSpec]:
    """The MuJoCo locust joint maps. Sections 5.3.2-5.3.3 discuss kappa_pass over 1e-4 to 1e1
    and beyond, and beta_pass around 0.1 to 1 (mN mm/rad, mN mm s/rad); g_a is held at 1
    for the activation sweeps (sec. 5.3.3). 40 x 40 and 24 x 24 cells by default."""
    passive = (_log("kappa_pass", 1e-4, 1e2, 40), _log("beta_pass", 1e-3, 1e1, 40))
    p = {"fig5_5": _physics("Fig. 5.5: θ_peak over κ_pass × β_pass, 3 ms square pulse (MuJoCo joint)",
                            {}, passive, "pulse"),
         "fig5_9": _physics("Fig. 5.9: θ_peak over κ_pass × β_pass, activation model (MuJoCo joint)",
                            {}, passive, "activation")}
    for C_a in (175.0, 210.0, 250.0):
        p[f"fig5_8_Ca{C_a:g}"] = _physics(
            f"Fig. 5.8: θ_peak over τ_s × g_u, C_a = {C_a:g}, g_a = 1 (MuJoCo joint)",
            {"C_a": C_a, "g_a": 1.0},
            (_log("tau_s", 1.0, 30.0, 24), _log("g_u", 1.0, 50.0, 24)), "activation")
    return p


def _named(spec: SweepSpec, name: str) -> SweepSpec:
    """``spec`` naming itself ``name``: a copy with only its ``preset`` label set, the spec
    already checked when it was made (``dataclasses.replace`` would check it again, doubling
    the registry's cost; the names' pattern is checked by tests/sim/analysis)."""
    named = copy.copy(spec)
    object.__setattr__(named, "preset", name)
    return named


class _Presets(Mapping):
    """The presets by name, built (each spec checked) when first read, so that importing this
    module, the CLI's ``--help`` among its importers, costs nothing (issue 30: a light registry)."""

    def __init__(self):
        self._specs: dict[str, SweepSpec] | None = None

    def _all(self) -> dict[str, SweepSpec]:
        if self._specs is None:  # two threads may both build it: the same specs, one kept
            self._specs = {name: _named(s, name) for name, s in _build().items()}
        return self._specs

    def __getitem__(self, name: str) -> SweepSpec:
        return self._all()[name]

    def __iter__(self):
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


#: Each preset names itself in its spec (``preset``): what identifies it when resized, read
#: another way or sent back by a client, never its title.
PRESETS: Mapping[str, SweepSpec] = _Presets()


def get(name: str) -> SweepSpec:
    from sim.params import ParameterError
    if name not in PRESETS:
        raise ParameterError("preset", f"unknown preset {name!r}; known: {', '.join(PRESETS)}")
    return PRESETS[name]
