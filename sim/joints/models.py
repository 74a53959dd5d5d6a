"""The joint models as the contract describes them (:class:`sim.contract.ModelSpec`):
``single_mtu`` and ``antagonistic`` (nondimensional, the JIT engine; time in tau) and their
dimensional twins ``single_mtu_dimensional`` and ``antagonistic_dimensional`` (CGS, the numpy
reference integrator; time in s). Dimensional parameters are flat names (``kappa_max``,
``beta_max_fl``, ...) mapped onto the nested dataclasses here."""

from __future__ import annotations

import math

import dataclasses

import numpy as np

from sim import flags
from sim.contract import CellBatch, CellResults, CellRunner, Fit, ModelSpec, settled
from sim.joints import engine, groups, stimuli
from sim.joints.antagonistic import AntagonisticParams, AntagonisticPhysical
from sim.joints.engine import EngineOptions
from sim.joints.joint import JointCommon
from sim.joints.metrics import ENGINE
from sim.joints.mtu import SIGMA_READING, MTUParams
from sim.joints.reference import ReferenceOptions, simulate_dimensional
from sim.joints.single_mtu import FIT_ALSO_FIXED, FIT_PARAMS, SingleMTUParams, SingleMTUPhysical
from sim.joints.stimuli import Stimulus, activation_of
from sim.params import infos, renamed
from sim.results import RunResult

_SINGLE = SingleMTUPhysical()
_ANTAG = AntagonisticPhysical()
_MUSCLE = infos(MTUParams)
SINGLE_DIM_PARAMS = {**infos(JointCommon), **renamed(_MUSCLE, defaults=_SINGLE.muscle.as_dict()),
                     **infos(SingleMTUPhysical)}
# The antagonistic pair: active elements only; one L_min/L_0 from the joint.
_ACTIVE = {k: v for k, v in _MUSCLE.items() if k not in ("kappa_p", "beta_p", "lmin_ratio")}
# Its L_min/L_0 is the nondimensional joint's (one declaration: AntagonisticParams).
ANTAG_DIM_PARAMS = {**infos(JointCommon), "lmin_ratio": infos(AntagonisticParams)["lmin_ratio"],
                    **renamed(_ACTIVE, suffix="_fl", defaults=_ANTAG.flexor.as_dict()),
                    **renamed(_ACTIVE, suffix="_ext", defaults=_ANTAG.extensor.as_dict()),
                    **infos(AntagonisticPhysical)}


def _joint_result(name, t, theta, omega, stimulus, duration, used, flag, time_unit, **extra) -> RunResult:
    a_fl, a_ext = activation_of(stimulus, t, duration)
    return RunResult(model=name, time_unit=time_unit, t=t, flag=flag, params=used, theta=theta, omega=omega,
                     a_fl=a_fl, a_ext=a_ext, **extra)


def _overflowed(tr) -> np.ndarray:
    """Per cell: the engine could not integrate it, because a parameter's or the stimulus's
    value overflowed its step size (the step is not a positive finite number: too stiff or
    too fast a stimulus to resolve, and the substep count wrapped around). Read after the
    fact from the trajectories; the kernel is not touched."""
    h = np.asarray(tr.steps, dtype=float)
    return ~(np.isfinite(h) & (h > 0))


def _with_overflow(tr) -> np.ndarray:
    """The cells' flags, OVERFLOW where the engine reported ok but overflowed."""
    return np.where((tr.flags == flags.OK) & _overflowed(tr), flags.OVERFLOW, tr.flags)


def _run_nondim(model: str):
    def run(params: dict, stimulus: Stimulus, duration: float, options: EngineOptions) -> RunResult:
        tr = engine.simulate_batch(model, params, stimulus, duration, dt_out=options.dt_out,
                                   scheme=options.scheme, h_max=options.h_max)
        used = {k: (v[0] if isinstance(v, np.ndarray) else v) for k, v in tr.params.items()}
        for k in ("theta_min_deg", "theta_max_deg"):  # no stop: null, as the request gives it
            if k in used and not math.isfinite(float(used[k])):
                used[k] = None
        with np.errstate(all="ignore"):  # an overflow is flagged below, not warned about
            a_fl, a_ext = activation_of(stimulus, tr.t, duration)
            torque = engine.net_torque(model, params, tr.theta[0], tr.omega[0], a_fl, a_ext)
        flag = int(_with_overflow(tr)[0])
        if flag == flags.OK and not all(np.all(np.isfinite(x)) for x in (tr.theta[0], tr.omega[0], torque, a_fl, a_ext)):
            flag = flags.OVERFLOW  # never "ok" with a non-finite state, torque or activation
        return _joint_result(model, tr.t, tr.theta[0], tr.omega[0], stimulus, duration, used, flag,
                             "tau", torque=torque, torque_unit="1 (scaled)")
    return run


