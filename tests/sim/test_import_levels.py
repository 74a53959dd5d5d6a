"""The import graph of sim/: no circle, and no module imports from a level above its own.

Levels, bottom up (docs/model.md, "Layout"): 0 the declarations and data every layer shares
(params, flags, the model contract, results, the thesis's numbers and stored data); 1 the
joints (levels 1-2 of the thesis's hierarchy); 2 the MuJoCo bodies (levels 3-4); 3 the registry
that collects the models; 4 requests (one run as data); 5 analysis; 6 tools. A module may
import its own level and the levels below. Imports inside functions count too."""

from __future__ import annotations

import ast
from pathlib import Path

SIM = Path(__file__).resolve().parents[2] / "sim"
LEVELS = [
    ("sim.params", "sim.flags", "sim.contract", "sim.results", "sim.data", "sim.worker_process", "sim.lazy"),
    ("sim.joints",),
    ("sim.bodies",),
    ("sim.models",),
    ("sim.requests",),
    ("sim.analysis",),
    ("sim.tools", "sim.__main__"),
]


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SIM.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def level(module: str) -> int | None:
    for i, prefixes in enumerate(LEVELS):
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return i
    return None


def imports_of(path: Path) -> set[str]:
    """The sim modules ``path`` imports (``from sim.x import y`` counts ``sim.x.y`` when that
    is a module, else ``sim.x``)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("sim"))
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("sim") and node.level == 0:
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                out.add(sub if (SIM.parent / (sub.replace(".", "/") + ".py")).exists()
                        or (SIM.parent / sub.replace(".", "/")).is_dir() else node.module)
    return out


def graph() -> dict[str, set[str]]:
    return {module_name(p): imports_of(p) for p in SIM.rglob("*.py")}


def test_every_module_has_a_level():
    assert [m for m in graph() if level(m) is None and m != "sim"] == []


def test_no_module_imports_from_a_higher_level():
    upward = [f"{m} (level {level(m)}) imports {i} (level {level(i)})"
              for m, deps in graph().items() if m != "sim" for i in deps
              if level(i) is not None and level(i) > level(m)]
    assert upward == []


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Every circle that a depth-first walk meets (edges from a package to its own submodules,
    its re-exports, left out)."""
    edges = {m: {d for d in deps if d in g and d != m and not d.startswith(m + ".")} for m, deps in g.items()}
    state: dict[str, int] = {}
    found = []

    def visit(m, stack):
        state[m] = 1
        for d in sorted(edges[m]):
            if state.get(d) == 1:
                found.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d, stack + [d])
        state[m] = 2
    for m in sorted(edges):
        if m not in state:
            visit(m, [m])
    return found


def test_no_import_circle():
    assert cycles(graph()) == []


def test_the_checks_can_fail():
    assert cycles({"a": {"b"}, "b": {"a"}}) == [["a", "b", "a"]]
    assert level("sim.analysis.sweeps.spec") > level("sim.models") > level("sim.bodies.beetle") > level("sim.flags")
