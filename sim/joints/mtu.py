"""Muscle-tendon unit (MTU): thesis eqs. 4.1-4.3 (dimensional) and 4.8-4.10, A.4-A.6, A.11
(nondimensional).

An MTU is an activation-dependent spring-damper (active element) in parallel with a
passive spring-damper. Dimensional quantities are CGS: lengths in cm, forces in dyn,
stiffness in dyn/cm, damping in dyn s/cm, time in s. Nondimensional lengths are scaled
by the resting length L_0 and time by the characteristic time tau.

Geometry (section 4.2): the thesis prints L_m^ext = cos(theta), L_m^fl = -cos(theta) for
the *nondimensional* lengths. Read literally the passive spring is then compressed at rest
(L_hat = 0 < 1, f_p = eta_p at theta = 90 deg) and drives the joint towards 0 deg, so the
joint would not rest at theta_rest. We therefore
measure length from the resting length: L_hat^ext = 1 + cos(theta) - cos(theta_rest),
L_hat^fl = 1 - cos(theta) + cos(theta_rest). The moment arms r = dL/dtheta are unchanged
(r_ext = -sin(theta), r_fl = sin(theta)). The printed form is kept as the option
``length_convention="printed"``. See docs/model.md.

The scalar functions here are compiled with numba so that the batched engine calls the
very same code that tests and notebooks call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from sim.lazy import njit

from sim.data.thesis import EXTENSOR_BETA_MAX, EXTENSOR_L0_CM

#: Floating-point licences for the JIT kernels: fused multiply-add, reassociation and
#: reciprocals, but no assumption that NaN or infinity never occur (the engine flags them).
FAST_MATH = {"contract", "arcp", "reassoc", "nsz"}

from sim.params import Validated, param

#: L_min / L_0 is not given in the thesis. 0.5 is the classical shortest length of a
#: sarcomere-limited muscle (about half its rest length): the default of a physical MTU and of
#: the single-MTU joint. The antagonistic and MuJoCo joints declare their own, picked by the
#: scans of docs/model.md 7b; it is a parameter everywhere.
LMIN_RATIO_DEFAULT = 0.5

LENGTH_CONVENTIONS = ("rest", "printed")


#: The reading of eq. 4.13's σ(A_m) (sim.analysis.readings; docs/model.md 7c): no parameter
#: switches it, so the models whose forces follow eq. 4.13 list it (ModelSpec.readings).
SIGMA_READING = "σ in eq. 4.13"


@njit(cache=True, error_model="numpy", fastmath=FAST_MATH)
def sigma(a):
    """Clip an activation to [0, 1] (the piecewise-linear sigma of section 4.2)."""
    if a <= 0.0:
        return 0.0
    if a >= 1.0:
        return 1.0
    return a


@njit(cache=True, error_model="numpy", fastmath=FAST_MATH)
def tension_length_hat(a, lmin_ratio):
    """Nondimensional activation-dependent tension length L_t / L_0 (appendix A.1.1)."""
    return 1.0 - sigma(a) * (1.0 - lmin_ratio)


@njit(cache=True, error_model="numpy", fastmath=FAST_MATH)
def active_force_hat(a, eta_a, lmin_ratio, L_hat, Ldot_hat):
    """Nondimensional active force, eq. A.4 / A.11 (= eq. 4.13 with the sigma(A_m) factor).

    ``f_a_hat = sigma(A) [eta_a (L_t_hat - L_hat) - dL_hat/dt_hat]`` with the force scaled by
    L_0 beta_max / tau. Eq. 4.13 as printed omits sigma(A) and writes L_hat for its rate;
    both are typographical (A.11 and the derivation keep them), see docs/model.md.
    """
    s = sigma(a)
    return s * (eta_a * (tension_length_hat(a, lmin_ratio) - L_hat) - Ldot_hat)


@njit(cache=True, error_model="numpy", fastmath=FAST_MATH)
def passive_force_hat(eta_p, L_hat, Ldot_hat):
    """Nondimensional passive force, eq. 4.9 / A.5, scaled by L_0 beta_p / tau."""
    return eta_p * (1.0 - L_hat) - Ldot_hat


@njit(cache=True, error_model="numpy", fastmath=FAST_MATH)
def extensor_length_hat(theta, length_offset):
    """L_hat^ext = length_offset + cos(theta); ``length_offset`` is 1 - cos(theta_rest) (rest
    convention) or 0 (printed)."""
    return length_offset + math.cos(theta)


@njit(cache=True, error_model="numpy", fastmath=FAST_MATH)
def flexor_length_hat(theta, length_offset):
    """L_hat^fl = length_offset - cos(theta); offset 1 + cos(theta_rest) or 0 (printed)."""
    return length_offset - math.cos(theta)


def length_offsets(theta_rest: float, convention: str) -> tuple[float, float]:
    """(extensor, flexor) length offsets for a length convention (see module docstring)."""
    if convention == "rest":
        return 1.0 - math.cos(theta_rest), 1.0 + math.cos(theta_rest)
    if convention == "printed":
        return 0.0, 0.0
    raise ValueError(f"length_convention must be one of {LENGTH_CONVENTIONS}, got {convention!r}")


# --- dimensional MTU (eqs. 4.1-4.3), plain numpy, the reference for the nondimensional form ---

@dataclass(frozen=True, kw_only=True)
class MTUParams(Validated):
    """Physical parameters of one muscle-tendon unit (CGS)."""

    kappa_max: float = param(1320.0, symbol="κ_max", unit="dyn/cm", lo=0.0,
                             doc="active stiffness at full activation")
    beta_max: float = param(EXTENSOR_BETA_MAX, symbol="β_max", unit="dyn s/cm", lo=0.0, lo_open=True,
                            doc=f"active damping at full activation (locust extensor: {EXTENSOR_BETA_MAX:g}, sec. 4.6.1)")
    kappa_p: float = param(0.0, symbol="κ_p", unit="dyn/cm", lo=0.0,
                           doc="passive stiffness (single-MTU model only)")
    beta_p: float = param(0.0, symbol="β_p", unit="dyn s/cm", lo=0.0,
                          doc="passive damping (single-MTU model only)")
    L0: float = param(EXTENSOR_L0_CM, symbol="L_0", unit="cm", lo=0.0, lo_open=True,
                      doc=f"resting length (locust extensor tibiae: {EXTENSOR_L0_CM:g} cm)")
    lmin_ratio: float = param(LMIN_RATIO_DEFAULT, symbol="L_min/L_0", unit="1", lo=0.0, hi=1.0,
                              doc="shortest length at full activation over resting length")


def active_force(p: MTUParams, a, L, Ldot):
    """Active force f_a [dyn], eq. 4.1, for activation ``a`` [1], length ``L`` [cm] and
    lengthening rate ``Ldot`` [cm/s]; numpy-vectorised."""
    s = np.clip(a, 0.0, 1.0)
    L_t = p.L0 - s * (p.L0 - p.lmin_ratio * p.L0)
    return p.kappa_max * s * (L_t - L) - p.beta_max * s * Ldot


def passive_force(p: MTUParams, L, Ldot):
    """Passive force f_p [dyn], eq. 4.2; numpy-vectorised."""
    return p.kappa_p * (p.L0 - L) - p.beta_p * Ldot


def total_force(p: MTUParams, a, L, Ldot):
    """Total MTU force F = f_a + f_p [dyn], eq. 4.3."""
    return active_force(p, a, L, Ldot) + passive_force(p, L, Ldot)
