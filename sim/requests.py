"""One run as data: ``{"model", "params", "stimulus", "duration", "options"}``, checked against
the schema generated from the model's declarations (:func:`request_schema`), then run.

The same schema serves every door: the HTTP body (``app.schemas.SimulationRequest`` is the
union of these models), the CLI (``python -m sim simulate``, whose ``--set NAME=VALUE``
strings it parses), :func:`run` (Python) and a sweep cell's
:meth:`sim.analysis.sweeps.SweepSpec.cell_request`, so a click on a map re-runs exactly that cell.
Unset fields take the declared defaults: parameters, the model's default stimulus and
default duration (:class:`sim.contract.ModelSpec`). One :class:`Limits` bounds what a service
accepts, for runs and sweeps alike.

Stimuli: ``{"kind": name, **parameters}`` with a kind the model takes (times in the model's
time unit: tau for the nondimensional models, s for the others); the locust joint also
takes ``{"kind": "protocol", "name", "drive", "onset"}`` (section 5.2.2); the beetle takes
none (its gait is in its parameters).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np

from sim import models
from sim.contract import ModelSpec
from sim.params import ParameterError, error_of, field_type, schema, under
from sim.results import RunResult

_REQUESTS: dict = {}


def _camel(name: str) -> str:
    return "".join(p.capitalize() for p in name.split("_"))


def stimulus_schema(spec: ModelSpec, kind: str):
    """The pydantic model of one stimulus kind: ``kind`` and its declared parameters."""
    from pydantic import ConfigDict, Field, create_model
    key = ("stimulus", kind)
    if key not in _REQUESTS:
        fields = {k: (field_type(i), i.default) for k, i in spec.stimulus_infos(kind).items()}
        _REQUESTS[key] = create_model(f"{_camel(kind)}Stimulus", __config__=ConfigDict(extra="forbid", strict=True),
                                      kind=(Literal[kind], Field(description="stimulus kind")), **fields)
    return _REQUESTS[key]


def params_schema(name: str):
    """The pydantic model of model ``name``'s parameters (every field optional)."""
    return schema(f"{_camel(name)}Params", models.get(name).params)


def request_schema(name: str):
    """The pydantic model of a run of model ``name``, generated from its registry entry."""
    from pydantic import ConfigDict, Field, create_model
    if name not in _REQUESTS:
        spec = models.get(name)
        kinds = [stimulus_schema(spec, k) for k in spec.stimuli]
        stim = kinds[0] if len(kinds) == 1 else Annotated[Union[tuple(kinds)], Field(discriminator="kind")]
        unit = "τ" if spec.time_unit == "tau" else spec.time_unit
        _REQUESTS[name] = create_model(
            f"{_camel(name)}Run", __config__=ConfigDict(extra="forbid", strict=True),
            __doc__=f"A run of {spec.description}.",
            model=(Literal[name], Field(description="the model (GET /api/models)")),
            params=(params_schema(name),
                    Field(default_factory=dict, description="parameter name -> value; unset ones take their "
                                                           "defaults")),
            stimulus=(Optional[stim], Field(None, description=f"unset: {spec.default_stimulus}")),
            duration=(Optional[Annotated[float, Field(gt=0, allow_inf_nan=False)]],
                      Field(None, description=f"simulated time [{unit}]; unset: {spec.default_duration:g}")),
            options=(schema(f"{_camel(name)}Options", spec.option_infos),
                     Field(default_factory=dict, description="how the run is integrated and recorded")))
    return _REQUESTS[name]


