"""What to sweep: one or two axes over a model's (or its stimulus's) parameters, the fixed
parameters, the stimulus and the metric, each checked against the declarations the model's
registry entry carries (:mod:`sim.models`); what a sweep may do with a model is the model's
declared capabilities (:class:`sim.contract.ModelSpec`), never its kind."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from sim import models
from sim.analysis.sweeps import schema
from sim.analysis.sweeps.schema import AXIS_FIELDS, SWEEP_DT_OUT
from sim.contract import REPLICATE_PARAM, CellBatch, MetricContext, MetricOptions, ModelSpec
from sim.params import ParameterError, check_value, infos, under

@dataclass(frozen=True, kw_only=True)
class Axis:
    """One sweep axis: ``count`` values of parameter ``name`` from ``start`` to ``stop``
    (declared in :class:`~sim.analysis.sweeps.schema.AxisFields`)."""

    name: str
    start: float
    stop: float
    count: int
    scale: Literal["linear", "log"] = "log"

    def __post_init__(self):
        with under(f"axes.{self.name}"):
            for k, info in AXIS_FIELDS.items():
                if k == "count" and isinstance(self.count, (bool, float)):
                    raise ParameterError("count", "must be an integer")
                check_value(info, getattr(self, k))
        if self.scale == "log" and (self.start <= 0 or self.stop <= 0):
            raise ParameterError(f"axes.{self.name}", "log axes need start and stop > 0")

    def values(self) -> np.ndarray:
        if self.scale == "log":
            return np.logspace(math.log10(self.start), math.log10(self.stop), self.count)
        return np.linspace(self.start, self.stop, self.count)


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """What to sweep. ``stimulus`` is {"kind": name, **parameters} (unset: the model's default);
    ``duration`` in the model's time unit (unset: its default); ``metric_options`` are
    :class:`~sim.contract.MetricOptions` plus, for ``rmse``, a ``trace``
    {t, theta_deg}. ``dt_out``, ``scheme`` and ``h_max`` integrate the cells of models whose
    options have them (the engine's); ``backend`` is the engine of models whose options have one
    (the beetle's: sim.bodies.backends); unset, its default (the service sets its own)."""

    model: str
    axes: tuple[Axis, ...]
    metric: str
    fixed: dict = field(default_factory=dict)
    stimulus: dict | None = None
    duration: float | None = None
    dt_out: float = SWEEP_DT_OUT
    scheme: str = "rk4"
    h_max: float | None = None
    metric_options: dict = field(default_factory=dict)
    replicates: int = 1
    backend: str | None = None  # models with a backend option: the engine (unset: its default)
    title: str = ""
    preset: str = ""  # the thesis map this sweep draws (sim.analysis.presets), kept when resized or re-read

    def __post_init__(self):
        spec = models.get(self.model)
        if not spec.sweepable:
            sweepable = ", ".join(m.name for m in models.MODELS.values() if m.sweepable)
            raise ParameterError("model", f"sweeps run {sweepable}; got {self.model!r}")
        metric = spec.metric(self.metric)
        if self.stimulus is None:
            object.__setattr__(self, "stimulus", dict(spec.default_stimulus))
        if self.duration is None:
            object.__setattr__(self, "duration", spec.default_duration)
        if not (isinstance(self.duration, (int, float)) and math.isfinite(self.duration) and self.duration > 0):
            raise ParameterError("duration", "must be a positive finite number")
        if not 1 <= len(self.axes) <= 2:
            raise ParameterError("axes", "need one or two axes")
        backend = spec.option_infos.get("backend")
        if backend is None and self.backend is not None:
            raise ParameterError("backend", f"{self.model} has no backend option (one engine)")
        if backend is not None and self.backend is not None:
            with under("backend", whole=True):
                spec.options(backend=self.backend)  # its choices, and whether this installation runs it
        schema.check(self.to_dict())
        if self.replicates > 1 and spec.replicate_param is None:
            raise ParameterError("replicates", f"{self.model} has no replicate parameter: its runs are deterministic")
        if REPLICATE_PARAM in {a.name for a in self.axes} or (self.replicates > 1 and REPLICATE_PARAM in self.fixed):
            raise ParameterError("replicates", "replicates set the replicate parameter; do not also fix or sweep it")
        names = [a.name for a in self.axes]
        if len(set(names)) != len(names):
            raise ParameterError("axes", "axis names must differ")
        for name in names:  # the cells take the axis's values: a fixed value would be silently ignored
            if name in self.fixed:
                raise ParameterError(f"fixed.{name}", f"{name} is an axis of this sweep (its cells take the axis's "
                                                      "values); do not also fix it")
        kind = self.stimulus.get("kind", "none")
        stim_infos = spec.stimulus_infos(kind)
        if kind not in spec.sweep_stimuli:
            raise ParameterError("stimulus.kind", f"sweeps of {self.model} take the stimulus kind"
                                                  f"{'s' if len(spec.sweep_stimuli) > 1 else ''} "
                                                  f"{', '.join(map(repr, spec.sweep_stimuli))}")
        sweepable = spec.axis_infos(kind)
        for a in self.axes:
            info = sweepable.get(a.name)
            if info is None:
                raise ParameterError(f"axes.{a.name}", f"not a numeric parameter of {self.model}"
                                     + (f" or of stimulus {kind!r}" if spec.stimulus_axes else ""))
            with under(f"axes.{a.name}", whole=True):
                check_value(info, self._axis_values(a, info))
        MetricOptions(**self._metric_option_values())
        if not metric.accepts(stim_infos):
            raise ParameterError("metric", f"{self.metric} needs a stimulus with {metric.needs_param}, such as "
                                           f"{', '.join(spec.metric_stimuli(metric)) or 'none of this model'} "
                                           "(it is measured per period)")
        if metric.needs_trace and self.trace() is None:
            raise ParameterError("metric_options.trace", "rmse needs a reference trace {t, theta_deg}")
        # Build the first cell's model, for the checks only a whole parameter set can make.
        first = {a.name: float(self._axis_values(a, sweepable[a.name])[0]) for a in self.axes}
        with under("fixed"):
            spec.build({**self.fixed, **{k: v for k, v in first.items() if k in spec.params}})

    @staticmethod
    def _axis_values(axis: Axis, info) -> np.ndarray:
        v = axis.values()
        return np.round(v).astype(np.int64) if info.kind == "int" else v

    def _metric_option_values(self) -> dict:
        known = set(infos(MetricOptions))
        for k in self.metric_options:
            if k not in known | {"trace"}:
                raise ParameterError(f"metric_options.{k}", "unknown metric option")
        return {k: v for k, v in self.metric_options.items() if k in known}

    @property
    def model_spec(self) -> ModelSpec:
        return models.get(self.model)

    def metric_context(self) -> MetricContext:
        return MetricContext(model=self.model, options=MetricOptions(**self._metric_option_values()),
                             trace=self.trace())

    def trace(self):
        """The reference trace (t [s or tau], theta [deg]) of metric_options, if any."""
        tr = self.metric_options.get("trace")
        if tr is None:
            return None
        t = np.asarray(tr.get("t", ()), dtype=float)
        th = np.asarray(tr.get("theta_deg", ()), dtype=float)
        if t.ndim != 1 or t.shape != th.shape or t.size < 2 or not np.all(np.diff(t) > 0):
            raise ParameterError("metric_options.trace", "needs equal-length t (increasing) and theta_deg")
        return t, th

    def with_trace(self, trace: dict) -> "SweepSpec":
        """This sweep mapping its model's trace metric (the RMSE of eq. 5.1) against ``trace``
        ({t, theta_deg}): the one switch HTTP (``trace_id``) and the CLI (``--trace``) make."""
        d = traced({"model": self.model, "metric": self.metric, "metric_options": self.metric_options}, trace)
        return dataclasses.replace(self, metric=d["metric"], metric_options=d["metric_options"])

    def with_reading(self, name: str, choice) -> "SweepSpec":
        """This sweep with the declared reading ``name`` (sim.analysis.readings) set to
        ``choice``; a ParameterError names ``reading.name`` when the sweep cannot take it (its
        model or stimulus lacks the parameter, or it is an axis) and ``reading.choice`` when
        the value is not one of the parameter's."""
        from sim.analysis import readings
        r = readings.BY_NAME[name]
        m = self.model_spec
        kind = self.stimulus.get("kind") if self.stimulus else None
        stimuli = {k: set(m.stimulus_infos(k)) for k in m.stimuli}
        if not readings.applies(r, set(m.params), kind, stimuli, {a.name for a in self.axes}):
            raise ParameterError("reading.name", f"{name!r} ({r.param}) cannot be switched on this sweep: its model "
                                                 "or stimulus has no such parameter, or it is an axis")
        with under("reading.choice", whole=True):
            return SweepSpec.from_dict(readings.apply(self.to_dict(), r, choice))

    def with_count(self, n: int) -> "SweepSpec":
        """The same sweep with ``n`` cells along every axis (a coarse preview or a finer map)."""
        return dataclasses.replace(self, axes=tuple(dataclasses.replace(a, count=n) for a in self.axes))

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.count for a in self.axes)

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.shape))

    def _stimulus_names(self) -> set[str]:
        spec = self.model_spec
        if not spec.stimulus_axes:
            return set()
        return set(spec.stimulus_infos(self.stimulus.get("kind", "none")))

    def grid(self) -> dict[str, np.ndarray]:
        """Flattened per-cell axis values (C order: the last axis varies fastest); integer
        parameters take the nearest integer."""
        mesh = np.meshgrid(*self.axis_values().values(), indexing="ij")
        return {a.name: m.ravel() for a, m in zip(self.axes, mesh)}

    def axis_values(self) -> dict[str, np.ndarray]:
        """Each axis's values as the cells take them (integer parameters rounded)."""
        spec = self.model_spec
        known = {**spec.params, **spec.stimulus_infos(self.stimulus.get("kind", "none"))}
        return {a.name: self._axis_values(a, known[a.name]) for a in self.axes}

    def cell_inputs(self, cells: np.ndarray):
        """(params, stimulus) of the given flat cell indices: fixed values as scalars, axis
        values as arrays, swept stimulus parameters in the built stimulus."""
        stim_names = self._stimulus_names()
        grid = {k: v[cells] for k, v in self.grid().items()}
        params = dict(self.fixed)
        stim_values = {k: v for k, v in self.stimulus.items() if k != "kind"}
        for name, values in grid.items():
            (stim_values if name in stim_names else params)[name] = values
        return params, self.model_spec.build_stimulus(self.stimulus.get("kind", "none"), stim_values)

    def cell_values(self, cells) -> list[dict]:
        """The flat parameters of the given cells (one dict per flat cell index)."""
        grid = self.grid()
        return [{**self.fixed, **{k: v[c].item() for k, v in grid.items()}} for c in cells]

    def cell_seconds(self, cells=None) -> np.ndarray:
        """How long each run of the given flat cells (default: every cell) lasts [model time
        unit]: the sweep's duration, or what the model makes of it for that cell
        (ModelSpec.seconds: a slow beetle walk lasts until its steady part holds its strides).
        Replicates of a cell last as long as it."""
        spec = self.model_spec
        idx = np.arange(self.n_cells) if cells is None else np.asarray(cells, dtype=int)
        if spec.run_seconds is None:
            return np.full(len(idx), float(self.duration))
        every = self.__dict__.get("_cell_seconds")
        if every is None:  # a frozen spec: computed once, kept beside its fields
            every = np.array([spec.seconds(v, self.duration) for v in self.cell_values(range(self.n_cells))])
            object.__setattr__(self, "_cell_seconds", every)
        return every[idx]

    def run_options(self) -> dict:
        """The sweep's integration settings that the model's run options declare."""
        given = {"dt_out": self.dt_out, "scheme": self.scheme, "h_max": self.h_max}
        if self.backend is not None:
            given["backend"] = self.backend
        return {k: v for k, v in given.items() if k in self.model_spec.option_infos}

    def measured(self) -> tuple[str, ...]:
        """What a cell records: the mapped metric and, for models whose runs measure every
        metric at once, the others that apply (the RMSE only with a trace; an ``on_demand``
        metric only when it is the mapped one)."""
        spec = self.model_spec
        if not spec.records_every_metric:
            return (self.metric,)
        others = [m.name for m in spec.metrics if m.name != self.metric and not m.on_demand
                  and (not m.needs_trace or self.trace() is not None)]
        return (self.metric, *others)

    def cell_batch(self, cells, nthread: int = 1) -> CellBatch:
        """The model contract's batch of the given flat cell indices; with replicates, each cell
        ``replicates`` times in a row (replicate = 0 .. n-1)."""
        cells = np.asarray(cells, dtype=int)
        r = self.replicates
        params, stimulus = self.cell_inputs(np.repeat(cells, r))
        if r > 1:
            params[REPLICATE_PARAM] = np.tile(np.arange(r), len(cells))
        return CellBatch(n=len(cells) * r, params=params, stimulus=stimulus, duration=self.duration,
                         options=self.model_spec.options(**self.run_options()), metrics=self.measured(),
                         context=self.metric_context(), nthread=nthread)

    def cell_request(self, index: int | tuple[int, ...]) -> dict:
        """The single run behind one cell (flat index or one index per axis), as
        {model, params, stimulus, duration, options}: what a click on a map re-simulates or
        replays (options: the integration settings, so the re-run is the same computation)."""
        flat = int(np.ravel_multi_index(index, self.shape)) if isinstance(index, tuple) else int(index)
        if not 0 <= flat < self.n_cells:
            raise ParameterError("cell", f"must be in 0..{self.n_cells - 1}")
        point = {k: v[flat].item() for k, v in self.grid().items()}
        stimulus = dict(self.stimulus)
        params = dict(self.fixed)
        stim_names = self._stimulus_names()
        for k, v in point.items():
            (stimulus if k in stim_names else params)[k] = v
        return {"model": self.model, "params": params, "stimulus": stimulus, "duration": self.duration,
                "options": self.run_options()}

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["axes"] = [dataclasses.asdict(a) for a in self.axes]
        if d["backend"] is None:  # a model with one engine: its specs (and their keys) carry none
            del d["backend"]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "SweepSpec":
        d = dict(d)
        try:
            d["axes"] = tuple(Axis(**a) for a in d.get("axes", ()))
        except TypeError as e:
            raise ParameterError("axes", str(e)) from None
        unknown = set(d) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParameterError(sorted(unknown)[0], "unknown field of a sweep spec")
        return cls(**d)


def traced(d: dict, trace: dict) -> dict:
    """A sweep spec as a dict (unchecked) mapping its model's trace metric (``needs_trace``: the
    RMSE of eq. 5.1) against ``trace`` ({t, theta_deg}): the trace is its reference before the
    spec is checked. A model without one is refused (``metric``); an unknown model is left to
    the spec's own check, which names it."""
    spec = models.MODELS.get(d.get("model")) if isinstance(d.get("model"), str) else None
    metric = d.get("metric")
    if spec is not None:
        metric = next((m.name for m in spec.metrics if m.needs_trace), None)
        if metric is None:
            raise ParameterError("metric", f"{spec.name} maps no metric against a reference trace")
    return {**d, "metric": metric, "metric_options": {**d.get("metric_options", {}), "trace": trace}}
