"""The MuJoCo locust femur-tibia joint as the contract describes it (``locust_joint``): its
flat parameters (:func:`sim.bodies.locust.parameter_infos`), the Ache-Matheson protocols as
its own stimulus kind, and its metrics, each measured on one recorded run."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim import flags
from sim.bodies import locust, torque_budget
from sim.bodies.replay import ReplayOptions
from sim.bodies.timestep import mujoco_steps
from sim.contract import CellBatch, Metric, MetricContext, ModelSpec, StimulusKind, measured_runs
from sim.joints import measures, stimuli
from sim.joints.mtu import SIGMA_READING
from sim.results import RunResult


@dataclass(frozen=True)
class CellRun:
    """One sweep cell's run with the options it ran under (tau_relax needs theta0)."""

    run: locust.PhysicsRun
    options: locust.PhysicsJointOptions

    @property
    def warnings(self) -> int:
        return self.run.warnings


def _tau_relax(c: CellRun, ctx: MetricContext) -> float:
    """From the peak to 1/e of the peak deviation from the initial angle (section 5.3.1) [s]."""
    tau, _ = measures.tau_relax(c.run.t, c.run.theta, math.radians(c.options.theta0_deg), start="peak")
    return float(tau[0])


METRICS = (
    Metric(name="theta_peak", symbol="θ_peak", unit="deg", description="largest joint angle",
           iso_option="target_peak_deg", of_run=lambda c, ctx: measures.theta_peak(c.run.t, c.run.theta)[0]),
    Metric(name="peak_velocity", symbol="|ω|_max", unit="deg/{t}", description="largest angular speed",
           of_run=lambda c, ctx: measures.peak_velocity(c.run.t, c.run.omega)[0]),
    Metric(name="tau_relax", symbol="τ_relax", unit="{t}",
           description="time for the deviation from the reference angle to fall to 1/e", of_run=_tau_relax),
    Metric(name="theta_final", symbol="θ_final", unit="deg", description="angle at the end of the run",
           of_run=lambda c, ctx: math.degrees(c.run.theta[-1])),
    Metric(name="rmse", symbol="ε", unit="deg", description="RMSE against a reference trace (eq. 5.1)",
           of_run=lambda c, ctx: measures.rmse(c.run.t, c.run.theta, *ctx.trace)[0], needs_trace=True),
)


def _simulate_cells(batch: CellBatch) -> list[CellRun]:
    """One physics run per cell. Cells of a (kappa_pass, beta_pass) map share their geometry:
    compile once, then set the joint's stiffness and damping in place."""
    out = []
    compiled: dict = {}
    for i in range(batch.n):
        joint, opts = locust.from_flat(batch.cell(i))
        key = (opts, joint.tibia_length, joint.tibia_mass)
        if key not in compiled:
            compiled[key] = locust.compile_model(joint, opts)
        m = compiled[key]
        m.jnt_stiffness[0] = joint.kappa_pass_cgs
        m.dof_damping[0] = joint.beta_pass_cgs
        run = locust.simulate(joint, batch.stimulus.resolve(joint.activation), batch.duration, opts, model=m)
        out.append(CellRun(run, opts))
    return out


def _run(params: dict, stimulus, duration: float, options: ReplayOptions) -> RunResult:
    joint, opts = locust.from_flat(params)
    run = locust.simulate(joint, stimulus, duration, opts, replay_fps=options.replay_fps, budget=True)
    flag = flags.of_physics(bool(np.all(np.isfinite(run.theta))), run.warnings)
    used = {**{k: v for k, v in joint.as_dict().items() if k != "activation"},
            **joint.activation.as_dict(), **opts.as_dict()}
    return RunResult(model="locust_joint", time_unit="s", t=run.t, flag=flag, params=used, theta=run.theta,
                     omega=run.omega, a_fl=np.zeros_like(run.a), a_ext=run.a, torque=run.torque,
                     torque_unit="dyn cm", deactivation_rate=run.g_a, mujoco_warnings=run.warnings, replay=run.replay,
                     torque_budget={k: v[:, None] for k, v in run.budget.items()},
                     torque_budget_words=torque_budget.PART_WORDS,
                     metrics={"torque_budget_share": {"FeTi": budget_shares(run)}})


def budget_shares(run: locust.PhysicsRun) -> dict[str, float]:
    """The joint's torque-budget shares over the whole run (a transient response has no steady
    state): RMS of each part over the sum of the parts' RMS (:func:`sim.bodies.torque_budget.shares`)."""
    from sim.bodies import torque_budget
    x = torque_budget.shares(run.budget, np.ones(len(run.t), dtype=bool))
    return {p: float(x[i]) for i, p in enumerate(torque_budget.SHARE_PARTS)}


def _axis(name, start, stop, count):
    return {"name": name, "start": start, "stop": stop, "count": count, "scale": "log"}


SPEC = ModelSpec(
    name="locust_joint", description="MuJoCo locust femur-tibia joint driven by the extensor MTU (sec. 4.6, 5.3)",
    kind="mujoco", time_unit="s", params=locust.parameter_infos(), options=ReplayOptions, run=_run,
    build=locust.from_flat, stimulus_kinds={"protocol": StimulusKind.of(locust.Protocol), **stimuli.kinds()},
    default_stimulus={"kind": "protocol"}, default_duration=1.0, has_replay=True, body_word="joint", metrics=METRICS,
    sweep_chunk=16, run_cells=measured_runs(_simulate_cells, METRICS), costly=True, sweep_stimuli=("protocol",),
    steps=mujoco_steps, step_params=("timestep",), protocols=tuple(locust.PROTOCOLS), readings=(SIGMA_READING,),
    # docs/benchmarks.md (`--physics`): the Fig. 5.9 map, 1600 cells of 1 s, 10.66 s on 2 worker
    # processes [s per simulated s of one cell, on one]
    cell_cost_s={1: 2 * 10.66 / 1600},
    run_example={"stimulus": {"kind": "protocol", "name": "spikes_5_at_20hz", "drive": "activation"},
                 "duration": 1, "options": {"replay_fps": 30}},
    sweep_example={"axes": [_axis("kappa_pass", 1e-4, 100.0, 8), _axis("beta_pass", 1e-3, 10.0, 8)],
                   "metric": "theta_peak", "stimulus": {"kind": "protocol"}, "duration": 1.0})


def run_metrics(run: locust.PhysicsRun, o: locust.PhysicsJointOptions, trace=None) -> dict:
    """Every metric of one run by name (rmse only with a reference ``trace``: t [s], theta [deg])."""
    ctx = MetricContext(model=SPEC.name, trace=trace)
    return {m.name: float(m.of_run(CellRun(run, o), ctx)) for m in METRICS if trace is not None or not m.needs_trace}
