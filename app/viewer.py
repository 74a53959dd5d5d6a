"""The 3D viewer: a viser server on loopback that plays replays and streams live beetle runs.

One replay is shown at a time. Its time follows one monotonic clock (:class:`PlaybackClock`):
while playing, t = t_start + speed * (now - wall_start), re-anchored at each play, seek and
speed change. A playback thread, at up to ``fps`` updates per second, shows the poses at that
time (interpolated between the recorded frames), each update one ``server.atomic()`` block
followed by ``server.flush()`` (without the flush the client sees at most about 60 updates/s).
So a loop that falls behind (a loaded machine) drops frames and never stalls the replay's
time: after a late tick it shows the pose where the clock is, not the next frame. The GUI
panel has play/pause, a time slider (set from the same t: at about 10 Hz while playing, at
once on play, pause, seek and the end) and a speed slider; its callbacks run on viser's thread pool, so all playback state sits behind one lock.
Where a page around the viewer has its own controls (the dashboard), viser's panel starts
minimised (``panel_collapsed``): it repeats them and covers about a quarter of the view.

The camera frames the bodies at the first frame (app.viewer_scene.frame_camera: the beetle
fills about a third of the view's height); with ``follow`` on (the default for each replay)
each pose update sets every client's camera at its offset from the root body's horizontal
position, so a walk stays framed (absolute poses: a camera report that arrives late cannot
lose a step); turning follow on takes each person's current view as its offset. ``loop`` plays a replay again from the
start when it ends. Feet in stance (replays that mark stance, sim.bodies.beetle_engine) show a
green ball at the tibia's tip, so the tripod is visible; a live run's balls are set by the same
code from each streamed frame's stance.

Live runs simulate in a spawned process (app.viewer_live) and stream their frames through a
multiprocessing queue; a reader thread appends them to the shown track, which the playback
thread plays in real time as far as frames have arrived. While streaming, a frame's stance is
the raw stance of the latest record (debouncing needs the records after it); when the run ends
its frames take the finished replay's debounced stance, and its result (the same JSON as a
simulation job's) is kept for the dashboard's panels (:meth:`Viewer.live_run`).
"""

from __future__ import annotations

import math
import multiprocessing as mp
import queue as queue_mod
import threading
import time
from collections.abc import Mapping

import numpy as np

from app.viewer_live import LIVE_MODEL, MAX_LIVE_S, check_live_request, live_worker
from app.viewer_scene import (ROOT, body_node, body_points, build_scene, check_replay, follow_anchor, frame_camera,
                               pose_at, projected_height, stance_feet, standalone_html)

__all__ = ["Viewer", "LiveBusy", "standalone_html", "MAX_LIVE_S", "SPEED_RANGE"]

SPEED_RANGE = (0.01, 100.0)  # playback speed, times real time
LIVE_FPS = 30.0  # frames per second of simulated time sent by a live run
STANCE_COLOUR = (30, 160, 70)  # the ball on a foot in stance
STANCE_BALL = 2.2  # its radius over the tibia capsule's


class PlaybackClock:
    """The replay time [s] of a playing replay from a monotonic wall clock ``now`` [s]
    (injectable for tests): t = t_start + speed * (now - wall_start). :meth:`start` anchors it
    (play, seek, a speed change, a loop's wrap); while stopped it holds ``t_start``. Not
    locked: the viewer calls it under its playback lock."""

    def __init__(self, now=time.monotonic):
        self.now = now
        self.t_start = 0.0
        self.speed = 1.0
        self.wall_start: float | None = None  # None: stopped

    @property
    def running(self) -> bool:
        return self.wall_start is not None

    def start(self, t: float, speed: float, now: float | None = None) -> None:
        """Run from replay time ``t`` [s] at ``speed`` (times real time) from ``now`` [s]."""
        self.t_start, self.speed = float(t), float(speed)
        self.wall_start = self.now() if now is None else float(now)

    def stop(self, t: float) -> None:
        """Hold replay time ``t`` [s]."""
        self.t_start, self.wall_start = float(t), None

    def time(self, now: float | None = None) -> float:
        """The replay time [s] at wall time ``now`` [s] (read from the clock when None)."""
        if self.wall_start is None:
            return self.t_start
        now = self.now() if now is None else float(now)
        return self.t_start + self.speed * (now - self.wall_start)


