"""The sweep panel follows its job (docs/service.md, Time limits and ETA): a map queued behind
another shows its place and the work ahead by name ("after Fig. 7.6A: about ..."); a map that
failed says why and offers Resume, which finishes it with its finished cells kept. Real
server, real worker processes (killed with SIGKILL), real database file, Chromium."""

import base64
import json
import os
import signal
import sqlite3
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from app.polling import wait_for
from tests.app.browser import launch_browser
from tests.app.live_server import live_server, running_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import Tab

pytestmark = [pytest.mark.browser, pytest.mark.slow]

# 64 beetles of 0.25 s: two tasks of one batch of 32, seconds each here.
BEETLE_MAP = {"model": "beetle", "metric": "cfe_rmse_deg", "duration": 0.25,
              "axes": [{"name": "f_hz", "start": 0.8, "stop": 2.0, "count": 8, "scale": "linear"},
                       {"name": "S_mass", "start": 1.0, "stop": 5.0, "count": 8, "scale": "linear"}]}


def _hash_of(spec: dict) -> str:
    text = base64.urlsafe_b64encode(json.dumps(spec).encode()).decode().rstrip("=")
    return f"#spec={text}"


def _tasks(data_dir: Path, job_id: str) -> list[tuple]:
    """(seq, cells, finished, ok) of the job's tasks, from the server's database file."""
    db = sqlite3.connect(f"file:{data_dir / 'lab.sqlite3'}?mode=ro", uri=True)
    try:
        rows = db.execute("SELECT seq, cells, finished, ok FROM tasks WHERE job_id = ? ORDER BY seq",
                          (job_id,)).fetchall()
    finally:
        db.close()
    return [(s, json.loads(c or "[]"), f, ok) for s, c, f, ok in rows]


def _worker(server) -> int:
    """The server's one worker process (IJL_WORKERS=1)."""
    def find():
        pids = [p for p in server.children()
                if b"spawn_main" in Path(f"/proc/{p}/cmdline").read_bytes()]
        return pids[0] if len(pids) == 1 else None
    return wait_for(find, 60, 0.05, "the worker process", until=lambda p: p is not None)


def _kill_running_task(server, job_id: str, after: int = 0) -> int:
    """SIGKILL the worker once a task of the job started after task ``after`` runs; its seq."""
    row = wait_for(lambda: next((t for t in _tasks(server.data_dir, job_id) if t[0] > after and t[2] is None), None),
                   120, 0.02, "a task of the map to run", until=lambda t: t is not None)
    os.kill(_worker(server), signal.SIGKILL)
    return row[0]


def test_a_queued_map_names_the_work_ahead_of_it(live_server):  # noqa: F811
    with sync_playwright() as p:
        context = launch_browser(p)
        tab = Tab(context)
        with live_server.api() as c:
            ahead = c.post("/api/sweeps", json={"preset": "fig7_6_cfe_rmse_deg", "count": 3}).json()
            try:
                wait_for(lambda: c.get(ahead["url"]).json()["status"], 120, 0.05, "Fig. 7.6A to run",
                         until=lambda s: s == "running")
                # Fig. 7.8's three walks wait for the worker that Fig. 7.6A's batch holds.
                tab.open(live_server, "#preset=fig7_8_eta_a")
                tab.page.wait_for_function(
                    "document.getElementById('sweep-eta').textContent.includes('after Fig. 7.6A: about')")
                text = tab.page.text_content("#sweep-eta")
                assert text.startswith("Place 2 in the queue: after Fig. 7.6A: about"), text
                assert "for this map (ETA:" in text, text
                tile = "li[data-name='fig7_8_eta_a'] .gallery-status"
                tab.page.wait_for_function(f"document.querySelector(\"{tile}\").textContent.startsWith('computing')")
                # Cancelled (by another client): the panel says why and offers Resume; its
                # gallery card says so too, not "not computed".
                mine = next(s for s in c.get("/api/sweeps").json()["items"] if s["id"] != ahead["id"])
                c.delete(mine["url"])
                tab.page.wait_for_function(
                    "document.getElementById('sweep-progress-label').textContent.startsWith('Sweep cancelled')")
                assert "cancelled by a client" in tab.page.text_content("#sweep-progress-label")
                assert tab.page.locator("#sweep-resume").is_visible()
                tab.page.wait_for_function(f"document.querySelector(\"{tile}\").textContent.startsWith('cancelled')")
                assert tab.page.text_content(tile) == "cancelled at 0 / 3: cancelled by a client · click to resume"
                assert tab.errors == []
            finally:
                for s in c.get("/api/sweeps").json()["items"]:
                    if s["status"] in ("queued", "running"):
                        c.delete(s["url"])
                tab.close()
                context.close()


def test_a_failed_map_says_why_and_resume_finishes_it_with_its_cells_kept(tmp_path):
    env = {"IJL_WORKERS": "1"}
    with running_server(tmp_path, env=env) as server, sync_playwright() as p:
        context = launch_browser(p)
        tab = Tab(context)
        try:
            tab.open(server, _hash_of(BEETLE_MAP))
            with server.api() as c:
                job = wait_for(lambda: c.get("/api/sweeps").json()["items"], 60, 0.05, "the page's map",
                               until=lambda items: len(items) == 1)[0]
            # Its first task's worker dies twice (killed): those 32 cells are lost, the other
            # task's 32 are computed, and the map fails saying so.
            first = _kill_running_task(server, job["id"])
            _kill_running_task(server, job["id"], after=first)
            tab.page.wait_for_function(
                "document.getElementById('sweep-progress-label').textContent.startsWith('Sweep failed')")
            label = tab.page.text_content("#sweep-progress-label")
            assert "32 of 64 cells lost: the worker process computing them died twice" in label, label
            resume = tab.page.locator("#sweep-resume")
            assert resume.is_visible()
            kept = [t for t in _tasks(server.data_dir, job["id"]) if t[3]]
            assert sum(len(t[1]) for t in kept) == 32
            resume.click()
            tab.wait_map_done()
            assert not resume.is_visible()
            with server.api() as c:
                items = c.get("/api/sweeps").json()["items"]
                again = next(i for i in items if i["id"] != job["id"])
                assert again["status"] == "done" and again["progress"]["done"] == 64
            # Only the lost cells ran again: the kept task's cells came from the failed job.
            ran = [t for t in _tasks(server.data_dir, again["id"]) if t[3]]
            assert sum(len(t[1]) for t in ran) == 32
            assert not set(ran[0][1]) & set(kept[0][1])
            assert tab.errors == []
        finally:
            tab.close()
            context.close()
