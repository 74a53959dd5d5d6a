"""docs/parameters.md: every model's parameters, options and stimulus parameters with their
unit, allowed range and default, written from the declarations (``python -m
sim.tools.param_table > docs/parameters.md``; tests/sim/tools/test_param_table.py checks that
the file is current). Ranges without a physical bound of their own carry the engine bounds of
:mod:`sim.params` (:data:`~sim.params.MAGNITUDE_MAX`, :data:`~sim.params.POSITIVE_MIN`)."""

from __future__ import annotations

import sys

from sim import models
from sim.params import MAGNITUDE_MAX, POSITIVE_MIN, ParamInfo

HEADER = f"""# Parameters and their ranges

Written by `python -m sim.tools.param_table > docs/parameters.md` from the declarations in
`sim/` (one `param()` each); a test keeps this file current. `GET /api/models` lists the same
ranges (`min`, `max`, `min_exclusive`), and `python -m sim simulate --help` prints them.

A side of a range that the physics leaves open carries the **engine bound**: a magnitude of at
most {MAGNITUDE_MAX:g} in the parameter's own unit, and at least {POSITIVE_MIN:g} for a
strictly positive quantity (one that divides or sets a time scale). The thesis's values lie
six decades or more inside. Each value alone at its bound, the others at their defaults,
leaves the joint engines' step count, torque and activation finite
(`tests/sim/test_param_bounds.py`); several values at their bounds together can still
overflow, and such a run or cell is flagged `overflow` (nondimensional engine) or `nonfinite`
(the dimensional joints; MuJoCo models, which are flagged whenever MuJoCo warns), never "ok".
docs/model.md ("Engine bounds") gives the reasons. No parameter takes infinity: a
range-of-motion stop that is not wanted is null.
"""


def _default(p: ParamInfo) -> str:
    d = p.default
    if d is None:
        return "null" if p.optional else "—"
    return f"{d:g}" if isinstance(d, float) else str(d)


def _rows(infos: dict[str, ParamInfo]) -> list[str]:
    out = ["| name | symbol | unit | type | range | default |", "|---|---|---|---|---|---|"]
    for p in infos.values():
        kind = " \\| ".join(p.choices) if p.kind == "choice" else p.kind
        rng = p.range_text + (" (±inf allowed)" if p.allow_inf else "") if p.numeric else ""
        out.append(f"| `{p.name}` | {p.symbol} | {p.unit} | {kind} | {rng} | {_default(p)} |")
    return out


def markdown() -> str:
    lines = [HEADER]
    for spec in models.MODELS.values():
        lines += [f"## `{spec.name}`: {spec.description}", "", "Parameters:", "", *_rows(spec.params), ""]
        if spec.option_infos:
            lines += ["Options:", "", *_rows(spec.option_infos), ""]
        for kind in spec.stimuli:
            infos = spec.stimulus_infos(kind)
            if infos:
                lines += [f"Stimulus `{kind}`:", "", *_rows(infos), ""]
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":
    sys.stdout.write(markdown())
