"""The dashboard (static/) learns its models and metrics from GET /api/models: no model name
and no metric name of the registry may be written into it, as a quoted string, an object key
or a property name, so per-model facts cannot drift back into the page. No browser needed."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sim import models

STATIC = Path(__file__).resolve().parents[2] / "static"
TEXT_SUFFIXES = {".js", ".mjs", ".html", ".css", ".json", ".svg", ".txt"}


def registry_names() -> set[str]:
    names = set(models.MODELS)
    for spec in models.MODELS.values():
        names.update(m.name for m in spec.metrics)
    return names


def static_files() -> list[Path]:
    return sorted(p for p in STATIC.rglob("*") if p.is_file() and p.suffix in TEXT_SUFFIXES)


def offences(text: str, name: str) -> list[str]:
    n = re.escape(name)
    patterns = {
        "quoted": rf"([\"'`]){n}\1",
        "object key": rf"(?<![\w.$-]){n}\s*:(?!:)",
        "property": rf"\.{n}\b",
    }
    out = []
    for what, pattern in patterns.items():
        for m in re.finditer(pattern, text):
            line = text.count("\n", 0, m.start()) + 1
            out.append(f"line {line} ({what}): {m.group(0)!r}")
    return out


def test_the_registry_and_the_page_are_there():
    assert len(registry_names()) > len(models.MODELS) > 1
    assert any(p.suffix == ".js" for p in static_files())


@pytest.mark.parametrize("path", static_files(), ids=lambda p: str(p.relative_to(STATIC)))
def test_no_model_or_metric_name_is_hard_coded(path: Path):
    text = path.read_text(encoding="utf-8")
    found = [f"{name}: {o}" for name in sorted(registry_names()) for o in offences(text, name)]
    assert found == [], f"{path.relative_to(STATIC)} names registry entries; read them from GET /api/models"


@pytest.mark.parametrize("snippet, name", [
    ('new Set(["a_model", "b"])', "a_model"),
    ("x === 'a_model'", "a_model"),
    ("`a_model`", "a_model"),
    ("const M = { a_model: [1] };", "a_model"),
    ("catalog.models.a_model", "a_model"),
])
def test_the_check_catches_a_name(snippet, name):
    assert offences(snippet, name)


@pytest.mark.parametrize("snippet", ["a_model_dimensional", "'a_model_x'", "// a walking a_model", "#a_model-panels"])
def test_the_check_passes_other_words(snippet):
    assert offences(snippet, "a_model") == []
