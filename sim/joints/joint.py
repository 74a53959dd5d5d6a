"""What every joint model shares: rest angle, initial state, range of motion, gravity phase.

Angles are in degrees at the interface and radians inside the engine. The nondimensional
angular velocity is in rad per unit of nondimensional time (rad per tau).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.data.thesis import G_CGS, TIBIA_LENGTH_CM, TIBIA_MASS_G
from sim.joints.mtu import LENGTH_CONVENTIONS, LMIN_RATIO_DEFAULT
from sim.params import ParameterError, Validated, param


#: The declared range of every angle limit (stops and the valid range) [deg]: one turn either
#: way, as the initial angle's.
ANGLE_LIMIT_DEG = 360.0


def stop_rad(deg: float | None, side: int) -> float:
    """A range-of-motion stop in rad; null (no stop) is -inf (``side`` -1) or +inf (+1) inside."""
    return side * math.inf if deg is None else math.radians(deg)


@dataclass(frozen=True, kw_only=True)
class JointCommon(Validated):
    """Geometry, initial state and limits common to the single-MTU and antagonistic joints."""

    theta_rest_deg: float = param(90.0, symbol="θ_rest", unit="deg", lo=0.0, hi=180.0,
                                  doc="resting angle: muscles at resting length, joint spring relaxed")
    theta0_deg: float = param(90.0, symbol="θ_0", unit="deg", lo=-360.0, hi=360.0,
                              doc="initial joint angle")
    omega0: float = param(0.0, symbol="θ̇_0", unit="rad/τ", doc="initial angular velocity")
    lmin_ratio: float = param(LMIN_RATIO_DEFAULT, symbol="L_min/L_0", unit="1", lo=0.0, hi=1.0,
                              doc="shortest MTU length at full activation over resting length "
                                  "(not given in the thesis)")
    gravity_zero_deg: float = param(0.0, symbol="θ_g", unit="deg", lo=-360.0, hi=360.0,
                                    doc="angle where the gravity torque -γ sin(θ-θ_g) vanishes "
                                        "(0 as printed in eqs. 4.4-4.15; 90 for a tibia hanging at rest)")
    # The angle limits have finite declared ranges like every number (docs/parameters.md): a stop
    # that is not wanted is null, never infinity, and the valid range cannot be opened to
    # +-infinity, so the unbounded flag cannot be switched off (a run beyond +-360 deg is flagged).
    theta_min_deg: float | None = param(None, symbol="θ_min", unit="deg", lo=-ANGLE_LIMIT_DEG, hi=ANGLE_LIMIT_DEG,
                                        kind="float", optional=True,
                                        doc="range-of-motion stop (flexion); null for none")
    theta_max_deg: float | None = param(None, symbol="θ_max", unit="deg", lo=-ANGLE_LIMIT_DEG, hi=ANGLE_LIMIT_DEG,
                                        kind="float", optional=True,
                                        doc="range-of-motion stop (extension); null for none")
    valid_min_deg: float = param(0.0, symbol="θ_valid,min", unit="deg", lo=-ANGLE_LIMIT_DEG, hi=ANGLE_LIMIT_DEG,
                                 doc="below this angle a run is flagged unbounded (the lever "
                                     "geometry L = 1 ± cos θ folds over at 0 deg)")
    valid_max_deg: float = param(180.0, symbol="θ_valid,max", unit="deg", lo=-ANGLE_LIMIT_DEG, hi=ANGLE_LIMIT_DEG,
                                 doc="above this angle a run is flagged unbounded")
    length_convention: str = param("rest", symbol="L(θ)", choices=LENGTH_CONVENTIONS,
                                   doc="MTU length convention: rest (lengths measured from theta_rest) or "
                                       "printed (eqs. 4.4-4.15 as printed); docs/model.md")

    def __post_init__(self):
        super().__post_init__()
        if stop_rad(self.theta_min_deg, -1) >= stop_rad(self.theta_max_deg, 1):
            raise ParameterError("theta_min_deg", "must be below theta_max_deg")
        if self.valid_min_deg >= self.valid_max_deg:
            raise ParameterError("valid_min_deg", "must be below valid_max_deg")


@dataclass(frozen=True, kw_only=True)
class DistalLink(Validated):
    """The moving segment of a dimensional joint (CGS): a uniform rod about one end.
    Defaults: the locust tibia of section 4.6.1."""

    m: float = param(TIBIA_MASS_G, symbol="m", unit="g", lo=0.0,
                     doc=f"distal link mass (locust tibia {TIBIA_MASS_G * 1e3:g} mg)")
    l: float = param(TIBIA_LENGTH_CM, symbol="l", unit="cm", lo=0.0, lo_open=True, doc="distal link length")
    J: float | None = param(None, symbol="J", unit="g cm^2", lo=0.0, lo_open=True, kind="float", optional=True,
                            doc="moment of inertia about the joint; null means m l^2 / 3 (uniform rod)")
    g: float = param(G_CGS, symbol="g", unit="cm/s^2", lo=0.0, doc="gravitational acceleration")

    def __post_init__(self):
        super().__post_init__()  # m, l within their declared ranges: m l^2 / 3 is finite
        if self.J is None:
            if self.m == 0:
                raise ParameterError("m", "must be > 0 g unless J is given: the inertia m l^2 / 3 would be 0")
            object.__setattr__(self, "J", self.m * self.l * self.l / 3.0)
