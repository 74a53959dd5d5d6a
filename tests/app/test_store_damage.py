"""A damaged store is named at start: ``PRAGMA quick_check`` (app.store.check_store) refuses a
truncated file, a garbage header or garbage in the middle with one line (the path, what is
wrong, how to move it aside) and no traceback, from ``python -m app`` too; an empty or new
store says so in the log."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from app.local_server import REPO_ROOT, free_port, running_server
from app.store import STORE_FILE, Store, StoreDamaged, check_store

PAGE = 4096


def filled_store(data_dir: Path) -> Path:
    """A store with jobs, cells and traces over many pages, closed (checkpointed)."""
    store = Store(data_dir)
    for i in range(40):
        store.new_job("simulation", f"h{i}", {"n": i, "pad": "x" * 2000}, "v", 1)
    for i in range(5):
        store.add_trace([0.01 * k for k in range(2000)], [float(k % 90) for k in range(2000)])
    store.close()
    path = data_dir / STORE_FILE
    assert path.stat().st_size > 40 * PAGE and not Path(f"{path}-wal").exists()
    return path


def truncate(path: Path):
    with path.open("r+b") as f:
        f.truncate(path.stat().st_size // 2 + 100)


def garbage_header(path: Path):
    with path.open("r+b") as f:
        f.write(random.Random(1).randbytes(100))


def garbage_middle(path: Path):
    n = path.stat().st_size // PAGE
    with path.open("r+b") as f:  # whole pages past the schema page: b-tree pages of the tables
        f.seek((n // 3) * PAGE)
        f.write(random.Random(2).randbytes(PAGE * (n // 3)))


DAMAGE = {"truncated": truncate, "garbage header": garbage_header, "garbage in the middle": garbage_middle}


def assert_one_clear_line(text: str, path: Path):
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, text
    assert str(path) in lines[0] and "damaged" in lines[0] and f"mv {path} {path}.damaged" in lines[0]
    assert "Traceback" not in text


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_check_store_names_the_damage(tmp_path, damage):
    path = filled_store(tmp_path)
    assert "40 jobs, quick_check ok" in check_store(tmp_path)
    DAMAGE[damage](path)
    with pytest.raises(StoreDamaged) as exc:
        check_store(tmp_path)
    assert exc.value.path == path and exc.value.what
    assert_one_clear_line(str(exc.value), path)


def test_a_new_and_an_empty_store_say_so(tmp_path):
    assert "new" in check_store(tmp_path / "none")
    (tmp_path / STORE_FILE).write_bytes(b"")
    assert "empty (0 bytes)" in check_store(tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("damage", list(DAMAGE))
def test_the_server_refuses_a_damaged_store_with_one_line(tmp_path, damage):
    path = filled_store(tmp_path)
    DAMAGE[damage](path)
    before = path.read_bytes()
    proc = subprocess.run([sys.executable, "-m", "app", "--port", str(free_port()), "--viewer-port",
                           str(free_port()), "--data-dir", str(tmp_path)],
                          cwd=REPO_ROOT, capture_output=True, text=True, timeout=120,
                          env={**os.environ, "IJL_VIEWER": "false"})
    assert proc.returncode == 1
    assert_one_clear_line(proc.stdout + proc.stderr, path)
    assert path.read_bytes() == before  # left as it was, for whoever moves it aside


@pytest.mark.slow
def test_the_server_log_says_a_store_is_empty_or_new(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / STORE_FILE).write_bytes(b"")
    env = {"IJL_VIEWER": "false"}
    with running_server(tmp_path / "empty", env=env) as server:
        assert "the file is empty (0 bytes), starting an empty history" in server.log()
    with running_server(tmp_path / "new", env=env) as server:
        assert "new, starting an empty history" in server.log()
    with running_server(tmp_path / "new", env=env) as server:  # restarted: the store it made is fine
        assert "quick_check ok" in server.log()


@pytest.mark.slow  # a worker pool starts
def test_damage_found_while_serving_is_a_named_503(tmp_path):
    import sqlite3

    from tests.app.conftest import make_client
    with make_client(tmp_path, workers=1) as client:
        def broken(*args, **kwargs):
            raise sqlite3.DatabaseError("database disk image is malformed")
        client.app.state.jobs.store.job = broken
        r = client.get("/api/simulations/" + "0" * 32)
        assert r.status_code == 503
        assert "malformed" in r.json()["detail"] and str(tmp_path / STORE_FILE) in r.json()["detail"]


# ---------- issue 29: a damaged result file is a named 503, the job marked so that it re-runs ----------

def _cut_in_half(path: Path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _garbage(path: Path):
    path.write_bytes(b"\x1f\x8b" + os.urandom(64))  # a gzip magic, then noise


@pytest.mark.slow
@pytest.mark.parametrize("damage", [_cut_in_half, _garbage], ids=["truncated", "garbage"])
def test_over_http_a_damaged_result_file_is_a_named_503_and_the_run_can_be_posted_again(tmp_path, damage):
    from tests.app.conftest import wait_job
    run = {"model": "antagonistic", "duration": 2.0, "stimulus": {"kind": "sine", "f_hat": 1.0}}
    sweep = {"spec": {"model": "antagonistic", "metric": "theta_p2p", "duration": 2.0,
                      "stimulus": {"kind": "sine", "f_hat": 1.0},
                      "axes": [{"name": "eta_a", "start": 1, "stop": 10, "count": 3}]}}
    with running_server(tmp_path, env={"IJL_VIEWER": "false", "IJL_WORKERS": "1"}) as server, server.api() as c:
        ids = {}
        for kind, body, sub, ext in (("simulations", run, "results", "json.gz"), ("sweeps", sweep, "sweeps", "npz")):
            job = c.post(f"/api/{kind}", json=body).json()
            assert wait_job(c, f"/api/{kind}/{job['id']}")["status"] == "done"
            ids[kind] = job["id"]
        for kind, sub, ext in (("simulations", "results", "json.gz"), ("sweeps", "sweeps", "npz")):
            path = tmp_path / sub / f"{ids[kind]}.{ext}"
            damage(path)
    # A fresh server: no answer of the first one is cached in memory.
    with running_server(tmp_path, env={"IJL_VIEWER": "false", "IJL_WORKERS": "1"}) as server, server.api() as c:
        for kind, sub, ext, body in (("simulations", "results", "json.gz", run), ("sweeps", "sweeps", "npz", sweep)):
            path = tmp_path / sub / f"{ids[kind]}.{ext}"
            r = c.get(f"/api/{kind}/{ids[kind]}")
            assert r.status_code == 503, r.text
            detail = r.json()["detail"]
            assert str(path) in detail and "damaged" in detail and f"POST /api/{kind}" in detail
            job = c.get(f"/api/{kind}/{ids[kind]}").json()  # marked: failed, with the reason
            assert job["status"] == "failed" and str(path) in job["error"]
            again = c.post(f"/api/{kind}", json=body)
            assert again.status_code == 202 and again.json()["id"] != ids[kind], again.text
            assert wait_job(c, f"/api/{kind}/{again.json()['id']}")["status"] == "done"
            assert c.get(f"/api/{kind}/{again.json()['id']}").status_code == 200
        log = server.log()
    assert "Traceback" not in log
    for kind, sub, ext in (("simulations", "results", "json.gz"), ("sweeps", "sweeps", "npz")):
        assert sum(f"{ids[kind]}.{ext} is damaged" in line for line in log.splitlines()) == 1
