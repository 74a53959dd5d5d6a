"""Request and response bodies of the HTTP API (pydantic: validation at the edge only)."""

from __future__ import annotations

from typing import Annotated, Any, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictStr

from sim import models
from sim.analysis import presets, readings
from sim.analysis.sweeps.schema import sweep_spec_schema
from sim.contract import Kind
from sim.requests import request_schema

Finite = Annotated[float, Field(allow_inf_nan=False)]
#: A number given as a JSON number (the string "1" is refused, not read as 1).
StrictFinite = Annotated[float, Field(strict=True, allow_inf_nan=False)]
#: A parameter value: a number (never NaN or infinity), a word (an enum) or a switch.
Scalar = Union[StrictBool, Finite, Annotated[StrictStr, Field(max_length=64)]]
Name = Annotated[str, Field(min_length=1, max_length=64)]
Status = Literal["queued", "running", "done", "failed", "cancelled"]
# The registries' names as enums, so the OpenAPI document lists what the service runs.
PresetName = Literal[tuple(presets.PRESETS)]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


#: One run of one model: the union of the models' request schemas (sim.requests), generated
#: from their declarations and told apart by ``model``. Times are in the model's unit.
SimulationRequest = Annotated[Union[tuple(request_schema(name) for name in models.MODELS)],
                              Field(discriminator="model")]
#: One small run of each model that declares one (ModelSpec.run_example), named by the model.
SIMULATION_EXAMPLES = {name: {"summary": spec.description, "value": {"model": name, **spec.run_example}}
                       for name, spec in models.MODELS.items() if spec.run_example}
#: A sweep of the first sweepable model, from its own example (ModelSpec.sweep_example).
SWEEP_EXAMPLE = next({"model": name, **spec.sweep_example} for name, spec in models.MODELS.items()
                     if spec.sweepable and spec.sweep_example)
#: The models POST /api/scale places a physical joint on (ModelSpec.scale).
SCALABLE = tuple(name for name, spec in models.MODELS.items() if spec.scale is not None)


class AheadJob(BaseModel):
    id: str
    kind: str | None
    label: str = Field(description="how the page names it: a thesis map by its figure (\"Fig. 7.6A\"), another "
                                    "job by its model")


class Progress(BaseModel):
    done: int
    total: int
    eta_s: float | None = Field(None, description="a queued or running job: seconds until it is done (a sweep: "
                                                 "from the measured time per cell; a run or fit: from the tasks "
                                                 "ahead of it and the measured task times; null: not known)")
    position: int | None = Field(None, description="a queued job: how many queued tasks start before its first "
                                                   "(0: it is next); null once it runs")
    wait_s: float | None = Field(None, description="a queued sweep: seconds until its first task starts (the work "
                                                 "ahead of it at the measured rates; its eta_s includes it); null "
                                                 "once it runs")
    ahead: list[AheadJob] = Field(default_factory=list, description="a queued sweep: the jobs whose tasks run or "
                                                                    "start before its first, in that order")


class JobOut(BaseModel):
    id: str
    kind: Literal["simulation", "sweep", "fit"]
    status: Status
    url: str
    cached: bool = False
    error: str | None = None
    progress: Progress
    created: float
    started: float | None = None
    finished: float | None = None
    elapsed_s: float | None = None
    code_version: str


class SimulationOut(JobOut):
    request: dict[str, Any]
    result: dict[str, Any] | None = Field(None, description="when done: t, theta_deg, activations, torque, flags, ...")


class JobSummary(JobOut):
    model: str | None = Field(None, description="the model run (simulations and sweeps)")
    params: dict[str, Any] | None = Field(None, description="the run's parameters (simulations)")
    has_replay: bool = Field(False, description="a replay can be fetched (GET .../replay)")


class JobList(BaseModel):
    items: list[JobSummary]


class ReadingIn(Strict):
    """One reading of an ambiguity of the thesis (GET /api/models ``readings``) for this sweep."""

    name: Literal[tuple(r.name for r in readings.READINGS if r.param is not None)]
    choice: Scalar = Field(description="the value of the reading's parameter (one of its choices, or any valid value)")


class SweepRequest(Strict):
    """A preset by name (optionally with ``count`` cells per axis), or a full spec; optionally
    under one reading of an ambiguity (``reading``)."""

    preset: PresetName | None = None
    count: int | None = Field(None, ge=2, le=512, description="cells per axis instead of the preset's")
    spec: Optional[sweep_spec_schema()] = Field(None, description="a sweep spec as in GET /api/presets (its "
                                                                 "schema: the model's, sim.analysis.sweeps.schema)")
    trace_id: Annotated[str, Field(max_length=64)] | None = Field(
        None, description="map the RMSE (eq. 5.1) against an uploaded trace (POST /api/traces)")
    reading: ReadingIn | None = Field(None, description="set the reading's parameter of the sweep to ``choice``")

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"preset": "fig6_4B"}, {"preset": "fig6_4B", "count": 16},
        {"spec": SWEEP_EXAMPLE}]})


