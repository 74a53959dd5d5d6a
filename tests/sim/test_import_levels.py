"""The import graph of sim/: no circle, and no module imports from a level above its own.

Levels, bottom up (docs/model.md, "Layout"): 0 the declarations and data every layer shares
(params, flags, the model contract, results, the thesis's numbers and stored data); 1 the
joints (levels 1-2 of the thesis's hierarchy); 2 the MuJoCo bodies (levels 3-4); 3 the registry
that collects the models; 4 requests (one run as data); 5 analysis; 6 tools. A module may
import its own level and the levels below. Imports inside functions count too, as do relative
imports and modules loaded by a constant string (``importlib.import_module``, ``__import__``);
sim imports no other first-party package (``app``, the tests: sim knows nothing of the service).
Each check is shown failing on injected source (a copy, never the real tree)."""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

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


#: The repository's other first-party packages: sim knows nothing of them (the service, the tests).
ROOT = SIM.parent
OTHER_FIRST_PARTY = tuple(sorted(p.name for p in ROOT.iterdir() if (p / "__init__.py").is_file() and p.name != "sim"))
#: The calls that load a module by its name as a string.
_LOADERS = ("import_module", "__import__")


def _first_party(name: str) -> bool:
    return name.split(".")[0] in ("sim", *OTHER_FIRST_PARTY)


def _module_or_package(name: str) -> str | None:
    """``name`` if it is a module or package of this repository, else None."""
    path = ROOT / name.replace(".", "/")
    return name if path.with_suffix(".py").is_file() or path.is_dir() else None


def _resolve(module: str, is_package: bool, level: int, name: str | None) -> str:
    """The absolute name of a relative import ``level`` dots up from ``module``."""
    package = module.split(".") if is_package else module.split(".")[:-1]
    base = package[: len(package) - (level - 1)] if level > 1 else package
    return ".".join([*base, name] if name else base)


def imports_in(source: str, module: str, is_package: bool = False) -> set[str]:
    """The first-party modules ``source`` (the text of module ``module``) imports, wherever the
    import stands (inside functions too): ``import x``; ``from x import y`` (``x.y`` when that
    is a module, else ``x``); relative imports, resolved against ``module``; and modules loaded
    by a constant string (``importlib.import_module("app.settings")``, ``__import__("app")``)."""
    out = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if _first_party(a.name))
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, is_package, node.level, node.module) if node.level else node.module
            if not base or not _first_party(base):
                continue
            for a in node.names:
                out.add(_module_or_package(f"{base}.{a.name}") or base)
        elif isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant) \
                and isinstance(node.args[0].value, str):
            func = node.func
            called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
            if called in _LOADERS:
                name = node.args[0].value
                if name.startswith("."):
                    level = len(name) - len(name.lstrip("."))
                    name = _resolve(module, is_package, level, name.lstrip(".") or None)
                if _first_party(name):
                    out.add(name)
    return out


def imports_of(path: Path, module: str | None = None) -> set[str]:
    """The first-party modules the file ``path`` imports (:func:`imports_in`); ``module``: its
    name (default: from its place under sim/)."""
    return imports_in(path.read_text(encoding="utf-8"), module or module_name(path), path.name == "__init__.py")


@functools.cache
def _tree_graph() -> dict[str, frozenset[str]]:
    return {module_name(p): frozenset(imports_of(p)) for p in SIM.rglob("*.py")}


def graph() -> dict[str, set[str]]:
    """Each module of sim/ -> the first-party modules it imports (read once per session)."""
    return {m: set(deps) for m, deps in _tree_graph().items()}


def upward(g: dict[str, set[str]]) -> list[str]:
    """Each import of a module from a level above its own."""
    return [f"{m} (level {level(m)}) imports {i} (level {level(i)})"
            for m, deps in g.items() if m != "sim" for i in deps
            if level(i) is not None and level(i) > level(m)]


def foreign(g: dict[str, set[str]]) -> list[str]:
    """Each import of another first-party package (the service ``app``, the tests) from sim."""
    return [f"{m} imports {i}" for m, deps in g.items() for i in sorted(deps) if i.split(".")[0] in OTHER_FIRST_PARTY]


