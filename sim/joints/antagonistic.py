"""Antagonistic-MTU joint (level 2): eqs. 4.6-4.7 (dimensional) and 4.13-4.15 (nondimensional).

A flexor and an extensor MTU, active elements only, act on a viscoelastic hinge
(section 4.4). Nondimensional equation of motion (eq. 4.15):

    J_hat theta'' = mu_c (F_fl r_fl + mu_m F_ext r_ext) - eta_j (theta - theta_rest)
                    - theta' - gamma sin(theta - theta_g),
    F_i = sigma(A_i) [eta_a (L_t,i - L_i) - L_i']              (eq. 4.13 with A.11's sigma),
    L_ext = 1 + cos(theta) - cos(theta_rest),  L_fl = 1 - cos(theta) + cos(theta_rest)
    (see sim.joints.mtu for this choice of length origin),
    r_ext = -sin(theta),  r_fl = sin(theta).

Dimensional equation (eq. 4.7), CGS: J theta'' = sum_i F_i r_i - kappa_j (theta - theta_rest)
- beta_j theta' - (m g l / 2) sin(theta - theta_g), with F_i [dyn] from eq. 4.1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from sim.lazy import njit

from sim.data.thesis import CHAPTER_6_REFERENCE
from sim.joints.joint import DistalLink, JointCommon
from sim.joints.mtu import (FAST_MATH as _FAST, MTUParams, active_force, active_force_hat, extensor_length_hat,
                            flexor_length_hat, length_offsets)
from sim.params import param


@dataclass(frozen=True, kw_only=True)
class AntagonisticParams(JointCommon):
    """Dimensionless groups of the antagonistic joint (Table 4.1, lower half).

    Defaults are the chapter 6 reference point (gamma = 1, J_hat = 0.1, mu_c = 1, mu_m = 1).
    """

    eta_a: float = param(100.0, symbol="η_a", unit="1", lo=0.0,
                         doc="active stiffness-to-damping ratio κ_max τ / β_max of both MTUs")
    eta_a_eff: float = param(0.0, symbol="η_a^eff", unit="1", lo=0.0,
                             doc="if > 0, fixed total capacity: η_a = 2 η_a^eff / (1 + μ_m) (sec. 6.2.3)")
    eta_j: float = param(1.0, symbol="η_j", unit="1", lo=0.0,
                         doc="passive joint stiffness-to-damping ratio κ_j τ / β_j")
    mu_c: float = param(CHAPTER_6_REFERENCE.mu_c, symbol="μ_c", unit="1", lo=0.0,
                        doc="active-to-passive ratio (L_0^fl)^2 β_max^fl / β_j (see docs/model.md)")
    mu_m: float = param(CHAPTER_6_REFERENCE.mu_m, symbol="μ_m", unit="1", lo=0.0,
                        doc="MTU asymmetry (L_0^ext)^2 β_max^ext / ((L_0^fl)^2 β_max^fl)")
    gamma: float = param(CHAPTER_6_REFERENCE.gamma, symbol="γ", unit="1", lo=0.0,
                         doc="gravitational-to-viscous torque ratio m g l τ / (2 β_j)")
    J_hat: float = param(CHAPTER_6_REFERENCE.J_hat, symbol="Ĵ", unit="1", lo=0.0, lo_open=True,
                         doc="dimensionless moment of inertia J / (β_j τ)")
    lmin_ratio: float = param(0.05, symbol="L_min/L_0", unit="1", lo=0.0, hi=1.0,
                              doc="shortest MTU length at full activation over resting length, both MTUs "
                                  "(not given in the thesis; picked by the scan of docs/model.md 7b against "
                                  "Fig. 6.4B's I → II boundary)")

    @classmethod
    def chapter_6_reference(cls, **overrides) -> "AntagonisticParams":
        """The chapter 6 reference point: gamma = 1, J_hat = 0.1, mu_c = 1, mu_m = 1, with gravity
        restoring the joint to rest (theta_g = 90 deg, as chapter 6 describes it)."""
        return cls(**{**CHAPTER_6_REFERENCE.as_dict(), **overrides})


def effective_eta_a(eta_a, eta_a_eff, mu_m):
    """eta_a actually used: eta_a itself, or 2 eta_a_eff / (1 + mu_m) where eta_a_eff > 0."""
    eta_a_eff = np.asarray(eta_a_eff, dtype=float)
    return np.where(eta_a_eff > 0.0, 2.0 * eta_a_eff / (1.0 + np.asarray(mu_m, dtype=float)), eta_a)


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def mtu_pair_torque_hat(theta, omega, a_fl, a_ext, eta_a, mu_m, lmin_ratio, off_ext, off_fl):
    """Nondimensional torque of the two MTUs, F_fl r_fl + mu_m F_ext r_ext (T_in_hat of eq. 4.18),
    at angle ``theta`` [rad] and rate ``omega`` [rad/tau]."""
    s = math.sin(theta)
    F_ext = active_force_hat(a_ext, eta_a, lmin_ratio, extensor_length_hat(theta, off_ext), -s * omega)
    F_fl = active_force_hat(a_fl, eta_a, lmin_ratio, flexor_length_hat(theta, off_fl), s * omega)
    return F_fl * s - mu_m * F_ext * s


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def torque_hat(theta, omega, a_fl, a_ext, eta_a, eta_j, mu_c, mu_m, gamma, lmin_ratio,
               theta_rest, off_ext, off_fl, cos_g, sin_g):
    """Nondimensional net torque of eq. 4.14 (scaled by beta_j / tau).

    ``cos_g``, ``sin_g`` are cos and sin of the gravity-zero angle theta_g, so that
    sin(theta - theta_g) costs no extra transcendental call in the engine's inner loop."""
    s = math.sin(theta)
    c = math.cos(theta)
    T_mtu = mtu_pair_torque_hat(theta, omega, a_fl, a_ext, eta_a, mu_m, lmin_ratio, off_ext, off_fl)
    return mu_c * T_mtu - eta_j * (theta - theta_rest) - omega - gamma * (s * cos_g - c * sin_g)