class SweepOut(JobOut):
    result: dict[str, Any] | None = Field(
        None, description="spec, unit, axes, values (null where not computed), flags, flag_names, extra")


class CellRequest(BaseModel):
    model: str
    params: dict[str, Any]
    stimulus: dict[str, Any]
    duration: float
    options: dict[str, Any]


class CellMetric(BaseModel):
    value: float | None = Field(description="null where undefined")
    flag: str | None = Field(description="the metric's own flag name (sim.flags); null where the store keeps none")


class CellMetrics(BaseModel):
    """What the store holds of one sweep cell, read without running anything."""

    index: int
    computed: bool = Field(description="false while the cell is not finished (or was lost): POST its run instead")
    metric: str = Field(description="the metric the map shows")
    metrics: dict[str, CellMetric] = Field(description="every metric its run measured, by name")


class CellSketch(BaseModel):
    """A cell's run drawn small (sim.bodies.beetle_sketch): the thorax path [cm] and the legs'
    stance bars [s]."""

    cell: int = Field(description="flat index, last axis fastest")
    params: dict[str, Any] = Field(description="the cell's axis values")
    t_end: float = Field(description="the run's last sample [s]")
    path: list[list[float | None]] = Field(description="thorax [x, y, z] rows [cm], x forward, y left, z up")
    stance: dict[str, list[list[float]]] = Field(description="per leg, [start, end] of each stance [s]")


class CellSketches(BaseModel):
    cells: list[CellSketch] = Field(description="the asked cells that have a stored sketch, by cell")


class ParamOut(BaseModel):
    """One declared parameter (sim.params.ParamInfo)."""

    name: str
    symbol: str
    unit: str
    type: Literal["float", "int", "bool", "choice"]
    choices: list[str]
    default: float | int | bool | str | None
    min: float | None
    max: float | None
    min_exclusive: bool
    optional: bool
    description: str


class MetricOut(BaseModel):
    name: str
    symbol: str
    unit: str
    description: str
    needs: str | None = Field(None, description="what the metric needs, in words (a stimulus parameter or a trace)")
    needs_trace: bool = Field(description="a reference trace (metric_options.trace or a trace_id)")
    stimuli: list[str] = Field(description="the sweep stimulus kinds under which this metric has a meaning")


class ModelOut(BaseModel):
    """A model and what it can do (its registry entry, sim.models.ModelSpec)."""

    name: str
    description: str
    kind: Kind
    replicate_param: str | None = Field(None, description="the parameter that numbers a chaotic run's replicates "
                                                         "(null: the model's runs are deterministic)")
    time_unit: str
    time_unit_symbol: str = Field(description="the time unit as written (τ for tau)")
    has_replay: bool
    default_duration: float
    sweepable: bool
    sweep_chunk: int = Field(description="cells per sweep task")
    batched: bool = Field(description="a sweep task steps its cells together on threads")
    costly: bool = Field(description="each simulated second costs real time: own duration and sweep limits")
    sweep_stimuli: list[str] = Field(description="the stimulus kinds a sweep of this model takes")
    sweep_axes: dict[str, list[str]] = Field(description="per sweep stimulus kind, the parameters that can be axes")
    scalable: bool = Field(description="POST /api/scale places a physical joint on this model's groups")
    physical_inputs: list[ParamOut] = Field(description="the physical inputs of POST /api/scale for this model")
    stimuli: list[str] = Field(description="the stimulus kinds the model takes")
    default_stimulus: dict[str, Any]
    params: list[ParamOut]
    options: list[ParamOut]
    metrics: list[MetricOut] = Field(description="what a sweep of this model can map (empty: not sweepable)")
    sweep_example: dict[str, Any] = Field(description="a small map to start a custom sweep from")
    part_names: dict[str, str] = Field(default_factory=dict,
                                       description="the parts a result names by code (joint 'L1_CFe') in words")
    fittable: bool = Field(False, description="POST /api/fits fits this model's groups to a trace")
    live: bool = Field(False, description="the viewer can play a run of this model as it simulates")
    protocols: list[str] = Field(default_factory=list, description="the named stimulus protocols it takes")
    readings: list[str] = Field(default_factory=list,
                                description="the readings without a parameter that concern its equations")
    body_word: str = Field("body", description="what a replay of this model shows, one word for labels "
                                               "('Follow the beetle', 'Frame the joint')")


class StimulusOut(BaseModel):
    kind: str
    params: list[ParamOut]


class ReadingOut(BaseModel):
    name: str = Field(description="the ambiguity, e.g. 'L_min/L_0'")
    param: str | None = Field(description="the parameter that switches it (null: none does)")
    where: Literal["params", "stimulus"] = Field(description="a model parameter (a sweep's fixed) or a stimulus one")
    choices: list[Any] = Field(description="the readings worth comparing, the chapter 6 presets' first")
    equation: str
    why: str
    doc: str
    switchable: bool
    models: list[str] = Field(description="the models it concerns: those that declare its parameter, or, "
                                          "with none, those whose equations it names (GET /api/models names)")


