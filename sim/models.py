"""The model registry: one :class:`ModelSpec` per runnable model, carrying everything the other
layers ask about it (kind, time unit, parameters, options, stimuli, default duration, replays,
the metrics a sweep can map and how sweeps split it), and a uniform :func:`run`.

Models: ``single_mtu`` and ``antagonistic`` (nondimensional, JIT engine; time in tau),
``single_mtu_dimensional`` and ``antagonistic_dimensional`` (CGS, the numpy reference
integrator; time in s), ``locust_joint`` and ``beetle`` (MuJoCo; time in s). Dimensional
parameters are flat names (``kappa_max``, ``beta_max_fl``, ...) mapped onto the nested
dataclasses here.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Literal

import numpy as np

from sim.analysis import metric_registry
from sim.analysis.metric_registry import Metric
from sim.bodies import beetle, locust
from sim.bodies.beetle_body import JOINTS, LEGS
from sim.bodies.replay import ReplayOptions
from sim.joints import engine
from sim.joints.antagonistic import AntagonisticParams, AntagonisticPhysical
from sim.joints.engine import EngineOptions
from sim.joints.joint import JointCommon
from sim.joints.mtu import MTUParams
from sim.joints.reference import ReferenceOptions, simulate_dimensional
from sim.joints.single_mtu import SingleMTUParams, SingleMTUPhysical
from sim.joints.stimuli import STIMULI, Stimulus, activation_of, stimulus_infos
from sim.joints.stimuli import build as build_stimulus
from sim.params import ParameterError, ParamInfo, check_flat, infos, renamed, under
from sim.results import RunResult

Kind = Literal["nondimensional", "dimensional", "mujoco"]


@dataclass(frozen=True, kw_only=True)
class ModelSpec:
    """A runnable model and what it can do.

    ``run(params, stimulus, duration, options) -> RunResult`` takes checked values;
    ``build(params)`` makes the model's parameter objects from them, raising what only the
    whole set can tell (e.g. theta_min below theta_max).
    ``sweep_chunk`` is the number of cells a sweep task holds (0: not sweepable);
    ``run_cells(cells, spec, nthread)`` measures MuJoCo cells (one metrics record per flat
    parameter set), as one batch on ``nthread`` threads where ``batched``, else one by one
    (a sweep then spreads its tasks over processes); ``sweep_example`` is a small map to start a custom sweep from (a SweepSpec's fields)."""

    name: str
    description: str
    kind: Kind
    time_unit: str
    params: dict[str, ParamInfo]
    options: type
    run: Callable[..., RunResult]
    build: Callable[[dict], Any]
    stimuli: tuple[str, ...]
    default_stimulus: dict
    default_duration: float
    has_replay: bool = False
    metrics: tuple[Metric, ...] = ()
    sweep_chunk: int = 0
    run_cells: Callable | None = None
    batched: bool = False
    sweep_example: dict = field(default_factory=dict)

    @property
    def option_infos(self) -> dict[str, ParamInfo]:
        return infos(self.options)

    @property
    def sweepable(self) -> bool:
        return self.sweep_chunk > 0

    def metric(self, name: str) -> Metric:
        for m in self.metrics:
            if m.name == name:
                return m
        known = ", ".join(m.name for m in self.metrics) or "none (not sweepable)"
        raise ParameterError("metric", f"{self.name} maps {known}; got {name!r}")

    def stimulus_infos(self, kind: str) -> dict[str, ParamInfo]:
        if kind not in self.stimuli:
            raise ParameterError("stimulus.kind", f"{self.name} takes {', '.join(self.stimuli)}; got {kind!r}")
        return infos(locust.Protocol) if kind == "protocol" else stimulus_infos(kind)

    def build_stimulus(self, kind: str, values: dict) -> Stimulus | None:
        """The stimulus object of checked ``values``."""
        values = check_flat(values, self.stimulus_infos(kind), f"stimulus {kind!r}")
        return locust.Protocol(**values) if kind == "protocol" else build_stimulus(kind, values)

    def public(self) -> dict:
        """JSON-ready description (``GET /api/models``)."""
        return {"name": self.name, "description": self.description, "kind": self.kind,
                "time_unit": self.time_unit, "has_replay": self.has_replay,
                "default_duration": self.default_duration, "sweepable": self.sweepable,
                "sweep_chunk": self.sweep_chunk, "batched": self.batched, "stimuli": list(self.stimuli),
                "default_stimulus": self.default_stimulus,
                "params": [i.public() for i in self.params.values()],
                "options": [i.public() for i in self.option_infos.values()],
                "metrics": [m.public(self.time_unit) for m in self.metrics],
                "sweep_example": self.sweep_example}


# --- the dimensional joints: flat names onto nested dataclasses ---

_SINGLE = SingleMTUPhysical()
_ANTAG = AntagonisticPhysical()
_MUSCLE = infos(MTUParams)
SINGLE_DIM_PARAMS = {**infos(JointCommon), **renamed(_MUSCLE, defaults=_SINGLE.muscle.as_dict()),
                     **infos(SingleMTUPhysical)}
# The antagonistic pair: active elements only; one L_min/L_0 from the joint.
_ACTIVE = {k: v for k, v in _MUSCLE.items() if k not in ("kappa_p", "beta_p", "lmin_ratio")}
ANTAG_DIM_PARAMS = {**infos(JointCommon), **renamed(_ACTIVE, suffix="_fl", defaults=_ANTAG.flexor.as_dict()),
                    **renamed(_ACTIVE, suffix="_ext", defaults=_ANTAG.extensor.as_dict()),
                    **infos(AntagonisticPhysical)}


def _joint_result(name, t, theta, omega, stimulus, duration, used, flag, time_unit, **extra) -> RunResult:
    a_fl, a_ext = activation_of(stimulus, t, duration)
    return RunResult(model=name, time_unit=time_unit, t=t, flag=flag, params=used, theta=theta, omega=omega,
                     a_fl=a_fl, a_ext=a_ext, **extra)


def _run_nondim(model: str):
    def run(params: dict, stimulus: Stimulus, duration: float, options: EngineOptions) -> RunResult:
        tr = engine.simulate_batch(model, params, stimulus, duration, dt_out=options.dt_out,
                                   scheme=options.scheme, h_max=options.h_max)
        used = {k: (v[0] if isinstance(v, np.ndarray) else v) for k, v in tr.params.items()}
        a_fl, a_ext = activation_of(stimulus, tr.t, duration)
        torque = engine.net_torque(model, params, tr.theta[0], tr.omega[0], a_fl, a_ext)
        return _joint_result(model, tr.t, tr.theta[0], tr.omega[0], stimulus, duration, used, int(tr.flags[0]),
                             "tau", torque=torque, torque_unit="1 (scaled)")
    return run


def _dimensional_flag(theta, joint: JointCommon) -> int:
    if not np.all(np.isfinite(theta)):
        return engine.NONFINITE
    deg = np.degrees(theta)
    if deg.min() < joint.valid_min_deg or deg.max() > joint.valid_max_deg:
        return engine.UNBOUNDED
    return engine.OK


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
    joint = _joint_of(params)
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


# --- the MuJoCo bodies ---

def _run_locust(params: dict, stimulus, duration: float, options: ReplayOptions) -> RunResult:
    joint, opts = locust.from_flat(params)
    run = locust.simulate(joint, stimulus, duration, opts, replay_fps=options.replay_fps)
    flag = engine.OK if np.all(np.isfinite(run.theta)) else engine.NONFINITE
    used = {**{k: v for k, v in joint.as_dict().items() if k != "activation"},
            **joint.activation.as_dict(), **opts.as_dict()}
    return RunResult(model="locust_joint", time_unit="s", t=run.t, flag=flag, params=used, theta=run.theta,
                     omega=run.omega, a_fl=np.zeros_like(run.a), a_ext=run.a, torque=run.torque,
                     torque_unit="dyn cm", mujoco_warnings=run.warnings, replay=run.replay)


def _run_beetle(params: dict, stimulus, duration: float, options: ReplayOptions) -> RunResult:
    run = beetle.run_flat(params, duration, replay_fps=options.replay_fps)
    flag = engine.OK if np.all(np.isfinite(run.path)) else engine.NONFINITE
    n = len(run.t)
    used = {**{k: i.default for k, i in MODELS["beetle"].params.items()}, **params}
    return RunResult(model="beetle", time_unit="s", t=run.t, flag=flag, params=used,
                     mujoco_warnings=run.warnings, replay=run.replay,
                     joint_names=[f"{leg}_{j}" for leg in LEGS for j in JOINTS],
                     joint_deg=run.q_deg.reshape(n, -1), target_deg=run.target_deg.reshape(n, -1),
                     activation=run.activation.reshape(n, -1, 2),
                     stance={leg: run.stance[:, i] for i, leg in enumerate(LEGS)}, path=run.path,
                     metrics=run.metrics)


def _locust_cells(cells: list[dict], spec, nthread: int = 1) -> list[dict]:
    st = {k: v for k, v in spec.stimulus.items() if k != "kind"}
    p = locust.Protocol(**st)
    return locust.run_cells(cells, p.name, p.drive, spec.duration, spec.trace())


def _beetle_cells(cells: list[dict], spec, nthread: int = 1) -> list[dict]:
    return beetle.run_cells(cells, spec.duration, nthread=nthread)


def _axis(name, start, stop, count=16, scale="log"):
    return {"name": name, "start": start, "stop": stop, "count": count, "scale": scale}


_JOINT_STIMULI = tuple(STIMULI)
#: Beetles per sweep task: one batch. Measured on 2 cores (docs/benchmarks.md, 64 cells of the
#: Fig. 7.6 map): 2 threads over 1 gave 1.64x at 8 beetles a batch, 1.67x at 16, 1.82x at 32
#: (MuJoCo's threads share the steps of a batch; few simulations balance badly); the time
#: outside MuJoCo is 5-6 % at each. More per task would only coarsen progress and what a
#: killed worker loses.
BEETLE_BATCH = 32
MODELS: dict[str, ModelSpec] = {m.name: m for m in (
    ModelSpec(name="single_mtu", description="single-MTU joint, nondimensional (eqs. 4.8-4.12)",
              kind="nondimensional", time_unit="tau", params=infos(SingleMTUParams), options=EngineOptions,
              run=_run_nondim("single_mtu"), build=lambda p: engine.pack_params("single_mtu", p, 1), stimuli=_JOINT_STIMULI, default_stimulus={"kind": "none"},
              default_duration=5.0, metrics=metric_registry.ENGINE, sweep_chunk=256,
              sweep_example={"axes": [_axis("eta_a", 0.1, 1e4), _axis("eta_p", 0.01, 100.0)],
                             "metric": "theta_peak", "stimulus": {"kind": "pulse"}, "duration": 5.0}),
    ModelSpec(name="antagonistic", description="antagonistic-MTU joint, nondimensional (eqs. 4.13-4.15)",
              kind="nondimensional", time_unit="tau", params=infos(AntagonisticParams), options=EngineOptions,
              run=_run_nondim("antagonistic"), build=lambda p: engine.pack_params("antagonistic", p, 1), stimuli=_JOINT_STIMULI, default_stimulus={"kind": "none"},
              default_duration=5.0, metrics=metric_registry.ENGINE, sweep_chunk=256,
              sweep_example={"axes": [_axis("eta_a", 0.1, 1e4), _axis("eta_j", 0.01, 100.0)],
                             "metric": "theta_p2p", "stimulus": {"kind": "sine", "f_hat": 1.0}, "duration": 5.0,
                             # the joint of Fig. 6.4: gravity, heavy segment, hanging at rest
                             "fixed": {"gamma": 1.0, "J_hat": 0.1, "mu_c": 1.0, "mu_m": 1.0,
                                       "gravity_zero_deg": 90.0}}),
    ModelSpec(name="single_mtu_dimensional", description="single-MTU joint, CGS (eqs. 4.1-4.5)",
              kind="dimensional", time_unit="s", params=SINGLE_DIM_PARAMS, options=ReferenceOptions,
              run=_run_single_dimensional, build=_single_physical, stimuli=_JOINT_STIMULI, default_stimulus={"kind": "none"},
              default_duration=5.0),
    ModelSpec(name="antagonistic_dimensional", description="antagonistic-MTU joint, CGS (eqs. 4.1, 4.6-4.7)",
              kind="dimensional", time_unit="s", params=ANTAG_DIM_PARAMS, options=ReferenceOptions,
              run=_run_antagonistic_dimensional, build=_antagonistic_physical, stimuli=_JOINT_STIMULI, default_stimulus={"kind": "none"},
              default_duration=5.0),
    ModelSpec(name="locust_joint",
              description="MuJoCo locust femur-tibia joint driven by the extensor MTU (sec. 4.6, 5.3)",
              kind="mujoco", time_unit="s", params=locust.parameter_infos(), options=ReplayOptions,
              run=_run_locust, build=locust.from_flat, stimuli=("protocol",) + _JOINT_STIMULI, default_stimulus={"kind": "protocol"},
              default_duration=1.0, has_replay=True, metrics=metric_registry.LOCUST, sweep_chunk=16,
              run_cells=_locust_cells,
              sweep_example={"axes": [_axis("kappa_pass", 1e-4, 100.0, 8), _axis("beta_pass", 1e-3, 10.0, 8)],
                             "metric": "theta_peak", "stimulus": {"kind": "protocol"}, "duration": 1.0}),
    # BEETLE_BATCH beetles per task, stepped together on threads (docs/benchmarks.md).
    ModelSpec(name="beetle", description="MuJoCo dung beetle, 6 legs x 3 joints, antagonistic MTUs under PD "
                                         "control, tripod gait (sec. 4.7, 7)",
              kind="mujoco", time_unit="s", params=beetle.parameter_infos(), options=ReplayOptions,
              run=_run_beetle, build=beetle.setup_flat, stimuli=("none",), default_stimulus={"kind": "none"}, default_duration=10.0,
              has_replay=True, metrics=metric_registry.BEETLE, sweep_chunk=BEETLE_BATCH, run_cells=_beetle_cells,
              batched=True,
              sweep_example={"axes": [_axis("f_hz", 0.1, 10.0, 4), _axis("S_mass", 1.0, 20.0, 4, "linear")],
                             "metric": "forward_distance_cm", "stimulus": {"kind": "none"}, "duration": 4.0}),
)}


def get(name: Any) -> ModelSpec:
    if not isinstance(name, str) or name not in MODELS:
        raise ParameterError("model", f"unknown model {name!r}; known: {', '.join(MODELS)}")
    return MODELS[name]


def run(name: str, params: dict | None = None, stimulus: Stimulus | dict | None = None,
        duration: float | None = None, **options) -> RunResult:
    """Run one trajectory of model ``name``: ``params`` by flat name (unset: the defaults),
    ``stimulus`` as an object or ``{"kind": ..., **values}`` (unset: the model's default),
    ``duration`` in the model's time unit (unset: its default), ``options`` of its options
    dataclass. Every value is checked against its declaration first."""
    from sim.requests import RunRequest
    spec = get(name)
    if stimulus is None or isinstance(stimulus, dict):
        req = RunRequest.parse({"model": name, "params": params or {}, "stimulus": stimulus,
                                "duration": duration, "options": options})
        return req.run()
    if duration is not None and not (isinstance(duration, (int, float)) and math.isfinite(duration)
                                     and duration > 0):
        raise ParameterError("duration", "must be a positive finite number")
    with under("params"):
        checked = check_flat(params or {}, spec.params, name)
    with under("options"):
        opts = spec.options(**check_flat(options, spec.option_infos, f"options of {name}"))
    return spec.run(checked, stimulus, spec.default_duration if duration is None else float(duration), opts)