def _engine_cells(model: str):
    """``run_cells`` of an engine model: the cells in one JIT batch (numba's threads), each
    asked metric computed over the batch's trajectories."""
    def run_cells(batch: CellBatch) -> CellResults:
        o = batch.options
        tr = engine.simulate_batch(model, batch.params, batch.stimulus, batch.duration, dt_out=o.dt_out,
                                   scheme=o.scheme, h_max=o.h_max)
        run_flags = _with_overflow(tr)  # an overflowed cell's metrics are NaN (settled)
        measured = {}
        for m in ENGINE:
            if m.name in batch.metrics:
                v, f = m.compute(tr, batch.stimulus, batch.context)
                measured[m.name] = settled(v, f, run_flags)
        return CellResults(values={k: v for k, (v, _) in measured.items()},
                           flags={k: f for k, (_, f) in measured.items()})
    return CellRunner(ENGINE, run_cells)


def _dimensional_flag(theta, joint: JointCommon) -> int:
    if not np.all(np.isfinite(theta)):
        return flags.NONFINITE
    deg = np.degrees(theta)
    if deg.min() < joint.valid_min_deg or deg.max() > joint.valid_max_deg:
        return flags.UNBOUNDED
    return flags.OK


def _joint_of(params: dict) -> JointCommon:
    return JointCommon(**{k: v for k, v in params.items() if k in infos(JointCommon)})


def _single_physical(params: dict) -> tuple[SingleMTUPhysical, JointCommon]:
    joint = _joint_of(params)
    rest = {k: v for k, v in params.items() if k not in infos(JointCommon)}
    muscle = dataclasses.replace(_SINGLE.muscle, **{k: v for k, v in rest.items() if k in _MUSCLE})
    return SingleMTUPhysical(muscle=muscle, **{k: v for k, v in rest.items() if k not in _MUSCLE}), joint


def _run_single_dimensional(params: dict, stimulus: Stimulus, duration: float,
                            options: ReferenceOptions) -> RunResult:
    q, joint = _single_physical(params)
    t, th, om = simulate_dimensional(q, joint, stimulus, duration, options.dt_out, options.substeps)
    used = {**joint.as_dict(), **q.muscle.as_dict(), "m": q.m, "l": q.l, "J": q.J, "g": q.g}
    return _joint_result("single_mtu_dimensional", t, th, om, stimulus, duration, used,
                         _dimensional_flag(th, joint), "s")


def _antagonistic_physical(params: dict) -> tuple[AntagonisticPhysical, JointCommon]:
    joint = _joint_of({"lmin_ratio": ANTAG_DIM_PARAMS["lmin_ratio"].default, **params})
    rest = {k: v for k, v in params.items() if k not in infos(JointCommon)}
    muscles = {}
    for side, default in (("fl", _ANTAG.flexor), ("ext", _ANTAG.extensor)):
        kw = {k[: -len(side) - 1]: v for k, v in rest.items() if k.endswith("_" + side)}
        muscles[side] = dataclasses.replace(default, lmin_ratio=joint.lmin_ratio, **kw)
    others = {k: v for k, v in rest.items() if not (k.endswith("_fl") or k.endswith("_ext"))}
    return AntagonisticPhysical(flexor=muscles["fl"], extensor=muscles["ext"], **others), joint


def _run_antagonistic_dimensional(params: dict, stimulus: Stimulus, duration: float,
                                  options: ReferenceOptions) -> RunResult:
    q, joint = _antagonistic_physical(params)
    t, th, om = simulate_dimensional(q, joint, stimulus, duration, options.dt_out, options.substeps)
    used = {**joint.as_dict(), "kappa_j": q.kappa_j, "beta_j": q.beta_j, "m": q.m, "l": q.l, "J": q.J, "g": q.g}
    for side, mus in (("fl", q.flexor), ("ext", q.extensor)):
        used.update({f"{k}_{side}": v for k, v in mus.as_dict().items() if k in ("kappa_max", "beta_max", "L0")})
    return _joint_result("antagonistic_dimensional", t, th, om, stimulus, duration, used,
                         _dimensional_flag(th, joint), "s")


