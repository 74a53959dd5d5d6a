"""Chapter 6 of the reproduction report: the regime boundaries of sec. 6.2 on the antagonistic
joint (the I -> II boundary against eta_a, the best eta_j under asymmetry, Fig. 6.6's fall of
theta_p2p away from mu_m = 1), as checks and table data (the joint's L_min/L_0 scan is in
sim.analysis.report.lmin_scans)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from sim.analysis import presets, sweeps
from sim.analysis.regimes import falls_to
from sim.analysis.report.rows import Check, verdict
from sim.analysis.thesis_claims import I_II_BOUNDARY
from sim.data import thesis

_SEC_623 = "sec. 6.2.3"
_QUOTE_ASYMMETRY = ("In particular, joints with intermediate passive stiffness (1 < η_j < 10) maintain the "
                    "directional bias imposed by asymmetric actuation whilst recovering nearly the full dynamic range.")
_QUOTE_FALLS = ("The peak-to-peak amplitude, θ_{p2p}, decreases as the system moves away from the symmetric case, "
                "as seen in Fig. 6.6A-B. Higher amplitudes, represented by warmer colours, are concentrated near "
                "μ_m = 1 and gradually diminish with increasing asymmetry.")
_BOUNDARY_CRITERION = "where θ_p2p falls to half, or to 90 %, of its low-η_j value (two criteria, stated)"
#: eta_a of the boundary rows, and of the L_min/L_0 scan's boundary.
BOUNDARY_ETA_A = (0.1, 1.0, 3.0, 10.0, 30.0, 100.0, 1000.0)
SCAN_ETA_A = (1.0, 10.0, 100.0, 1000.0)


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


def best_eta_j_under_asymmetry(n: int, mu_m: float, gamma: float) -> float:
    """eta_j maximising theta_p2p at asymmetry mu_m (Fig. 6.6B/D, eta_a^eff = 1000)."""
    spec = presets.get(f"fig6_6B_gamma{gamma:g}")
    spec = dataclasses.replace(spec, axes=(sweeps.Axis(name="mu_m", start=mu_m, stop=mu_m, count=1),
                                           sweeps.Axis(name="eta_j", start=1e-2, stop=1e2, count=n)))
    r = sweeps.run_sweep(spec)
    v = r.values[0]
    return float(r.axes["eta_j"][int(np.nanargmax(v))]) if np.isfinite(v).any() else float("nan")


@dataclass(frozen=True, kw_only=True)
class Boundaries:
    """The checks of sec. 6.2 and ``flat``: the eta_a whose boundary (half criterion) lies within
    a factor 2 of its value at eta_a = 1."""

    checks: tuple[Check, ...]
    flat: tuple[float, ...]


def _boundary_checks(n: int) -> tuple[list[Check], list[float]]:
    bounds, out = {}, []
    eta_j = thesis.I_II_BOUNDARY_ETA_J
    for eta_a in BOUNDARY_ETA_A:
        x, x90 = regime_I_to_II(n, eta_a), regime_I_to_II(n, eta_a, 0.9)
        bounds[eta_a] = x
        out.append(Check(
            claim=f"regime I → II under sinusoidal input (Fig. 6.4B set-up, η_a = {eta_a:g}, f̂ = 1)",
            section=I_II_BOUNDARY.section, quote=I_II_BOUNDARY.quote, thesis=f"η_j ≈ {eta_j:g}",
            ours=f"η_j = {x:.3g} (half); {x90:.3g} (90 %)",
            criterion=_BOUNDARY_CRITERION, verdict="n/a", details=(("note", _BOUNDARY_CRITERION),)))
    flat = [a for a, x in bounds.items() if abs(math.log10(x / bounds[1.0])) < math.log10(2.0)]
    return out, flat


def _asymmetry_checks(n: int) -> list[Check]:
    low, high = thesis.ASYMMETRY_BEST_ETA_J
    out = []
    for g in (1.0, 100.0):
        for mu_m in (0.2, 5.0):
            b = best_eta_j_under_asymmetry(n, mu_m, g)
            inside = low <= b <= high
            out.append(Check(claim=f"best η_j under asymmetry μ_m = {mu_m:g}, γ = {g:g} (Fig. 6.6B/D)",
                             section=_SEC_623, quote=_QUOTE_ASYMMETRY, thesis=f"{low:g} < η_j < {high:g}",
                             ours=f"η_j = {b:.3g}", criterion="inside the thesis's range", verdict=verdict(inside),
                             details=(("note", ("inside" if inside else "outside") + " the thesis's range"),)))
    return out


def _fig6_6_checks() -> list[Check]:
    out = []
    for g, eff in ((1, 1000.0), (100, 1000.0), (1, 100.0), (100, 100.0), (1, 10.0), (100, 10.0)):
        spec = presets.get(f"fig6_6B_gamma{g}")
        spec = dataclasses.replace(spec, fixed={**spec.fixed, "eta_a_eff": eff},
                                   axes=(sweeps.Axis(name="mu_m", start=0.1, stop=10.0, count=3),
                                         sweeps.Axis(name="eta_j", start=1.0, stop=1.0, count=1)))
        p2p = sweeps.run_sweep(spec).values[:, 0]
        falls = bool(p2p[1] > max(p2p[0], p2p[2]))
        out.append(Check(
            claim=f"θ_p2p falls as μ_m leaves 1 (Fig. 6.6, η_a^eff = {eff:g}, η_j = 1, f̂ = 1, γ = {g})",
            section=_SEC_623, quote=_QUOTE_FALLS, thesis="largest at μ_m = 1",
            ours=f"{p2p[0]:.1f}° / {p2p[1]:.1f}° / {p2p[2]:.1f}° at μ_m = 0.1 / 1 / 10",
            criterion="θ_p2p at μ_m = 1 above both ends", verdict=verdict(falls),
            details=(("note", "falls" if falls else "does not fall"),)))
    return out


def boundaries(n: int) -> Boundaries:
    """Sec. 6.2's regime statements on ``n``-cell eta_j scans."""
    rows, flat = _boundary_checks(n)
    return Boundaries(checks=tuple(rows + _asymmetry_checks(n) + _fig6_6_checks()), flat=tuple(flat))
