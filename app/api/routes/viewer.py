"""The 3D viewer over HTTP: where it is, what it shows, play/pause/seek/speed, live beetle runs
and a downloadable offline replay. The viewer is ``app.state.viewer`` (None when disabled:
503); replays come from ``app.state.jobs.replay(id)`` (KeyError: 404)."""

from __future__ import annotations

import json
import math
import re
from typing import Annotated, Literal

from fastapi import APIRouter, HTTPException, Path, Query, Request
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field

from app.api.errors import BUSY, MessageOut, ValidationErrorOut
from app.viewer import SPEED_RANGE, LiveBusy
from app.viewer_live import LIVE_FORM, LIVE_MODEL, MAX_LIVE_S, check_live_request
from app.downloads import attachment, run_stem
from app.viewer_title import run_title
from sim.params import ParameterError

router = APIRouter(prefix="/viewer", tags=["viewer"])

# Non-finite numbers (JSON NaN/Infinity, 1e999) are refused by our own checks, not pydantic's:
# its error would echo the NaN back and the 422 body would not encode as JSON. Strict: true is
# no number here.
Number = Annotated[float, Field(strict=True)]
SimulationId = Annotated[str, Field(min_length=1, max_length=200, description="id of a finished simulation job")]


class ViewerState(BaseModel):
    loaded: str | None = Field(description="simulation id (or 'live') shown, null when none")
    title: str | None = Field(None, description="the shown run by its model and parameters (the panel's title)")
    status: Literal["empty", "live", "playing", "paused", "ended"] = Field(
        description="nothing shown, a live run streaming, playing, paused, or stopped at the end")
    t: float = Field(description="playback time [s] from the first frame")
    duration: float = Field(description="length of the shown replay [s] (live: of the requested run)")
    playing: bool
    speed: float = Field(description="playback speed, times real time")
    frame: int = Field(description="index of the frame at or before t")
    n_frames: int = Field(description="frames loaded (live: arrived so far)")
    live: bool = Field(description="a live run is still simulating")
    live_records: bool = Field(False, description="the live run shown has finished: GET /api/viewer/live has its "
                                                  "records (false for one stopped early or failed)")
    follow: bool = Field(description="the cameras follow the walking body")
    loop: bool = Field(description="the replay plays again from the start when it ends")
    error: str | None = Field(None, description="why the last live run failed, if it did")
    body_word: str = Field("body", description="what the shown replay shows, one word for labels "
                                               "(its model's; GET /api/models body_word)")
    panel_t: float = Field(0.0, description="the value of the viewer's own time slider [s] (set from t: about 10 "
                                            "times a second while playing, at once on play, pause and seek)")


class ViewerInfo(BaseModel):
    url: str = Field(description="the viser viewer page (loopback)")
    state: ViewerState
    live_model: str = Field(LIVE_MODEL, description="the model a live run simulates (GET /api/models)")
    live_form: list[str] = Field(list(LIVE_FORM), description="the parameters a live run's form offers")


class ClientFraming(BaseModel):
    client: int = Field(description="viser's id of the connected client")
    image_height: int = Field(description="height of the client's view [px]")
    fov: float = Field(description="the client's vertical field of view [rad]")
    height_fraction: float = Field(description="fraction of the view's height the moving bodies span now")


class ViewerFraming(BaseModel):
    t: float = Field(description="playback time [s] of the poses measured")
    clients: list[ClientFraming]


class ReplayRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    simulation_id: SimulationId


class ControlRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    action: Literal["play", "pause", "seek", "speed", "follow", "loop", "frame"]
    value: Number | None = Field(None, description="seek: time [s] (clamped to [0, duration]); "
                                                  "speed: times real time")
    on: bool | None = Field(None, description="follow, loop: on or off")


class LiveRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    params: dict[Annotated[str, Field(max_length=64)], Number | Annotated[str, Field(max_length=64)]] = Field(
        default_factory=dict, max_length=64, description="flat beetle parameters (see GET /api/models)")
    duration: Number = Field(5.0, description="simulated time [s]",
                            json_schema_extra={"exclusiveMinimum": 0, "maximum": MAX_LIVE_S})
    replace: bool = Field(False, description="stop a running live run first (the dashboard's button does); "
                                             "without it a start while one runs is refused with 429")


class LiveRunOut(BaseModel):
    request: dict = Field(description="the live run's model, parameters and duration [s]")
    result: dict = Field(description="its result, as GET /api/simulations/ID gives a finished run's")


