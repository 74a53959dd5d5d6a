"""Jobs under faults: a server killed mid-sweep resumes it, a run whose worker dies twice fails
only its job (tests/app/test_dead_worker.py: sweeps),
cancel and time limits stop the work, a full queue pushes back."""

import os
import signal
import threading

import httpx
import numpy as np
import pytest

from app.jobs import JobManager
from app.polling import wait_for
from sim.analysis import presets
from sim.analysis.sweeps import SweepSpec, run_sweep
from tests.app.conftest import make_client, wait_job
from tests.app.live_server import running_server

NO_VIEWER = {"IJL_VIEWER": "false"}
BEETLE = {"model": "beetle", "params": {"f_hz": 1.2}, "duration": 10}


def _alive(pid: int) -> bool:
    try:
        return open(f"/proc/{pid}/stat").read().split()[2] != "Z"
    except FileNotFoundError:
        return False


class HeldResults:
    """Holds back every finished task's report (JobManager._on_done) until :meth:`release`: a
    job that is running stays running, however fast its worker is, until the test lets it end
    (or cancels it). The workers compute as usual; only the report of the end waits."""

    def __init__(self, monkeypatch):
        self._gate = threading.Event()
        self._held: list[threading.Thread] = []
        on_done = JobManager._on_done

        def held(manager, task, ok, value):  # on the pool's thread: it goes on dispatching
            t = threading.Thread(target=lambda: self._gate.wait() and on_done(manager, task, ok, value),
                                 name="held-result", daemon=True)
            self._held.append(t)
            t.start()

        # Before the client is made: the manager hands its bound _on_done to the pool when built.
        monkeypatch.setattr(JobManager, "_on_done", held)

    def release(self) -> None:
        """Deliver the held reports (call it while the client is still open)."""
        self._gate.set()
        for t in self._held:
            t.join(timeout=30)


@pytest.fixture
def held_results(monkeypatch):
    held = HeldResults(monkeypatch)
    yield held
    held.release()


# A beetle map of 160 cells of 0.25 s: five tasks of one batch of 32 (sim.models.BEETLE_BATCH).
BEETLE_SWEEP = {"model": "beetle", "metric": "cfe_rmse_deg", "duration": 0.25,
                "axes": [{"name": "f_hz", "start": 0.8, "stop": 2.0, "count": 16, "scale": "linear"},
                         {"name": "S_mass", "start": 1.0, "stop": 5.0, "count": 10, "scale": "linear"}]}
SWEEPS = {"locust_joint": ({"preset": "fig5_9", "count": 24}, presets.get("fig5_9").with_count(24), 64),
          "beetle": ({"spec": BEETLE_SWEEP}, SweepSpec.from_dict(BEETLE_SWEEP), 32)}


@pytest.mark.slow
@pytest.mark.parametrize("model", list(SWEEPS))
def test_sigkill_mid_sweep_resumes_to_the_uninterrupted_result(tmp_path, model):
    """Killed once some tasks have finished (576 locust cells in tasks of 16; 160 beetles in
    batches of 32), the server loses no finished cell; restarted, it resumes the sweep, whose
    grid and flags equal an uninterrupted run's."""
    body, spec, some = SWEEPS[model]
    with running_server(tmp_path, env=NO_VIEWER) as server:
        job = httpx.post(server.url + "api/sweeps", json=body).json()
        url = server.url + job["url"].lstrip("/")
        done = wait_for(lambda: httpx.get(url).json()["progress"]["done"], 120, 0.02, f"{some} finished cells",
                        until=lambda n: n >= some)
        partial = httpx.get(url).json()
        filled = sum(v is not None for row in partial["result"]["values"] for v in row)
        assert partial["progress"]["done"] <= filled < spec.n_cells, "the partial grid shows the finished cells"
        workers = server.children()
        server.proc.send_signal(signal.SIGKILL)
        server.proc.wait(timeout=30)
    assert done < spec.n_cells, "the sweep finished before the kill; make it longer"
    wait_for(lambda: [p for p in workers if _alive(p)], 10, 0.1, "the workers to die with the killed server",
             until=lambda alive: not alive)

    with running_server(tmp_path, env=NO_VIEWER) as server:
        url = server.url + job["url"].lstrip("/")
        final = httpx.get(url).json()
        assert final["progress"]["done"] >= done, "finished cells were lost"

        def resumed() -> dict:
            body = httpx.get(url).json()
            assert body["status"] in ("queued", "running", "done"), body
            return body

        final = wait_for(resumed, 180, 0.2, "the resumed sweep", until=lambda b: b["status"] == "done")
    got = np.array([[np.nan if v is None else v for v in row] for row in final["result"]["values"]])
    want = run_sweep(spec, workers=1)
    assert np.array_equal(got, want.values, equal_nan=True)
    assert final["result"]["flags"] == want.flags.tolist()
    # No cell computed twice: the tasks that finished (before and after the kill) hold each cell once.
    from app.store import Store
    store = Store(tmp_path)
    try:
        cells = [c for t in store.tasks(job["id"]) if t["ok"] for c in t["cells"]]
    finally:
        store.close()
    assert sorted(cells) == list(range(spec.n_cells))


