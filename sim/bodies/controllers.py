"""Controllers and gaits for the beetle (sec. 7.2.3), kept apart from the body model.

* :func:`shaped_sine` - the tanh-shaped sinusoid of the walking targets (dwells near its
  extremes);
* :class:`TripodGait` - joint targets for a tripod: L1, R2, L3 in phase, R1, L2, R3 in
  anti-phase; ThC protracts in swing and retracts in stance, CFe lifts the leg in swing
  (leading ThC by a quarter cycle) and presses it down in stance, FeTi held extended;
* :class:`PDMuscleController` - turns tracking error and velocity into anti-phase
  activations of each joint's MTU pair (one up, the other down), low-pass filtered.

Angles are joint angles [rad] from the rest posture; gains in 1/rad and s/rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.bodies.beetle_body import JOINTS, LEGS
from sim.params import Validated, param

TRIPOD_PHASE = {"L1": 0.0, "R2": 0.0, "L3": 0.0, "R1": math.pi, "L2": math.pi, "R3": math.pi}


def shaped_sine(phase, sharpness: float):
    """tanh(k sin(phase)) / tanh(k): a sinusoid that dwells near +-1 for k > 0 (k -> 0: sine)."""
    if sharpness <= 1e-6:
        return np.sin(phase)
    return np.tanh(sharpness * np.sin(phase)) / math.tanh(sharpness)


@dataclass(frozen=True, kw_only=True)
class TripodGait(Validated):
    """Tripod joint targets. Amplitudes [deg] are chosen so the body stays nearly upright
    (docs/model.md, "Gait")."""

    f_hz: float = param(1.2, symbol="f", unit="Hz", lo=0.0, hi=50.0, doc="stride frequency (sec. 7.2.3)")
    thc_amp_deg: float = param(18.0, symbol="A_ThC", unit="deg", lo=0.0, hi=60.0,
                               doc="protraction-retraction amplitude")
    cfe_lift_deg: float = param(20.0, symbol="A_CFe", unit="deg", lo=0.0, hi=45.0,
                                doc="elevation in swing")
    cfe_press_deg: float = param(6.0, symbol="D_CFe", unit="deg", lo=0.0, hi=45.0,
                                 doc="depression in stance (support)")
    feti_deg: float = param(0.0, symbol="θ_FeTi", unit="deg", lo=-80.0, hi=80.0,
                            doc="static FeTi target (tibias held extended)")
    feti_swing_deg: float = param(0.0, symbol="A_FeTi", unit="deg", lo=0.0, hi=80.0,
                                  doc="FeTi flexion in swing, peak to peak (walking: 0; the fixed-body "
                                      "targets of sec. 7.2.2: 17, the excursion the thesis cites)")
    sharpness: float = param(1.5, symbol="k", unit="1", lo=0.0, hi=20.0, doc="tanh shaping of the sinusoids")
    ramp_s: float = param(0.5, symbol="t_ramp", unit="s", lo=0.0, doc="amplitudes ramp up over this time")

    def targets(self, t: float) -> np.ndarray:
        """(6 legs x 3 joints) target angles [rad] at time ``t`` [s], legs in LEGS order."""
        ramp = 1.0 if self.ramp_s <= 0 else min(1.0, t / self.ramp_s)
        ph = 2 * math.pi * self.f_hz * t + _PHASES
        out = np.empty((len(LEGS), len(JOINTS)))
        out[:, 0] = ramp * math.radians(self.thc_amp_deg) * shaped_sine(ph, self.sharpness)
        lift = shaped_sine(ph + math.pi / 2, self.sharpness)
        out[:, 1] = ramp * np.radians(self.cfe_lift_deg * np.maximum(lift, 0.0)
                                      + self.cfe_press_deg * np.minimum(lift, 0.0))
        out[:, 2] = np.radians(self.feti_deg - ramp * self.feti_swing_deg * np.maximum(lift, 0.0))
        return out


_PHASES = np.array([TRIPOD_PHASE[leg] for leg in LEGS])


#: The proportional gains (ThC, CFe, FeTi) [1/rad] per MTU length reading: the output of the
#: tuning procedure (:func:`sim.bodies.controller_tuning.tune`, docs/model.md §10: Fig. 7.4's
#: ramps, per joint the smallest K_p of its grid whose settled error and overshoot stay within
#: 2 % of the step) at the committed L_min/L_0; a test reruns it and compares. Printed lengths
#: converge at (4, 5, 4); rest lengths converge at no K_p of the grid, so the procedure's
#: fallback (the smallest settled error) gives the grid's largest, 25.
TUNED_KP = {"rest": (25.0, 25.0, 25.0), "printed": (4.0, 5.0, 4.0)}


@dataclass(frozen=True, kw_only=True)
class PDMuscleController(Validated):
    """PD control of an antagonistic MTU pair per joint (sec. 7.2.3, Fig. 7.4).

    u = alpha (K_p e - K_d dq/dt) with e = target - q; the extensor-side muscle (protractor,
    levator, extensor) gets a0 + u and its antagonist a0 - u, clipped to [0, 1], each
    approaching that value with time constant tau_filter."""

    alpha: float = param(1.0, symbol="α", unit="1", lo=0.0, doc="global gain scale")
    kp_thc: float | None = param(None, symbol="K_p,ThC", unit="1/rad", lo=0.0, kind="float", optional=True,
                                 doc="ThC proportional gain; null: tuned for the length reading (docs/model.md §10)")
    kp_cfe: float | None = param(None, symbol="K_p,CFe", unit="1/rad", lo=0.0, kind="float", optional=True,
                                 doc="CFe proportional gain; null: tuned for the length reading")
    kp_feti: float | None = param(None, symbol="K_p,FeTi", unit="1/rad", lo=0.0, kind="float", optional=True,
                                  doc="FeTi proportional gain; null: tuned for the length reading")
    kd_thc: float = param(0.02, symbol="K_d,ThC", unit="s/rad", lo=0.0, doc="ThC derivative gain")
    kd_cfe: float = param(0.02, symbol="K_d,CFe", unit="s/rad", lo=0.0, doc="CFe derivative gain")
    kd_feti: float = param(0.02, symbol="K_d,FeTi", unit="s/rad", lo=0.0, doc="FeTi derivative gain")
    a0: float = param(0.05, symbol="A_0", unit="1", lo=0.0, hi=1.0, doc="baseline co-activation")
    tau_filter: float = param(0.01, symbol="τ_f", unit="s", lo=0.0, doc="activation low-pass time constant")

    def proportional(self, length_convention: str = "rest") -> tuple[float, float, float]:
        """(K_p,ThC, K_p,CFe, K_p,FeTi) [1/rad]: those set, the others tuned for the reading."""
        tuned = TUNED_KP[length_convention]
        return tuple(t if k is None else k for k, t in zip((self.kp_thc, self.kp_cfe, self.kp_feti), tuned))

    def gains(self, length_convention: str = "rest") -> tuple[np.ndarray, np.ndarray]:
        kp = self.alpha * np.array(self.proportional(length_convention))
        kd = self.alpha * np.array([self.kd_thc, self.kd_cfe, self.kd_feti])
        return np.tile(kp, len(LEGS)), np.tile(kd, len(LEGS))

    def step(self, state, q, qdot, target, dt, kp, kd):
        """Update ``state`` = (a_fl, a_ext) arrays in place from joint angles, rates, targets."""
        u = kp * (target - q) - kd * qdot
        goal_ext = np.clip(self.a0 + u, 0.0, 1.0)
        goal_fl = np.clip(self.a0 - u, 0.0, 1.0)
        w = 1.0 if self.tau_filter <= 0 else min(1.0, dt / self.tau_filter)
        state[0] += w * (goal_fl - state[0])
        state[1] += w * (goal_ext - state[1])
        return state