class _Track:
    """Frame times [s] from 0, body positions [cm] and wxyz quaternions, and where the replay
    marks stance (app.viewer_scene.stance_feet), each leg's stance per frame; grows while live."""

    def __init__(self, replay: Mapping):
        t = np.asarray(replay["t"], dtype=float)
        self.t0 = float(t[0])
        self.t = t - self.t0
        self.pos = np.asarray(replay["pos"], dtype=float)
        self.quat = np.asarray(replay["quat"], dtype=float)
        self.n = len(self.t)
        legs = len(stance_feet(replay))
        marked = legs and np.shape(replay.get("stance", ())) == (self.n, legs)
        self.stance = np.asarray(replay["stance"], dtype=bool) if marked else None

    def append(self, t: float, pos: np.ndarray, quat: np.ndarray, stance: np.ndarray | None = None) -> None:
        t -= self.t0
        k = self.n if t > self.t[self.n - 1] else self.n - 1  # same time: the newer pose wins
        if k >= len(self.t):
            grow = max(64, len(self.t))
            self.t = np.concatenate([self.t, np.zeros(grow)])
            self.pos = np.concatenate([self.pos, np.zeros((grow, *self.pos.shape[1:]))])
            self.quat = np.concatenate([self.quat, np.zeros((grow, *self.quat.shape[1:]))])
            if self.stance is not None:
                self.stance = np.concatenate([self.stance, np.zeros((grow, self.stance.shape[1]), dtype=bool)])
        self.t[k], self.pos[k], self.quat[k] = t, pos, quat
        if self.stance is not None and stance is not None:
            self.stance[k] = stance
        self.n = k + 1

    def restance(self, t: np.ndarray, stance: np.ndarray) -> None:
        """Each frame's stance from ``stance`` (frames, legs) at times ``t`` [s] (the run's own
        clock): the frame at or before each of this track's frames."""
        if self.stance is None or np.shape(stance)[1:] != self.stance.shape[1:] or not len(t):
            return
        t = np.asarray(t, dtype=float) - self.t0
        k = np.clip(np.searchsorted(t, self.t[: self.n] + 1e-9, side="right") - 1, 0, len(t) - 1)
        self.stance[: self.n] = np.asarray(stance, dtype=bool)[k]

    @property
    def end(self) -> float:
        return float(self.t[self.n - 1])

    def pose(self, time_s: float):
        return pose_at(self.t[: self.n], self.pos[: self.n], self.quat[: self.n], time_s)


class _LiveRun:
    def __init__(self, process, queue, duration: float):
        self.process, self.queue, self.duration = process, queue, duration
        self.stop = threading.Event()
        self.reader: threading.Thread | None = None
        self.request: dict = {}  # the run's model, parameters and duration [s]
        self.result: dict | None = None  # its JSON result once it has ended (as a simulation job's)
        self.frames = 0
        self.sim_t = 0.0  # simulated time [s] of the last frame that arrived
        self.started = time.monotonic()
        self._reaping = threading.Lock()  # the reader and a stop may both reap: one waits

    def reap(self, *, ended: bool = False, grace_s: float = 2.0) -> None:
        """End the process and collect its exit status, so that it leaves no zombie: a run
        that has ``ended`` gets ``grace_s`` to exit by itself; then terminate, then kill after
        ``grace_s``."""
        with self._reaping:
            p = self.process
            if p.pid is None or p.exitcode is not None:  # never started, or already reaped
                return
            if ended:
                p.join(timeout=grace_s)
            if p.is_alive():
                p.terminate()
            p.join(timeout=grace_s)
            if p.is_alive():
                p.kill()
                p.join(timeout=grace_s)

    def remaining_s(self) -> float:
        """Wall seconds until the run should end, from its pace so far (its duration before
        the first frame)."""
        elapsed = time.monotonic() - self.started
        if self.sim_t <= 0:
            return self.duration
        return max(0.0, elapsed * (self.duration - self.sim_t) / self.sim_t)