def _axis(name, start, stop, count=16, scale="log"):
    return {"name": name, "start": start, "stop": stop, "count": count, "scale": scale}


#: The JIT engine's cost of a sweep cell [s per tau], one thread: docs/benchmarks.md, the Fig.
#: 6.4B map (4096 antagonistic cells of 5 tau) in 0.448 s on 2 numba threads. The single-MTU
#: engine was not timed apart; its cells are taken to cost the same.
ENGINE_CELL_COST_S = {1: 2 * 0.448 / (4096 * 5)}


def _reference_steps(stimulus, duration: float, o: ReferenceOptions, params: dict) -> tuple[float, str]:
    """RK4 steps of a dimensional run: output samples x ``substeps`` (sim.joints.reference)."""
    n_out = max(1, int(round(duration / o.dt_out)))
    return n_out * o.substeps, (f"{n_out} output samples (duration {duration:g} / dt_out {o.dt_out:g}) x "
                                f"{o.substeps} substeps")


def _engine_spec(name: str, description: str, params: type, example: dict, **own) -> ModelSpec:
    return ModelSpec(name=name, description=description, kind="nondimensional", time_unit="tau",
                     params=infos(params), options=EngineOptions, run=_run_nondim(name),
                     build=lambda p: engine.pack_params(name, p, 1), stimulus_kinds=stimuli.kinds(),
                     default_stimulus={"kind": "none"}, default_duration=5.0, metrics=ENGINE, sweep_chunk=256,
                     run_cells=_engine_cells(name), batched=True, stimulus_axes=True,
                     scale=groups.SCALES[name], sweep_example=example, **own,
                     cell_cost_s=ENGINE_CELL_COST_S,
                     steps=lambda stim, duration, o, params: engine.predicted_steps(stim, duration, o.dt_out,
                                                                                    o.scheme, o.h_max))


SPECS = (
    _engine_spec("single_mtu", "single-MTU joint, nondimensional (eqs. 4.8-4.12)", SingleMTUParams,
                 {"axes": [_axis("eta_a", 0.1, 1e4), _axis("eta_p", 0.01, 100.0)],
                  "metric": "theta_peak", "stimulus": {"kind": "pulse"}, "duration": 5.0},
                 # sec. 5.3.1: differential evolution of its groups to a measured trace
                 fit=Fit(params=FIT_PARAMS, also_fixed=FIT_ALSO_FIXED)),
    _engine_spec("antagonistic", "antagonistic-MTU joint, nondimensional (eqs. 4.13-4.15)", AntagonisticParams,
                 {"axes": [_axis("eta_a", 0.1, 1e4), _axis("eta_j", 0.01, 100.0)],
                  "metric": "theta_p2p", "stimulus": {"kind": "sine", "f_hat": 1.0}, "duration": 5.0,
                  # the joint of Fig. 6.4: gravity, heavy segment, hanging at rest
                  "fixed": {"gamma": 1.0, "J_hat": 0.1, "mu_c": 1.0, "mu_m": 1.0, "gravity_zero_deg": 90.0}},
                 readings=(SIGMA_READING,),
                 run_example={"params": {"eta_a": 100, "eta_j": 1}, "stimulus": {"kind": "sine", "f_hat": 1},
                              "duration": 5}),
    ModelSpec(name="single_mtu_dimensional", description="single-MTU joint, CGS (eqs. 4.1-4.5)",
              kind="dimensional", time_unit="s", params=SINGLE_DIM_PARAMS, options=ReferenceOptions,
              run=_run_single_dimensional, build=_single_physical, stimulus_kinds=stimuli.kinds(),
              default_stimulus={"kind": "none"}, default_duration=5.0, steps=_reference_steps),
    ModelSpec(name="antagonistic_dimensional", description="antagonistic-MTU joint, CGS (eqs. 4.1, 4.6-4.7)",
              kind="dimensional", time_unit="s", params=ANTAG_DIM_PARAMS, options=ReferenceOptions,
              run=_run_antagonistic_dimensional, build=_antagonistic_physical, stimulus_kinds=stimuli.kinds(),
              default_stimulus={"kind": "none"}, default_duration=5.0, steps=_reference_steps),
)
