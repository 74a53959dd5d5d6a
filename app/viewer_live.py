"""A beetle run for the live viewer, in its own (spawned) process.

A MuJoCo Python loop holds the GIL for its whole run; in the server process it would stall
the API and the viewer. This module imports neither viser nor FastAPI so that the spawned
child starts quickly. Messages on the queue, in order:
``("geometry", replay)`` (a one-step replay: the static geometry and body names), then
``("frame", t [s], pos (nb, 3) [cm], quat (nb, 4) wxyz, stance (6,) bool)`` per replay frame
(stance: each leg's raw stance at the latest record, sim.bodies.beetle_engine.live_stance),
then ``("done", result, replay_t, replay_stance)`` or ``("error", text)``. ``result`` is the
run's JSON result as a simulation job's (sim.bodies.beetle.run_result); ``replay_t`` [s] and
``replay_stance`` (frames, 6) are the finished replay's frame times and stance per frame: the
debounced stance a replay of the run shows.
"""

from __future__ import annotations

from collections.abc import Mapping

def _live_spec():
    """The one model whose spec declares a live run (sim.contract.Live)."""
    from sim import models
    return models.declaring("live")


def __getattr__(name: str):
    """LIVE_MODEL (the model a live run simulates), LIVE_FORM (the parameters the dashboard's
    live form offers; the rest take the clicked cell's values or the model's defaults), both
    from that model's spec, and MAX_LIVE_S (the settings' ``max_live_s`` [s], Settings.limits),
    read when first asked so that the spawned child imports no registry it does not need."""
    if name == "LIVE_MODEL":
        return _live_spec().name
    if name == "LIVE_FORM":
        return _live_spec().live.form
    if name == "MAX_LIVE_S":
        from app.settings import get_settings
        return get_settings().max_live_s
    raise AttributeError(name)


def check_live_request(params: Mapping, duration: float, limits=None) -> None:
    """Raise sim.params.ParameterError (``field``, ``reason``) unless ``params`` are valid flat
    parameters of the live model and ``duration`` [s] is in (0, max_live_s] (``limits``: a
    sim.requests.Limits, default the settings'; its live-run bounds, Limits.for_live)."""
    from sim.requests import RunRequest
    if limits is None:
        from app.settings import get_settings
        limits = get_settings().limits
    RunRequest.parse({"model": _live_spec().name, "params": dict(params), "duration": duration}, limits.for_live())


def live_worker(params: dict, duration: float, fps: float, queue) -> None:
    """Process target: run the live model and put its frames on ``queue`` as it simulates."""
    try:
        result, replay_t, replay_stance = _live_spec().live.stream(
            params, duration, fps, lambda replay: queue.put(("geometry", replay)),
            lambda t, pos, quat, stance: queue.put(("frame", t, pos, quat, stance)))
        queue.put(("done", result, replay_t, replay_stance))
    except Exception as exc:  # reported to the viewer's state, the process ends either way
        queue.put(("error", f"{type(exc).__name__}: {exc}"))