def stiffness_bound(p) -> tuple[float, float]:
    """Upper bounds (k, c) on |dT/dtheta| and |dT/domega| for choosing a stable step."""
    k = 2.0 * p["mu_c"] * p["eta_a"] * (1.0 + p["mu_m"]) + p["eta_j"] + p["gamma"]
    return k, p["mu_c"] * (1.0 + p["mu_m"]) + 1.0


# --- dimensional form (eq. 4.7) ---

_JOINT_LMIN = AntagonisticParams.__dataclass_fields__["lmin_ratio"].default

@dataclass(frozen=True, kw_only=True)
class AntagonisticPhysical(DistalLink):
    """Physical antagonistic joint, CGS: two active MTUs on a viscoelastic hinge."""

    # The muscles' L_min/L_0 is the nondimensional joint's (its one declaration), so that the
    # default physical joint has the default groups' L_min/L_0.
    flexor: MTUParams = MTUParams(kappa_max=2000.0, beta_max=20.0, lmin_ratio=_JOINT_LMIN)
    extensor: MTUParams = MTUParams(kappa_max=2000.0, beta_max=20.0, lmin_ratio=_JOINT_LMIN)
    kappa_j: float = param(84.0, symbol="κ_j", unit="dyn cm/rad", lo=0.0, doc="joint rotational stiffness")
    beta_j: float = param(84.0, symbol="β_j", unit="dyn cm s/rad", lo=0.0, lo_open=True,
                          doc="joint rotational damping")


def torque_physical(q: AntagonisticPhysical, joint: JointCommon, theta, omega, a_fl, a_ext):
    """Net torque [dyn cm] of eq. 4.6 for ``theta`` [rad], ``omega`` [rad/s]; numpy-vectorised."""
    theta_rest = math.radians(joint.theta_rest_deg)
    off_ext, off_fl = length_offsets(theta_rest, joint.length_convention)
    fl, ext = q.flexor, q.extensor
    L_fl = fl.L0 * (off_fl - np.cos(theta))
    r_fl = fl.L0 * np.sin(theta)
    L_ext = ext.L0 * (off_ext + np.cos(theta))
    r_ext = -ext.L0 * np.sin(theta)
    T_mtu = (active_force(fl, a_fl, L_fl, r_fl * omega) * r_fl
             + active_force(ext, a_ext, L_ext, r_ext * omega) * r_ext)
    return (T_mtu - q.kappa_j * (theta - theta_rest) - q.beta_j * omega
            - 0.5 * q.m * q.g * q.l * np.sin(theta - math.radians(joint.gravity_zero_deg)))
