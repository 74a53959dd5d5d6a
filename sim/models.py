"""The model registry: one entry per runnable joint model, with a uniform ``run``.

The CLI (and later the HTTP API) talk to models only through this module: names,
parameter descriptions and a ``run(name, params, stimulus, duration)`` that returns a
plain result (time, angle, velocity, activations, flags, the parameters used).

Models: ``single_mtu`` and ``antagonistic`` (nondimensional, JIT engine; time in tau),
``single_mtu_dimensional`` and ``antagonistic_dimensional`` (CGS, numpy reference
integrator; time in s). Dimensional parameters are flat names (``kappa_max``,
``beta_max_fl``, ...) mapped onto the nested dataclasses here.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.joints import engine
from sim.joints.antagonistic import AntagonisticParams, AntagonisticPhysical
from sim.joints.joint import JointCommon
from sim.joints.mtu import MTUParams
from sim.params import ParameterError, ParamInfo, infos
from sim.joints.reference import simulate_dimensional
from sim.joints.single_mtu import SingleMTUParams, SingleMTUPhysical
from sim.joints.stimuli import STIMULI, Stimulus, activation_of


@dataclass(frozen=True)
class ModelSpec:
    name: str
    description: str
    time_unit: str
    params: dict[str, ParamInfo]
    run: Callable


def _muscle_infos(muscle: MTUParams, suffix: str = "") -> dict[str, ParamInfo]:
    """The MTU's parameters under flat names, with this joint's muscle as their defaults."""
    return {f"{k}{suffix}": dataclasses.replace(v, name=f"{k}{suffix}", default=getattr(muscle, k))
            for k, v in infos(MTUParams).items()}


_SINGLE = SingleMTUPhysical()
_ANTAG = AntagonisticPhysical()
SINGLE_DIM_PARAMS = {**infos(JointCommon), **_muscle_infos(_SINGLE.muscle), **infos(SingleMTUPhysical)}
ANTAG_DIM_PARAMS = {**infos(JointCommon), **_muscle_infos(_ANTAG.flexor, "_fl"),
                    **_muscle_infos(_ANTAG.extensor, "_ext"), **infos(AntagonisticPhysical)}
for _k in ("kappa_p_fl", "beta_p_fl", "kappa_p_ext", "beta_p_ext", "lmin_ratio_fl", "lmin_ratio_ext"):
    ANTAG_DIM_PARAMS.pop(_k)  # active elements only; one L_min/L_0 from the joint


def _split(params: dict, allowed: dict) -> tuple[dict, dict]:
    numeric = {k: v for k, v in params.items() if k != "length_convention"}
    for name, value in numeric.items():
        if name not in allowed:
            raise ParameterError(name, f"unknown parameter; known: {', '.join(sorted(allowed))}")
        if np.ndim(value) != 0:
            raise ParameterError(name, "dimensional models take scalar parameters")
    from sim.params import check_value
    for name, value in numeric.items():
        check_value(allowed[name], value)
    joint_names = set(infos(JointCommon))
    joint = {k: float(v) for k, v in numeric.items() if k in joint_names}
    if "length_convention" in params:
        joint["length_convention"] = params["length_convention"]
    rest = {k: float(v) for k, v in numeric.items() if k not in joint_names}
    return joint, rest


def _result(t, theta, omega, flags, stimulus, params, duration, time_unit):
    a_fl, a_ext = activation_of(stimulus, t, duration)
    return {"t": t, "theta": theta, "omega": omega, "a_fl": a_fl, "a_ext": a_ext,
            "flags": flags, "params": params, "time_unit": time_unit}


def _run_nondim(model: str):
    def run(params: dict, stimulus: Stimulus, duration: float, *, dt_out: float = 1e-3,
            scheme: str = "rk4", h_max: float | None = None):
        tr = engine.simulate_batch(model, params, stimulus, duration, dt_out=dt_out, scheme=scheme,
                                   h_max=h_max)
        used = {k: (v[0] if isinstance(v, np.ndarray) else v) for k, v in tr.params.items()}
        out = _result(tr.t, tr.theta[0], tr.omega[0], int(tr.flags[0]), stimulus, used, duration, "tau")
        out["torque"] = engine.net_torque(model, params, out["theta"], out["omega"], out["a_fl"], out["a_ext"])
        return out
    return run


def _dimensional_flags(theta, joint: JointCommon) -> int:
    if not np.all(np.isfinite(theta)):
        return engine.NONFINITE
    deg = np.degrees(theta)
    if deg.min() < joint.valid_min_deg or deg.max() > joint.valid_max_deg:
        return engine.UNBOUNDED
    return engine.OK


def _run_single_dimensional(params: dict, stimulus: Stimulus, duration: float, *,
                            dt_out: float = 1e-3, substeps: int = 20, **_):
    joint_kw, rest = _split(params, SINGLE_DIM_PARAMS)
    joint = JointCommon(**joint_kw)
    mus_names = set(infos(MTUParams))
    muscle = dataclasses.replace(_SINGLE.muscle, **{k: v for k, v in rest.items() if k in mus_names})
    q = SingleMTUPhysical(muscle=muscle, **{k: v for k, v in rest.items() if k not in mus_names})
    t, th, om = simulate_dimensional(q, joint, stimulus, duration, dt_out, substeps)
    used = {**joint.as_dict(), **muscle.as_dict(), "m": q.m, "l": q.l, "J": q.J, "g": q.g}
    return _result(t, th, om, _dimensional_flags(th, joint), stimulus, used, duration, "s")


def _run_antagonistic_dimensional(params: dict, stimulus: Stimulus, duration: float, *,
                                  dt_out: float = 1e-3, substeps: int = 20, **_):
    joint_kw, rest = _split(params, ANTAG_DIM_PARAMS)
    joint = JointCommon(**joint_kw)
    lmin = joint.lmin_ratio
    muscles = {}
    for side in ("fl", "ext"):
        kw = {k[: -len(side) - 1]: v for k, v in rest.items() if k.endswith("_" + side)}
        default = _ANTAG.flexor if side == "fl" else _ANTAG.extensor
        muscles[side] = dataclasses.replace(default, lmin_ratio=lmin, **kw)
    others = {k: v for k, v in rest.items() if not (k.endswith("_fl") or k.endswith("_ext"))}
    q = AntagonisticPhysical(flexor=muscles["fl"], extensor=muscles["ext"], **others)
    t, th, om = simulate_dimensional(q, joint, stimulus, duration, dt_out, substeps)
    used = {**joint.as_dict(), "kappa_j": q.kappa_j, "beta_j": q.beta_j, "m": q.m, "l": q.l,
            "J": q.J, "g": q.g}
    for side, mus in muscles.items():
        used.update({f"{k}_{side}": v for k, v in mus.as_dict().items()
                     if k in ("kappa_max", "beta_max", "L0")})
    return _result(t, th, om, _dimensional_flags(th, joint), stimulus, used, duration, "s")


def _run_locust(params: dict, stimulus, duration: float, *, replay_fps: float | None = None, **_):
    from sim.bodies import locust
    joint, opts = locust.from_flat(params)
    run = locust.simulate(joint, stimulus, duration, opts, replay_fps=replay_fps)
    flag = engine.OK if np.all(np.isfinite(run.theta)) else engine.NONFINITE
    used = {**{k: v for k, v in joint.as_dict().items() if k != "activation"},
            **joint.activation.as_dict(), **opts.as_dict()}
    out = {"t": run.t, "theta": run.theta, "omega": run.omega, "a_fl": np.zeros_like(run.a),
           "a_ext": run.a, "torque": run.torque, "flags": flag, "params": used, "time_unit": "s",
           "mujoco_warnings": run.warnings}
    if run.replay is not None:
        out["replay"] = run.replay
    return out


def _run_beetle(params: dict, stimulus, duration: float, *, replay_fps: float | None = None, **_):
    from sim.bodies import beetle
    from sim.bodies.beetle_body import LEGS
    run = beetle.run_flat(params, duration, replay_fps=replay_fps)
    flag = engine.OK if np.all(np.isfinite(run.path)) else engine.NONFINITE
    out = {"t": run.t, "theta": np.radians(run.q_deg.reshape(len(run.t), -1)), "flags": flag,
           "params": dict(params), "time_unit": "s", "metrics": run.metrics, "mujoco_warnings": run.warnings,
           "stance": {leg: run.stance[:, i] for i, leg in enumerate(LEGS)}, "path": run.path,
           "joint_deg": run.q_deg, "target_deg": run.target_deg, "activation": run.activation}
    if run.replay is not None:
        out["replay"] = run.replay
    return out


def _beetle_infos():
    from sim.bodies import beetle
    return beetle.parameter_infos()


def _locust_infos():
    from sim.bodies import locust
    return locust.parameter_infos()


MODELS: dict[str, ModelSpec] = {
    "single_mtu": ModelSpec("single_mtu", "single-MTU joint, nondimensional (eqs. 4.8-4.12)",
                            "tau", infos(SingleMTUParams), _run_nondim("single_mtu")),
    "antagonistic": ModelSpec("antagonistic", "antagonistic-MTU joint, nondimensional (eqs. 4.13-4.15)",
                              "tau", infos(AntagonisticParams), _run_nondim("antagonistic")),
    "single_mtu_dimensional": ModelSpec("single_mtu_dimensional",
                                        "single-MTU joint, CGS (eqs. 4.1-4.5)", "s",
                                        SINGLE_DIM_PARAMS, _run_single_dimensional),
    "antagonistic_dimensional": ModelSpec("antagonistic_dimensional",
                                          "antagonistic-MTU joint, CGS (eqs. 4.1, 4.6-4.7)", "s",
                                          ANTAG_DIM_PARAMS, _run_antagonistic_dimensional),
    "locust_joint": ModelSpec("locust_joint",
                              "MuJoCo locust femur-tibia joint driven by the extensor MTU (sec. 4.6, 5.3)",
                              "s", _locust_infos(), _run_locust),
    "beetle": ModelSpec("beetle", "MuJoCo dung beetle, 6 legs x 3 joints, antagonistic MTUs under PD "
                        "control, tripod gait (sec. 4.7, 7)", "s", _beetle_infos(), _run_beetle),
}


def get(name: str) -> ModelSpec:
    if name not in MODELS:
        raise ParameterError("model", f"unknown model {name!r}; known: {', '.join(MODELS)}")
    return MODELS[name]


def make_stimulus(kind: str, values: dict) -> Stimulus:
    """Build a stimulus of ``kind`` from name -> value (strings allowed for enums)."""
    if kind not in STIMULI:
        raise ParameterError("stimulus", f"unknown stimulus {kind!r}; known: {', '.join(STIMULI)}")
    cls = STIMULI[kind]
    names = {f.name for f in dataclasses.fields(cls)}
    for k in values:
        if k not in names:
            raise ParameterError(k, f"unknown parameter of stimulus {kind!r}; known: "
                                    f"{', '.join(sorted(names - {'activation'})) or 'none'}")
    return cls(**values)


def stimulus_params(kind: str) -> dict[str, ParamInfo]:
    return infos(STIMULI[kind])


def run(name: str, params: dict, stimulus: Stimulus, duration: float, **options) -> dict:
    """Run one trajectory of model ``name``; see the module docstring for the result."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ParameterError("duration", "must be a positive finite number")
    return get(name).run(params, stimulus, duration, **options)