@dataclass(frozen=True, kw_only=True)
class Limits:
    """What a service allows (the CLI and Python allow anything finite). ``costly`` models
    (:attr:`sim.contract.ModelSpec.costly`: each simulated second costs real time) have their
    own duration and sweep-size bounds. The service builds this from its settings
    (``app.settings.Settings.limits``); docs/service.md lists it."""

    max_duration: float = math.inf  # a run or a sweep cell [the model's time unit]
    max_duration_costly_s: float = math.inf  # a run or a sweep cell of a costly model [s]
    max_samples: int = 2_000_000  # output samples of one run
    max_samples_per_cell: int = 50_000  # output samples of one sweep cell (a task holds its cells' samples)
    max_cells: int = 2 ** 31  # cells in one sweep
    max_costly_sweep_s: float = math.inf  # cells x duration of one sweep of a costly model [s]
    max_fit_steps: float = math.inf  # model steps of one fit (sim.analysis.calibration.fit_steps)
    max_run_steps: float = math.inf  # integrator steps of one run or one sweep cell (ModelSpec.steps)
    max_sweep_steps: float = math.inf  # integrator steps of one sweep: cells x a cell's steps
    max_costly_run_steps: float = math.inf  # as max_run_steps, for a costly model (MuJoCo steps)
    max_costly_sweep_steps: float = math.inf  # as max_sweep_steps, for a costly model (replicates counted)
    max_live_s: float = math.inf  # a live run (the viewer plays it as it simulates) [s]

    def for_live(self) -> "Limits":
        """The limits of a live run: its duration bound ``max_live_s`` in place of a costly
        run's; the live viewer's one run is bounded by its duration alone."""
        return Limits(max_duration_costly_s=self.max_live_s)

    def step_limits(self, spec: ModelSpec) -> tuple[float, float]:
        """(steps of one run, steps of one sweep) allowed for ``spec``: a costly model's steps
        cost far more than an engine's (docs/service.md, Limits), so they have their own."""
        if spec.costly:
            return self.max_costly_run_steps, self.max_costly_sweep_steps
        return self.max_run_steps, self.max_sweep_steps

    @staticmethod
    def steps_field(options: dict, prefix: str, params_given: dict | None = None,
                    step_params: tuple[str, ...] = ()) -> str:
        """The field a refusal for steps names: the parameter given that sets them (a body's
        timestep: ``params.timestep``, a sweep's ``spec.fixed.timestep`` or
        ``spec.axes.timestep``), else the option given (h_max, then dt_out, then substeps, then
        scheme), else the stimulus that bounds the step."""
        param = next((k for k in step_params if k in (params_given or {})), None)
        if param:
            if not prefix:
                return f"params.{param}"
            return f"{prefix}{params_given[param]}.{param}"  # a sweep's: where it is given (axes or fixed)
        given = next((k for k in ("h_max", "dt_out", "substeps", "scheme") if k in options), None)
        if given:  # a run's options are under "options"; a sweep spec's (prefix "spec.") are its own fields
            return f"{prefix}{given}" if prefix else f"options.{given}"
        return f"{prefix}stimulus"

    def check_run_steps(self, spec: ModelSpec, stimulus, duration: float, opts, options_given: dict,
                        prefix: str = "", cells: int = 1, params: dict | None = None,
                        params_given: dict | None = None, replicates: int = 1) -> float:
        """The predicted steps of a run (``cells`` = 1) or of each of a sweep's cells (each run
        ``replicates`` times), ``duration`` the run's seconds (ModelSpec.seconds) and
        ``params`` its flat parameters; a refusal names the field that set them and spells
        out the product. ``params_given``: the step parameters given, by name (a sweep's map
        each to where it is given: "axes" or "fixed"). Returns the steps per run."""
        if spec.steps is None:
            return 0.0
        steps, how = spec.steps(stimulus, duration, opts, dict(params or {}))
        given = {k: v for k, v in (params_given if params_given is not None else (params or {})).items()
                 if k in spec.step_params}
        field_ = (self.steps_field(options_given, prefix, given, spec.step_params)
                  if (options_given or given or stimulus is not None) else "duration")
        run_limit, sweep_limit = self.step_limits(spec)
        larger = (f"a larger {' or '.join(spec.step_params)}" if spec.step_params
                  else "a larger h_max or dt_out")
        if steps > run_limit:
            raise ParameterError(field_, f"{how} = {steps:.3g} integrator steps; at most {run_limit:.3g} "
                                         f"in one run: {larger}, or a shorter duration")
        runs = cells * max(1, replicates)
        if runs > 1 and runs * steps > sweep_limit:
            times = f"{cells} cells x " + (f"{replicates} replicates x " if replicates > 1 else "")
            raise ParameterError(field_, f"{times}({how}) = {runs * steps:.3g} integrator steps; at most "
                                         f"{sweep_limit:.3g} in one sweep: fewer cells or replicates, {larger}, "
                                         "or a shorter duration")
        return steps

    def duration_limit(self, spec: ModelSpec) -> float:
        return self.max_duration_costly_s if spec.costly else self.max_duration

    def check_duration(self, spec: ModelSpec, duration: float, field: str = "duration") -> None:
        limit = self.duration_limit(spec)
        if not 0 < duration <= limit:
            raise ParameterError(field, f"must be in (0, {limit:g}]")

    def check_run_seconds(self, spec: ModelSpec, params: dict, duration: float, field: str = "duration") -> float:
        """The simulated time a run of ``params`` asked for ``duration`` really lasts
        (ModelSpec.seconds), within the duration limit; returned."""
        seconds = spec.seconds(params, duration)
        limit = self.duration_limit(spec)
        if seconds > limit:
            raise ParameterError(field, f"this run lasts {seconds:g} (its steady part must hold min_steady_strides "
                                        f"strides of f_hz); at most {limit:g}: a higher f_hz or fewer "
                                        "min_steady_strides")
        return seconds

    def check_samples(self, duration: float, dt_out: float, limit: int, field: str, too_coarse: str) -> None:
        if dt_out > duration:
            raise ParameterError(too_coarse, f"the output interval {dt_out:g} must not exceed the duration")
        if duration / dt_out > limit:
            raise ParameterError(field, f"more than {limit} output samples")

    def check_fit(self, steps: float, detail: str, field: str = "maxiter") -> None:
        """A fit of ``steps`` model steps (``detail`` says how they multiply)."""
        if steps > self.max_fit_steps:
            raise ParameterError(field, f"{detail} = {steps:.3g} model steps; at most {self.max_fit_steps:.3g} "
                                        "in one fit: fewer iterations or ensemble members, or a shorter trace")

    def check_sweep(self, sweep) -> None:
        """A sweep (:class:`sim.analysis.sweeps.SweepSpec`): its size, each cell's duration and,
        for models that record samples (an output interval), each cell's samples."""
        spec = sweep.model_spec
        if sweep.n_cells > self.max_cells:
            raise ParameterError("spec.axes", f"{sweep.n_cells} cells; at most {self.max_cells}")
        self.check_duration(spec, sweep.duration, "spec.duration")
        seconds = sweep.cell_seconds()
        if seconds.size and seconds.max() > self.duration_limit(spec):
            raise ParameterError("spec.duration", f"its longest cell lasts {seconds.max():g} (a steady part of "
                                                  f"min_steady_strides strides); at most {self.duration_limit(spec):g}")
        if spec.costly and float(seconds.sum()) > self.max_costly_sweep_s:
            raise ParameterError("spec.axes", f"{sweep.n_cells} cells, {float(seconds.sum()):g} s of simulated time in "
                                              f"all; at most {self.max_costly_sweep_s:g} s in one sweep")
        if "dt_out" in spec.option_infos:
            self.check_samples(sweep.duration, sweep.dt_out, self.max_samples_per_cell, "spec.dt_out", "spec.dt_out")
        if spec.steps is not None and any(math.isfinite(x) for x in self.step_limits(spec)):
            worst = sweep_cell_inputs(sweep)
            self.check_run_steps(spec, worst.stimulus, worst.seconds, worst.options, worst.options_given,
                                 prefix="spec.", cells=sweep.n_cells, params=worst.params,
                                 params_given=worst.params_given, replicates=sweep.replicates)



