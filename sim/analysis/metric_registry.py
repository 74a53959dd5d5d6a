"""What a sweep can map: one :class:`Metric` per quantity, with its symbol, unit, description
and the function that computes it, grouped by the kind of model that yields it.

Engine models (nondimensional joints) compute a metric from a batch of trajectories
(:attr:`Metric.compute`); the MuJoCo bodies measure every metric of a run at once (the
locust joint's :func:`sim.bodies.locust.run_metrics`, the beetle's run metrics) and a
metric is read from that record by name. The model registry (:mod:`sim.models`) names
each model's metrics; nothing else lists them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.analysis import metrics
from sim.joints.engine import OK, passive_equilibrium
from sim.params import ParameterError, Validated, param


@dataclass(frozen=True, kw_only=True)
class MetricOptions(Validated):
    """Options of the metrics (unset: these defaults)."""

    reference: str = param("equilibrium", symbol="θ_ref", choices=("equilibrium", "rest", "initial"),
                           doc="tau_relax: the angle relaxed to (passive equilibrium, theta_rest or the "
                               "initial angle)")
    start: str = param("initial", symbol="t_0", choices=("initial", "peak"),
                       doc="tau_relax: measured from t = 0 or from the peak")
    mode: str = param("first", symbol="mode", choices=("first", "settle"),
                      doc="tau_relax: the first 1/e crossing, or the last (settled)")
    cycles: int = param(2, symbol="n_cyc", lo=1, hi=1000, doc="theta_p2p: periods measured at the end")
    target_peak_deg: float | None = param(None, symbol="θ_target", unit="deg", optional=True, kind="float",
                                          doc="theta_peak: level of the equal-peak iso line [deg]")


@dataclass(frozen=True)
class MetricContext:
    """What an engine metric may need besides the trajectories."""

    model: str
    options: MetricOptions
    trace: tuple[np.ndarray, np.ndarray] | None = None  # (t, theta [deg]) of the rmse


@dataclass(frozen=True, kw_only=True)
class Metric:
    """One mappable quantity. ``unit`` may hold ``{t}``, the model's time unit (τ or s)."""

    name: str
    symbol: str
    unit: str
    description: str
    compute: Callable | None = None  # (trajectories, stimulus, MetricContext) -> (values, flags)
    needs: str = ""  # "sine" (measured per period of a stimulus with f_hat) or "trace" (a reference trajectory)

    def unit_in(self, time_unit: str) -> str:
        return self.unit.replace("{t}", "τ" if time_unit == "tau" else time_unit)

    def public(self, time_unit: str) -> dict:
        return {"name": self.name, "symbol": self.symbol, "unit": self.unit_in(time_unit),
                "description": self.description, "needs": self.needs or None}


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
    return metrics.tau_relax(tr.t, tr.theta, r, start=ctx.options.start, mode=ctx.options.mode)


def _p2p(which: int):
    def compute(tr, stimulus, ctx: MetricContext):
        n = tr.theta.shape[0]
        period = 1.0 / np.broadcast_to(np.asarray(stimulus.f_hat, dtype=float), (n,))
        out = metrics.theta_p2p(tr.t, tr.theta, period, cycles=ctx.options.cycles)
        return out[which], out[3]
    return compute


def _rmse(tr, stimulus, ctx: MetricContext):
    if ctx.trace is None:
        raise ParameterError("metric_options.trace", "rmse needs a reference trace {t, theta_deg}")
    return _ok(metrics.rmse(tr.t, tr.theta, *ctx.trace))


THETA_PEAK = Metric(name="theta_peak", symbol="θ_peak", unit="deg", description="largest joint angle",
                    compute=lambda tr, s, c: _ok(metrics.theta_peak(tr.t, tr.theta)))
PEAK_VELOCITY = Metric(name="peak_velocity", symbol="|ω|_max", unit="deg/{t}",
                       description="largest angular speed",
                       compute=lambda tr, s, c: _ok(metrics.peak_velocity(tr.t, tr.omega)))
TAU_RELAX = Metric(name="tau_relax", symbol="τ_relax", unit="{t}",
                   description="time for the deviation from the reference angle to fall to 1/e",
                   compute=_tau_relax)
THETA_FINAL = Metric(name="theta_final", symbol="θ_final", unit="deg", description="angle at the end of the run",
                     compute=lambda tr, s, c: _ok(np.degrees(tr.theta[:, -1])))
RMSE = Metric(name="rmse", symbol="ε", unit="deg", description="RMSE against a reference trace (eq. 5.1)",
              compute=_rmse, needs="trace")
THETA_P2P = Metric(name="theta_p2p", symbol="θ_p2p", unit="deg",
                   description="peak-to-peak amplitude over the last cycles", compute=_p2p(0), needs="sine")
THETA_EXT = Metric(name="theta_ext", symbol="θ_ext", unit="deg", description="most extended angle over the last cycles",
                   compute=_p2p(1), needs="sine")
THETA_FL = Metric(name="theta_fl", symbol="θ_fl", unit="deg", description="most flexed angle over the last cycles",
                  compute=_p2p(2), needs="sine")

ENGINE = (THETA_P2P, THETA_PEAK, PEAK_VELOCITY, TAU_RELAX, THETA_EXT, THETA_FL, THETA_FINAL, RMSE)
#: The locust joint measures these per run (sim.bodies.locust.run_metrics); tau_relax from the peak.
LOCUST = (THETA_PEAK, PEAK_VELOCITY, TAU_RELAX, THETA_FINAL, RMSE)


def _beetle(name, symbol, unit, description):
    return Metric(name=name, symbol=symbol, unit=unit, description=description)


#: The beetle measures these per run (sim.bodies.beetle): right-hind leg, after the first 2 s.
BEETLE = (
    _beetle("cfe_rmse_deg", "ε_CFe", "deg", "right-hind CFe tracking RMSE"),
    _beetle("p2p_ratio", "P2P/P2P_target", "1", "right-hind CFe amplitude over target amplitude"),
    _beetle("mean_speed_cm_s", "v̄", "cm/s", "mean horizontal speed of the abdomen"),
    _beetle("forward_distance_cm", "d_fwd", "cm", "thorax displacement along +x"),
    _beetle("min_thorax_height_cm", "z_min", "cm", "lowest thorax height"),
    _beetle("max_tilt_deg", "tilt_max", "deg", "largest tilt of the body from upright"),
    _beetle("lateral_drift_cm", "d_lat", "cm", "thorax displacement along y"),
    _beetle("feti_p2p_deg", "θ_p2p,FeTi", "deg", "right-hind FeTi peak-to-peak amplitude"),
    _beetle("tripod_index", "TCI", "1", "tripod coordination: mean cos(phase - tripod phase) of the legs, 1 perfect"),
    _beetle("stride_length_cm", "λ", "cm", "thorax displacement per stride"),
    _beetle("heading_drift_deg", "Δψ", "deg", "change of the body's heading, + to the left"),
)

ALL: dict[str, Metric] = {m.name: m for m in ENGINE + LOCUST + BEETLE}
