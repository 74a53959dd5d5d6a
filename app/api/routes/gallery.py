"""The gallery of the thesis's figures: every preset with its figure, one-line caption, whether
our map of it is ready (or computing, with its progress and ETA) and, once it is, a thumbnail."""

from __future__ import annotations

import math
import re

import numpy as np
from fastapi import APIRouter, Query, Request
from pydantic import BaseModel, Field

from app.api.jobs_view import manager
from sim import models
from sim.analysis import presets, thesis_claims

router = APIRouter(tags=["presets"])
_THUMBS: dict[tuple[str, int], dict] = {}  # (finished job id, size) -> thumbnail (results never change)


class Thumbnail(BaseModel):
    x: list[float] = Field(description="the first axis's values at the sampled cells")
    y: list[float] = Field(description="the second axis's values (one axis: empty)")
    z: list[list[float | None]] = Field(description="z[j][i]: the metric at x[i], y[j] (null: undefined)")


class GalleryItem(BaseModel):
    name: str
    figure: str
    caption: str
    variant: str = Field("", description="what tells it from the other presets of its figure, e.g. 'γ = 0.1'")
    note: str = Field("", description="where our map shows another quantity than the thesis's figure: what and why")
    model: str
    costly: bool = Field(description="each cell costs real time (MuJoCo runs: minutes per map, not seconds)")
    metric: str
    n_cells: int
    status: str | None = Field(description="our map: done, queued, running, failed or cancelled (its last job "
                                           "stopped: posting it again resumes it), or null (not computed)")
    error: str | None = Field(None, description="a failed or cancelled map: why")
    sweep_id: str | None
    done: int = 0
    eta_s: float | None = None
    thumbnail: Thumbnail | None = None


class GalleryOut(BaseModel):
    reference: str = Field(description="the preset a first visit shows (the reference map of chapter 6)")
    items: list[GalleryItem] = Field(description="every preset, in the thesis's order of figures (chapters 5, 6, 7)")


def _thumbnail(job_id: str, load, size: int) -> dict:
    """The thumbnail of a finished sweep, its result read by ``load()`` only the first time."""
    key = (job_id, size)
    if key not in _THUMBS:
        result = load()
        pick = lambda n: np.unique(np.linspace(0, n - 1, min(n, size)).round().astype(int))  # noqa: E731
        names = [a.name for a in result.spec.axes]
        v = np.asarray(result.values, dtype=float)
        v = np.where(result.flags == 0, v, np.nan) if v.ndim == 2 else v
        if v.ndim == 1:
            v = v[:, None]
        i, j = pick(v.shape[0]), pick(v.shape[1])
        sub = v[np.ix_(i, j)].T
        _THUMBS[key] = {"x": result.axes[names[0]][i].tolist(),
                        "y": result.axes[names[1]][j].tolist() if len(names) > 1 else [],
                        "z": [[float(x) if np.isfinite(x) else None for x in row] for row in sub]}
    return _THUMBS[key]


def thesis_order(figure: str) -> tuple:
    """Sort key of a figure as the thesis orders them: "Fig. 5.9" before "Fig. 6.2" before
    "Fig. 6.10", panels in letter order ("Fig. 7.3A" before "Fig. 7.3B"); others last."""
    m = re.match(r"Fig\.\s*(\d+)\.(\d+)([A-Z]?)", figure)
    return (int(m[1]), int(m[2]), m[3]) if m else (math.inf, math.inf, figure)


@router.get("/gallery", response_model=GalleryOut)
def gallery(request: Request, size: int = Query(24, ge=2, le=64, description="thumbnail cells per axis")) -> dict:
    jobs = manager(request)
    items = []
    for name, spec in presets.PRESETS.items():
        fig = thesis_claims.figure_of(name, spec.title)
        job = jobs.latest_sweep(spec)
        item = {"name": name, "figure": fig.figure, "caption": fig.caption, "variant": fig.variant,
                "note": fig.note, "model": spec.model,
                "costly": models.MODELS[spec.model].costly, "metric": spec.metric, "n_cells": spec.n_cells,
                "status": job["status"] if job else None, "sweep_id": job["id"] if job else None,
                "done": job["done"] if job else 0, "eta_s": jobs.eta_s(job) if job else None,
                "error": job["error"] if job and job["status"] in ("failed", "cancelled") else None}
        if job and job["status"] == "done":
            item["thumbnail"] = _thumbnail(job["id"], lambda: jobs.sweep_result(job), size)
        items.append(item)
    # The thesis's order (chapters 5, 6, 7); presets of one figure in their declared order.
    items.sort(key=lambda it: thesis_order(it["figure"]))
    return {"reference": thesis_claims.REFERENCE, "items": items}