class LiveBusy(Exception):
    """A live run is running and may not be replaced; retry after ``retry_after`` seconds."""

    def __init__(self, retry_after: int):
        super().__init__(f"a live run is running; retry after {retry_after} s")
        self.retry_after = retry_after


class Viewer:
    """A viser server on ``host``:``port`` (0: a free port; viser moves on when a port is
    taken, so the real one is read back) showing one replay at a time."""

    def __init__(self, host: str = "127.0.0.1", port: int = 8080, *, fps: float = 60.0,
                 allowed_hosts=None, dashboard_port: int = 0, token: str | None = None,
                 panel_collapsed: bool = False, clock=time.monotonic):
        """``fps``: pose updates per second at most; ``panel_collapsed``: viser's own control
        panel starts minimised (a page around the viewer has the controls); ``clock``: the
        monotonic wall clock [s] the replay time follows (:class:`PlaybackClock`)."""
        import viser

        from app.api.security import default_hosts
        from app.viewer_guard import install
        # Host and Origin checks on viser's port; only the dashboard may frame it.
        install(allowed_hosts or default_hosts(host), dashboard_port, token)
        self._viser = viser
        self._host = host
        self._server = viser.ViserServer(host=host, port=port, label="Insect joint lab", verbose=False)
        self._server.scene.set_up_direction("+z")
        self._lock = threading.RLock()
        self._period = 1.0 / float(fps)
        self._track: _Track | None = None
        self._handles: dict = {}
        self._handle_list: list = []
        self._root = None
        self._name: str | None = None
        self._t = 0.0
        self._duration = 0.0
        self._frame = 0
        self._playing = False
        self._speed = 1.0
        self._clock = PlaybackClock(clock)
        self._body_word = "body"  # what the shown model's replay shows (ModelSpec.body_word)
        self._follow = True
        self._loop = False
        self._title: str | None = None
        self._replay: Mapping | None = None  # the geometry of the shown replay (framing)
        # Following: each framed client's camera position and look-at point as offsets [cm]
        # from the anchor (the root body's x, y at the height it was framed at). Set as absolute
        # poses each update, so that a camera report arriving late cannot lose a step.
        self._offsets: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._anchor_z = 0.0
        self._anchored: np.ndarray | None = None  # the anchor the cameras were last set to
        self._markers: list = []  # one ball per leg, child of its tibia frame
        self._shown_stance: np.ndarray | None = None
        self._live: _LiveRun | None = None
        # One start or stop of a live run at a time (concurrent requests: the second waits for
        # the first to finish starting, then finds it running). Never taken under self._lock.
        self._live_gate = threading.Lock()
        self._error: str | None = None
        self._shown_t: float | None = None  # time of the poses last sent (None: none sent)
        self._pose_updates = 0
        self._pose_seconds = 0.0
        self._closed = False
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._build_gui()
        if panel_collapsed:
            self._server.gui.main_panel.minimize()  # replayed to clients that connect later
        self._thread = threading.Thread(target=self._play_loop, name="viewer-playback", daemon=True)
        self._thread.start()

    # --- public API ---

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self._host in ("0.0.0.0", "", "::") else self._host
        return f"http://{host}:{self._server.get_port()}/"

    @property
    def server(self):
        """The underlying viser.ViserServer."""
        return self._server

    @property
    def body_handles(self) -> dict:
        """Scene frame handle of each moving body of the shown replay, by body name."""
        with self._lock:
            return dict(self._handles)

    @property
    def stance_markers(self) -> list:
        """The stance ball of each leg of the shown replay (empty when it marks no stance), in
        the replay's ``stance_body`` order."""
        with self._lock:
            return list(self._markers)

    def shown_stance(self) -> dict:
        """{"t": the time [s] of the poses last sent (None: none), "stance": per leg in
        ``stance_body`` order whether its ball is shown with them, "live": whether a live run
        still streams}, read together under the playback lock."""
        with self._lock:
            return {"t": self._shown_t, "stance": [bool(m.visible) for m in self._markers],
                    "live": self._live_running()}

    def live_run(self) -> dict | None:
        """The live run shown, once it has ended: {"request": its model, parameters and
        duration [s], "result": its JSON result, as a simulation job's}; None while it still
        streams, when it failed, or when the viewer shows something else."""
        with self._lock:
            live = self._live
            if live is None or live.result is None or self._track is None:
                return None
            return {"request": dict(live.request), "result": live.result}

    def show_replay(self, replay: Mapping, name: str, *, play: bool = False, title: str | None = None,
                    body_word: str = "body") -> dict:
        """Show ``replay`` (see app.viewer_scene) under ``name`` (the panel shows ``title``, else
        ``name``), paused at t = 0 unless ``play``; ends a live run. ``body_word``: what the
        replay shows, in the labels "Follow the ..." and "Frame the ..." (the model's
        ModelSpec.body_word). Raises ValueError for a malformed replay."""
        check_replay(replay)
        with self._live_gate:
            self._stop_live()
        with self._lock:
            self._live = None  # the stopped live run is no longer what is shown
            self._follow = True  # each replay starts followed (the toggle turns it off)
            self._load(replay, name)
            self._title = title
            self._body_word = str(body_word)
            self._error = None
            self._set_playing(bool(play))
            self._sync_gui()
        self._wake.set()
        return self.state()

    def set_follow(self, on: bool) -> dict:
        """Follow the walking body with every client's camera (on), or leave the cameras be."""
        with self._lock:
            was, self._follow = self._follow, bool(on)
            if self._follow and not was and self._track is not None:
                self._capture_offsets()  # follow from the view each person has now
            self._sync_gui()
        return self.state()

    def set_loop(self, on: bool) -> dict:
        """Play the replay again from the start when it ends (on), or stop at its end."""
        with self._lock:
            self._loop = bool(on)
            self._sync_gui()
        return self.state()

    def frame(self) -> dict:
        """Point every client's camera at the bodies as they stand now, framing them."""
        with self._lock:
            self._frame_clients(list(self._server.get_clients().values()), initial=True)
        return self.state()

    def framing(self) -> list[dict]:
        """Per connected client whose camera has reported: its view's height [px], vertical
        field of view [rad] and the fraction of that height the moving bodies span now."""
        with self._lock:
            if self._track is None or self._replay is None:
                return []
            _, pos, quat = self._track.pose(self._t)
            points = body_points(self._replay, pos, quat)
            out = []
            for cid, client in sorted(self._server.get_clients().items()):
                cam = client.camera
                try:
                    position, wxyz, fov, height = cam.position, cam.wxyz, cam.fov, cam.image_height
                except AssertionError:  # the client has not reported its camera yet
                    continue
                out.append({"client": int(cid), "image_height": int(height), "fov": float(fov),
                            "height_fraction": projected_height(points, position, wxyz, fov)})
            return out

    def play(self) -> dict:
        with self._lock:
            if self._track is not None:
                if not self._live_running() and self._t >= self._duration:
                    self._t = 0.0  # play at the end starts again
                if not self._playing:
                    self._set_playing(True)
                self._sync_gui()
        state = self.state()  # where playing starts from, before the play loop is woken
        self._wake.set()
        return state

    def pause(self) -> dict:
        """Stop at the clock's time now, with the poses of that time shown."""
        with self._lock:
            if self._playing:
                self._advance(self._clock.now())  # where the clock is, not the last tick's time
            self._set_playing(False)
            self._sync_gui()
        return self.state()

    def seek(self, t: float) -> dict:
        """Jump to time ``t`` [s] (clamped to [0, duration]) and pose the bodies there now."""
        t = float(t)
        if not math.isfinite(t):
            raise ValueError("seek time must be finite")
        with self._lock:
            if self._track is not None:
                self._t = min(max(t, 0.0), self._duration, self._track.end)
                if self._playing:
                    self._clock.start(self._t, self._speed)  # plays on from there
                self._apply_pose()
                self._sync_gui()
        return self.state()

    def set_speed(self, x: float) -> dict:
        """Playback speed, times real time, within SPEED_RANGE."""
        x = float(x)
        if not (math.isfinite(x) and SPEED_RANGE[0] <= x <= SPEED_RANGE[1]):
            raise ValueError(f"speed must be in [{SPEED_RANGE[0]:g}, {SPEED_RANGE[1]:g}]")
        with self._lock:
            if self._playing:
                self._advance(self._clock.now())  # the time so far at the old speed
                self._clock.start(self._t, x)
            self._speed = x
            self._sync_gui()
        return self.state()

    def state(self) -> dict:
        """{"loaded", "title", "status", "t" [s], "duration" [s], "playing", "speed", "frame",
        "n_frames", "live", "live_records", "follow", "loop", "error", "body_word", "panel_t"};
        ``panel_t`` [s] is the value of viser's own time slider (from the same time as ``t``, at
        about 10 Hz while playing, at once on play, pause, seek and the end); ``status`` is one of
        "empty", "live", "playing", "paused" and "ended" (stopped at the end); ``live_records``
        whether the live run shown has finished and GET /api/viewer/live has its records (not
        for a run stopped early or failed)."""
        with self._lock:
            return {"loaded": self._name, "title": self._title or self._name, "status": self._status(),
                    "t": float(self._t), "duration": float(self._duration),
                    "playing": self._playing, "speed": self._speed, "frame": int(self._frame),
                    "n_frames": int(self._track.n) if self._track is not None else 0,
                    "live": self._live_running(),
                    "live_records": self._live is not None and self._live.result is not None,
                    "follow": self._follow, "loop": self._loop, "error": self._error,
                    "body_word": self._body_word, "panel_t": float(self._g_time.value)}

    def perf(self) -> dict:
        """Pose updates sent so far and their mean cost [ms] (Python side, atomic block + flush)."""
        with self._lock:
            n = self._pose_updates
            return {"pose_updates": n, "ms_per_update": 1e3 * self._pose_seconds / n if n else float("nan"),
                    "live_frames": self._live.frames if self._live is not None else 0}

    def stream_live(self, params: Mapping, duration: float, *, name: str = "live", replace: bool = True,
                    title: str | None = None) -> dict:
        """Simulate a beetle run (flat parameters of sim.bodies.beetle.run_flat) for ``duration`` [s]
        (at most MAX_LIVE_S) in a spawned process and play it as it arrives. One live run at a
        time: a running one is stopped first when ``replace``, else LiveBusy is raised. Raises
        sim.params.ParameterError for invalid parameters."""
        check_live_request(params, duration)
        with self._live_gate:
            if self._closed:
                raise RuntimeError("the viewer is closed")
            with self._lock:
                running = self._live if self._live_running() else None
            if running is not None and not replace:
                raise LiveBusy(max(1, math.ceil(running.remaining_s())))
            self._stop_live()
            self._start_live(params, duration, name, title)
        return self.state()

    def stop_live(self) -> dict:
        """Stop the live run, if one is running (what arrived stays shown and playable)."""
        with self._live_gate:
            self._stop_live()
        with self._lock:
            if self._track is not None:
                self._duration = self._track.end
            self._sync_gui()
        return self.state()

    def _start_live(self, params: Mapping, duration: float, name: str, title: str | None = None) -> None:
        from sim import models
        ctx = mp.get_context("spawn")
        q = ctx.Queue()
        # the walk lasts what a run of these parameters lasts (a slow gait's steady strides)
        seconds = models.get(LIVE_MODEL).seconds(dict(params), float(duration))
        proc = ctx.Process(target=live_worker, args=(dict(params), seconds, LIVE_FPS, q),
                           name="viewer-live", daemon=True)
        live = _LiveRun(proc, q, seconds)
        live.request = {"model": LIVE_MODEL, "params": dict(params), "duration": float(duration)}
        with self._lock:
            self._live = live
            if self._root is not None:
                self._root.remove()
                self._root = None
            self._track, self._handles, self._handle_list = None, {}, []
            self._replay, self._markers = None, []
            self._name, self._title, self._error = name, title, None
            self._body_word = models.get(LIVE_MODEL).body_word
            self._follow = True
            self._t, self._frame, self._duration = 0.0, 0, float(duration)
            self._set_playing(True)
            self._sync_gui()
        proc.start()
        live.reader = threading.Thread(target=self._read_live, args=(live, name), name="viewer-live-reader",
                                       daemon=True)
        live.reader.start()

    def close(self) -> None:
        """Stop the live run, the playback thread and the server; safe to call twice."""
        with self._live_gate:
            with self._lock:
                if self._closed:
                    return
                self._closed = True
            self._stop_live()
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout=2.0)
        self._server.stop()

    # --- internals (call with the lock held) ---

    def _live_running(self) -> bool:
        return self._live is not None and not self._live.stop.is_set()

    def _status(self) -> str:
        if self._track is None and not self._live_running():
            return "empty"
        if self._live_running():
            return "live"
        if self._playing:
            return "playing"
        return "ended" if self._t >= self._duration - 1e-9 else "paused"

    def _load(self, replay: Mapping, name: str) -> None:
        if self._root is not None:
            self._root.remove()
        self._root = self._server.scene.add_frame(ROOT, show_axes=False)
        self._handles = build_scene(self._server.scene, replay, ROOT)
        self._handle_list = [self._handles[str(b)] for b in replay["body"]]
        self._track = _Track(replay)
        self._replay = replay
        self._name = name
        self._t = 0.0
        self._frame = 0
        self._shown_t = None
        self._duration = self._track.end
        self._markers, self._shown_stance = [], None
        if self._track.stance is not None:  # replays and live runs alike
            for body, foot, radius in stance_feet(replay):
                self._markers.append(self._server.scene.add_icosphere(
                    f"{body_node(body)}/stance", radius=STANCE_BALL * radius, color=STANCE_COLOUR,
                    position=foot, visible=False, cast_shadow=False))
        self._offsets.clear()
        self._frame_clients(list(self._server.get_clients().values()), initial=True)
        self._apply_pose()

    def _anchor(self, root) -> np.ndarray:
        return follow_anchor(root, self._anchor_z)

    def _frame_clients(self, clients, *, initial: bool = False) -> None:
        """Point the cameras of ``clients`` (and, ``initial``, a new client's) at the bodies at
        the current time; clients that have not reported a camera yet are framed later."""
        if self._track is None or self._replay is None:
            return
        _, pos, quat = self._track.pose(self._t)
        position, look_at = frame_camera(body_points(self._replay, pos, quat))
        if initial:
            self._server.initial_camera.position = tuple(position)
            self._server.initial_camera.look_at = tuple(look_at)
        self._anchor_z = float(pos[0][2])
        anchor = self._anchor(pos[0])
        for client in clients:
            try:
                client.camera.position = tuple(position)
                client.camera.look_at = tuple(look_at)
            except AssertionError:  # no camera reported yet
                continue
            self._offsets[client.client_id] = (position - anchor, look_at - anchor)
        self._anchored = anchor

    def _capture_offsets(self) -> None:
        """Each client's camera as it is now, as offsets from the current anchor."""
        anchor = self._anchor(self._track.pose(self._t)[1][0])
        for cid, client in self._server.get_clients().items():
            try:
                self._offsets[cid] = (np.asarray(client.camera.position) - anchor,
                                      np.asarray(client.camera.look_at) - anchor)
            except AssertionError:
                continue
        self._anchored = anchor

    def _frame_new_clients(self) -> None:
        clients = [c for cid, c in self._server.get_clients().items() if cid not in self._offsets]
        if clients:
            self._frame_clients(clients)

    def _follow_cameras(self, root: np.ndarray) -> None:
        """Keep every framed client's camera at its offsets from the root body's horizontal
        position (the camera does not bob with each step)."""
        anchor = self._anchor(root)
        if self._anchored is not None and not np.any(np.abs(anchor - self._anchored) > 1e-6):
            return
        self._anchored = anchor
        clients = self._server.get_clients()
        for cid, (p_off, l_off) in list(self._offsets.items()):
            client = clients.get(cid)
            if client is None:
                self._offsets.pop(cid, None)
                continue
            try:
                client.camera.position = tuple(anchor + p_off)
                client.camera.look_at = tuple(anchor + l_off)
            except AssertionError:
                continue

    def _mark_stance(self, frame: int) -> None:
        stance = self._track.stance
        if stance is None or not self._markers:
            return
        now = stance[min(frame, self._track.n - 1)]
        for leg, marker in enumerate(self._markers):
            if self._shown_stance is None or now[leg] != self._shown_stance[leg]:
                marker.visible = bool(now[leg])
        self._shown_stance = now.copy()

    def _apply_pose(self) -> None:
        """Send the poses at self._t (skipped when they were already sent)."""
        if self._track is None or self._shown_t == self._t:
            return
        start = time.perf_counter()
        self._frame, pos, quat = self._track.pose(self._t)
        with self._server.atomic():
            for j, handle in enumerate(self._handle_list):
                handle.position = pos[j]
                handle.wxyz = quat[j]
            self._mark_stance(self._frame)
        if self._follow and len(pos):
            self._follow_cameras(pos[0])
        self._server.flush()
        self._shown_t = self._t
        self._pose_updates += 1
        self._pose_seconds += time.perf_counter() - start

    def _set_playing(self, on: bool) -> None:
        """Play from self._t on the clock (on), or hold self._t."""
        self._playing = on
        if on:
            self._clock.start(self._t, self._speed)
        else:
            self._clock.stop(self._t)

    def _advance(self, now: float) -> None:
        """Set self._t to the clock's time at wall time ``now`` [s] and show the poses there:
        the frame at that time, whichever frames a late tick skipped. At the end of a replay
        it loops or stops; a live run waits at its last arrived frame (its clock re-anchored
        there, so that it plays on from it in real time as frames arrive)."""
        t = self._clock.time(now)
        if self._live_running():
            if t > self._track.end:
                t = self._track.end
                self._clock.start(t, self._speed, now)
        elif t >= self._duration:
            if self._loop and self._duration > 0:
                t = t % self._duration  # again from the start
                self._clock.start(t, self._speed, now)
            else:
                t = self._duration
                self._set_playing(False)
        self._t = min(max(t, 0.0), self._track.end)
        self._apply_pose()

    def _play_loop(self) -> None:
        next_tick = time.monotonic()
        # viser's panel at about 10 Hz while playing: each update re-renders the client's panel,
        # which on a loaded machine slows the page around it; every stop, seek and end at once.
        gui_every = max(1, int(round(0.1 / self._period)))
        ticks = 0
        while not self._stop.is_set():
            with self._lock:
                active = self._playing and self._track is not None
                self._frame_new_clients()
            if not active:
                self._wake.wait(0.2)
                self._wake.clear()
                next_tick = time.monotonic()
                continue
            with self._lock:
                if self._playing and self._track is not None:
                    self._advance(self._clock.now())
                    ticks += 1
                    if ticks % gui_every == 0 or not self._playing:
                        self._sync_gui()  # viser's slider from the same t
            # The pace of updates only: the time shown comes from the clock, so a tick that is
            # late (or sleeps long) skips frames instead of slowing the replay.
            next_tick += self._period
            delay = next_tick - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_tick = time.monotonic()  # fell behind: do not try to catch up in a burst

    def _read_live(self, live: _LiveRun, name: str) -> None:
        error = None
        while not live.stop.is_set():
            try:
                msg = live.queue.get(timeout=0.2)
            except queue_mod.Empty:
                if not live.process.is_alive() and live.queue.empty():
                    error = f"live run ended without finishing (exit code {live.process.exitcode})"
                    break
                continue
            except (EOFError, OSError):
                break
            kind = msg[0]
            if kind == "geometry":
                with self._lock:
                    if live is not self._live:
                        break
                    self._load(msg[1], name)
                    self._duration = live.duration
                    self._set_playing(True)  # from t = 0 now that there is a scene
                    self._sync_gui()
                self._wake.set()
            elif kind == "frame":
                with self._lock:
                    if live is not self._live or self._track is None:
                        break
                    self._track.append(msg[1], msg[2], msg[3], msg[4])
                    live.frames += 1
                    live.sim_t = float(msg[1])
            elif kind == "done":
                with self._lock:
                    if live is self._live and self._track is not None:
                        live.result = msg[1]
                        # From now on the marks are the finished run's (debounced) stance, as
                        # a replay of it shows them.
                        self._track.restance(msg[2], msg[3])
                        self._shown_t = None
                        self._apply_pose()
                        live.stop.set()  # ended, in the same step as its marks changed
                break
            elif kind == "error":
                error = str(msg[1])
                break
        with self._lock:
            if live is self._live:
                if error is not None:
                    self._error = error
                if self._track is not None:
                    self._duration = self._track.end  # the run as it came, playable afterwards
                live.stop.set()
                self._sync_gui()
        live.reap(ended=True)  # a run that ended (or failed) leaves no zombie

    def _stop_live(self) -> None:
        """Stop and reap the live run (call with self._live_gate held, never self._lock)."""
        with self._lock:
            live = self._live
            if live is None:
                return
            live.stop.set()
        live.reap()
        if live.reader is not None and live.reader is not threading.current_thread():
            live.reader.join(timeout=2.0)
        live.queue.close()
        live.queue.cancel_join_thread()

    # --- GUI panel ---

    def _build_gui(self) -> None:
        gui = self._server.gui
        self._g_status = gui.add_markdown("No replay loaded.")
        self._g_play = gui.add_button("Play", icon=self._viser.Icon.PLAYER_PLAY)
        self._g_time = gui.add_slider("Time [s]", min=0.0, max=1.0, step=0.001, initial_value=0.0)
        self._g_speed = gui.add_slider("Speed [x]", min=0.05, max=4.0, step=0.05, initial_value=1.0)
        self._g_follow = gui.add_checkbox("Follow the body", initial_value=True)
        self._g_loop = gui.add_checkbox("Loop", initial_value=False)
        self._g_frame = gui.add_button("Frame the body", icon=self._viser.Icon.FOCUS_CENTERED)
        self._gui_label = None
        self._gui_word = "body"

        # Assignments from Python also fire these callbacks (with no client): only a person's
        # input is acted on.
        @self._g_play.on_click
        def _(event) -> None:
            if event.client is not None:
                self.pause() if self.state()["playing"] else self.play()

        @self._g_time.on_update
        def _(event) -> None:
            if event.client is not None:
                self.seek(self._g_time.value)

        @self._g_speed.on_update
        def _(event) -> None:
            if event.client is not None:
                self.set_speed(min(max(float(self._g_speed.value), SPEED_RANGE[0]), SPEED_RANGE[1]))

        @self._g_follow.on_update
        def _(event) -> None:
            if event.client is not None:
                self.set_follow(self._g_follow.value)

        @self._g_loop.on_update
        def _(event) -> None:
            if event.client is not None:
                self.set_loop(self._g_loop.value)

        @self._g_frame.on_click
        def _(event) -> None:
            if event.client is not None:
                self.frame()

    def _sync_gui(self) -> None:
        label = "Pause" if self._playing else "Play"
        if label != self._gui_label:
            self._g_play.label = label
            self._g_play.icon = self._viser.Icon.PLAYER_PAUSE if self._playing else self._viser.Icon.PLAYER_PLAY
            self._gui_label = label
        if self._body_word != self._gui_word:
            self._g_follow.label = f"Follow the {self._body_word}"
            self._g_frame.label = f"Frame the {self._body_word}"
            self._gui_word = self._body_word
        top = max(self._duration, 1e-3)
        if self._g_time.max != top:
            self._g_time.value = min(self._g_time.value, top)
            self._g_time.max = top
        shown = min(self._t, top)
        if self._g_time.value != shown:
            self._g_time.value = shown
        speed = min(max(self._speed, 0.05), 4.0)
        if self._g_speed.value != speed:
            self._g_speed.value = speed
        if self._g_follow.value != self._follow:
            self._g_follow.value = self._follow
        if self._g_loop.value != self._loop:
            self._g_loop.value = self._loop
        word = {"live": "streaming live", "playing": "playing", "paused": f"paused at {self._t:.2f} s",
                "ended": "ended"}.get(self._status(), "")
        title = self._title or self._name
        status = f"**{title}**\n\n{word.capitalize()}." if title else "No replay loaded."
        if self._error:
            status += f"\n\nError: {self._error}"
        if self._g_status.content != status:
            self._g_status.content = status
