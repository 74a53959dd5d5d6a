"""The reproduction report's checks as data (docs/data/reproduction.json, written by
``python -m sim reproduce --json``), read-only, so the page can show beside each thesis
figure's map where ours and the thesis's part.

The file is read once per app (the first request that needs it); a missing or damaged file is
a 503 naming it. A check is *of* a figure when its ``section`` or ``claim`` names that figure
("Fig. 7.6", "Fig. 7.6C", "Figs. 6.2-6.3", "Fig. 6.6B/D"), or when its ``quote`` is the quote
of a statement the thesis layer draws on a map of that figure (sim.analysis.thesis_claims): the
same sentence of the thesis, so the same claim. Without a panel letter ("Fig. 7.6") every panel
matches; with one ("Fig. 7.6A") a reference to another panel of it does not.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from fastapi import APIRouter, HTTPException, Query, Request
from pydantic import BaseModel, Field

from app.api.errors import INVALID, MessageOut, field_error
from sim.analysis import thesis_claims

router = APIRouter(tags=["report"])

#: The report's data, beside the report (the repository's docs/data).
REPORT_FILE = Path(__file__).resolve().parents[3] / "docs" / "data" / "reproduction.json"
#: Where the file sits, as the 503 and the docs name it (no path of this machine).
REPORT_NAME = "docs/data/reproduction.json"
_FIELDS = ("claim", "section", "quote", "thesis", "ours", "criterion", "verdict")

# "Fig. 7.6", "Fig. 7.6A", "Fig. 7.6E-F", "Fig. 6.6B/D", "Figs. 6.2-6.3" (a range of figures).
_REF = re.compile(r"Figs?\.\s*(\d+)\.(\d+)([A-Z](?:\s*[-–/]\s*[A-Z])*)?(?:\s*[-–]\s*(\d+)\.(\d+))?")
_FIGURE = re.compile(r"^Figs?\.\s*(\d+)\.(\d+)([A-Z]?)$")


class CheckOut(BaseModel):
    claim: str = Field(description="the claim, short, in our words with the thesis's symbols")
    section: str = Field(description="where the thesis states it (e.g. 'sec. 7.2.3, Fig. 7.8')")
    quote: str = Field(description="the thesis's words, verbatim but for LaTeX markup")
    thesis: str = Field(description="the thesis's value as the report prints it")
    ours: str
    criterion: str = Field(description="how the verdict follows from ours (written before the run)")
    verdict: str
    details: dict[str, str] = Field(default_factory=dict)


class ChecksOut(BaseModel):
    file: str = Field(description="the file the checks are read from")
    generated: str = Field(description="the date the report was generated")
    digest: str = Field(description="the code digest the report was made from (sim/tools/digest.py)")
    small: bool = Field(description="whether it was a reduced (coarse-grid) run")
    figure: str | None = Field(description="the figure asked for (null: every check)")
    verdicts: list[str]
    checks: list[CheckOut]


MISSING = {503: {"model": MessageOut, "description": f"{REPORT_NAME} is missing or damaged"}}


def _letters(spec: str | None) -> set[str] | None:
    """Panel letters of a reference ("E-F" -> {E, F}, "B/D" -> {B, D}); None: the whole figure."""
    if not spec:
        return None
    parts = re.split(r"\s*([-–/])\s*", spec)
    out: set[str] = {parts[0]}
    for sep, letter in zip(parts[1::2], parts[2::2]):
        if sep == "/":
            out.add(letter)
        else:  # a range of panels
            out.update(chr(c) for c in range(ord(max(out)) + 1, ord(letter) + 1))
    return out


def figures_named(text: str) -> list[tuple[tuple[int, int], set[str] | None]]:
    """The figures ``text`` names: [((chapter, number), panel letters or None), ...]."""
    out = []
    for m in _REF.finditer(text):
        ch, num = int(m.group(1)), int(m.group(2))
        out.append(((ch, num), _letters(m.group(3))))
        if m.group(4) and int(m.group(4)) == ch:  # "Figs. 6.2-6.3": every figure between
            out.extend(((ch, n), None) for n in range(num + 1, int(m.group(5)) + 1))
    return out


def _quotes_of(figure: tuple[int, int], panel: str) -> set[str]:
    """The quotes of the statements the thesis layer draws on maps of ``figure`` (a panel's only
    when ``panel`` is given)."""
    out = set()
    for f in thesis_claims.FIGURES.values():
        m = _FIGURE.match(f.figure)
        if m and (int(m.group(1)), int(m.group(2))) == figure and (not panel or m.group(3) in ("", panel)):
            out.update(c.quote for c in f.claims)
    return out


def checks_of(checks: list[dict], figure: str) -> list[dict]:
    """The checks of ``figure`` ("Fig. 7.6" or "Fig. 7.6A"), in the report's order."""
    m = _FIGURE.match(figure.strip())
    if not m:
        raise ValueError("a figure as the thesis numbers it, e.g. 'Fig. 7.6' or 'Fig. 7.6A'")
    want, panel = (int(m.group(1)), int(m.group(2))), m.group(3)
    quotes = _quotes_of(want, panel)

    def of(c: dict) -> bool:
        if c["quote"] in quotes:
            return True
        return any(num == want and (not panel or letters is None or panel in letters)
                   for num, letters in figures_named(f"{c['section']} {c['claim']}"))
    return [c for c in checks if of(c)]


def load_report(path: Path) -> dict:
    """The report's data from ``path``; ValueError (saying what is wrong) when it is missing or damaged."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError("missing: write it with python -m sim reproduce --json docs/data/reproduction.json") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"damaged: {type(exc).__name__}: {exc}") from None
    if not isinstance(data, dict) or not isinstance(data.get("checks"), list):
        raise ValueError("damaged: no list of checks")
    for k, c in enumerate(data["checks"]):
        if not isinstance(c, dict) or any(not isinstance(c.get(f), str) for f in _FIELDS):
            raise ValueError(f"damaged: check {k} lacks one of {', '.join(_FIELDS)}")
    if not isinstance(data.get("digest"), str):
        raise ValueError("damaged: no digest")
    return data


def report_data(request: Request) -> dict:
    """The app's report data, read on first use (``app.state.report_file`` overrides the file,
    for tests); a 503 naming the file when it is missing or damaged."""
    state = request.app.state
    cached = getattr(state, "report_data", None)
    if cached is not None:
        return cached
    path = getattr(state, "report_file", REPORT_FILE)
    try:
        state.report_data = load_report(Path(path))
    except ValueError as exc:
        raise HTTPException(503, detail=f"{REPORT_NAME} {exc}") from None
    return state.report_data


@router.get("/report/checks", response_model=ChecksOut, responses={**MISSING, **INVALID})
def report_checks(request: Request,
                  figure: str | None = Query(None, max_length=32, description="only the checks of this figure, "
                                             "e.g. 'Fig. 7.6' (every panel) or 'Fig. 7.6A'")):
    """The reproduction report's checks (claim, the thesis's words, thesis, ours, criterion,
    verdict), all or one figure's."""
    data = report_data(request)
    checks = data["checks"]
    if figure is not None:
        try:
            checks = checks_of(checks, figure)
        except ValueError as exc:
            return field_error("figure", str(exc), where="query")
    return {"file": REPORT_NAME, "generated": str(data.get("generated", "")), "digest": data["digest"],
            "small": bool(data.get("small", False)), "figure": figure,
            "verdicts": [str(v) for v in data.get("verdicts", [])],
            "checks": [{**{f: c[f] for f in _FIELDS}, "details": {str(k): str(v) for k, v in (c.get("details") or {}).items()}}
                       for c in checks]}
