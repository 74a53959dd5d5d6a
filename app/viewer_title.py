"""A run's title for the 3D viewer's panel and the page's 3D status line: the model and the
parameters that set the run apart from the model's defaults, by their declared symbol (in plain
text: "τₛ", never the notation "τ_s") and unit, values to 3 significant digits, booleans as the
page writes them ("true", "false"); never the run's id."""

from __future__ import annotations

import re
from collections.abc import Mapping

MAX_PARAMS = 5  # more would not fit the panel's width

# Unicode's subscript and superscript letters and digits, as the page's plainSymbol
# (static/js/registry.js) writes a symbol in plain text.
_SUB = dict(zip("0123456789aehijklmnoprstuvx+-=()", "₀₁₂₃₄₅₆₇₈₉ₐₑₕᵢⱼₖₗₘₙₒₚᵣₛₜᵤᵥₓ₊₋₌₍₎"))
_SUP = dict(zip("0123456789abcdefghijklmnoprstuvwxyz+-", "⁰¹²³⁴⁵⁶⁷⁸⁹ᵃᵇᶜᵈᵉᶠᵍʰⁱʲᵏˡᵐⁿᵒᵖʳˢᵗᵘᵛʷˣʸᶻ⁺⁻"))


def plain_symbol(symbol: str) -> str:
    """A symbol as plain text: "τ_s" -> "τₛ", "η_a^eff" -> "ηₐᵉᶠᶠ"; a part Unicode cannot write
    (capitals: "S_mass" works, "ε_CFe" does not) in parentheses, "ε(CFe)"; never "_" or "^"."""
    def one(m: re.Match) -> str:
        op, text = m[1], m[2]
        table = _SUB if op == "_" else _SUP
        if all(c in table for c in text):
            return "".join(table[c] for c in text)
        return f"({text})" if op == "_" else f"^({text})"
    return re.sub(r"([_^])([^_^/\s|]+)", one, symbol)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if not isinstance(v, (int, float)):
        return str(v)
    return f"{v:.3g}"


def run_title(model: str, params: Mapping | None, *, what: str | None = None) -> str:
    """E.g. "MuJoCo dung beetle: f = 1.5 Hz, Sₘₐₛₛ = 3"; ``what`` replaces the model's name."""
    from sim.models import MODELS

    spec = MODELS.get(model)
    name = what or (spec.description.split(",")[0].split("(")[0].strip() if spec else model)
    infos = spec.params if spec else {}
    parts = []
    for key, v in (params or {}).items():
        info = infos.get(key)
        if info is not None and info.default == v:
            continue
        symbol = plain_symbol(getattr(info, "symbol", None) or key)
        unit = getattr(info, "unit", "") or ""
        unit = "" if unit == "1" or isinstance(v, (bool, str)) else f" {unit}"
        parts.append(f"{symbol} = {_value(v)}{unit}")
    if not parts:
        return f"{name}: defaults"
    more = f", and {len(parts) - MAX_PARAMS} more" if len(parts) > MAX_PARAMS else ""
    return f"{name}: {', '.join(parts[:MAX_PARAMS])}{more}"
