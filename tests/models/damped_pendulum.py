"""A toy model in one module, to show that a model describes itself: a damped pendulum
theta'' = -2 zeta omega_0 theta' - omega_0^2 sin(theta) (time in s, angles from hanging).

Nothing else in the project names it: ``IJL_MODELS=damped_pendulum`` (with this folder on
``PYTHONPATH``) adds it to the registry, and the API, the CLI, sweeps and the dashboard take
it from its :class:`~sim.contract.ModelSpec`."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.contract import CellBatch, CellResults, CellRunner, Metric, ModelSpec, StimulusKind, settled
from sim.flags import NONFINITE, OK
from sim.joints.stimuli import NoStimulus
from sim.params import Validated, infos, param
from sim.results import RunResult


@dataclass(frozen=True, kw_only=True)
class PendulumParams(Validated):
    omega0: float = param(6.0, symbol="ω_0", unit="rad/s", lo=0.0, lo_open=True, hi=1e3, doc="natural frequency")
    zeta: float = param(0.1, symbol="ζ", unit="1", lo=0.0, hi=100.0, doc="damping ratio")
    theta0_deg: float = param(30.0, symbol="θ_0", unit="deg", lo=-180.0, hi=180.0, doc="initial angle")


@dataclass(frozen=True, kw_only=True)
class PendulumOptions(Validated):
    dt_out: float = param(1e-3, symbol="Δt", unit="s", lo=0.0, lo_open=True, hi=0.1, doc="step and output interval")


@dataclass(frozen=True)
class Trajectories:
    t: np.ndarray
    theta: np.ndarray  # (n, T) [rad]
    omega: np.ndarray
    flags: np.ndarray


def simulate(params: dict, n: int, duration: float, dt: float) -> Trajectories:
    """Classic RK4 over ``n`` pendulums at once (parameters scalar or arrays of ``n``)."""
    p = {k: np.broadcast_to(np.asarray(params.get(k, i.default), dtype=float), (n,))
         for k, i in infos(PendulumParams).items()}
    w0, z = p["omega0"], p["zeta"]
    steps = int(round(duration / dt))
    t = np.arange(steps + 1) * dt
    th = np.empty((n, steps + 1))
    om = np.empty((n, steps + 1))
    th[:, 0], om[:, 0] = np.radians(p["theta0_deg"]), 0.0

    def f(x, v):
        return v, -2.0 * z * w0 * v - w0 ** 2 * np.sin(x)
    for i in range(steps):
        x, v = th[:, i], om[:, i]
        k1 = f(x, v)
        k2 = f(x + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1])
        k3 = f(x + 0.5 * dt * k2[0], v + 0.5 * dt * k2[1])
        k4 = f(x + dt * k3[0], v + dt * k3[1])
        th[:, i + 1] = x + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        om[:, i + 1] = v + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    flags = np.where(np.all(np.isfinite(th), axis=1), OK, NONFINITE)
    return Trajectories(t=t, theta=th, omega=om, flags=flags)


def _ok(v):
    return v, np.full(len(v), OK)


METRICS = (
    Metric(name="theta_final", symbol="θ_final", unit="deg", description="angle at the end of the run",
           compute=lambda tr, s, c: _ok(np.degrees(tr.theta[:, -1]))),
    Metric(name="swing_deg", symbol="θ_swing", unit="deg", description="largest minus smallest angle",
           compute=lambda tr, s, c: _ok(np.degrees(np.ptp(tr.theta, axis=1)))),
)


def _run_cells(batch: CellBatch) -> CellResults:
    tr = simulate(batch.params, batch.n, batch.duration, batch.options.dt_out)
    got = {m.name: settled(*m.compute(tr, batch.stimulus, batch.context), tr.flags)
           for m in METRICS if m.name in batch.metrics}
    return CellResults(values={k: v for k, (v, _) in got.items()}, flags={k: f for k, (_, f) in got.items()})


def _run(params: dict, stimulus, duration: float, options: PendulumOptions) -> RunResult:
    tr = simulate(params, 1, duration, options.dt_out)
    used = {**{k: i.default for k, i in infos(PendulumParams).items()}, **params}
    zero = np.zeros_like(tr.t)
    return RunResult(model="damped_pendulum", time_unit="s", t=tr.t, flag=int(tr.flags[0]), params=used,
                     theta=tr.theta[0], omega=tr.omega[0], a_fl=zero, a_ext=zero)


SPEC = ModelSpec(
    name="damped_pendulum", description="a damped pendulum (a toy model from one module)", kind="dimensional",
    time_unit="s", params=infos(PendulumParams), options=PendulumOptions, run=_run,
    build=lambda p: PendulumParams(**p), stimulus_kinds={"none": StimulusKind.of(NoStimulus)},
    default_stimulus={"kind": "none"}, default_duration=2.0, metrics=METRICS, sweep_chunk=64,
    run_cells=CellRunner(METRICS, _run_cells), batched=True,
    sweep_example={"axes": [{"name": "omega0", "start": 1.0, "stop": 20.0, "count": 6, "scale": "log"},
                            {"name": "zeta", "start": 0.0, "stop": 1.0, "count": 5, "scale": "linear"}],
                   "metric": "swing_deg", "stimulus": {"kind": "none"}, "duration": 2.0})