@pytest.mark.slow  # over 3 s on two cores (--durations)
def test_a_run_whose_worker_dies_is_retried_once_then_fails_and_the_server_goes_on(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        store = c.app.state.jobs.store
        wait_job(c, c.post("/api/simulations", json={**BEETLE, "duration": 0.05}).json()["url"])  # warm
        # 60 s of beetle: seconds of work, so that it is still computing when its worker is
        # killed a poll after it started (10 s, under a second here, left that to chance).
        job = c.post("/api/simulations", json={**BEETLE, "duration": 60}).json()
        for attempt in (1, 2):  # the run, then its retry on the new worker: each killed as it runs
            wait_for(lambda: store.tasks(job["id"]), 120, 0.01, f"attempt {attempt} to start",
                     until=lambda log: len(log) == attempt and log[-1]["finished"] is None)
            (pid,) = c.app.state.jobs.pool.worker_pids()
            os.kill(pid, signal.SIGKILL)
        body = wait_job(c, job["url"])
        assert body["status"] == "failed" and "worker process died" in body["error"] and "twice" in body["error"]
        assert [t["ok"] for t in store.tasks(job["id"])] == [0, 0]
        after = wait_job(c, c.post("/api/simulations", json={"model": "single_mtu", "duration": 1}).json()["url"])
        assert after["status"] == "done"
        assert c.get("/api/health").status_code == 200


@pytest.mark.slow  # over 3 s on two cores (--durations)
def test_cancel_stops_the_work(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        pool = c.app.state.jobs.pool
        job = c.post("/api/sweeps", json={"preset": "fig7_6_mean_speed_cm_s", "count": 8}).json()
        wait_job(c, job["url"], until=("running",))
        (busy,) = pool.worker_pids()
        assert pool.pending() > 1  # one batch of 32 beetles running, the next queued
        r = c.delete(job["url"])
        assert r.status_code == 200 and r.json()["status"] == "cancelled"
        assert pool.pending() <= 1, "the sweep's queued cells were dropped"  # the killed worker's, until reaped
        done = c.get(job["url"]).json()["progress"]["done"]
        # The worker was stopped: a new run is served by its replacement with nothing of the
        # sweep left before or after it, and the sweep gains no cells.
        after = wait_job(c, c.post("/api/simulations", json={"model": "single_mtu", "duration": 1}).json()["url"])
        assert after["status"] == "done"
        assert busy not in pool.worker_pids() and not _alive(busy), "the sweep's worker was not stopped"
        assert pool.pending() == 0
        assert c.get(job["url"]).json()["progress"]["done"] == done
        assert c.get(job["url"]).json()["status"] == "cancelled"


@pytest.mark.slow
def test_time_limit_fails_the_job(tmp_path):
    # A task's limit is the margin x its expected cost, at least IJL_JOB_TIMEOUT_S
    # (docs/service.md, Time limits): a margin of 0.01 leaves the 1 s floor.
    with make_client(tmp_path, workers=1, job_timeout_s=1.0, task_limit_margin=0.01) as c:
        # 60 s of beetle: several times the 1 s limit here (30 s took about 2 s, near enough to 1 s
        # that a faster machine could finish it in time)
        body = wait_job(c, c.post("/api/simulations", json={**BEETLE, "duration": 60}).json()["url"])
        assert body["status"] == "failed" and "time limit" in body["error"]
        ok = wait_job(c, c.post("/api/simulations", json={"model": "single_mtu", "duration": 1}).json()["url"])
        assert ok["status"] == "done"


def test_full_queue_answers_429_with_retry_after(tmp_path, held_results):
    # held_results: neither accepted run can end (and free its place) before the third request.
    with make_client(tmp_path, workers=1, max_queue=2) as c:
        codes = [c.post("/api/simulations", json={**BEETLE, "params": {"f_hz": 1.0 + i / 10}}) for i in range(3)]
        assert [r.status_code for r in codes[:2]] == [202, 202]
        assert codes[2].status_code == 429 and int(codes[2].headers["retry-after"]) >= 1
        for r in codes[:2]:
            c.delete(r.json()["url"])
        held_results.release()


@pytest.mark.slow  # over 3 s on two cores (--durations)
def test_api_stays_responsive_while_both_workers_are_busy(tmp_path, held_results):
    with make_client(tmp_path, workers=2) as c:
        # Two 60 s beetle runs: seconds of work for each worker. Their ends are held back
        # (held_results), so both stay running until cancelled, however fast the workers are.
        jobs = [c.post("/api/simulations", json={**BEETLE, "duration": 60, "params": {"f_hz": 1.1 + i / 10}}).json()
                for i in range(2)]
        for job in jobs:
            wait_job(c, job["url"], until=("running",))
        # Both workers stopped: their runs cannot go on, so an API that waited for one would never answer now.
        workers = c.app.state.jobs.pool.worker_pids()
        for pid in workers:
            os.kill(pid, signal.SIGSTOP)
        try:
            for _ in range(10):
                assert c.get("/api/health").status_code == 200
                assert c.get("/api/presets").status_code == 200
            assert [c.get(job["url"]).json()["status"] for job in jobs] == ["running", "running"]
        finally:
            for pid in workers:
                os.kill(pid, signal.SIGCONT)
        assert [c.delete(job["url"]).json()["status"] for job in jobs] == ["cancelled", "cancelled"]
        held_results.release()  # the cancelled runs' late reports are dropped
        assert [c.get(job["url"]).json()["status"] for job in jobs] == ["cancelled", "cancelled"]


@pytest.mark.slow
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