def test_every_module_has_a_level():
    assert [m for m in graph() if level(m) is None and m != "sim"] == []


def test_no_module_imports_from_a_higher_level():
    assert upward(graph()) == []


def test_sim_imports_no_other_first_party_package():
    assert "app" in OTHER_FIRST_PARTY
    assert foreign(graph()) == []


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


def test_the_checks_can_fail(tmp_path):
    """Each check, fed through imports_of, fails on a file that breaks it."""
    assert cycles({"a": {"b"}, "b": {"a"}}) == [["a", "b", "a"]]
    assert level("sim.analysis.sweeps.spec") > level("sim.models") > level("sim.bodies.beetle") > level("sim.flags")
    bad = tmp_path / "metrics.py"
    bad.write_text("from sim.analysis import presets\nfrom sim.joints import engine\n", encoding="utf-8")
    deps = imports_of(bad, "sim.joints.metrics")
    assert deps == {"sim.analysis.presets", "sim.joints.engine"}
    assert upward({"sim.joints.metrics": deps}) == [
        "sim.joints.metrics (level 1) imports sim.analysis.presets (level 5)"]
    back = tmp_path / "engine.py"
    back.write_text("from sim.joints import metrics\n", encoding="utf-8")
    g = {"sim.joints.metrics": deps, "sim.joints.engine": imports_of(back, "sim.joints.engine")}
    assert cycles(g) == [["sim.joints.engine", "sim.joints.metrics", "sim.joints.engine"]]


METRICS = "sim.joints.metrics"  # the module the issue injected into (level 1)


@pytest.mark.parametrize("line, caught", [
    ("from app import settings", "app.settings"),
    ("import app.jobs", "app.jobs"),
    ("from app.settings import Settings", "app.settings"),
    ("import importlib\nimportlib.import_module('app.settings')", "app.settings"),
    ("from importlib import import_module\nimport_module('app')", "app"),
    ("__import__('app.jobs')", "app.jobs"),
    ("def later():\n    from app import jobs", "app.jobs"),
])
def test_an_injected_import_of_the_service_is_caught(tmp_path, line, caught):
    """Each way sim could load ``app``, injected into a copy of sim/joints/metrics.py (the real
    tree untouched), is caught through :func:`imports_of`; the unchanged copy is clean."""
    source = (SIM / "joints" / "metrics.py").read_text(encoding="utf-8")
    clean, injected = tmp_path / "clean.py", tmp_path / "metrics.py"
    clean.write_text(source, encoding="utf-8")
    injected.write_text(source + "\n" + line + "\n", encoding="utf-8")
    assert foreign({METRICS: imports_of(clean, METRICS)}) == []
    assert foreign({METRICS: imports_of(injected, METRICS)}) == [f"{METRICS} imports {caught}"]


@pytest.mark.parametrize("line, caught", [
    ("from ..analysis import presets", "sim.analysis.presets"),
    ("from .. import models", "sim.models"),
    ("from ..requests import Limits", "sim.requests"),
    ("import importlib\nimportlib.import_module('..tools.cli', __package__)", "sim.tools.cli"),
])
def test_an_injected_upward_import_is_caught_relative_or_by_name(tmp_path, line, caught):
    """Relative imports resolve against the module (sim/joints/metrics.py, level 1): one
    reaching a higher level is refused as the absolute import would be."""
    injected = tmp_path / "metrics.py"
    injected.write_text((SIM / "joints" / "metrics.py").read_text(encoding="utf-8") + "\n" + line + "\n",
                        encoding="utf-8")
    deps = imports_of(injected, METRICS)
    assert caught in deps
    assert [u for u in upward({METRICS: deps}) if u.endswith(f"imports {caught} (level {level(caught)})")]


def test_a_relative_import_in_a_package_resolves_from_the_package_itself():
    assert imports_in("from . import engine\nfrom .mtu import MTUParams", "sim.joints", is_package=True) == \
        {"sim.joints.engine", "sim.joints.mtu"}
    assert imports_in("from .mtu import MTUParams", "sim.joints.engine") == {"sim.joints.mtu"}
