"""A run's result as one typed record (:class:`RunResult`), and its JSON and CSV views, which
the CLI prints and the HTTP service stores and serves alike."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim.flags import FLAG_NAMES


def jsonable(x):
    """Lists and plain numbers; NaN and infinity become None (JSON has no NaN)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        if x.dtype.kind == "f":
            return np.where(np.isfinite(x), x, None).tolist()
        return x.tolist()
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


@dataclass
class RunResult:
    """One run of one model.

    Times ``t`` in the model's ``time_unit`` (tau or s). A joint gives ``theta`` [rad],
    ``omega`` [rad per time unit], the activations ``a_fl``, ``a_ext`` [1], its net
    ``torque`` (``torque_unit``) and, where eqs. 4.19-4.21 made the activation, the
    deactivation rate g_a of eq. 4.21 (``deactivation_rate``, [1]). The beetle gives per sample its 18 joint angles and
    targets [deg] (``joint_deg``, ``target_deg``: (T, 18), joints named ``joint_names``),
    activations (T, 18, 2) (flexor side, extensor side), each joint's MTU-pair torque
    ``joint_torque`` (T, 18) [``torque_unit``], per-leg ``stance`` booleans, the thorax ``path`` [cm] and its run
    ``metrics``. ``flag`` is one of :data:`sim.flags.FLAG_NAMES`; MuJoCo runs count
    MuJoCo's warnings and may carry a ``replay`` (:mod:`sim.bodies.replay`); a beetle names the
    ``backend`` that stepped it (:mod:`sim.bodies.backends`). ``torque_budget`` (MuJoCo runs
    that recorded one, :mod:`sim.bodies.torque_budget`): part -> (T, n_joints) [``torque_unit``],
    each joint's generalised force split into the MTU pair, the implicit MTU stiffness term, the
    passive spring and damper, joint limits, contacts, gravity and velocity products, and their
    sum M q̈ (``inertia``), in the joints of ``joint_names`` (the beetle) or the one joint (the
    locust joint, n_joints = 1)."""

    model: str
    time_unit: str
    t: np.ndarray
    flag: int
    params: dict
    theta: np.ndarray | None = None
    omega: np.ndarray | None = None
    a_fl: np.ndarray | None = None
    a_ext: np.ndarray | None = None
    torque: np.ndarray | None = None
    torque_unit: str = ""
    deactivation_rate: np.ndarray | None = None
    mujoco_warnings: int | None = None
    replay: dict | None = None
    joint_names: list[str] | None = None
    joint_deg: np.ndarray | None = None
    target_deg: np.ndarray | None = None
    activation: np.ndarray | None = None
    joint_torque: np.ndarray | None = None
    stance: dict[str, np.ndarray] = field(default_factory=dict)
    path: np.ndarray | None = None
    metrics: dict = field(default_factory=dict)
    backend: str | None = None  # the engine that stepped a beetle (sim.bodies.backends)
    torque_budget: dict[str, np.ndarray] | None = None
    torque_budget_words: dict[str, str] = field(default_factory=dict)  # each part in words

    @property
    def flag_name(self) -> str:
        return FLAG_NAMES.get(self.flag, "unknown").split(":")[0]

    @property
    def theta_deg(self) -> np.ndarray | None:
        return None if self.theta is None else np.degrees(self.theta)

    def to_json(self) -> dict:
        """The JSON view (HTTP results, ``python -m sim simulate``): angles in degrees."""
        res = {"model": self.model, "t": self.t, "time_unit": self.time_unit, "flags": self.flag,
               "flag_name": self.flag_name, "params": self.params, "has_replay": self.replay is not None}
        if self.joint_deg is not None:
            res.update({"t_joint": self.t, "joint_names": self.joint_names, "joint_deg": self.joint_deg,
                        "target_deg": self.target_deg, "activation": self.activation, "stance": self.stance,
                        "path": self.path, "metrics": self.metrics})
            if self.joint_torque is not None:
                res.update({"joint_torque": self.joint_torque, "torque_unit": self.torque_unit})
        else:
            res.update({"theta_deg": self.theta_deg, "omega": self.omega, "a_fl": self.a_fl, "a_ext": self.a_ext})
            if self.torque is not None:
                res.update({"torque": self.torque, "torque_unit": self.torque_unit})
            if self.deactivation_rate is not None:
                res["deactivation_rate"] = self.deactivation_rate
            if self.metrics:
                res["metrics"] = self.metrics
        if self.torque_budget is not None:
            res.update({"torque_budget": self.torque_budget, "torque_unit": self.torque_unit,
                        "torque_budget_words": {k: self.torque_budget_words.get(k, k) for k in self.torque_budget}})
        if self.mujoco_warnings is not None:
            res["mujoco_warnings"] = self.mujoco_warnings
        if self.backend is not None:
            res["backend"] = self.backend
        return jsonable(res)

    def to_csv(self) -> str:
        return csv_of(self.to_json())


CSV_COLUMNS = ("t", "theta_deg", "omega", "a_fl", "a_ext", "torque")


def csv_header(res: dict) -> dict[str, str]:
    """Each CSV column of a JSON result by its quantity and unit, ``"t [s]"``, ``"theta [deg]"``:
    the time in the result's ``time_unit``, omega in rad per that unit, the torque in its
    ``torque_unit``."""
    tu = res.get("time_unit", "")
    return {"t": f"t [{tu}]", "theta_deg": "theta [deg]", "omega": f"omega [rad/{tu}]", "a_fl": "a_fl [1]",
            "a_ext": "a_ext [1]", "torque": f"torque [{res.get('torque_unit') or '1'}]"}


def csv_of(res: dict) -> str:
    """One row per sample of a JSON result (:meth:`RunResult.to_json`), a header naming each
    column with its unit; the beetle's joint angles as one column per joint [deg]."""
    head = csv_header(res)
    if "joint_deg" in res:
        cols = [head["t"]] + [f"{n} [deg]" for n in res["joint_names"]]
        rows = ([t, *q] for t, q in zip(res["t"], res["joint_deg"]))
    else:
        names = [c for c in CSV_COLUMNS if c in res]
        cols = [head[c] for c in names]
        rows = zip(*(res[c] for c in names))
    fmt = lambda v: "" if v is None else f"{v:.9g}"  # noqa: E731
    return "\n".join([",".join(cols)] + [",".join(fmt(v) for v in r) for r in rows]) + "\n"
