"""Sweeps: regime maps as jobs, with progress, partial grids, a progress stream and exports."""

import asyncio
import io
import json
import math

import numpy as np

from fastapi import APIRouter, HTTPException, Path, Query, Request
from fastapi.responses import JSONResponse, PlainTextResponse, Response, StreamingResponse
from starlette.concurrency import run_in_threadpool

from app.api.body_cache import cached_json, finished_json
from app.api.errors import BUSY, INVALID, NOT_FOUND
from app.downloads import map_csv, map_stem
from app.api.jobs_view import Limit, job_or_404, live_view, manager, submitted, summary, uploaded_trace, view
from app.schemas import CellMetrics, CellRequest, CellSketches, JobList, JobOut, SweepOut, SweepRequest, ThesisOverlay
from app.store import TERMINAL
from sim.analysis import presets, thesis_claims
from sim.analysis.overlay import thesis_overlay
from sim.params import ParameterError, under
from sim.analysis.sweeps import SweepSpec
from sim.analysis.sweeps.spec import traced

router = APIRouter(prefix="/sweeps", tags=["sweeps"])


def _spec(body: SweepRequest, request: Request) -> SweepSpec:
    if (body.preset is None) == (body.spec is None):
        raise ParameterError("preset", "give either a preset name or a spec")
    if body.preset is not None:
        spec = presets.get(body.preset)
        if body.count is not None:
            spec = spec.with_count(body.count)
    else:
        if body.count is not None:
            raise ParameterError("count", "count resizes a preset; a spec gives its own counts")
        d = body.spec.model_dump(exclude_unset=True)
        if body.trace_id is not None:  # the uploaded trace is the spec's reference before it is checked
            d = traced(d, uploaded_trace(request, body.trace_id))
        try:
            with under("spec"):  # located in the body, as pydantic locates the spec's own fields
                spec = SweepSpec.from_dict(d)
        except TypeError as e:  # a spec field of the wrong type or missing
            raise ParameterError("spec", str(e)) from None
    if body.reading is not None:
        spec = spec.with_reading(body.reading.name, body.reading.choice)
    if body.trace_id is not None and body.preset is not None:
        spec = spec.with_trace(uploaded_trace(request, body.trace_id))
    return spec


def _view(request: Request, job: dict, cached: bool = False) -> dict:
    return live_view(request, job, cached)


@router.post("", status_code=202, response_model=JobOut,
             responses={200: {"model": JobOut, "description": "answered from an identical earlier sweep"},
                        **INVALID, **BUSY})
def create_sweep(body: SweepRequest, request: Request):
    jobs = manager(request)
    job, cached = jobs.submit_sweep(_spec(body, request))
    return submitted(job, cached, request)


@router.get("", response_model=JobList)
def list_sweeps(request: Request, limit: Limit = 50):
    return {"items": [summary(j) for j in manager(request).store.jobs("sweep", limit=limit)]}


@router.get("/{job_id}", response_model=SweepOut, responses=NOT_FOUND)
async def get_sweep(job_id: str, request: Request):
    # As a simulation: a finished map from memory on the event loop, the rest in the threadpool.
    if (cached := cached_json(request, "sweep", job_id)) is not None:
        return cached
    return await run_in_threadpool(_get_sweep, job_id, request)


def _get_sweep(job_id: str, request: Request):
    job = job_or_404(request, job_id, "sweep")
    if job["status"] == "done":
        return finished_json(request, job, SweepOut,
                             lambda: {**view(job), "result": manager(request).sweep_result(job).to_json()})
    return {**_view(request, job), "result": manager(request).sweep_result(job).to_json()}


@router.get("/{job_id}/events", responses={**NOT_FOUND, 200: {"content": {"text/event-stream": {}},
                                                              "description": "progress as Server-Sent Events"}})
async def sweep_events(job_id: str, request: Request):
    job_or_404(request, job_id, "sweep")
    jobs = manager(request)
    store = jobs.store

    stopping = request.app.state.stopping

    async def stream():
        last = None
        while True:
            if stopping.is_set():  # SIGTERM: a last event, then the stream ends (docs/service.md)
                yield f"event: stopping\ndata: {json.dumps({'status': 'server stopping'})}\n\n"
                return
            job = store.job(job_id)
            eta = jobs.eta_s(job)
            wait, ahead = jobs.ahead_of(job)  # a queued map: the work ahead of it
            # An event when the state changes, and each second of the ETA's count-down (the
            # number the gallery card shows at the same moment).
            now = (job["status"], job["done"], job["total"], None if eta is None else math.ceil(eta),
                   None if wait is None else math.ceil(wait), tuple(a["id"] for a in ahead))
            if now != last:
                last = now
                event = {"status": now[0], "done": now[1], "total": now[2], "eta_s": eta, "wait_s": wait,
                         "ahead": ahead, "error": job["error"]}
                yield f"data: {json.dumps(event)}\n\n"
            if job["status"] in TERMINAL or await request.is_disconnected():
                return
            await asyncio.sleep(0.2)

    return StreamingResponse(stream(), media_type="text/event-stream", headers={"Cache-Control": "no-cache"})


