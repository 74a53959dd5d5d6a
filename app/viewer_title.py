"""A run's title for the 3D viewer's panel: the model and the parameters that set the run apart
from the model's defaults, by symbol and unit (the models' parameter declarations), values to
3 significant digits; never the run's id."""

from __future__ import annotations

from collections.abc import Mapping

MAX_PARAMS = 5  # more would not fit the panel's width


def _value(v) -> str:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    return f"{v:.3g}"


def run_title(model: str, params: Mapping | None, *, what: str | None = None) -> str:
    """E.g. "MuJoCo dung beetle: f = 1.5 Hz, S_mass = 3"; ``what`` replaces the model's name."""
    from sim.models import MODELS

    spec = MODELS.get(model)
    name = what or (spec.description.split(",")[0].split("(")[0].strip() if spec else model)
    infos = spec.params if spec else {}
    parts = []
    for key, v in (params or {}).items():
        info = infos.get(key)
        if info is not None and info.default == v:
            continue
        symbol = getattr(info, "symbol", None) or key
        unit = getattr(info, "unit", "") or ""
        unit = "" if unit == "1" else f" {unit}"
        parts.append(f"{symbol} = {_value(v)}{unit}")
    if not parts:
        return f"{name}: defaults"
    more = f", and {len(parts) - MAX_PARAMS} more" if len(parts) > MAX_PARAMS else ""
    return f"{name}: {', '.join(parts[:MAX_PARAMS])}{more}"
