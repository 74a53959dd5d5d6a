"""The beetle's metrics (chapter 7), each measured on one recorded run
(:class:`sim.bodies.beetle_engine.BeetleRun`): the right-hind leg's tracking over the steady
state (after the first 2 s, or half the run), the body's path and tilt, and the gait."""

from __future__ import annotations

import numpy as np

from sim.bodies import gait_analysis as gait
from sim.bodies import torque_budget
from sim.bodies.beetle_body import JOINTS, LEGS
from sim.contract import Metric

_RH = LEGS.index("R3")


def _rh(run, joint: int, which: str) -> np.ndarray:
    """The right-hind leg's steady angles (``q_deg``) or targets (``target_deg``) of one joint [deg]."""
    return getattr(run, which)[gait.steady_state(run.t), _RH, joint]


def cfe_rmse(run, ctx=None) -> float:
    err = _rh(run, 1, "q_deg") - _rh(run, 1, "target_deg")
    return float(np.sqrt(np.mean(err ** 2))) if err.size else float("nan")


def p2p_ratio(run, ctx=None) -> float:
    target = _rh(run, 1, "target_deg")
    if not target.size:
        return float("nan")
    p2p_t = np.ptp(target)
    return float(np.ptp(_rh(run, 1, "q_deg")) / p2p_t) if p2p_t > 0 else float("nan")


def mean_speed(run, ctx=None) -> float:
    """Speed of the abdomen's centre in the horizontal plane over 0.1 s windows
    (:func:`sim.bodies.gait_analysis.horizontal_steps`)."""
    steps, interval = gait.horizontal_steps(run.t, run.abdomen_path)
    return float(np.nanmean(steps / interval)) if steps.size else 0.0


def feti_p2p(run, ctx=None) -> float:
    q = _rh(run, 2, "q_deg")
    return float(np.ptp(q)) if q.size else float("nan")


def max_tilt(run, ctx=None) -> float:
    return float(np.degrees(np.arccos(np.clip(run.up[:, 2], -1, 1))).max())


def budget_shares(run) -> dict | None:
    """Each joint's torque-budget shares over the steady state, ``{"R3_CFe": {part: share}}``
    (:func:`sim.bodies.torque_budget.shares`: RMS of the part over the sum of the parts' RMS,
    every part but the inertia; the shares of a joint sum to 1); None without a budget."""
    if run.budget is None:
        return None
    x = torque_budget.shares(run.budget, gait.steady_state(run.t))  # (parts, 6, 3)
    return {f"{leg}_{j}": {p: float(x[i, a, b]) for i, p in enumerate(torque_budget.SHARE_PARTS)}
            for a, leg in enumerate(LEGS) for b, j in enumerate(JOINTS)}


def self_contact_shares(run) -> dict | None:
    """Per self-contact pair ``"<geom1>|<geom2>"`` (ground excluded, names sorted), the
    fraction of the steady state's records in which it touches; only pairs above 0; None
    without a record of the contacts."""
    if run.self_contacts is None:
        return None
    steady = gait.steady_state(run.t)
    out = {k: float(np.mean(v[steady])) if steady.any() else 0.0 for k, v in run.self_contacts.items()}
    return {k: v for k, v in out.items() if v > 0}


def self_contact_fraction(run, ctx=None) -> float:
    """Fraction of the steady state's records with any leg-leg or leg-body contact (NaN
    without a record of the contacts)."""
    if run.self_contacts is None:
        return float("nan")
    steady = gait.steady_state(run.t)
    if not steady.any():
        return float("nan")
    if not run.self_contacts:
        return 0.0
    return float(np.mean(np.any(np.stack(list(run.self_contacts.values()))[:, steady], axis=0)))


def _rh_cfe_share(part: str):
    i = torque_budget.SHARE_PARTS.index(part)

    def of_run(run, ctx=None) -> float:
        if run.budget is None:
            return float("nan")
        return float(torque_budget.shares(run.budget, gait.steady_state(run.t))[i, _RH, 1])
    return of_run


