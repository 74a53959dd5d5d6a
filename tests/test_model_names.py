"""No layer outside a model's own module names the model: the service (app/), the tools
(sim/tools/) and the analysis (sim/analysis/, but for the thesis's presets and the report, whose
data are runs of named models) find what a model does in its ModelSpec (fit, scale, live,
protocols, readings, examples), so no Python string literal there is a registry's model name.
The dashboard's own check is tests/app/test_static_has_no_registry_facts.py."""

from __future__ import annotations

import ast
from pathlib import Path

from sim import models

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("app", "sim/tools", "sim/analysis")
#: The report's data: the thesis's maps and the reproduction report are runs of named models.
EXEMPT = ("sim/analysis/presets.py", "sim/analysis/report/")


def named_models(source: str, names: set[str]) -> list[tuple[int, str]]:
    """(line, name) of every string literal of ``source`` that is one of ``names`` (f-strings'
    constant parts included)."""
    return sorted((n.lineno, n.value) for n in ast.walk(ast.parse(source))
                  if isinstance(n, ast.Constant) and isinstance(n.value, str) and n.value in names)


def scanned_files() -> list[Path]:
    files = [p for d in SCANNED for p in sorted((ROOT / d).rglob("*.py"))]
    return [p for p in files if not str(p.relative_to(ROOT).as_posix()).startswith(EXEMPT)]


def test_the_check_finds_a_model_name_however_it_is_written():
    src = 'A = "beetle"\nB = {"antagonistic": 1}\ndef f(m):\n    return m == "locust_joint" or f"{m}" == "x"\n'
    assert named_models(src, set(models.MODELS)) == [(1, "beetle"), (2, "antagonistic"), (4, "locust_joint")]
    assert named_models('A = "beetle body"\nB = "the antagonistic joint"\n', set(models.MODELS)) == []


def test_the_scan_covers_the_service_the_tools_and_the_analysis():
    rel = {p.relative_to(ROOT).as_posix() for p in scanned_files()}
    assert {"app/schemas.py", "app/viewer_live.py", "app/api/routes/fits.py", "sim/tools/cli.py",
            "sim/tools/bench.py", "sim/analysis/sweeps/result.py", "sim/analysis/readings.py"} <= rel
    assert not any(r.startswith("sim/analysis/report/") for r in rel) and "sim/analysis/presets.py" not in rel


def test_no_model_is_named_outside_its_own_module():
    names = set(models.MODELS)
    found = [f"{p.relative_to(ROOT)}:{line}: {name!r}" for p in scanned_files()
             for line, name in named_models(p.read_text(encoding="utf-8"), names)]
    assert not found, "ask the model's ModelSpec instead of naming it:\n" + "\n".join(found)
