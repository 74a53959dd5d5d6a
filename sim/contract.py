"""The contract every model follows, so that no layer asks which kind of model it runs.

A model module exports its :class:`ModelSpec` (or a tuple ``SPECS``) beside the model it
describes; :mod:`sim.models` only collects them. A spec carries what the other layers ask:
parameters and options (declared once, :mod:`sim.params`), stimuli, metrics, limits-relevant
capabilities and two ways to run:

* ``run(params, stimulus, duration, options) -> RunResult``: one trajectory, checked values;
* ``run_cells(CellBatch) -> CellResults``: many parameter sets at once (a sweep task), each
  measured by the spec's :class:`Metric` entries.

This module is level 0: it imports only :mod:`sim.params` and :mod:`sim.flags`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Literal

import numpy as np

from sim.flags import NOT_PERIODIC, OK, UNDEFINED, of_physics
from sim.params import ParameterError, ParamInfo, Validated, check_flat, infos, param

Kind = Literal["nondimensional", "dimensional", "mujoco"]

TIME_UNIT_SYMBOLS = {"tau": "τ"}


def time_unit_symbol(unit: str) -> str:
    """How a time unit is written: the characteristic time ``tau`` is τ, others as they are."""
    return TIME_UNIT_SYMBOLS.get(unit, unit)

#: The parameter by which a model numbers the replicates of a chaotic run (replicate 0 is the
#: unperturbed run); sweeps with ``replicates`` set it (sim.analysis.sweeps.spec).
REPLICATE_PARAM = "replicate"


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
    """What a metric may need besides the run: the model's name, the metric options and a
    reference trace (t [model time unit], theta [deg]) for the RMSE."""

    model: str
    options: MetricOptions = MetricOptions()
    trace: tuple[np.ndarray, np.ndarray] | None = None


@dataclass(frozen=True, kw_only=True)
class Metric:
    """One mappable quantity. ``unit`` may hold ``{t}``, the model's time unit (τ or s).

    Computed one of two ways, declared here with the name so that a name cannot exist without
    its computation: ``compute(trajectories, stimulus, ctx) -> (values, flags)`` over a batch of
    engine trajectories, or ``of_run(run, ctx) -> float`` over one recorded run of a body.
    ``needs_param``: a stimulus parameter the metric needs (``f_hat``: measured per period);
    ``needs_trace``: a reference trajectory (the RMSE of eq. 5.1); ``on_demand``: a sweep of a
    model whose runs measure every metric at once measures this one only when it maps it (its
    runs cost more: the beetle's torque budget and self-contacts); ``iso_option``: the metric
    option (:class:`MetricOptions`) that, when set, asks a two-axis map of this metric for its
    iso line at that level."""

    name: str
    symbol: str
    unit: str
    description: str
    compute: Callable | None = None
    of_run: Callable | None = None
    needs_param: str = ""
    needs_trace: bool = False
    on_demand: bool = False
    iso_option: str = ""

    def __post_init__(self):
        if self.iso_option and self.iso_option not in infos(MetricOptions):
            raise ValueError(f"metric {self.name!r}: iso_option {self.iso_option!r} is no metric option")
        if (self.compute is None) == (self.of_run is None):
            raise ValueError(f"metric {self.name!r}: declare exactly one of compute (a batch of trajectories) "
                             "or of_run (one recorded run)")

    def unit_in(self, time_unit: str) -> str:
        return self.unit.replace("{t}", time_unit_symbol(time_unit))

    def accepts(self, stimulus_params) -> bool:
        """Whether a stimulus with these parameter names gives this metric a meaning."""
        return not self.needs_param or self.needs_param in stimulus_params

    def public(self, time_unit: str, stimuli: list[str]) -> dict:
        needs = "trace" if self.needs_trace else (f"a stimulus with {self.needs_param}" if self.needs_param else None)
        return {"name": self.name, "symbol": self.symbol, "unit": self.unit_in(time_unit),
                "description": self.description, "needs": needs, "needs_trace": self.needs_trace,
                "stimuli": stimuli}


@dataclass(frozen=True, kw_only=True)
class CellBatch:
    """Cells of one model to run together: ``params`` by flat name (a scalar shared by every
    cell, or an array of ``n`` values), the built ``stimulus`` (its swept values as arrays),
    ``duration`` [model time unit], the model's ``options`` object, the ``metrics`` to measure
    and their context, and the threads a batched model may step the cells on."""

    n: int
    params: dict
    stimulus: Any
    duration: float
    options: Any
    metrics: tuple[str, ...]
    context: MetricContext
    nthread: int = 1

    def cell(self, i: int) -> dict:
        """The flat parameters of cell ``i`` (plain Python numbers)."""
        return {k: (np.asarray(v).ravel()[i].item() if np.ndim(v) else v) for k, v in self.params.items()}


@dataclass(frozen=True)
class CellResults:
    """What ``run_cells`` returns: per measured metric, ``n`` values and ``n`` flags
    (:mod:`sim.flags`; a value is NaN unless its flag is ok or not_periodic), per-cell
    extras (e.g. MuJoCo's warning count) and, for a model that draws its runs small, one
    sketch per cell (plain JSON data, e.g. a beetle's downsampled path and stance bars) or None."""

    values: dict[str, np.ndarray]
    flags: dict[str, np.ndarray]
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    sketches: list | None = None


def settled(values, flags, run_flags=None) -> tuple[np.ndarray, np.ndarray]:
    """A metric's (values, flags) as a sweep keeps them: a run's own flag (unstable,
    unbounded) wins over the metric's; a value counts only where its flag is ok or
    not_periodic; an ok cell without a finite value is undefined."""
    values = np.asarray(values, dtype=float)
    flags = np.asarray(flags, dtype=np.int64)
    if run_flags is not None:
        flags = np.where(run_flags != OK, run_flags, flags)
    values = np.where(np.isin(flags, (OK, NOT_PERIODIC)), values, np.nan)
    flags = np.where((flags == OK) & ~np.isfinite(values), UNDEFINED, flags)
    return values, flags


@dataclass(frozen=True)
class CellRunner:
    """A model's ``run_cells``: the function and the metrics it can measure, so that the
    registry can refuse, when the model is declared, a metric that its runs would not give."""

    metrics: tuple[Metric, ...]
    run: Callable[[CellBatch], CellResults]

    def __call__(self, batch: CellBatch) -> CellResults:
        return self.run(batch)


def measured_runs(simulate: Callable[[CellBatch], list], metrics: tuple[Metric, ...],
                  sketch: Callable[[Any], dict] | None = None) -> CellRunner:
    """``run_cells`` of a body that records whole runs: ``simulate(batch)`` gives one run per
    cell (with its ``warnings`` count: a cell whose MuJoCo warned is flagged, its metrics NaN,
    :func:`sim.flags.of_physics`), then every asked metric's ``of_run`` measures it, and
    ``sketch`` (when given) keeps a small drawing of each run with the cell."""
    missing = [m.name for m in metrics if m.of_run is None]
    if missing:
        raise ValueError(f"metrics {missing} have no of_run: a recorded run cannot measure them")

    def run_cells(batch: CellBatch) -> CellResults:
        runs = simulate(batch)
        run_flags = np.array([of_physics(True, int(r.warnings)) for r in runs], dtype=np.int64)
        ok = np.full(len(runs), OK, dtype=np.int64)
        measured = {m.name: settled([m.of_run(r, batch.context) for r in runs], ok, run_flags)
                    for m in metrics if m.name in batch.metrics}
        return CellResults(values={k: v for k, (v, _) in measured.items()},
                           flags={k: f for k, (_, f) in measured.items()},
                           extra={"warnings": np.array([float(r.warnings) for r in runs])},
                           sketches=[sketch(r) for r in runs] if sketch else None)
    return CellRunner(tuple(metrics), run_cells)


@dataclass(frozen=True)
class StimulusKind:
    """One stimulus kind a model takes: its declared parameters and how checked values become
    the stimulus object."""

    infos: Callable[[], dict[str, ParamInfo]]
    build: Callable[[dict], Any]

    @classmethod
    def of(cls, dataclass_type: type) -> "StimulusKind":
        """A kind whose parameters are one dataclass's fields."""
        return cls(infos=lambda: infos(dataclass_type), build=lambda values: dataclass_type(**values))


@dataclass(frozen=True, kw_only=True)
class Scale:
    """How a model places a physical joint on its groups ("place my joint", POST /api/scale):
    ``inputs`` the physical parameters by flat name (CGS, ``tau`` [s]), ``to_groups(physical,
    convention)`` their groups, ``from_groups(groups, scales)`` a physical joint of those groups
    (flat names, CGS) given the scales L0 [cm], beta_max [dyn s/cm], tau [s], l [cm], g [cm/s^2]."""

    inputs: dict[str, ParamInfo]
    to_groups: Callable[[dict, str], dict]
    from_groups: Callable[[dict, dict], dict]


@dataclass(frozen=True, kw_only=True)
class Fit:
    """A model's fit to a measured trace (POST /api/fits, ``python -m sim fit``): the
    parameters the fit adjusts and the further run parameters a fit may hold fixed."""

    params: tuple[str, ...]
    also_fixed: tuple[str, ...] = ()

    @property
    def fixable(self) -> tuple[str, ...]:
        return self.params + self.also_fixed


@dataclass(frozen=True, kw_only=True)
class Live:
    """A model's live run (the viewer plays it as it simulates): ``form`` the parameters the
    dashboard's live form offers, and ``stream(params, duration, fps, on_geometry, on_frame)``,
    which runs checked flat ``params`` for ``duration`` [s], hands ``on_geometry`` a one-step
    replay (the static geometry) before the first frame and ``on_frame(t [s], pos (nb, 3) [cm],
    quat (nb, 4) wxyz, stance)`` each replay frame at ``fps``, and returns (the run's JSON
    result, the replay's frame times [s], its stance per frame)."""

    form: tuple[str, ...]
    stream: Callable[..., tuple]


@dataclass(frozen=True, kw_only=True)
class ModelSpec:
    """A runnable model and what it can do.

    ``run`` and ``build`` take checked values (``build(params)`` makes the model's parameter
    objects, raising what only the whole set can tell, e.g. theta_min below theta_max).
    Capabilities, each explicit:

    * ``stimulus_kinds``: the stimulus kinds it takes, kind -> :class:`StimulusKind`;
    * ``sweep_chunk``: cells a sweep task holds (0: not sweepable); ``sweep_stimuli``: the
      stimulus kinds a sweep takes (unset: every kind); ``stimulus_axes``: whether a
      stimulus parameter can be a sweep axis;
    * ``batched``: ``run_cells`` steps its cells together on threads (else a sweep spreads
      its tasks over processes);
    * ``costly``: each simulated second costs real time (the bodies): the service bounds its
      duration and sweep size by their own limits (:class:`sim.requests.Limits`);
    * ``scale``: how a physical joint is placed on this model's groups (:class:`Scale`; its
      ``inputs`` are ``scale_inputs``); ``fit``: the model's fit to a trace (:class:`Fit`);
      ``live``: its live run (:class:`Live`); ``protocols``: the named stimulus protocols it
      takes; ``readings``: the names of the declared readings (sim.analysis.readings) its
      results have;
    * ``cell_cost_s``: what one sweep cell costs per unit of its simulated time [s per model
      time unit], measured by the benchmark (docs/benchmarks.md) on one worker task of the
      2-vCPU development machine, by the threads the task steps on ({threads: seconds};
      empty: not measured). The service's ETA starts from it before it has timed a task.

    * ``run_seconds(params, duration)``: how long a run of these (checked, flat) parameters
      asked for ``duration`` lasts (unset: ``duration``); the beetle lengthens a slow walk until
      its steady part holds its strides (``min_steady_strides``). Requests, sweeps, limits and
      the service's cost model ask :meth:`seconds`.

    ``sweep_example`` is a small map to start a custom sweep from (a SweepSpec's fields);
    ``run_example`` a small run (a run request's fields besides ``model``: the API's example);
    ``part_names`` names the parts its results list by code (a joint "L1_CFe") in words ("L1
    coxa-femur"), for what a reader sees."""

    name: str
    description: str
    kind: Kind
    time_unit: str
    params: dict[str, ParamInfo]
    options: type
    run: Callable[..., Any]
    build: Callable[[dict], Any]
    stimulus_kinds: dict[str, StimulusKind]
    default_stimulus: dict
    default_duration: float
    has_replay: bool = False
    metrics: tuple[Metric, ...] = ()
    sweep_chunk: int = 0
    run_cells: CellRunner | None = None
    batched: bool = False
    costly: bool = False
    sweep_stimuli: tuple[str, ...] = ()
    stimulus_axes: bool = False
    scale: Scale | None = None
    fit: Fit | None = None
    live: Live | None = None
    protocols: tuple[str, ...] = ()
    readings: tuple[str, ...] = ()
    sweep_example: dict = field(default_factory=dict)
    run_example: dict = field(default_factory=dict)
    cell_cost_s: dict[int, float] = field(default_factory=dict)
    part_names: dict[str, str] = field(default_factory=dict)
    #: What a reader calls the thing a replay of this model shows, one word for labels
    #: ("Follow the beetle"; the locust model's replay shows a joint).
    body_word: str = "body"
    run_seconds: Callable[[dict, float], float] | None = None
    #: (stimulus object, seconds, options object, flat params) -> (integrator steps of one run,
    #: how they multiply, in words), from the options, the stimulus and the parameters that set
    #: the step (``step_params``); ``seconds`` is how long the run lasts (:meth:`seconds`), the
    #: params the checked flat ones given (unset: defaults). None: not predicted. The service's
    #: limits (``sim.requests.Limits.max_run_steps``) and its ETA use it.
    steps: Callable[[Any, float, Any, dict], tuple[float, str]] | None = None
    #: The parameters (not options) that set ``steps``: a MuJoCo body's ``timestep``. A refusal
    #: names the one given; the ETA's work factor compares with their defaults.
    step_params: tuple[str, ...] = ()

    def seconds(self, params: dict, duration: float) -> float:
        """How long a run of ``params`` asked for ``duration`` lasts [model time unit]."""
        return float(duration) if self.run_seconds is None else float(self.run_seconds(params, duration))

    def __post_init__(self):
        names = [m.name for m in self.metrics]
        if len(set(names)) != len(names):
            raise ValueError(f"model {self.name!r}: metric names repeat: {names}")
        if self.sweep_chunk > 0 and self.run_cells is None:
            raise ValueError(f"model {self.name!r}: sweepable (sweep_chunk > 0) but no run_cells")
        if self.run_cells is not None:
            given = {m.name for m in self.run_cells.metrics}
            missing = [n for n in names if n not in given]
            if missing:
                raise ValueError(f"model {self.name!r} declares metrics {missing} that its run_cells does not measure")
        if not self.sweep_stimuli:
            object.__setattr__(self, "sweep_stimuli", tuple(self.stimuli))
        unknown = set(self.sweep_stimuli) - set(self.stimuli)
        if unknown or self.default_stimulus.get("kind") not in self.stimuli:
            raise ValueError(f"model {self.name!r}: sweep or default stimuli {sorted(unknown)} not among its stimuli")

    def work(self, stimulus, duration: float, options, params: dict | None = None) -> float:
        """How many times the work of the same run at the default options and default
        ``step_params`` a run of ``options`` and ``params`` is (its predicted steps over theirs;
        1 where steps are not predicted): what the ETA scales the measured cost per simulated
        time by. ``duration``: the run's seconds (:meth:`seconds`)."""
        if self.steps is None:
            return 1.0
        params = dict(params or {})
        base_params = {k: v for k, v in params.items() if k not in self.step_params}
        base = self.steps(stimulus, duration, self.options(), base_params)[0]
        return self.steps(stimulus, duration, options, params)[0] / base if base > 0 else 1.0

    @property
    def scale_inputs(self) -> dict[str, ParamInfo]:
        """The physical inputs of :attr:`scale`, by flat name (empty: the model does not scale)."""
        return self.scale.inputs if self.scale is not None else {}

    @property
    def stimuli(self) -> tuple[str, ...]:
        return tuple(self.stimulus_kinds)

    @property
    def option_infos(self) -> dict[str, ParamInfo]:
        return infos(self.options)

    @property
    def sweepable(self) -> bool:
        return self.sweep_chunk > 0

    @property
    def time_unit_symbol(self) -> str:
        return time_unit_symbol(self.time_unit)

    @property
    def records_every_metric(self) -> bool:
        """Whether a run of this model measures all its metrics at once (recorded runs): a
        sweep then keeps every metric per cell, not only the mapped one."""
        return bool(self.metrics) and all(m.of_run is not None for m in self.metrics)

    def metric(self, name: str) -> Metric:
        for m in self.metrics:
            if m.name == name:
                return m
        known = ", ".join(m.name for m in self.metrics) or "none (not sweepable)"
        raise ParameterError("metric", f"{self.name} maps {known}; got {name!r}")

    def stimulus_infos(self, kind: str) -> dict[str, ParamInfo]:
        if kind not in self.stimuli:
            raise ParameterError("stimulus.kind", f"{self.name} takes {', '.join(self.stimuli)}; got {kind!r}")
        return self.stimulus_kinds[kind].infos()

    def build_stimulus(self, kind: str, values: dict):
        """The stimulus object of checked ``values``."""
        values = check_flat(values, self.stimulus_infos(kind), f"stimulus {kind!r}")
        return self.stimulus_kinds[kind].build(values)

    def axis_infos(self, kind: str) -> dict[str, ParamInfo]:
        """What can be a sweep axis under stimulus ``kind``: the numeric parameters, and the
        stimulus's own where ``stimulus_axes``."""
        own = {k: i for k, i in self.params.items() if i.numeric}
        if self.stimulus_axes:
            own.update({k: i for k, i in self.stimulus_infos(kind).items() if i.numeric})
        return own

    def metric_stimuli(self, metric: Metric) -> list[str]:
        """The sweep stimulus kinds under which ``metric`` has a meaning."""
        return [k for k in self.sweep_stimuli if metric.accepts(self.stimulus_infos(k))]

    @property
    def replicate_param(self) -> str | None:
        """The parameter that numbers a chaotic run's replicates (:data:`REPLICATE_PARAM`),
        when the model has one; None for deterministic models."""
        return REPLICATE_PARAM if REPLICATE_PARAM in self.params else None

    def public(self) -> dict:
        """JSON-ready description (``GET /api/models``)."""
        return {"name": self.name, "description": self.description, "kind": self.kind,
                "replicate_param": self.replicate_param,
                "time_unit": self.time_unit, "time_unit_symbol": self.time_unit_symbol,
                "has_replay": self.has_replay, "default_duration": self.default_duration,
                "sweepable": self.sweepable, "sweep_chunk": self.sweep_chunk, "batched": self.batched,
                "costly": self.costly, "stimuli": list(self.stimuli), "default_stimulus": self.default_stimulus,
                "sweep_stimuli": list(self.sweep_stimuli) if self.sweepable else [],
                "sweep_axes": {k: list(self.axis_infos(k)) for k in self.sweep_stimuli} if self.sweepable else {},
                "params": [i.public() for i in self.params.values()],
                "options": [i.public() for i in self.option_infos.values()],
                "metrics": [m.public(self.time_unit, self.metric_stimuli(m)) for m in self.metrics],
                "scalable": bool(self.scale_inputs),
                "physical_inputs": [i.public() for i in self.scale_inputs.values()],
                "sweep_example": self.sweep_example, "part_names": self.part_names,
                "fittable": self.fit is not None, "live": self.live is not None,
                "protocols": list(self.protocols), "readings": list(self.readings),
                "body_word": self.body_word}
