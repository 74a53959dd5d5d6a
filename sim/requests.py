"""One run as data: ``{"model", "params", "stimulus", "duration", "options"}`` parsed and
validated without running it, then run. The HTTP service validates requests with
:meth:`RunRequest.parse` before queueing them, and its workers run them with
:meth:`RunRequest.run`; a sweep cell's :meth:`sim.analysis.sweeps.SweepSpec.cell_request` is in the
same shape, so a click on a map re-runs exactly that cell.

Stimuli: ``{"kind": name, **parameters}`` with a kind of :data:`sim.joints.stimuli.STIMULI` (times
in the model's time unit: tau for the nondimensional models, s for the others). The locust
joint also takes ``{"kind": "protocol", "name": ..., "drive": "pulse"|"activation"}``
(section 5.2.2); the beetle takes no stimulus (its gait is in its parameters).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

from sim import models
from sim.params import ParameterError

ENGINE_OPTIONS = ("dt_out", "scheme", "h_max")
DIMENSIONAL_OPTIONS = ("dt_out", "substeps")
MUJOCO_OPTIONS = ("replay_fps",)
OPTIONS = {"single_mtu": ENGINE_OPTIONS, "antagonistic": ENGINE_OPTIONS,
           "single_mtu_dimensional": DIMENSIONAL_OPTIONS, "antagonistic_dimensional": DIMENSIONAL_OPTIONS,
           "locust_joint": MUJOCO_OPTIONS, "beetle": MUJOCO_OPTIONS}
MUJOCO_MODELS = ("locust_joint", "beetle")
LOCUST_FLAGS = ("adaptive", "mtu")
#: Output interval of an engine run without options.dt_out (sim.models) [tau].
ENGINE_DT_OUT = 1e-3


def _positive(name: str, value, lo: float = 0.0, hi: float = math.inf, integer: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(name, "must be a finite number")
    if not lo < value <= hi:
        raise ParameterError(name, f"must be in ({lo:g}, {hi:g}]")
    if integer and int(value) != value:
        raise ParameterError(name, "must be an integer")
    return int(value) if integer else float(value)


@dataclass(frozen=True, kw_only=True)
class RunRequest:
    """A validated run of one model: ``duration`` in the model's time unit (tau or s)."""

    model: str
    params: dict = field(default_factory=dict)
    stimulus: dict = field(default_factory=lambda: {"kind": "none"})
    duration: float = 1.0
    options: dict = field(default_factory=dict)

    @classmethod
    def parse(cls, d: dict, *, max_duration: float = math.inf, max_duration_mujoco_s: float = math.inf,
              max_samples: int = 2_000_000) -> "RunRequest":
        """Validate a request dict; raises :class:`ParameterError` naming the field."""
        name = d.get("model")
        spec = models.get(name if isinstance(name, str) else repr(name))
        params = dict(d.get("params") or {})
        stimulus = dict(d.get("stimulus") or {"kind": "none"})
        stimulus.setdefault("kind", "none")
        options = {k: v for k, v in dict(d.get("options") or {}).items() if v is not None}
        limit = max_duration_mujoco_s if name in MUJOCO_MODELS else max_duration
        duration = _positive("duration", d.get("duration", 1.0), hi=limit)
        for k in options:
            if k not in OPTIONS[name]:
                raise ParameterError(f"options.{k}", f"not an option of {name}; known: {', '.join(OPTIONS[name])}")
        if "dt_out" in options:
            dt = _positive("options.dt_out", options["dt_out"], hi=duration)
            if duration / dt > max_samples:
                raise ParameterError("options.dt_out", f"more than {max_samples} output samples")
        elif name in ("single_mtu", "antagonistic") and duration < ENGINE_DT_OUT:
            raise ParameterError("duration", f"must be at least the output interval {ENGINE_DT_OUT:g} "
                                             "(or give a smaller options.dt_out)")
        if "h_max" in options:
            _positive("options.h_max", options["h_max"], hi=1.0)
        if "substeps" in options:
            _positive("options.substeps", options["substeps"], hi=1000, integer=True)
        if "scheme" in options and options["scheme"] not in ("rk4", "euler", "imex"):
            raise ParameterError("options.scheme", "must be rk4, euler or imex")
        if "replay_fps" in options:
            _positive("options.replay_fps", options["replay_fps"], hi=120)
        req = cls(model=name, params=params, stimulus=stimulus, duration=duration, options=options)
        req._check_params(spec)
        req.build_stimulus()
        return req

    def _check_params(self, spec: models.ModelSpec) -> None:
        p = self.params
        for k, v in p.items():
            if not isinstance(k, str) or not isinstance(v, (int, float, str, bool)):
                raise ParameterError(str(k), "must be a single number, word or true/false")
            if isinstance(v, bool) and not (self.model == "locust_joint" and k in LOCUST_FLAGS):
                raise ParameterError(k, "must be a number, not true/false")
        if self.model in ("single_mtu", "antagonistic"):
            from sim.joints import engine
            engine.pack_params(self.model, p, 1)
        elif self.model == "locust_joint":
            from sim.bodies import locust
            for k in LOCUST_FLAGS:
                if k in p and not isinstance(p[k], bool):
                    raise ParameterError(k, "must be true or false")
            locust.from_flat(p)  # checks the names and values, builds the joint
        elif self.model == "beetle":
            from sim.bodies import beetle
            beetle.check_values(p)
        else:
            from sim.joints.joint import LENGTH_CONVENTIONS
            for k, v in p.items():  # true/false was refused above
                if k != "length_convention" and isinstance(v, str):
                    raise ParameterError(k, "must be a number")
            if p.get("length_convention", "rest") not in LENGTH_CONVENTIONS:
                raise ParameterError("length_convention", f"must be one of {LENGTH_CONVENTIONS}")
            models._split(p, spec.params)

    def build_stimulus(self):
        """The stimulus object this request runs (None for the beetle)."""
        kind = self.stimulus.get("kind", "none")
        values = {k: v for k, v in self.stimulus.items() if k != "kind"}
        if self.model == "beetle":
            if kind != "none" or values:
                raise ParameterError("stimulus", "the beetle takes no stimulus; its gait is in params")
            return None
        if kind == "protocol":
            if self.model != "locust_joint":
                raise ParameterError("stimulus.kind", "protocols drive the locust_joint model")
            from sim.bodies import locust
            unknown = set(values) - {"name", "drive", "onset"}
            if unknown:
                raise ParameterError(f"stimulus.{sorted(unknown)[0]}", "unknown field of a protocol")
            for k in ("name", "drive"):
                if k in values and not isinstance(values[k], str):
                    raise ParameterError(f"stimulus.{k}", "must be a string")
            onset = _positive("stimulus.onset", values["onset"], lo=-1e-300) if "onset" in values else 0.0
            return locust.Protocol(protocol=values.get("name", "single_spike"),
                                   drive=values.get("drive", "activation"), onset=onset)
        for k, v in values.items():
            if isinstance(v, bool) or not isinstance(v, (int, float, str)):
                raise ParameterError(f"stimulus.{k}", "must be a number or a word")
        try:
            return models.make_stimulus(kind, values)
        except TypeError as e:  # a dataclass refusing a value's type
            raise ParameterError("stimulus", str(e)) from None

    def key(self) -> str:
        """Canonical JSON of the request: equal for equal runs."""
        return json.dumps({"model": self.model, "params": self.params, "stimulus": self.stimulus,
                           "duration": self.duration, "options": self.options}, sort_keys=True)

    def run(self) -> dict:
        """Run it: the result dict of :func:`sim.models.run`."""
        return models.run(self.model, self.params, self.build_stimulus(), self.duration, **self.options)
