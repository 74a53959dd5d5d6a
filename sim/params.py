"""Parameter machinery shared by every model: each parameter declared once.

Each model's parameters are a frozen keyword-only dataclass whose fields are declared with
:func:`param`: type (float, int, bool or one of a set of words), symbol, unit, allowed range,
default and description. From that one declaration come

* the check of a single parameter set at construction (:class:`Validated`) and of a batch
  of arrays in the engine (:func:`check_batch`), with :func:`check_value`;
* the request schemas (:func:`schema`: pydantic models whose fields carry the same type,
  range and description), used for HTTP bodies, for the CLI's ``--set NAME=VALUE`` strings
  (:func:`validate` with ``strings=True``) and for sweep specs;
* the listing of ``/api/models`` and of the CLI's ``--help`` (:meth:`ParamInfo.public`).

Every refusal is a :class:`ParameterError` naming the field, with one reason worded by
:func:`check_value`, whichever door the value came in by.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from contextlib import contextmanager
from typing import Annotated, Any, Literal, Mapping

import numpy as np

Kind = Literal["float", "int", "bool", "choice"]

#: The engine bounds: what a number may be where its physics declares no bound of its own (a
#: side of :func:`param`'s range left open). A magnitude above ``MAGNITUDE_MAX`` (in the
#: parameter's own unit) is refused, and so is a strictly positive quantity (``lo=0``,
#: ``lo_open``: it divides, or sets a time scale) below ``POSITIVE_MIN``. The thesis's values
#: lie within 1e-5 to 1e4 in these units (J_hat 1e-4, eta_a 66 to 1e3, kappa_max 1320 dyn/cm),
#: so every map it draws is inside by six decades or more; and a product of up to 25 values
#: each within [1e-12, 1e12] stays inside float64 (|x| < 1.8e308), so no parameter alone, at
#: its bound with the others at their defaults, overflows the engine's arithmetic (its step
#: size, step count or torque: tests/sim/test_param_bounds.py). A combination of several
#: values at their bounds still can (eta_a = 1e12 with J_hat = 1e-12 asks for more steps than
#: a 64-bit count holds): such a run is flagged ``overflow`` (:mod:`sim.flags`), never "ok".
#: docs/model.md ("Engine bounds") lists each parameter's range.
MAGNITUDE_MAX = 1e12
POSITIVE_MIN = 1e-12


@dataclass(frozen=True, kw_only=True)
class ParamInfo:
    """Description of one model parameter (metadata of a dataclass field).

    ``kind`` is its type; ``choices`` the words a ``"choice"`` accepts; ``optional`` allows
    None (meaning what ``doc`` says, e.g. "the scheme's own step")."""

    name: str
    symbol: str
    unit: str
    default: Any
    doc: str
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False  # True when the lower bound itself is not allowed (e.g. J_hat > 0)
    allow_inf: bool = False  # True for limits where +/-infinity means "no limit"
    kind: Kind = "float"
    choices: tuple[str, ...] = ()
    optional: bool = False

    @property
    def numeric(self) -> bool:
        return self.kind in ("float", "int")

    @property
    def range_text(self) -> str:
        """The allowed range in words ("[1e-12, 1e+12]", "(0, 1]"), "" for a non-number."""
        if not self.numeric:
            return ""
        return f"{'(' if self.lo_open else '['}{self.lo:g}, {self.hi:g}]"

    def public(self) -> dict:
        """JSON-ready description (``/api/models``): no infinities, which JSON cannot hold."""
        def num(x):
            return x if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) else None
        default = self.default if not isinstance(self.default, float) else num(self.default)
        return {"name": self.name, "symbol": self.symbol, "unit": self.unit, "type": self.kind,
                "choices": list(self.choices), "default": default,
                "min": num(self.lo) if self.numeric else None, "max": num(self.hi) if self.numeric else None,
                "min_exclusive": self.lo_open, "optional": self.optional, "description": self.doc}


def _kind_of(default, choices) -> Kind:
    if choices:
        return "choice"
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, int):
        return "int"
    return "float"


def param(default, *, symbol: str, doc: str, unit: str = "1", lo: float = -math.inf, hi: float = math.inf,
          lo_open: bool = False, allow_inf: bool = False, choices: tuple[str, ...] = (),
          kind: Kind | None = None, optional: bool = False):
    """A dataclass field with its type, physical documentation and allowed range. The type
    follows the default (``True`` a switch, ``3`` an integer, ``3.0`` a number, a word with
    ``choices``) unless ``kind`` says otherwise. A side of the range left open takes the
    engine bound (:data:`MAGNITUDE_MAX`, :data:`POSITIVE_MIN`) unless ``allow_inf``."""
    if not allow_inf:
        hi = min(hi, MAGNITUDE_MAX)
        lo = max(lo, -MAGNITUDE_MAX)
        if lo_open and lo == 0:
            lo, lo_open = POSITIVE_MIN, False
    meta = {"symbol": symbol, "unit": unit, "doc": doc, "lo": lo, "hi": hi, "lo_open": lo_open,
            "allow_inf": allow_inf, "choices": tuple(choices), "optional": optional,
            "kind": kind or _kind_of(default, choices)}
    return field(default=default, metadata=meta)


def infos(cls) -> dict[str, ParamInfo]:
    """Every documented parameter of a parameter dataclass, by field name."""
    out = {}
    for f in dataclasses.fields(cls):
        if "symbol" not in f.metadata:
            continue
        m = f.metadata
        out[f.name] = ParamInfo(name=f.name, symbol=m["symbol"], unit=m["unit"], default=f.default,
                                lo=m["lo"], hi=m["hi"], doc=m["doc"], lo_open=m["lo_open"],
                                allow_inf=m["allow_inf"], kind=m["kind"], choices=m["choices"],
                                optional=m["optional"])
    return out


def renamed(known: Mapping[str, ParamInfo], prefix: str = "", suffix: str = "",
            defaults: Mapping[str, Any] | None = None) -> dict[str, ParamInfo]:
    """``known`` under flat names ``prefix + name + suffix`` (a composite model's namespace),
    with the composite's own ``defaults`` where it has them."""
    defaults = defaults or {}
    return {f"{prefix}{k}{suffix}": dataclasses.replace(v, name=f"{prefix}{k}{suffix}",
                                                         default=defaults.get(k, v.default))
            for k, v in known.items()}


class ParameterError(ValueError):
    """A parameter name or value that a model does not accept. ``field`` names the culprit."""

    def __init__(self, field: str, reason: str):
        super().__init__(f"{field}: {reason}")
        self.field = field
        self.reason = reason


@contextmanager
def under(prefix: str, *, whole: bool = False):
    """ParameterErrors raised inside name their field under ``prefix`` (``params`` turns
    ``eta_a`` into ``params.eta_a``), or, with ``whole``, by ``prefix`` alone."""
    try:
        yield
    except ParameterError as e:
        raise ParameterError(prefix if whole else f"{prefix}.{e.field}", e.reason) from None


def _reason(info: ParamInfo, value: Any) -> tuple[str | None, Any]:
    """(why ``value`` is refused or None, the value as its type: float array, int, bool or word)."""
    if value is None:
        return (None, None) if info.optional else ("must be given (null is not allowed)", None)
    if info.kind == "bool":
        return (None, value) if isinstance(value, (bool, np.bool_)) else ("must be true or false", None)
    if info.kind == "choice":
        if isinstance(value, str) and value in info.choices:
            return None, value
        return f"must be one of {', '.join(info.choices)}", None
    if isinstance(value, (bool, np.bool_, str)):
        return f"must be {'an integer' if info.kind == 'int' else 'a number'}, got {value!r}", None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return f"must be a number, got {value!r}", None
    if arr.dtype == object or np.any(np.isnan(arr)) or (not info.allow_inf and not np.all(np.isfinite(arr))):
        return "must be finite (got NaN or infinity)", None
    unit = "" if info.unit == "1" else f" {info.unit}"
    if info.lo_open and np.any(arr <= info.lo):
        return f"must be > {info.lo:g}{unit}", None
    if not info.lo_open and np.any(arr < info.lo):
        return f"must be >= {info.lo:g}{unit}", None
    if np.any(arr > info.hi):
        return f"must be <= {info.hi:g}{unit}", None
    if info.kind == "int":
        if np.any(arr != np.round(arr)):
            return "must be an integer", None
        return None, (int(arr) if arr.ndim == 0 else arr.astype(np.int64))
    return None, (float(arr) if arr.ndim == 0 else arr)


def check_value(info: ParamInfo, value: Any):
    """Validate a scalar (or, for numbers, an array) against ``info``; returns it as its type
    (float or a float array for numbers, int or an int array for integers, bool, the word)."""
    reason, out = _reason(info, value)
    if reason is not None:
        raise ParameterError(info.name, reason)
    return out


class Validated:
    """Mixin: validate every documented field in ``__post_init__``."""

    def __post_init__(self):
        for name, info in infos(type(self)).items():
            check_value(info, getattr(self, name))

    def as_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


def check_batch(cls, values: Mapping[str, Any]) -> dict[str, Any]:
    """Validate a mapping of parameter arrays for ``cls``; unknown names raise ParameterError."""
    return check_flat(values, infos(cls), cls.__name__)


def check_flat(values: Mapping[str, Any], known: Mapping[str, ParamInfo], model: str) -> dict[str, Any]:
    """Validate flat ``name -> value`` parameters of a composite model against ``known``;
    returns them as their types."""
    out = {}
    for name, value in values.items():
        if name not in known:
            raise ParameterError(name, f"unknown parameter of {model}; known: {', '.join(sorted(known))}")
        out[name] = check_value(known[name], value)
    return out


def pick(values: Mapping[str, Any], cls) -> dict[str, Any]:
    """The entries of ``values`` that are documented fields of ``cls``."""
    names = infos(cls)
    return {k: v for k, v in values.items() if k in names}


# --- request schemas (pydantic), generated from the declarations ---

_TRUE, _FALSE = ("true", "1", "yes", "on"), ("false", "0", "no", "off")


def from_string(info: ParamInfo, text: str):
    """A value as typed on a command line ("1.5", "inf", "true", "rest", "null")."""
    t = text.strip()
    if info.optional and t.lower() in ("null", "none"):
        return None
    try:
        if info.kind == "float":
            return float(t)
        if info.kind == "int":
            return int(t)
    except ValueError:
        return text  # refused by check_value, which names the type
    if info.kind == "bool":
        return True if t.lower() in _TRUE else False if t.lower() in _FALSE else text
    return t


def json_schema(info: ParamInfo) -> dict:
    """The JSON schema of one parameter (OpenAPI), from its declaration."""
    out: dict = {"type": {"float": "number", "int": "integer", "bool": "boolean", "choice": "string"}[info.kind]}
    if info.kind == "choice":
        out["enum"] = list(info.choices)
    if info.numeric:
        if math.isfinite(info.lo):
            out["exclusiveMinimum" if info.lo_open else "minimum"] = info.lo
        if math.isfinite(info.hi):
            out["maximum"] = info.hi
    if info.optional:
        out = {"anyOf": [out, {"type": "null"}]}
    public = info.public()
    if public["default"] is not None:
        out["default"] = public["default"]
    return {**out, "title": info.symbol, "description": info.doc, "x-unit": info.unit}


def field_type(info: ParamInfo):
    """The pydantic type of one parameter, whose one check is :func:`check_value`, so that
    every door (Python, HTTP, CLI) words a refusal alike. Strict: true is no number and, in
    JSON, "1" is a word; with ``context={"strings": True}`` words are parsed first (CLI)."""
    from pydantic import AfterValidator, Field, ValidationInfo, WithJsonSchema
    from pydantic_core import PydanticCustomError

    def check(v, vinfo: ValidationInfo):
        if isinstance(v, str) and (vinfo.context or {}).get("strings"):
            v = from_string(info, v)
        if not isinstance(v, (int, float, str, type(None))):  # bool is an int
            raise PydanticCustomError("parameter", "must be a single value")
        reason, out = _reason(info, v)
        if reason is not None:
            raise PydanticCustomError("parameter", reason)
        return out if isinstance(out, (float, int)) and not isinstance(out, bool) else v

    return Annotated[Any, AfterValidator(check), WithJsonSchema(json_schema(info)), Field(description=info.doc)]


_SCHEMAS: dict = {}


def schema(name: str, known: Mapping[str, ParamInfo]):
    """A pydantic model with one optional field per parameter of ``known`` (unset: the
    declared default), refusing unknown names. Cached by ``name``."""
    from pydantic import ConfigDict, create_model
    key = (name, tuple(known))
    if key not in _SCHEMAS:
        fields = {k: (field_type(i), i.default) for k, i in known.items()}
        _SCHEMAS[key] = create_model(name, __config__=ConfigDict(extra="forbid", strict=True), **fields)
    return _SCHEMAS[key]


def error_loc(e: dict, body: Any = None) -> list:
    """Where a pydantic error points, naming the discriminator (``model``, ``kind``) when the
    tag of a union is missing or unknown. With the validated ``body``, the tags pydantic puts in
    the path of a tagged union (``spec.antagonistic.axes``) are left out: a path names fields."""
    loc = list(e.get("loc", ()))
    if body is not None:
        loc = _without_tags(loc, body)
    if e.get("type") in ("union_tag_invalid", "union_tag_not_found"):
        loc.append(str((e.get("ctx") or {}).get("discriminator", "")).strip("'\""))
    return loc


def _without_tags(loc: list, body: Any) -> list:
    out, node = [], body
    for part in loc:
        if isinstance(node, dict) and part not in node and part in (node.get("model"), node.get("kind")):
            continue  # the union member's tag, not a field
        out.append(part)
        if isinstance(node, dict):
            node = node.get(part)
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
        else:
            node = None
    return out


def error_message(e: dict) -> str:
    return "unknown field" if e.get("type") == "extra_forbidden" else e.get("msg", "invalid")


def error_of(exc, prefix: str = "", body: Any = None) -> ParameterError:
    """The first error of a pydantic ``ValidationError`` as a ParameterError naming its field
    (dotted path, e.g. ``params.eta_a``; ``body``: what was validated, to leave union tags out)."""
    e = exc.errors()[0]
    loc = ".".join(str(p) for p in (prefix, *error_loc(e, body)) if p != "")
    return ParameterError(loc or "request", error_message(e))


def validate(model, values: Mapping[str, Any], prefix: str = "", *, strings: bool = False) -> dict:
    """``values`` checked by the pydantic ``model``; returns the fields that were given, typed.
    ``strings=True`` parses words as the CLI gives them ("1.5", "true", "rest")."""
    from pydantic import ValidationError
    try:
        m = model.model_validate(dict(values), context={"strings": strings})
    except ValidationError as exc:
        raise error_of(exc, prefix) from None
    return m.model_dump(exclude_unset=True)
