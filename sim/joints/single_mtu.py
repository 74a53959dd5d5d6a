"""Single-MTU joint (level 1): eqs. 4.4-4.5 (dimensional) and 4.11-4.12 (nondimensional).

A rigid hinge driven by one extensor MTU that carries both the active and the passive
spring-damper (section 4.3). Nondimensional equation of motion (eq. 4.12):

    J_hat theta'' = F_hat r_hat - gamma sin(theta - theta_g),
    F_hat = mu_j f_a_hat + f_p_hat                                  (eq. 4.10),
    L_hat = 1 + cos(theta) - cos(theta_rest),  r_hat = -sin(theta).

Dimensional equation (eq. 4.5), CGS: J theta'' = F r - (m g l / 2) sin(theta - theta_g),
with F [dyn] from eqs. 4.1-4.3, L = L_0 L_hat [cm] and r = L_0 r_hat [cm].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from sim.lazy import njit

from sim.data.thesis import TABLE_5_1, TABLE_5_2_REFIT_ETA_P
from sim.joints.joint import DistalLink, JointCommon
from sim.joints.mtu import (FAST_MATH as _FAST, MTUParams, active_force_hat, extensor_length_hat, length_offsets,
                            passive_force_hat, total_force)
from sim.params import param

#: The groups a fit to a measured trace adjusts (sec. 5.3.1; sim.analysis.calibration), and the
#: further parameter a fit may hold fixed (the trace's starting angle).
FIT_PARAMS = ("eta_a", "eta_p", "mu_j", "gamma", "J_hat")
FIT_ALSO_FIXED = ("theta0_deg",)


@dataclass(frozen=True, kw_only=True)
class SingleMTUParams(JointCommon):
    """Dimensionless groups of the single-MTU joint (Table 4.1, upper half); defaults: Table 5.1."""

    eta_a: float = param(TABLE_5_1.eta_a, symbol="η_a", unit="1", lo=0.0,
                         doc="active stiffness-to-damping ratio κ_max τ / β_max")
    eta_p: float = param(TABLE_5_1.eta_p, symbol="η_p", unit="1", lo=0.0,
                         doc="passive stiffness-to-damping ratio κ_p τ / β_p")
    mu_j: float = param(TABLE_5_1.mu_j, symbol="μ_j", unit="1", lo=0.0,
                        doc="MTU active-to-passive damping ratio β_max / β_p")
    gamma: float = param(TABLE_5_1.gamma, symbol="γ", unit="1", lo=0.0,
                         doc="gravitational-to-viscous torque ratio")
    J_hat: float = param(TABLE_5_1.J_hat, symbol="Ĵ", unit="1", lo=0.0, lo_open=True,
                         doc="dimensionless moment of inertia")

    @classmethod
    def table_5_1(cls, **overrides) -> "SingleMTUParams":
        """Table 5.1: single-MTU fit to the single-spike locust trace (eta_p = 3)."""
        return cls(**{**TABLE_5_1.as_dict(), **overrides})

    @classmethod
    def table_5_2_refit(cls, **overrides) -> "SingleMTUParams":
        """Table 5.2: the refit to five spikes at 20 Hz, which changed only eta_p to 0.05."""
        return cls.table_5_1(**{"eta_p": TABLE_5_2_REFIT_ETA_P, **overrides})


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def torque_hat(theta, omega, a_ext, eta_a, eta_p, mu_j, gamma, lmin_ratio, off_ext, cos_g, sin_g):
    """Nondimensional net torque of eq. 4.11 (scaled by L_0^2 beta_p / tau); ``cos_g``,
    ``sin_g`` are cos and sin of the gravity-zero angle theta_g."""
    s = math.sin(theta)
    c = math.cos(theta)
    L = extensor_length_hat(theta, off_ext)
    Ldot = -s * omega
    F = mu_j * active_force_hat(a_ext, eta_a, lmin_ratio, L, Ldot) + passive_force_hat(eta_p, L, Ldot)
    return -F * s - gamma * (s * cos_g - c * sin_g)


def stiffness_bound(p) -> tuple[float, float]:
    """Upper bounds (k, c) on |dT/dtheta| and |dT/domega| for choosing a stable step."""
    return 2.0 * (p["mu_j"] * p["eta_a"] + p["eta_p"]) + p["gamma"], p["mu_j"] + 1.0


# --- dimensional form (eq. 4.5) ---

@dataclass(frozen=True, kw_only=True)
class SingleMTUPhysical(DistalLink):
    """Physical single-MTU joint, CGS. Defaults: locust tibia (sec. 4.6.1) and extensor."""

    muscle: MTUParams = MTUParams(kappa_max=1320.0, beta_max=20.0, kappa_p=15.0, beta_p=5.0)


def torque_physical(q: SingleMTUPhysical, joint: JointCommon, theta, omega, a_ext):
    """Net torque [dyn cm] of eq. 4.4 for angle ``theta`` [rad] and rate ``omega`` [rad/s];
    numpy-vectorised. Lengths follow the joint's length convention."""
    mus = q.muscle
    off_ext, _ = length_offsets(math.radians(joint.theta_rest_deg), joint.length_convention)
    L = mus.L0 * (off_ext + np.cos(theta))
    r = -mus.L0 * np.sin(theta)
    F = total_force(mus, a_ext, L, r * omega)
    return F * r - 0.5 * q.m * q.g * q.l * np.sin(theta - math.radians(joint.gravity_zero_deg))
