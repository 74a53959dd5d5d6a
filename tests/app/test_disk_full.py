"""A full disk is a named condition, not a crash (issue 29). A write of the store that fails for
space fails its job with "disk full" (kept in memory when the database cannot take that either,
and written once space is back); the dispatcher and the pool go on; /api/health says "degraded:
disk full (N kB free at PATH)"; new work is refused with 507 and that reason; once space is back
work resumes without a restart and every finished result is still there. No answer advises
moving the store aside.

Twice over real HTTP: with ENOSPC injected at the store's file layer (its file writes and its
database writes; everywhere), and with a real small filesystem (a 3 MB tmpfs) where this
process may mount one (root), else the same run with the injected fault."""

from __future__ import annotations

import contextlib
import errno
import shutil
import sqlite3
import subprocess
import threading
from pathlib import Path

import httpx
import pytest
import uvicorn

from app.local_server import free_port, running_server
from app.main import create_app
from app.polling import wait_for
from app.settings import Settings
from app.store import PROBE_BYTES, STORE_FILE

RUN = {"model": "antagonistic", "duration": 2.0, "stimulus": {"kind": "sine", "f_hat": 1.0}}
# A result far larger than the space left (50,000 samples of several columns).
BIG_RUN = {"model": "antagonistic", "duration": 100.0, "options": {"dt_out": 0.002}, "stimulus": {"kind": "sine", "f_hat": 1.0}}


def run(c: httpx.Client, body: dict) -> httpx.Response:
    return c.post("/api/simulations", json=body)


def finished(c: httpx.Client, job_id: str) -> dict:
    return wait_for(lambda: c.get(f"/api/simulations/{job_id}").json(), 120, 0.1, f"job {job_id} to end",
                    until=lambda b: b["status"] in ("done", "failed", "cancelled"))


def no_advice_to_move_the_store(*texts: str) -> bool:
    return not any("aside" in t or " mv " in t for t in texts)


# ---------- ENOSPC injected at the store's file layer (any machine) ----------

class FullDatabase:
    """The store's SQLite connection with every write failing as SQLite fails on a full disk."""

    def __init__(self, db):
        self._db, self.full = db, False

    def _check(self, sql: str):
        if self.full and sql.lstrip().split(None, 1)[0].upper() in ("INSERT", "UPDATE", "DELETE", "REPLACE"):
            raise sqlite3.OperationalError("database or disk is full")

    def execute(self, sql, *args):
        self._check(sql)
        return self._db.execute(sql, *args)

    def executemany(self, sql, *args):
        self._check(sql)
        return self._db.executemany(sql, *args)

    def __getattr__(self, name):
        return getattr(self._db, name)


@contextlib.contextmanager
def served(app):
    """``app`` served by uvicorn on a free loopback port in a thread (real HTTP, this process)."""
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    try:
        wait_for(lambda: server.started, 90, 0.05, "the server to start")
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=30) as c:
            yield c
    finally:
        server.should_exit = True
        thread.join(timeout=30)


