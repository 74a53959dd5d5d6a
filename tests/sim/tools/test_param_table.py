"""docs/parameters.md is the table the declarations write: no parameter's range is stated
twice by hand, and the file cannot fall behind a changed declaration."""

from pathlib import Path

from sim import models
from sim.tools.param_table import markdown

DOC = Path(__file__).resolve().parents[3] / "docs" / "parameters.md"


def test_the_parameter_table_is_current():
    assert DOC.read_text() == markdown(), "run: python -m sim.tools.param_table > docs/parameters.md"


def test_the_table_lists_every_parameter_of_every_model_with_its_range():
    text = markdown()
    sections = {part.split("`", 1)[0]: part for part in text.split("\n## `")[1:]}
    for spec in models.MODELS.values():
        section = sections[spec.name]
        for p in spec.params.values():
            row = next(line for line in section.splitlines() if line.startswith(f"| `{p.name}` |"))
            assert p.numeric is False or f"| {p.range_text}" in row, row
    assert "| `eta_a` | η_a | 1 | float | [0, 1e+12] |" in text  # the overflowing value is past it