class FlagOut(BaseModel):
    code: int
    name: str
    description: str


class BackendsOut(BaseModel):
    """The engines of models with a ``backend`` option (the beetle: sim.bodies.backends)."""

    choices: list[str] = Field(description="every backend a request may name")
    available: list[str] = Field(description="those this installation runs (warp needs the extra gpu)")
    sweep_default: str = Field(description="the backend of sweeps that name none (settings: sweep_backend)")


class ModelsOut(BaseModel):
    models: list[ModelOut]
    flags: list[FlagOut] = Field(description="what a cell's or run's flag code means (sim.flags)")
    flag_codes: dict[str, int] = Field(description="flag name -> code")
    stimuli: list[StimulusOut]
    protocols: list[str]
    readings: list[ReadingOut] = Field(description="where the thesis can be read two ways (sim.analysis.readings)")
    backends: BackendsOut


class ClaimOut(BaseModel):
    kind: Literal["line", "region", "contour", "point"]
    label: str
    quote: str = Field(description="the thesis's sentence")
    section: str
    note: str = Field("", description="what a reader needs beside the quote (e.g. the thesis's symbol for our axis)")
    param: str | None = None
    value: float | None = None
    bounds: dict[str, tuple[float, float]] | None = None
    metric: str | None = None
    level: float | None = None
    at: dict[str, float] | None = None


class RegimeOut(BaseModel):
    name: str
    meaning: str


class PresetOut(BaseModel):
    name: str
    title: str
    model: str
    metric: str
    n_cells: int
    spec: dict[str, Any]
    figure: str = Field(description="the thesis figure, e.g. 'Fig. 6.4B'")
    caption: str = Field(description="the figure in one line")
    claims: list[ClaimOut] = Field(description="what the thesis states about it (sim.analysis.thesis_claims)")
    regimes: list[RegimeOut] = Field(description="the regimes the thesis names on it")
    variant: str = Field("", description="what tells it from the other presets of its figure, e.g. 'γ = 0.1'")
    note: str = Field("", description="where our map shows another quantity than the thesis's figure: what and why")


class RegimeLabelOut(BaseModel):
    name: str
    at: dict[str, float] = Field(description="axis name -> value of the labelled cell")
    cells: int
    fraction: float
    rule: str = Field(description="the class's rule on r = value / map maximum, e.g. 'r ≥ 0.9'")


class RegimesOut(BaseModel):
    criterion: str = Field(description="how our map's cells are classed (sim.analysis.regimes)")
    names: list[RegimeOut]
    labels: list[RegimeLabelOut] = Field(description="from our finished map; empty while it computes")


class ThesisOverlay(BaseModel):
    preset: str | None = Field(description="the preset the map draws, by its spec's title (null: none)")
    figure: str | None
    caption: str | None
    claims: list[ClaimOut]
    regimes: RegimesOut
    summary: list[str] = Field(default_factory=list,
                               description="the metrics the figure's text reads each cell by (a table beside the map)")


class PresetsOut(BaseModel):
    presets: list[PresetOut]
    reference: str = Field(description="the preset a first visit shows (the reference map of chapter 6)")


class TraceOut(BaseModel):
    id: str
    rows: int
    t_start: float
    t_stop: float


class FitRequest(Strict):
    trace_id: Annotated[str, Field(max_length=64)]
    seed: int = Field(0, ge=0, le=2**31 - 1)
    ensemble: int = Field(1, ge=1, le=10)
    maxiter: int = Field(200, ge=1, le=1000)
    fixed: dict[Name, StrictFinite] = Field(default_factory=dict, max_length=16)


class FitOut(JobOut):
    result: dict[str, Any] | None = None


def _scale_defaults(model: str) -> dict:
    return {k: i.default for k, i in models.get(model).scale_inputs.items()}


def _groups_of_defaults(model: str) -> dict:
    spec = models.get(model)
    return {k: v for k, v in spec.scale.to_groups(_scale_defaults(model), "exact").items() if k in spec.params}


class ScaleRequest(Strict):
    """Physical parameters (CGS) to the nondimensional groups (Table 4.1), or back."""

    model: Literal[SCALABLE] = Field(description="a model whose spec declares a scale (GET /api/models: scalable)")
    physical: dict[Name, StrictFinite] = Field(default_factory=dict, max_length=64,
                                         description="kappa_j, beta_j, m, l, L0, beta_max, tau, ... (CGS, s)")
    groups: dict[Name, StrictFinite] | None = Field(None, max_length=64,
                                              description="groups to convert back to a physical joint")
    convention: Literal["exact", "table_4_1"] = "exact"

    # Each scalable model's physical inputs at their declared defaults (sim.contract.Scale), and
    # back from their groups: the numbers come from the declarations, not from here.
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        *({"model": name, "physical": _scale_defaults(name)} for name in SCALABLE),
        *({"model": name, "groups": _groups_of_defaults(name)} for name in SCALABLE)]})


class ScaleOut(BaseModel):
    model: str
    groups: dict[str, float | None]
    physical: dict[str, float | None]