@dataclass(frozen=True)
class CellInputs:
    """What sets a sweep cell's steps (:func:`sweep_cell_inputs`): its stimulus object, how
    long it runs (ModelSpec.seconds) [model time unit], its options object, the options given
    away from their defaults, its flat parameters, and the step parameters the sweep gives, by
    name -> where ("axes" or "fixed")."""

    stimulus: Any
    seconds: float
    options: Any
    options_given: dict
    params: dict
    params_given: dict

    def work(self, spec: ModelSpec) -> float:
        """The cell's work over the same cell's at the default options and step (ModelSpec.work)."""
        return spec.work(self.stimulus, self.seconds, self.options, self.params)


def sweep_cell_inputs(sweep) -> CellInputs:
    """What sets the steps of a sweep's costliest cell: the cells at the corners of its grid
    hold each axis's extremes (a sine's step bound falls with its frequency, a pulse's with
    its width; a body's steps with its timestep, and its walk's length with f_hz)."""
    spec = sweep.model_spec
    corners = {int(np.ravel_multi_index(tuple(0 if b == "0" else n - 1 for b, n in zip(bits, sweep.shape)), sweep.shape))
               for bits in (format(i, f"0{len(sweep.shape)}b") for i in range(2 ** len(sweep.shape)))}
    worst = None
    for cell in sorted(corners):
        d = sweep.cell_request(cell)
        kind = d["stimulus"].get("kind", "none")
        stim = spec.build_stimulus(kind, {k: v for k, v in d["stimulus"].items() if k != "kind"})
        opts = spec.options(**d["options"])
        seconds = float(sweep.cell_seconds([cell])[0])
        steps = spec.steps(stim, seconds, opts, d["params"])[0]
        if worst is None or steps > worst[0]:
            worst = (steps, stim, seconds, opts, d["options"], d["params"])
    _, stim, seconds, opts, given, params = worst
    axes = {a.name for a in sweep.axes}
    return CellInputs(stimulus=stim, seconds=seconds, options=opts,
                      options_given={k: v for k, v in given.items() if k in ("h_max", "dt_out", "scheme")
                                     and v != spec.option_infos[k].default},
                      params=params, params_given={k: ("axes" if k in axes else "fixed") for k in spec.step_params
                                                   if k in params})