@pytest.mark.slow
def test_injected_enospc_fails_the_job_by_name_and_work_resumes_when_space_is_back(tmp_path):
    app = create_app(Settings(data_dir=tmp_path, viewer=False, workers=1))
    with served(app) as c:
        before = run(c, RUN).json()
        assert finished(c, before["id"])["status"] == "done"
        store, pool = app.state.jobs.store, app.state.jobs.pool
        db = store._db = FullDatabase(store._db)

        def no_space(path, data):  # the disk fills as the result is written: the database is full too
            db.full = True
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        store._write_file = no_space

        job = run(c, {**RUN, "duration": 3.0}).json()
        failed = finished(c, job["id"])
        assert failed["status"] == "failed" and failed["error"].startswith("disk full (")
        assert str(tmp_path) in failed["error"]
        health = c.get("/api/health")
        assert health.status_code == 200
        assert health.json()["status"].startswith(f"degraded: disk full (") and str(tmp_path) in health.json()["status"]
        refused = [run(c, {**RUN, "duration": 4.0 + i}) for i in range(3)]
        assert [r.status_code for r in refused] == [507] * 3
        assert all("disk full" in r.json()["detail"] for r in refused)
        sweep = c.post("/api/sweeps", json={"preset": "fig6_4B", "count": 4})
        assert sweep.status_code == 507
        assert pool._thread.is_alive(), "the dispatcher died"
        assert c.get(f"/api/simulations/{before['id']}").json()["result"] is not None  # still there
        # The failure is not in the database yet (it could not be written).
        with contextlib.closing(sqlite3.connect(tmp_path / STORE_FILE)) as raw:
            assert raw.execute("SELECT status FROM jobs WHERE id = ?", (job["id"],)).fetchone()[0] == "running"

        del store._write_file  # space is back
        db.full = False
        again = wait_for(lambda: run(c, {**RUN, "duration": 4.0}), 30, 0.2, "work to be accepted again",
                         until=lambda r: r.status_code != 507)
        assert again.status_code == 202, again.text
        assert finished(c, again.json()["id"])["status"] == "done"
        assert c.get("/api/health").json()["status"] == "ok"
        assert c.get(f"/api/simulations/{job['id']}").json()["status"] == "failed"
        texts = [failed["error"], health.text, *(r.text for r in refused), sweep.text]
    with contextlib.closing(sqlite3.connect(tmp_path / STORE_FILE)) as raw:  # recorded once space returned
        status, error = raw.execute("SELECT status, error FROM jobs WHERE id = ?", (job["id"],)).fetchone()
    assert status == "failed" and error.startswith("disk full (")
    assert no_advice_to_move_the_store(*texts)


# ---------- a real small filesystem ----------

def mount_tmpfs(where: Path, size: str) -> bool:
    """Mount a tmpfs of ``size`` at ``where``; False where this process may not (not root)."""
    where.mkdir(parents=True, exist_ok=True)
    if shutil.which("mount") is None:
        return False
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
                          capture_output=True).returncode == 0


def fill(where: Path, leave_bytes: int) -> Path:
    """A filler file leaving about ``leave_bytes`` free on ``where``'s filesystem."""
    filler = where / "filler"
    free = shutil.disk_usage(where).free
    with filler.open("wb") as f:
        f.write(b"\0" * max(0, free - leave_bytes))
    return filler


@pytest.mark.slow
def test_a_small_filesystem_filled_up_is_a_named_condition_and_recovers(tmp_path):
    disk = tmp_path / "disk"
    mounted = mount_tmpfs(disk, "3m")
    try:
        if not mounted:  # not root: the same promises with the fault injected
            return test_injected_enospc_fails_the_job_by_name_and_work_resumes_when_space_is_back(tmp_path / "inj")
        data = disk / "data"
        with running_server(data, env={"IJL_VIEWER": "false", "IJL_WORKERS": "1"}) as server, server.api() as c:
            before = run(c, RUN).json()
            assert finished(c, before["id"])["status"] == "done"
            filler = fill(disk, 64 * 1024)  # room for a job's rows, not for a 100-tau result
            job = run(c, BIG_RUN)
            texts = [job.text]
            if job.status_code == 202:  # its row fitted: its result does not
                failed = finished(c, job.json()["id"])
                assert failed["status"] == "failed" and failed["error"].startswith("disk full ("), failed
                texts.append(failed["error"])
            else:
                assert job.status_code == 507, job.text
            health = c.get("/api/health").json()["status"]
            assert health.startswith("degraded: disk full (") and str(data) in health
            refused = run(c, {**RUN, "duration": 5.0})
            assert refused.status_code == 507 and "disk full" in refused.json()["detail"]
            texts += [health, refused.text]
            assert c.get(f"/api/simulations/{before['id']}").json()["result"] is not None
            filler.unlink()  # space is back
            assert shutil.disk_usage(disk).free > PROBE_BYTES
            again = wait_for(lambda: run(c, {**RUN, "duration": 5.0}), 30, 0.2, "work to be accepted again",
                             until=lambda r: r.status_code != 507)
            assert again.status_code == 202, again.text
            assert finished(c, again.json()["id"])["status"] == "done"
            assert c.get("/api/health").json()["status"] == "ok"
            assert c.get(f"/api/simulations/{before['id']}").json()["result"] is not None
            log = server.log()
        assert "Traceback" not in log and "Exception in thread" not in log
        assert no_advice_to_move_the_store(*texts)
    finally:
        if mounted:
            subprocess.run(["umount", "-l", str(disk)], capture_output=True)
