"""The schema of a sweep spec, generated per model from the same declarations as its run
requests (:mod:`sim.requests`): the axes' names are the parameters the model lets a sweep
vary, ``fixed`` is the model's parameter schema, ``stimulus`` its sweep stimuli's schemas,
``metric`` its metrics, and the integration settings are the engine's declared options. Every
door checks a sweep with it: Python (:class:`~sim.analysis.sweeps.SweepSpec`), the CLI and
HTTP (``app.schemas.SweepRequest`` takes the union :func:`sweep_spec_schema`)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Annotated, Literal, Optional, Union

from sim import models
from sim.contract import MetricOptions
from sim.joints.engine import EngineOptions
from sim.params import ParameterError, Validated, error_loc, error_message, field_type, infos, param, schema
from sim.requests import params_schema, stimulus_schema

#: Output interval of a sweep cell of the engine models [tau]: twice a single run's, which
#: halves a chunk's memory; every metric refines its extremes between samples.
SWEEP_DT_OUT = 2e-3
#: Longest reference trace of the RMSE (samples).
MAX_TRACE_SAMPLES = 100_000


@dataclass(frozen=True, kw_only=True)
class AxisFields(Validated):
    """The declared fields of a sweep axis (:class:`~sim.analysis.sweeps.Axis`)."""

    start: float = param(1.0, symbol="start", doc="first value (a log axis: > 0)")
    stop: float = param(1.0, symbol="stop", doc="last value (a log axis: > 0)")
    count: int = param(16, symbol="n", lo=1, hi=4096, doc="values along the axis")
    scale: str = param("log", symbol="scale", choices=("linear", "log"), doc="spacing of the values")


AXIS_FIELDS = infos(AxisFields)


@dataclass(frozen=True, kw_only=True)
class ReplicateFields(Validated):
    """How many replicates a sweep runs per cell (models with a ``replicate`` parameter)."""

    replicates: int = param(1, symbol="n_rep", lo=1, hi=32,
                            doc="runs per cell (replicate = 0 .. n-1); a cell's value is their median, its "
                                "range the extra columns <metric>_min and <metric>_max")


REPLICATE_FIELDS = infos(ReplicateFields)
_ENGINE = infos(EngineOptions)
_SCHEMAS: dict = {}


def _camel(name: str) -> str:
    return "".join(p.capitalize() for p in name.split("_"))


def axis_names(spec: models.ModelSpec) -> tuple[str, ...]:
    """Every parameter that can be an axis of a sweep of ``spec``, under any of its sweep stimuli."""
    return tuple(dict.fromkeys(n for k in spec.sweep_stimuli for n in spec.axis_infos(k)))


def _axis_schema(spec: models.ModelSpec):
    from pydantic import ConfigDict, Field, create_model
    fields = {k: (field_type(i), ... if k != "scale" else i.default) for k, i in AXIS_FIELDS.items()}
    # The name is checked against the model's axes by the spec itself, which says which it takes.
    return create_model(f"{_camel(spec.name)}Axis", __config__=ConfigDict(extra="forbid", strict=True),
                        name=(Annotated[str, Field(min_length=1, max_length=64, examples=list(axis_names(spec)))],
                              Field(description="the parameter varied: one of the model's sweep_axes")), **fields)


def bounded_list(item, max_length: int):
    """A list type of at most ``max_length`` items whose length is checked before its items,
    and whose items are refused at the first bad one (not with one error each)."""
    from pydantic import BeforeValidator, Field
    from pydantic_core import PydanticCustomError

    def length_first(v):
        if isinstance(v, (list, tuple)) and len(v) > max_length:
            raise PydanticCustomError("too_long", "at most {max_length} items, not {actual_length}",
                                      {"max_length": max_length, "actual_length": len(v)})
        return v
    return Annotated[list[item], Field(max_length=max_length, fail_fast=True), BeforeValidator(length_first)]


def _metric_options_schema():
    from pydantic import ConfigDict, Field, create_model
    if "trace" not in _SCHEMAS:
        finite = Annotated[float, Field(allow_inf_nan=False)]
        samples = bounded_list(finite, MAX_TRACE_SAMPLES)
        trace = create_model("Trace", __config__=ConfigDict(extra="forbid", strict=True),
                             __doc__="A reference trajectory: times (increasing) and angles [deg].",
                             t=(samples, ...), theta_deg=(samples, ...))
        _SCHEMAS["trace"] = create_model("SweepMetricOptions", __base__=schema("MetricOptionsParams", infos(MetricOptions)),
                                         trace=(Optional[trace], Field(None, description="rmse: the reference trace")))
    return _SCHEMAS["trace"]


def spec_schema(name: str):
    """The pydantic model of a sweep of model ``name`` (cached)."""
    from pydantic import ConfigDict, Field, create_model
    if name not in _SCHEMAS:
        spec = models.get(name)
        kinds = [stimulus_schema(spec, k) for k in spec.sweep_stimuli]
        stim = kinds[0] if len(kinds) == 1 else Annotated[Union[tuple(kinds)], Field(discriminator="kind")]
        unit = spec.time_unit_symbol
        backend = spec.option_infos.get("backend")
        engines = {} if backend is None else {
            "backend": (Optional[field_type(backend)], Field(None, description=f"{backend.doc}; unset: the "
                                                                              "service's default for sweeps"))}
        _SCHEMAS[name] = create_model(
            f"{_camel(name)}Sweep", __config__=ConfigDict(extra="forbid", strict=True),
            __doc__=f"A sweep of {spec.description}.",
            model=(Literal[name], Field(description="the model (GET /api/models)")),
            axes=(Annotated[list[_axis_schema(spec)], Field(min_length=1, max_length=2)], ...),
            metric=(Literal[tuple(m.name for m in spec.metrics)], Field(description="what the map shows")),
            fixed=(params_schema(name), Field(default_factory=dict, description="parameters held fixed over the grid")),
            stimulus=(Optional[stim], Field(None, description=f"unset: {spec.default_stimulus}")),
            duration=(Optional[Annotated[float, Field(gt=0, allow_inf_nan=False)]],
                      Field(None, description=f"simulated time per cell [{unit}]; unset: {spec.default_duration:g}")),
            dt_out=(field_type(_ENGINE["dt_out"]), SWEEP_DT_OUT),
            scheme=(field_type(_ENGINE["scheme"]), _ENGINE["scheme"].default),
            h_max=(field_type(_ENGINE["h_max"]), _ENGINE["h_max"].default),
            metric_options=(_metric_options_schema(), Field(default_factory=dict)),
            replicates=(field_type(REPLICATE_FIELDS["replicates"]), 1), **engines,
            title=(Annotated[str, Field(max_length=200)], ""),
            preset=(Annotated[str, Field(max_length=64, pattern=r"^[A-Za-z0-9_.]*$")],
                    Field("", description="the thesis map this spec draws (its overlay); empty for one's own")))
    return _SCHEMAS[name]


def sweep_spec_schema():
    """The union of every sweepable model's sweep schema, told apart by ``model``."""
    from pydantic import Field
    sweepable = [spec_schema(n) for n, s in models.MODELS.items() if s.sweepable]
    return Annotated[Union[tuple(sweepable)], Field(discriminator="model")]


def check(d: dict) -> None:
    """Check a spec's fields (``SweepSpec.to_dict()`` form) by the schema of its model; raises
    :class:`ParameterError` naming the field (an axis by its parameter: ``axes.eta_a.count``)."""
    from pydantic import ValidationError
    try:
        spec_schema(d["model"]).model_validate(d)
    except ValidationError as exc:
        e = exc.errors()[0]
        loc = error_loc(e, d)
        if len(loc) > 1 and loc[0] == "axes" and isinstance(loc[1], int):
            axes = d.get("axes") or ()
            name = axes[loc[1]].get("name") if loc[1] < len(axes) and isinstance(axes[loc[1]], dict) else None
            if isinstance(name, str) and re.fullmatch(r"\w+", name):
                loc[1] = name
        raise ParameterError(".".join(str(p) for p in loc) or "spec", error_message(e)) from None
