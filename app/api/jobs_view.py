"""How a stored job is shown: the JOB object of the API, and the 404 of an unknown id."""

from __future__ import annotations

import json
from typing import Annotated

from fastapi import HTTPException, Query, Request
from pydantic import BeforeValidator
from fastapi.responses import JSONResponse

from app.jobs import JobManager

BASE = {"simulation": "/api/simulations", "sweep": "/api/sweeps", "fit": "/api/fits"}


def manager(request: Request) -> JobManager:
    return request.app.state.jobs


def job_or_404(request: Request, job_id: str, kind: str) -> dict:
    job = manager(request).job(job_id) if len(job_id) <= 64 else None
    if job is None or job["kind"] != kind:
        raise HTTPException(404, f"no {kind} with id {job_id!r}")
    return job


def view(job: dict, cached: bool = False, eta_s: float | None = None, position: int | None = None,
         wait_s: float | None = None, ahead: list | None = None) -> dict:
    return {"id": job["id"], "kind": job["kind"], "status": job["status"],
            "url": f"{BASE[job['kind']]}/{job['id']}", "cached": cached, "error": job["error"],
            "progress": {"done": job["done"], "total": job["total"], "eta_s": eta_s, "position": position,
                         "wait_s": wait_s, "ahead": ahead or []},
            "created": job["created"],
            "started": job["started"], "finished": job["finished"], "elapsed_s": job["elapsed_s"],
            "code_version": job["code_version"]}


def live_view(request: Request, job: dict, cached: bool = False) -> dict:
    """:func:`view` with an active job's place in the queue and its ETA (JobManager.queue_state)."""
    jobs = manager(request)
    position, eta_s = jobs.queue_state(job)
    wait_s, ahead = jobs.ahead_of(job)
    return view(job, cached, eta_s, position, wait_s, ahead)


def submitted(job: dict, cached: bool, request: Request | None = None) -> JSONResponse:
    """The answer to a POST that made or found ``job``: 200 when a finished job answers it, else
    202 (queued, or joined to the identical job already queued or running), with its place in
    the queue and ETA when ``request`` is given."""
    body = live_view(request, job, cached) if request is not None else view(job, cached)
    return JSONResponse(body, status_code=200 if cached and job["status"] == "done" else 202)


def request_of(job: dict) -> dict:
    return json.loads(job["request"])


def summary(job: dict, has_replay: bool = False) -> dict:
    """A job in a list: its view, the model and (for runs) the parameters."""
    req = request_of(job)
    model = req.get("model")
    return {**view(job), "model": model if isinstance(model, str) else None,
            "params": req.get("params") if job["kind"] == "simulation" else None, "has_replay": has_replay}


def uploaded_trace(request: Request, trace_id: str) -> dict:
    """The trace a request names by ``trace_id``; a 422 on that field when there is none."""
    from sim.params import ParameterError
    trace = manager(request).store.trace(trace_id)
    if trace is None:
        raise ParameterError("trace_id", "no trace with that id (upload one with POST /api/traces)")
    return trace


def _digits_only(v):
    """Refuse what Python's int() would quietly strip (spaces, a no-break space, a sign)."""
    if isinstance(v, str) and not (v.isascii() and v.isdigit()):
        raise ValueError("must be a whole number written in digits")
    return v


#: ``?limit=N`` of the run and sweep lists: the newest N jobs.
Limit = Annotated[int, BeforeValidator(_digits_only), Query(ge=1, le=500, description="the newest N jobs")]
