"""The metrics of the engine's joint models (chapters 5 and 6), each computed over a batch of
trajectories (:class:`sim.joints.engine.Trajectories`) by :mod:`sim.joints.measures`."""

from __future__ import annotations

import numpy as np

from sim.contract import Metric, MetricContext
from sim.flags import OK
from sim.joints import measures
from sim.joints.engine import passive_equilibrium
from sim.params import ParameterError


def _ok(v):
    return v, np.full(np.shape(v)[0], OK)


def _tau_relax(tr, stimulus, ctx: MetricContext):
    ref = ctx.options.reference
    if ref == "equilibrium":
        r = passive_equilibrium(ctx.model, tr.params)
    elif ref == "rest":
        r = np.radians(tr.params["theta_rest_deg"])
    else:
        r = tr.theta[:, 0]
    return measures.tau_relax(tr.t, tr.theta, r, start=ctx.options.start, mode=ctx.options.mode)


def _p2p(which: int):
    def compute(tr, stimulus, ctx: MetricContext):
        n = tr.theta.shape[0]
        period = 1.0 / np.broadcast_to(np.asarray(stimulus.f_hat, dtype=float), (n,))
        out = measures.theta_p2p(tr.t, tr.theta, period, cycles=ctx.options.cycles)
        return out[which], out[3]
    return compute


def _rmse(tr, stimulus, ctx: MetricContext):
    if ctx.trace is None:
        raise ParameterError("metric_options.trace", "rmse needs a reference trace {t, theta_deg}")
    return _ok(measures.rmse(tr.t, tr.theta, *ctx.trace))


THETA_PEAK = Metric(name="theta_peak", symbol="θ_peak", unit="deg", description="largest joint angle",
                    iso_option="target_peak_deg", compute=lambda tr, s, c: _ok(measures.theta_peak(tr.t, tr.theta)))
PEAK_VELOCITY = Metric(name="peak_velocity", symbol="|ω|_max", unit="deg/{t}",
                       description="largest angular speed",
                       compute=lambda tr, s, c: _ok(measures.peak_velocity(tr.t, tr.omega)))
TAU_RELAX = Metric(name="tau_relax", symbol="τ_relax", unit="{t}",
                   description="time for the deviation from the reference angle to fall to 1/e",
                   compute=_tau_relax)
THETA_FINAL = Metric(name="theta_final", symbol="θ_final", unit="deg", description="angle at the end of the run",
                     compute=lambda tr, s, c: _ok(np.degrees(tr.theta[:, -1])))
RMSE = Metric(name="rmse", symbol="ε", unit="deg", description="RMSE against a reference trace (eq. 5.1)",
              compute=_rmse, needs_trace=True)
THETA_P2P = Metric(name="theta_p2p", symbol="θ_p2p", unit="deg",
                   description="peak-to-peak amplitude over the last cycles", compute=_p2p(0), needs_param="f_hat")
THETA_EXT = Metric(name="theta_ext", symbol="θ_ext", unit="deg", description="most extended angle over the last cycles",
                   compute=_p2p(1), needs_param="f_hat")
THETA_FL = Metric(name="theta_fl", symbol="θ_fl", unit="deg", description="most flexed angle over the last cycles",
                  compute=_p2p(2), needs_param="f_hat")

ENGINE = (THETA_P2P, THETA_PEAK, PEAK_VELOCITY, TAU_RELAX, THETA_EXT, THETA_FL, THETA_FINAL, RMSE)
