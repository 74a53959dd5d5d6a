"""Jobs under faults: a server killed mid-sweep resumes it, a dying worker fails only its job,
cancel and time limits stop the work, a full queue pushes back."""

import os
import signal
import time

import httpx
import numpy as np
import pytest

from sim.analysis import presets
from sim.analysis.sweeps import run_sweep
from tests.app.conftest import make_client, wait_job
from tests.app.live_server import running_server

NO_VIEWER = {"IJL_VIEWER": "false"}
BEETLE = {"model": "beetle", "params": {"f_hz": 1.2}, "duration": 10}


def _alive(pid: int) -> bool:
    try:
        return open(f"/proc/{pid}/stat").read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_sigkill_mid_sweep_resumes_to_the_uninterrupted_result(tmp_path):
    spec = presets.get("fig5_9").with_count(24)  # 576 MuJoCo runs: several seconds on 2 workers
    with running_server(tmp_path, env=NO_VIEWER) as server:
        job = httpx.post(server.url + "api/sweeps", json={"preset": "fig5_9", "count": 24}).json()
        url = server.url + job["url"].lstrip("/")
        deadline = time.monotonic() + 120
        while (done := httpx.get(url).json()["progress"]["done"]) < 64:
            assert time.monotonic() < deadline
            time.sleep(0.02)
        partial = httpx.get(url).json()
        filled = sum(v is not None for row in partial["result"]["values"] for v in row)
        assert partial["progress"]["done"] <= filled < spec.n_cells, "the partial grid shows the finished cells"
        workers = server.children()
        server.proc.send_signal(signal.SIGKILL)
        server.proc.wait(timeout=30)
    assert done < spec.n_cells, "the sweep finished before the kill; make it longer"
    deadline = time.monotonic() + 10
    while any(_alive(p) for p in workers):
        assert time.monotonic() < deadline, "workers outlived the killed server"
        time.sleep(0.1)

    with running_server(tmp_path, env=NO_VIEWER) as server:
        url = server.url + job["url"].lstrip("/")
        final = httpx.get(url).json()
        assert final["progress"]["done"] >= done, "finished cells were lost"
        deadline = time.monotonic() + 180
        while final["status"] != "done":
            assert final["status"] in ("queued", "running") and time.monotonic() < deadline, final
            time.sleep(0.2)
            final = httpx.get(url).json()
    got = np.array([[np.nan if v is None else v for v in row] for row in final["result"]["values"]])
    want = run_sweep(spec, workers=1)
    assert np.array_equal(got, want.values, equal_nan=True)
    assert final["result"]["flags"] == want.flags.tolist()


def test_a_dying_worker_fails_its_job_and_the_server_goes_on(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        wait_job(c, c.post("/api/simulations", json={**BEETLE, "duration": 0.05}).json()["url"])  # warm
        job = c.post("/api/simulations", json=BEETLE).json()
        wait_job(c, job["url"], until=("running",))
        for pid in c.app.state.jobs.pool.worker_pids():
            os.kill(pid, signal.SIGKILL)
        body = wait_job(c, job["url"])
        assert body["status"] == "failed" and "worker process died" in body["error"]
        after = wait_job(c, c.post("/api/simulations", json={"model": "single_mtu", "duration": 1}).json()["url"])
        assert after["status"] == "done"
        assert c.get("/api/health").status_code == 200


def test_cancel_stops_the_work(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        job = c.post("/api/sweeps", json={"preset": "fig7_6_mean_speed_cm_s", "count": 4}).json()
        wait_job(c, job["url"], until=("running",))
        r = c.delete(job["url"])
        assert r.status_code == 200 and r.json()["status"] == "cancelled"
        done = c.get(job["url"]).json()["progress"]["done"]
        # The worker was stopped: a new run is served at once, and the sweep gains no cells.
        t0 = time.monotonic()
        after = wait_job(c, c.post("/api/simulations", json={"model": "single_mtu", "duration": 1}).json()["url"])
        assert after["status"] == "done" and time.monotonic() - t0 < 30
        assert c.get(job["url"]).json()["progress"]["done"] == done
        assert c.get(job["url"]).json()["status"] == "cancelled"


def test_time_limit_fails_the_job(tmp_path):
    with make_client(tmp_path, workers=1, job_timeout_s=1.0) as c:
        body = wait_job(c, c.post("/api/simulations", json={**BEETLE, "duration": 30}).json()["url"])
        assert body["status"] == "failed" and "time limit" in body["error"]
        ok = wait_job(c, c.post("/api/simulations", json={"model": "single_mtu", "duration": 1}).json()["url"])
        assert ok["status"] == "done"


def test_full_queue_answers_429_with_retry_after(tmp_path):
    with make_client(tmp_path, workers=1, max_queue=2) as c:
        codes = [c.post("/api/simulations", json={**BEETLE, "params": {"f_hz": 1.0 + i / 10}}) for i in range(3)]
        assert [r.status_code for r in codes[:2]] == [202, 202]
        assert codes[2].status_code == 429 and int(codes[2].headers["retry-after"]) >= 1
        for r in codes[:2]:
            c.delete(r.json()["url"])


def test_api_stays_responsive_while_both_workers_compute(tmp_path):
    with make_client(tmp_path, workers=2) as c:
        for i in range(2):
            c.post("/api/simulations", json={**BEETLE, "params": {"f_hz": 1.1 + i / 10}})
        worst = 0.0
        for _ in range(20):
            t0 = time.perf_counter()
            assert c.get("/api/health").status_code == 200
            assert c.get("/api/presets").status_code == 200
            worst = max(worst, time.perf_counter() - t0)
            time.sleep(0.05)
        assert worst < 1.0, f"API answered in {worst:.2f} s while the workers computed"


@pytest.mark.parametrize("kind", ["simulation", "sweep"])
def test_results_survive_a_restart(tmp_path, kind):
    body = ({"model": "antagonistic", "duration": 2} if kind == "simulation" else {"preset": "fig6_4B", "count": 4})
    url = "/api/simulations" if kind == "simulation" else "/api/sweeps"
    with make_client(tmp_path, workers=1) as c:
        first = wait_job(c, c.post(url, json=body).json()["url"])
    with make_client(tmp_path, workers=1) as c:
        again = c.post(url, json=body)
        assert again.status_code == 200 and again.json()["id"] == first["id"] and again.json()["cached"]
        assert c.get(again.json()["url"]).json()["result"] == first["result"]