DISABLED = {503: {"model": MessageOut, "description": "the 3D viewer is disabled"}}
INVALID = {422: {"model": ValidationErrorOut, "description": "a field and the reason it is refused"}}
NOT_FOUND = {404: {"model": MessageOut, "description": "no such simulation or it has no replay"}}


def _invalid(field: str, reason: str) -> HTTPException:
    return HTTPException(422, detail=[{"loc": ["body", *field.split(".")], "msg": reason, "type": "value_error"}])


def _viewer(request: Request):
    viewer = getattr(request.app.state, "viewer", None)
    if viewer is None:
        raise HTTPException(503, detail="the 3D viewer is disabled (start the server with the viewer on)")
    return viewer


def _replay(request: Request, simulation_id: str) -> dict:
    jobs = getattr(request.app.state, "jobs", None)
    try:
        if jobs is None:
            raise KeyError(simulation_id)
        return jobs.replay(simulation_id)
    except KeyError:
        raise HTTPException(404, detail=f"simulation {simulation_id!r} not found or has no replay") from None


@router.get("", response_model=ViewerInfo, responses=DISABLED, summary="Viewer URL and state")
def viewer_info(request: Request) -> ViewerInfo:
    viewer = _viewer(request)
    return ViewerInfo(url=viewer.url, state=ViewerState(**viewer.state()))


@router.get("/state", response_model=ViewerState, responses=DISABLED, summary="Playback state")
def viewer_state(request: Request) -> ViewerState:
    return ViewerState(**_viewer(request).state())


@router.get("/framing", response_model=ViewerFraming, responses=DISABLED,
            summary="How large the moving bodies appear in each connected client's view")
def viewer_framing(request: Request) -> ViewerFraming:
    """From each client's camera as it last reported it (position, orientation, field of view)
    and the bodies' geoms at the current playback time."""
    viewer = _viewer(request)
    t = viewer.state()["t"]
    return ViewerFraming(t=t, clients=[ClientFraming(**c) for c in viewer.framing()])


def _request(request: Request, simulation_id: str) -> dict | None:
    """The request a stored simulation was asked with, or None."""
    read = getattr(getattr(request.app.state, "jobs", None), "job", None)
    job = read(simulation_id) if read is not None else None
    if not job:
        return None
    return json.loads(job["request"]) if isinstance(job["request"], str) else job["request"]


def _title(req: dict | None) -> str | None:
    """The panel's title of a simulation: its model and the parameters it was asked with."""
    return run_title(req.get("model", ""), req.get("params")) if req else None


def _body_word(req: dict | None) -> str:
    """What the simulation's replay shows, in one word (its model's ModelSpec.body_word)."""
    from sim import models
    name = (req or {}).get("model")
    return models.MODELS[name].body_word if name in models.MODELS else "body"


@router.post("/replay", response_model=ViewerState, responses={**NOT_FOUND, **INVALID, **DISABLED},
             summary="Show a simulation's replay (paused at t = 0)")
def show_replay(body: ReplayRequest, request: Request) -> ViewerState:
    viewer = _viewer(request)
    replay = _replay(request, body.simulation_id)
    req = _request(request, body.simulation_id)
    try:
        return ViewerState(**viewer.show_replay(replay, body.simulation_id, title=_title(req),
                                                body_word=_body_word(req)))
    except ValueError as exc:
        raise _invalid("simulation_id", f"replay cannot be shown: {exc}") from None


@router.post("/control", response_model=ViewerState, responses={**INVALID, **DISABLED},
             summary="Play, pause, seek (value: time [s]) or set the speed (value: times real time)")
def control(body: ControlRequest, request: Request) -> ViewerState:
    if body.action in ("seek", "speed"):  # the request is judged before the viewer's presence
        if body.value is None:
            raise _invalid("value", f"{body.action} needs a value")
        if not math.isfinite(body.value):
            raise _invalid("value", "must be a finite number")
        if body.action == "speed" and not SPEED_RANGE[0] <= body.value <= SPEED_RANGE[1]:
            raise _invalid("value", f"speed must be in [{SPEED_RANGE[0]:g}, {SPEED_RANGE[1]:g}]")
    if body.action in ("follow", "loop") and body.on is None:
        raise _invalid("on", f"{body.action} needs on: true or false")
    viewer = _viewer(request)
    if body.action == "play":
        return ViewerState(**viewer.play())
    if body.action == "pause":
        return ViewerState(**viewer.pause())
    if body.action == "seek":
        return ViewerState(**viewer.seek(body.value))
    if body.action == "follow":
        return ViewerState(**viewer.set_follow(body.on))
    if body.action == "loop":
        return ViewerState(**viewer.set_loop(body.on))
    if body.action == "frame":
        return ViewerState(**viewer.frame())
    try:
        return ViewerState(**viewer.set_speed(body.value))
    except ValueError as exc:
        raise _invalid("value", str(exc)) from None


