"""Shutdown is bounded (issue 29): SIGTERM to ``python -m app`` while an event stream of a
running sweep is open ends the stream with a last "server stopping" event, the process exits
(it used to serve the stream until the sweep finished, 117 s), and the running sweep stays
resumable: restarted, the server runs it on from its finished cells."""

from __future__ import annotations

import json
import signal
import threading

import httpx
import pytest

from app.__main__ import SHUTDOWN_GRACE_S
from app.polling import wait_for
from app.store import Store
from tests.app.live_server import running_server

# 16,384 cells of 100 tau: minutes on two workers, so it is running when the server is stopped.
SWEEP = {"spec": {"model": "antagonistic", "metric": "theta_p2p", "duration": 100.0,
                  "stimulus": {"kind": "sine", "f_hat": 1.0},
                  "axes": [{"name": "eta_a", "start": 1, "stop": 100, "count": 128},
                           {"name": "eta_j", "start": 0.1, "stop": 10, "count": 128}]}}
#: How long the test waits for the exit: the grace, the pool's stop and the viewer's, with room
#: for two loaded cores. Not a timing claim (docs/service.md states the bound), a liveness one.
EXIT_WAIT_S = 30.0


@pytest.mark.slow
def test_sigterm_ends_open_streams_with_a_last_event_and_leaves_the_sweep_resumable(tmp_path):
    with running_server(tmp_path) as server:
        job = httpx.post(server.url + "api/sweeps", json=SWEEP, timeout=30).json()
        url = server.url + job["url"].lstrip("/")
        wait_for(lambda: httpx.get(url, timeout=30).json()["progress"]["done"], 120, 0.1, "some finished cells",
                 until=lambda n: n > 0)
        events: list[tuple[str, dict]] = []
        opened = threading.Event()

        def listen():
            with httpx.stream("GET", url + "/events", timeout=None) as r:
                name = "message"
                for line in r.iter_lines():
                    opened.set()
                    if line.startswith("event: "):
                        name = line[len("event: "):]
                    elif line.startswith("data: "):
                        events.append((name, json.loads(line[len("data: "):])))
                        name = "message"

        listener = threading.Thread(target=listen, daemon=True)
        listener.start()
        assert opened.wait(30)
        server.proc.send_signal(signal.SIGTERM)
        server.proc.wait(timeout=EXIT_WAIT_S)
        listener.join(timeout=10)
        assert not listener.is_alive(), "the stream was not ended"
    assert events[-1] == ("stopping", {"status": "server stopping"})
    assert all(name == "message" and e["status"] == "running" for name, e in events[:-1])
    assert server.proc.returncode in (0, -signal.SIGTERM)  # uvicorn re-raises the signal it stopped on
    store = Store(tmp_path)
    try:
        stopped = store.job(job["id"])
    finally:
        store.close()
    assert stopped["status"] == "running" and 0 < stopped["done"] < stopped["total"]
    with running_server(tmp_path) as server:  # resumed from its finished cells
        url = server.url + job["url"].lstrip("/")
        wait_for(lambda: httpx.get(url, timeout=30).json()["progress"]["done"], 120, 0.2, "the sweep to go on",
                 until=lambda n: n > stopped["done"])
        assert httpx.delete(url, timeout=30).status_code in (200, 202)
    assert SHUTDOWN_GRACE_S < EXIT_WAIT_S