@router.get("/{job_id}/thesis", response_model=ThesisOverlay, responses=NOT_FOUND)
def sweep_thesis(job_id: str, request: Request):
    """What the thesis states about this map (the claims its axes and metrics can show, from
    the preset its spec names) and our regime labels (sim.analysis.regimes) where
    the thesis names regimes on it."""
    job = job_or_404(request, job_id, "sweep")
    return thesis_overlay(manager(request).sweep_result(job), job["status"] == "done")


@router.get("/{job_id}/cells/{index}", response_model=CellRequest, responses={**NOT_FOUND, **INVALID})
def sweep_cell(request: Request, job_id: str, index: int = Path(ge=0)):
    """The exact run behind one cell (flat index, last axis fastest): POST it to /api/simulations."""
    job = job_or_404(request, job_id, "sweep")
    spec = manager(request).spec(job)
    if index >= spec.n_cells:  # a path parameter: located as pydantic locates one
        raise HTTPException(422, detail=[{"loc": ["path", "index"], "msg": f"must be in 0..{spec.n_cells - 1}",
                                          "type": "value_error", "input": index}])
    req = spec.cell_request(index)
    req["options"] = {k: v for k, v in req["options"].items() if v is not None}
    return req


@router.get("/{job_id}/cells/{index}/metrics", response_model=CellMetrics, responses={**NOT_FOUND, **INVALID})
def sweep_cell_metrics(request: Request, job_id: str, index: int = Path(ge=0)):
    """A computed cell's metrics, as stored: what a click on the map shows at once. Nothing
    runs; a trajectory or a replay of the cell is its run (GET .../cells/{index}, POST it)."""
    job = job_or_404(request, job_id, "sweep")
    jobs = manager(request)
    spec = jobs.spec(job)
    if index >= spec.n_cells:
        raise HTTPException(422, detail=[{"loc": ["path", "index"], "msg": f"must be in 0..{spec.n_cells - 1}",
                                          "type": "value_error", "input": index}])
    return {"index": index, "metric": spec.metric, **jobs.cell_metrics(job, index)}


#: Cells a sketches request may name (a Fig. 7.8 map has 3; about 10 kB each).
MAX_SKETCH_CELLS = 64


@router.get("/{job_id}/sketches", response_model=CellSketches, responses={**NOT_FOUND, **INVALID})
def sweep_sketches(request: Request, job_id: str,
                   cells: str | None = Query(None, description="flat cell indices, comma-separated; "
                                                               f"default every cell of a map of at most {MAX_SKETCH_CELLS}")):
    """The finished cells' runs drawn small (body path and stance bars, for a model that keeps
    them: the beetle), so a map of a few conditions draws them without running a cell again."""
    job = job_or_404(request, job_id, "sweep")
    jobs = manager(request)
    spec = jobs.spec(job)
    wanted = _cells_query(cells, spec.n_cells)
    found = jobs.cell_sketches(job, wanted)
    axes = spec.axis_values()
    names = [a.name for a in spec.axes]
    out = []
    for c in wanted:
        if c not in found:
            continue
        at = np.unravel_index(c, spec.shape)
        out.append({"cell": c, "params": {n: float(axes[n][i]) for n, i in zip(names, at)}, **found[c]})
    return {"cells": out}


def _cells_query(text: str | None, n_cells: int) -> list[int]:
    def refuse(msg):
        raise HTTPException(422, detail=[{"loc": ["query", "cells"], "msg": msg, "type": "value_error",
                                          "input": text}])
    if text is None:
        if n_cells > MAX_SKETCH_CELLS:
            refuse(f"this map has {n_cells} cells: name at most {MAX_SKETCH_CELLS} of them")
        return list(range(n_cells))
    try:
        wanted = sorted({int(part) for part in text.split(",")})
    except ValueError:
        refuse("must be flat cell indices separated by commas, e.g. 0,1,2")
    if len(wanted) > MAX_SKETCH_CELLS:
        refuse(f"at most {MAX_SKETCH_CELLS} cells at once")
    if wanted and (wanted[0] < 0 or wanted[-1] >= n_cells):
        refuse(f"each must be in 0..{n_cells - 1}")
    return wanted


@router.get("/{job_id}/result", responses={**NOT_FOUND, 200: {
        "content": {"application/json": {}, "text/csv": {}, "application/octet-stream": {}},
        "description": "the grid as JSON, CSV (one row per cell) or NPZ"}})
def sweep_export(job_id: str, request: Request, format: str = Query("json", pattern="^(json|csv|npz)$")):
    job = job_or_404(request, job_id, "sweep")
    result = manager(request).sweep_result(job)
    if format == "json":
        return JSONResponse({**view(job), "result": result.to_json()})
    # Named by the map's figure (its preset's), metric and axes, as the page names its images.
    preset = result.spec.preset
    figure = thesis_claims.figure_of(preset, result.spec.title).figure if preset else None
    name = map_stem(result.spec, figure)
    if format == "npz":
        buf = io.BytesIO()
        result.save(buf)
        return Response(buf.getvalue(), media_type="application/octet-stream",
                        headers={"Content-Disposition": f'attachment; filename="{name}.npz"'})
    return PlainTextResponse(map_csv(result), media_type="text/csv",
                             headers={"Content-Disposition": f'attachment; filename="{name}.csv"'})


@router.delete("/{job_id}", response_model=JobOut, responses=NOT_FOUND)
def cancel_sweep(job_id: str, request: Request):
    job_or_404(request, job_id, "sweep")
    return _view(request, manager(request).cancel(job_id))