@router.post("/live", response_model=ViewerState, responses={**INVALID, **DISABLED, **BUSY},
             summary="Simulate a beetle run and stream it to the viewer as it runs")
def live(body: LiveRequest, request: Request) -> ViewerState:
    """A live run is admitted like a job: refused (429, Retry-After) while the job queue is full,
    and while another live run is running unless ``replace`` (settings ``live_runs``: at most
    one at once; 0 turns live runs off, 503). Stop it with DELETE /api/viewer/live."""
    try:
        check_live_request(body.params, body.duration)  # the request is judged before the viewer's presence
    except ParameterError as exc:  # named as in a run's request: params.NAME or duration
        raise _invalid(exc.field, exc.reason) from None
    viewer = _viewer(request)
    settings = getattr(request.app.state, "settings", None)
    limit = settings.live_runs if settings is not None else 1
    if limit < 1:
        raise HTTPException(503, detail="live runs are off (settings live_runs = 0)")
    admit = getattr(getattr(request.app.state, "jobs", None), "_admit", None)
    if admit is not None:
        admit()  # app.jobs.QueueFull: the same 429 (and Retry-After) as a job's
    try:
        title = run_title(LIVE_MODEL, body.params, what="Live run")
        return ViewerState(**viewer.stream_live(body.params, body.duration, replace=body.replace, title=title))
    except LiveBusy as exc:
        raise HTTPException(429, detail=f"a live run is running (at most {limit} at once); stop it "
                                        "with DELETE /api/viewer/live, or send replace: true",
                            headers={"Retry-After": str(exc.retry_after)}) from None
    except ParameterError as exc:
        raise _invalid(exc.field, exc.reason) from None


@router.get("/live", response_model=LiveRunOut, responses={
    **DISABLED, 404: {"model": MessageOut, "description": "no finished live run is shown"}},
    summary="The records of the live run shown, once it has ended")
def live_records(request: Request) -> LiveRunOut:
    """The live run the viewer shows, once it has ended: its request and its result (angles,
    targets, activations, MTU torques, stance, path, metrics), so that the dashboard draws its
    gait, joint and muscle panels as for a replay. 404 while it streams, after it failed, or
    once the viewer shows another run."""
    run = _viewer(request).live_run()
    if run is None:
        raise HTTPException(404, detail="no finished live run is shown")
    return LiveRunOut(**run)


@router.delete("/live", response_model=ViewerState, responses=DISABLED, summary="Stop the live run")
def stop_live(request: Request) -> ViewerState:
    """Stop the live run (its process ended and reaped); what arrived stays shown. A no-op when
    none is running."""
    return ViewerState(**_viewer(request).stop_live())


@router.get("/standalone/{simulation_id}", response_class=Response, responses={
    200: {"content": {"text/html": {}}, "description": "a single HTML file that plays the replay offline"},
    **NOT_FOUND, **INVALID}, summary="Download a self-contained offline HTML replay")
def standalone(request: Request, simulation_id: Annotated[str, Path(min_length=1, max_length=200)],
               follow: Annotated[bool, Query(description="the scene follows the walking body, framed as "
                                                         "the live viewer frames it (off: it stands still)")] = True,
               ) -> Response:
    from app.viewer_scene import standalone_html
    replay = _replay(request, simulation_id)
    req = _request(request, simulation_id)
    try:
        # Titled by its run (model and parameters), as the viewer's panel is; its id only when
        # the run is not in the store.
        page = standalone_html(replay, _title(req) or f"Replay {simulation_id}", follow=follow)
    except ValueError as exc:
        raise HTTPException(422, detail=[{"loc": ["path", "simulation_id"], "msg": f"replay cannot be shown: {exc}",
                                          "type": "value_error"}]) from None
    # Named as the run's bundle names it (model and parameters), its id only when unknown.
    name = (f"{run_stem(req)}-replay" if req else
            f"replay-{re.sub(r'[^A-Za-z0-9_.-]', '_', simulation_id)[:80] or 'replay'}")
    return Response(page, media_type="text/html", headers=attachment(f"{name}.html"))
