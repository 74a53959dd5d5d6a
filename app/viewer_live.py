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

MAX_LIVE_S = 60.0
#: The model a live run simulates, and the parameters the dashboard's live form offers (the
#: rest take the clicked cell's values or the model's defaults).
LIVE_MODEL = "beetle"
LIVE_FORM = ("f_hz", "S_mass", "terrain", "terrain_seed")


def check_live_request(params: Mapping, duration: float) -> None:
    """Raise sim.params.ParameterError (``field``, ``reason``) unless ``params`` are valid flat
    beetle parameters (sim.bodies.beetle.run_flat) and ``duration`` [s] is in (0, MAX_LIVE_S]."""
    from sim.requests import Limits, RunRequest
    RunRequest.parse({"model": LIVE_MODEL, "params": dict(params), "duration": duration},
                     Limits(max_duration_costly_s=MAX_LIVE_S))


def live_worker(params: dict, duration: float, fps: float, queue) -> None:
    """Process target: run the beetle and put its frames on ``queue`` as it simulates."""
    try:
        from sim.bodies.beetle import run_flat, run_result
        # One step gives the geometry the viewer must build before the first pose arrives.
        queue.put(("geometry", run_flat(params, 1e-3, replay_fps=fps).replay))
        run = run_flat(params, duration, replay_fps=fps,
                       on_frame=lambda t, pos, quat, stance: queue.put(("frame", t, pos, quat, stance)))
        queue.put(("done", run_result(run, params).to_json(), run.replay["t"], run.replay["stance"]))
    except Exception as exc:  # reported to the viewer's state, the process ends either way
        queue.put(("error", f"{type(exc).__name__}: {exc}"))