@dataclass(frozen=True, kw_only=True)
class RunRequest:
    """A checked run of one model: ``duration`` in the model's time unit (tau or s);
    ``params`` and ``options`` hold the fields that were given, typed."""

    model: str
    params: dict = field(default_factory=dict)
    stimulus: dict = field(default_factory=lambda: {"kind": "none"})
    duration: float = 1.0
    options: dict = field(default_factory=dict)

    @property
    def spec(self) -> ModelSpec:
        return models.get(self.model)

    @classmethod
    def parse(cls, d: dict, limits: Limits = Limits(), *, strings: bool = False) -> "RunRequest":
        """Check a request dict (``strings``: values as the CLI gives them); raises
        :class:`ParameterError` naming the field."""
        from pydantic import ValidationError
        if not isinstance(d, dict):
            raise ParameterError("request", "must be an object")
        spec = models.get(d.get("model"))
        d = {k: v for k, v in d.items() if v is not None}
        for k in ("params", "options"):
            d[k] = {n: v for n, v in (d.get(k) or {}).items()}
        try:
            m = request_schema(spec.name)
            body = m.model_validate_strings(d, context={"strings": True}) if strings else m.model_validate(d)
        except ValidationError as exc:
            raise error_of(exc, body=d) from None
        got = body.model_dump(exclude_unset=True)
        stimulus = got.get("stimulus") or dict(spec.default_stimulus)
        duration = float(got.get("duration", spec.default_duration))
        req = cls(model=spec.name, params=got.get("params", {}), stimulus=stimulus, duration=duration,
                  options=got.get("options", {}))
        req._check_limits(limits)
        _, stimulus_obj, opts = req.build()
        limits.check_run_steps(spec, stimulus_obj, spec.seconds(req.params, duration), opts, req.options,
                               params=req.params)
        return req

    def _check_limits(self, limits: Limits) -> None:
        spec = self.spec
        limits.check_duration(spec, self.duration)
        limits.check_run_seconds(spec, self.params, self.duration)
        if "dt_out" in spec.option_infos:
            dt = self.options.get("dt_out", spec.option_infos["dt_out"].default)
            limits.check_samples(self.duration, dt, limits.max_samples, "options.dt_out",
                                 "options.dt_out" if "dt_out" in self.options else "duration")

    def build(self):
        """(checked parameters, stimulus object, options object) of this request; the model's
        parameter objects are built once, for the checks only a whole set can make."""
        spec = self.spec
        with under("params"):
            spec.build(self.params)
        kind = self.stimulus.get("kind", "none")
        stimulus = spec.build_stimulus(kind, {k: v for k, v in self.stimulus.items() if k != "kind"})
        with under("options"):
            opts = spec.options(**self.options)
        return self.params, stimulus, opts

    def key(self) -> str:
        """Canonical JSON of the request: equal for equal runs."""
        return json.dumps({"model": self.model, "params": self.params, "stimulus": self.stimulus,
                           "duration": self.duration, "options": self.options}, sort_keys=True)

    def as_dict(self) -> dict:
        return json.loads(self.key())

    def run(self) -> RunResult:
        """The run, for as long as the model says a run of these parameters lasts (ModelSpec.seconds)."""
        params, stimulus, opts = self.build()
        return self.spec.run(params, stimulus, self.spec.seconds(params, self.duration), opts)


def stimulus_request(stimulus) -> dict:
    """A stimulus object as request data ``{"kind": ..., **values}`` (a nested parameter set,
    such as the spikes' activation model, flattened into its request names)."""
    import dataclasses
    out = {"kind": getattr(stimulus, "kind", None)}
    for f in dataclasses.fields(stimulus):
        v = getattr(stimulus, f.name)
        out.update(dataclasses.asdict(v) if dataclasses.is_dataclass(v) else {f.name: v})
    return out


def run(name: str, params: dict | None = None, stimulus=None, duration: float | None = None,
        **options) -> RunResult:
    """Run one trajectory of model ``name``: ``params`` by flat name (unset: the defaults),
    ``stimulus`` as ``{"kind": ..., **values}`` or a stimulus object (unset: the model's
    default), ``duration`` in the model's time unit (unset: its default), ``options`` of its
    options dataclass. Every value is checked by the request schema first, as over HTTP."""
    if stimulus is not None and not isinstance(stimulus, dict):
        stimulus = stimulus_request(stimulus)
    return RunRequest.parse({"model": name, "params": params or {}, "stimulus": stimulus,
                             "duration": duration, "options": options}).run()
