"""Markdown pieces of the reproduction report."""

from __future__ import annotations

import math


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _pct(ours, theirs) -> str:
    if not (math.isfinite(ours) and math.isfinite(theirs)) or theirs == 0:
        return "n/a"
    return f"{100.0 * (ours - theirs) / theirs:+.1f}%"


def _verdict(ok: bool | None) -> str:
    return "n/a" if ok is None else ("reproduced" if ok else "not reproduced")
