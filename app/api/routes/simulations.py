"""Simulations: one run of one model, as a job."""

from typing import Annotated

from fastapi import APIRouter, Body, Query, Request
from fastapi.responses import JSONResponse, PlainTextResponse, Response
from starlette.concurrency import run_in_threadpool

from app.api.body_cache import cached_json, finished_json
from app.downloads import attachment, run_bundle, run_csv, run_stem
from app.viewer_title import run_title
from app.api.errors import BUSY, INVALID, NOT_FOUND, MessageOut
from app.api.jobs_view import Limit, job_or_404, live_view, manager, request_of, submitted, summary, view
from app.schemas import SIMULATION_EXAMPLES, JobList, JobOut, SimulationOut, SimulationRequest
from sim.requests import RunRequest

router = APIRouter(prefix="/simulations", tags=["simulations"])


@router.post("", status_code=202, response_model=JobOut,
             responses={200: {"model": JobOut, "description": "answered from an identical earlier run"},
                        **INVALID, **BUSY})
def create_simulation(body: Annotated[SimulationRequest, Body(openapi_examples=SIMULATION_EXAMPLES)],
                      request: Request):
    req = RunRequest.parse(body.model_dump(exclude_unset=True), request.app.state.settings.limits)
    job, cached = manager(request).submit_simulation(req)
    return submitted(job, cached, request)


@router.get("", response_model=JobList)
def list_simulations(request: Request, limit: Limit = 50,
                     has_replay: bool | None = Query(None, description="only runs with (true) or without a replay")):
    """The newest runs first, with their model, parameters and whether they have a replay."""
    m = manager(request)
    items = [summary(j, m.has_replay(j["id"])) for j in m.store.jobs("simulation", limit=limit)]
    return {"items": [i for i in items if has_replay is None or i["has_replay"] == has_replay]}


@router.get("/{job_id}", response_model=SimulationOut,
            responses={**NOT_FOUND, 200: {"content": {"text/csv": {}}, "description": "the job, or its result as CSV"},
                       409: {"model": MessageOut, "description": "format=csv of a run that has no result (yet)"}})
async def get_simulation(job_id: str, request: Request, format: str = Query("json", pattern="^(json|csv)$")):
    # A finished run's JSON is answered from memory on the event loop; all else reads the
    # database and files, in the threadpool.
    if format == "json" and (cached := cached_json(request, "simulation", job_id)) is not None:
        return cached
    return await run_in_threadpool(_get_simulation, job_id, request, format)


def _get_simulation(job_id: str, request: Request, format: str):
    job = job_or_404(request, job_id, "simulation")
    done = job["status"] == "done"
    if format == "json" and done:
        return finished_json(request, job, SimulationOut, lambda: {**view(job), "request": request_of(job),
                                                                   "result": manager(request).result(job)})
    result = manager(request).result(job) if done else None
    if format == "csv":
        if result is None:
            return JSONResponse({"detail": f"simulation {job_id} is {job['status']}; no CSV yet"}, status_code=409)
        return PlainTextResponse(run_csv(result), media_type="text/csv",
                                 headers=attachment(f"{run_stem(request_of(job))}.csv"))
    return {**live_view(request, job), "request": request_of(job), "result": result}


@router.get("/{job_id}/replay", responses={**NOT_FOUND, 200: {"content": {"application/octet-stream": {}},
                                                              "description": "the replay as .npz"}})
def get_replay(job_id: str, request: Request):
    job_or_404(request, job_id, "simulation")
    data = manager(request).replay_bytes(job_id)
    if data is None:
        return JSONResponse({"detail": "this run has no replay (runs of models with replays, with "
                                       "options.replay_fps record one)"}, status_code=404)
    return Response(data, media_type="application/octet-stream",
                    headers=attachment(f"{run_stem(request_of(job_or_404(request, job_id, 'simulation')))}-replay.npz"))


@router.get("/{job_id}/bundle", responses={**NOT_FOUND, 200: {"content": {"application/zip": {}},
                                                              "description": "the run's JSON, CSV and standalone replay"},
                                           409: {"model": MessageOut, "description": "a run that has no result (yet)"}})
def get_bundle(job_id: str, request: Request):
    """One zip of a finished run: its result as JSON, as CSV and, when it has a replay, the
    standalone HTML replay (plays offline), each named by the run's model and parameters."""
    job = job_or_404(request, job_id, "simulation")
    if job["status"] != "done":
        return JSONResponse({"detail": f"simulation {job_id} is {job['status']}; no result to bundle yet"},
                            status_code=409)
    jobs = manager(request)
    result = jobs.result(job)
    stem = run_stem(request_of(job))
    html = None
    if jobs.has_replay(job_id):
        from app.viewer_scene import standalone_html
        req = request_of(job)
        html = standalone_html(jobs.replay(job_id), run_title(req.get("model", ""), req.get("params")))
    return Response(run_bundle(stem, {**view(job), "request": request_of(job), "result": result}, run_csv(result), html),
                    media_type="application/zip", headers=attachment(f"{stem}.zip"))


@router.delete("/{job_id}", response_model=JobOut, responses=NOT_FOUND)
def cancel_simulation(job_id: str, request: Request):
    job_or_404(request, job_id, "simulation")
    return view(manager(request).cancel(job_id))