#: The metrics that need a run's torque budget and self-contacts (``budget=True`` of the
#: engines: one more forward pass per cell and record), so a sweep measures them only when
#: it maps one (``Metric.on_demand``).
BUDGET_METRICS = ("self_contact_fraction",) + tuple(f"rh_cfe_share_{p}" for p in torque_budget.SHARE_PARTS)

METRICS = (
    Metric(name="cfe_rmse_deg", symbol="ε_CFe", unit="deg", description="right-hind CFe tracking RMSE",
           of_run=cfe_rmse),
    Metric(name="p2p_ratio", symbol="P2P/P2P_target", unit="1",
           description="right-hind CFe amplitude over target amplitude", of_run=p2p_ratio),
    Metric(name="mean_speed_cm_s", symbol="v̄", unit="cm/s", description="mean horizontal speed of the abdomen",
           of_run=mean_speed),
    Metric(name="forward_distance_cm", symbol="d_fwd", unit="cm", description="thorax displacement along +x",
           of_run=lambda r, ctx=None: float(r.path[-1, 0] - r.path[0, 0])),
    Metric(name="min_thorax_height_cm", symbol="z_min", unit="cm", description="lowest thorax height",
           of_run=lambda r, ctx=None: float(r.path[:, 2].min())),
    Metric(name="max_tilt_deg", symbol="tilt_max", unit="deg", description="largest tilt of the body from upright",
           of_run=max_tilt),
    Metric(name="lateral_drift_cm", symbol="d_lat", unit="cm", description="thorax displacement along y",
           of_run=lambda r, ctx=None: float(r.path[-1, 1] - r.path[0, 1])),
    Metric(name="feti_p2p_deg", symbol="θ_p2p,FeTi", unit="deg", description="right-hind FeTi peak-to-peak amplitude",
           of_run=feti_p2p),
    Metric(name="tripod_index", symbol="TCI", unit="1",
           description="tripod coordination: mean cos(phase - tripod phase) of the legs, 1 perfect",
           of_run=lambda r, ctx=None: gait.tripod_index(gait.leg_phases(r.t, r.stance, r.f_hz))),
    Metric(name="stride_length_cm", symbol="λ", unit="cm", description="thorax displacement per stride",
           of_run=lambda r, ctx=None: gait.stride_length(r.t, r.f_hz, r.path)),
    Metric(name="heading_drift_deg", symbol="Δψ", unit="deg", description="change of the body's heading, + to the left",
           of_run=lambda r, ctx=None: gait.heading_drift(r.t, r.heading)),
    Metric(name="self_contact_fraction", symbol="f_self", unit="1",
           description="fraction of the steady walk with any leg-leg or leg-body contact", of_run=self_contact_fraction,
           on_demand=True),
    *(Metric(name=f"rh_cfe_share_{p}", symbol=f"s_{p}", unit="1",
             description=f"right-hind CFe: share of the {p} torque in the joint's torque budget (RMS over the sum "
                         f"of the parts' RMS)", of_run=_rh_cfe_share(p), on_demand=True)
      for p in torque_budget.SHARE_PARTS),
)


def record(run, total_mass_g: float) -> dict:
    """Everything a run reports: every metric by name, the body's total mass [g], the thorax
    path's straightness (net over travelled horizontal distance) and, per leg, the duty factor,
    the phase relative to L1 [deg] and each joint's tracking RMSE [deg]; with a torque budget,
    its shares per joint (``torque_budget_share``, :func:`budget_shares`) and the self-contacts
    (``self_contacts``, :func:`self_contact_shares`)."""
    out = {"total_mass_g": total_mass_g, **{m.name: m.of_run(run) for m in METRICS},
           "straightness": gait.straightness(run.t, run.path),
           "duty_factor": gait.duty_factors(run.t, run.stance),
           "phase_deg": gait.leg_phases(run.t, run.stance, run.f_hz),
           "joint_rmse_deg": gait.joint_rmse(run.t, run.q_deg, run.target_deg)}
    if run.budget is not None:
        out["torque_budget_share"] = budget_shares(run)
        out["self_contacts"] = self_contact_shares(run)
    return out
