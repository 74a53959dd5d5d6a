"""What a check of the reproduction report is: one claim of the thesis, our number beside it,
the criterion we judged it by and the verdict.

The cells are text as the report prints them (``ours`` carries its own units and rounding), so
the Markdown and the JSON of ``python -m sim reproduce`` say exactly the same; ``details``
holds a row's further columns (a difference, a sensitivity), in order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Every verdict a check can carry. "n/a": the report puts our number beside the thesis's
#: without a criterion (a table of values, or a row that checks the implementation).
VERDICTS = ("reproduced", "partly reproduced", "not reproduced", "n/a")


@dataclass(frozen=True, kw_only=True)
class Check:
    """One checked claim: ``claim`` (short, ours), ``section`` (of the thesis), ``quote`` (the
    thesis's words, verbatim but for LaTeX markup), ``thesis`` (its value as the report prints
    it), ``ours``, ``criterion`` (how the verdict follows from ours) and ``verdict`` (one of
    :data:`VERDICTS`)."""

    claim: str
    section: str
    quote: str
    thesis: str
    ours: str
    criterion: str
    verdict: str
    details: tuple[tuple[str, str], ...] = ()

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r} is not one of {VERDICTS}")

    def detail(self, name: str) -> str:
        return dict(self.details)[name]

    def public(self) -> dict:
        """The check as JSON-ready data (``details`` as an ordered mapping)."""
        return {"claim": self.claim, "section": self.section, "quote": self.quote, "thesis": self.thesis,
                "ours": self.ours, "criterion": self.criterion, "verdict": self.verdict,
                "details": dict(self.details)}


def verdict(ok: bool | None) -> str:
    """A yes/no criterion's verdict; None: none applies."""
    return "n/a" if ok is None else ("reproduced" if ok else "not reproduced")


def verdict_of_parts(parts) -> str:
    """Several criteria of one claim: reproduced if all hold, partly if some, not if none."""
    parts = [bool(p) for p in parts]
    return "partly reproduced" if any(parts) and not all(parts) else verdict(all(parts))


def verdict_of_claim(condition: bool, qualifiers=()) -> str:
    """A claim made of a condition and qualifiers of it ("tilts *slightly* to the *right*": the
    direction is the condition, "slightly" qualifies it): not reproduced unless the condition
    holds, whatever the qualifiers do; then reproduced if every qualifier holds, else partly.
    A "partly" so always means that the stated condition holds, never that some test passed."""
    if not condition:
        return "not reproduced"
    return "reproduced" if all(bool(q) for q in qualifiers) else "partly reproduced"


def share(hits: int, cells: int) -> str:
    """Verdict on a region: reproduced over half its cells, partly for fewer, not for none."""
    return "reproduced" if hits > 0.5 * cells else "partly reproduced" if hits else "not reproduced"


def pct(ours, theirs) -> str:
    """Our difference from the thesis's value, in percent of the thesis's ("n/a" if undefined)."""
    if not (math.isfinite(ours) and math.isfinite(theirs)) or theirs == 0:
        return "n/a"
    return f"{100.0 * (ours - theirs) / theirs:+.1f}%"
