"""Live viewer runs are admitted like jobs, over real HTTP against ``python -m app``: one at a
time (another start is refused with 429 and Retry-After unless it asks to replace the running
one), stoppable with DELETE /api/viewer/live, and every one reaped when it ends: concurrent
starts leave no process behind and answer no 5xx."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import pytest

from app.polling import wait_for
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)

pytestmark = pytest.mark.slow  # each start spawns a MuJoCo process (seconds on two cores)


def live_children(server, baseline: set[int]) -> list[tuple[int, str]]:
    """The server's children besides ``baseline`` (its workers) and multiprocessing's
    resource tracker, with their state (Z: a zombie, not reaped)."""
    out = []
    for pid in set(server.children()) - baseline:
        try:
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:  # gone meanwhile
            continue
        if "resource_tracker" not in cmdline:
            out.append((pid, state))
    return out


@pytest.fixture(scope="module")
def baseline(live_server):
    with live_server.api() as c:
        assert c.get("/api/viewer/state").json()["live"] is False
    return set(live_server.children())


def test_fifteen_concurrent_starts_leave_one_run_and_no_leak(live_server, baseline):
    def start(i):
        with httpx.Client(base_url=live_server.url, timeout=120) as c:
            return c.post("/api/viewer/live", json={"duration": 60, "params": {"f_hz": 1.0 + i * 0.01}})

    with ThreadPoolExecutor(15) as pool:
        answers = list(pool.map(start, range(15)))
    statuses = sorted(r.status_code for r in answers)
    assert statuses == [200] + [429] * 14, [r.text for r in answers if r.status_code not in (200, 429)]
    for r in answers:
        if r.status_code == 429:
            assert int(r.headers["retry-after"]) >= 1 and "DELETE /api/viewer/live" in r.json()["detail"]
    assert len(live_children(live_server, baseline)) == 1
    with live_server.api() as c:
        assert c.get("/api/viewer/state").json()["live"] is True
        stopped = c.delete("/api/viewer/live")
        assert stopped.status_code == 200 and stopped.json()["live"] is False
    wait_for(lambda: live_children(live_server, baseline), 30.0, 0.1, "the live process to be reaped",
             until=lambda left: left == [])
    assert "Traceback" not in live_server.log()


def test_a_start_may_replace_the_running_run(live_server, baseline):
    with live_server.api() as c:
        assert c.post("/api/viewer/live", json={"duration": 60}).status_code == 200
        first = live_children(live_server, baseline)
        r = c.post("/api/viewer/live", json={"duration": 60, "replace": True})
        assert r.status_code == 200 and r.json()["live"] is True
        now = live_children(live_server, baseline)
        assert len(now) == 1 and now != first
        assert c.delete("/api/viewer/live").json()["live"] is False
        assert c.delete("/api/viewer/live").status_code == 200  # none running: a no-op
    wait_for(lambda: live_children(live_server, baseline), 30.0, 0.1, "the live process to be reaped",
             until=lambda left: left == [])


def test_a_run_that_ends_is_reaped(live_server, baseline):
    with live_server.api() as c:
        assert c.post("/api/viewer/live", json={"duration": 0.2}).status_code == 200
        wait_for(lambda: c.get("/api/viewer/state").json(), 120.0, 0.1, "the live run to end",
                 until=lambda s: not s["live"])
    wait_for(lambda: live_children(live_server, baseline), 30.0, 0.1, "the finished live process to be reaped",
             until=lambda left: left == [])
