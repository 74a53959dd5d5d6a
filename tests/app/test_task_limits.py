"""Time limits bound tasks, not jobs (docs/service.md, Time limits): a beetle map that outlasts
``IJL_JOB_TIMEOUT_S`` finishes, task by task; a task past its own limit fails its job with the
reason; a stopped (failed or cancelled) sweep says why, its gallery card follows it, and posting
it again resumes it with its finished cells kept. A queued sweep's ETA holds the work ahead of
it and names it (docs/service.md, ETA). Real worker processes and a real database file."""

import pytest

from app.polling import wait_for
from sim.analysis import presets
from tests.app.conftest import make_client, wait_job

# 128 beetles of 1 s: four tasks of one batch of 32 (sim.models.BEETLE_BATCH). At the beetle's
# benchmark cost (0.075 s per simulated second on 2 threads, idle machine) the map needs at
# least 4 x 32 x 1 x 0.075 = 9.6 s, twice MAP_LIMIT_S, on the development machine idle.
BEETLE_MAP = {"model": "beetle", "metric": "cfe_rmse_deg", "duration": 1.0,
              "axes": [{"name": "f_hz", "start": 0.8, "stop": 2.0, "count": 16, "scale": "linear"},
                       {"name": "S_mass", "start": 1.0, "stop": 5.0, "count": 8, "scale": "linear"}]}
MAP_LIMIT_S = 5.0
# 32 cells of the MuJoCo locust joint, 10 s each: two tasks of 16 cells (its sweep_chunk), a
# second or more each here, so the first has ended and the second runs when it is cancelled.
LOCUST_MAP = {k: v for k, v in presets.get("fig5_9").to_dict().items() if k not in ("preset", "title")}
LOCUST_MAP["duration"] = 10.0
LOCUST_MAP["axes"] = [{**LOCUST_MAP["axes"][0], "count": 4}, {**LOCUST_MAP["axes"][1], "count": 8}]
BUSY = {"model": "antagonistic", "duration": 100, "options": {"scheme": "euler", "h_max": 1e-6}}  # ~25 s


def _tasks(store, job_id: str) -> list[dict]:
    return [t for t in store.tasks(job_id) if t["fn"] == "sweep_cells"]


@pytest.mark.slow  # 128 MuJoCo beetles
def test_a_beetle_map_longer_than_the_job_time_limit_finishes(tmp_path):
    with make_client(tmp_path, job_timeout_s=MAP_LIMIT_S) as c:
        jobs = c.app.state.jobs
        job = c.post("/api/sweeps", json={"spec": BEETLE_MAP}).json()
        done = wait_job(c, job["url"], timeout=600)
        assert done["status"] == "done", done["error"]
        assert done["progress"]["done"] == 128 and done["error"] is None
        tasks = _tasks(jobs.store, job["id"])
        assert len(tasks) == 4 and all(t["ok"] for t in tasks)
        # The premise, from the server's task log: the map outlasted the limit, which under the
        # old rule (a job whose first task started longer ago fails) would have failed it.
        span = max(t["finished"] for t in tasks) - min(t["started"] for t in tasks)
        assert span > MAP_LIMIT_S, f"the map took {span:.1f} s: not longer than the limit it is meant to outlast"
        # Each task had its own limit: the margin times its expected cost, at least the floor.
        assert jobs._rate[("beetle", 2)] > 0


@pytest.mark.slow  # a worker's start-up and a beetle run
def test_a_task_past_its_own_limit_fails_its_job_and_says_why(tmp_path):
    # A margin of 0.01 x the expected cost: the 1 s floor is the limit of a run of seconds.
    with make_client(tmp_path, workers=1, job_timeout_s=1.0, task_limit_margin=0.01) as c:
        run = {"model": "beetle", "params": {"f_hz": 1.2}, "duration": 30}
        body = wait_job(c, c.post("/api/simulations", json=run).json()["url"])
        assert body["status"] == "failed"
        assert body["error"].startswith("time limit exceeded (a task ran past its limit of 1 s)"), body["error"]
        assert "IJL_JOB_TIMEOUT_S = 1 s" in body["error"]


def test_the_limit_is_the_margin_times_the_expected_cost_at_least_the_floor(tmp_path):
    from app.pool import Task
    with make_client(tmp_path, workers=1, job_timeout_s=2.0, task_limit_margin=10.0) as c:
        jobs = c.app.state.jobs
        spec = presets.get("fig7_6_cfe_rmse_deg").with_count(20)
        d = spec.to_dict()
        task = Task(job_id="j", fn="sweep_cells", args=(d, list(range(32)), 1), timeout_s=1.0)
        cost = jobs._task_cost(task)  # the prior: 32 walks of 10 s or more at 0.12 s/s
        assert cost > 30
        assert jobs.time_limit(task) == pytest.approx(10 * cost)
        small = Task(job_id="j", fn="sweep_cells", args=(d, [399], 1), timeout_s=1.0)
        assert jobs.time_limit(small) == pytest.approx(max(2.0, 10 * jobs._task_cost(small)))
        # A faster measured rate does not lower the limit below the prior's; a slower one raises it.
        jobs._rate[("beetle", 1)] = 1e-6
        assert jobs.time_limit(task) == pytest.approx(10 * cost)
        jobs._rate[("beetle", 1)] = 1.0
        assert jobs.time_limit(task) == pytest.approx(10 * jobs._task_seconds(task))


@pytest.mark.slow  # MuJoCo locust cells
def test_a_cancelled_sweep_says_why_shows_on_its_card_and_resumes_with_its_cells(tmp_path):
    body = {"spec": LOCUST_MAP}
    with make_client(tmp_path, workers=1) as c:
        store = c.app.state.jobs.store
        job = c.post("/api/sweeps", json=body).json()
        wait_for(lambda: c.get(job["url"]).json()["progress"]["done"], 120, 0.01, "a finished task",
                 until=lambda n: n >= 16)
        c.delete(job["url"])
        stopped = c.get(job["url"]).json()
        assert stopped["status"] == "cancelled" and "cancelled by a client" in stopped["error"]
        assert "its finished cells are kept" in stopped["error"]
        kept = stopped["progress"]["done"]
        assert 16 <= kept < 32
        old = [[v for v in row] for row in stopped["result"]["values"]]
        again = c.post("/api/sweeps", json=body).json()
        assert again["id"] != job["id"]
        done = wait_job(c, again["url"])
        assert done["status"] == "done"
        computed = sum(len(t["cells"] or []) for t in _tasks(store, again["id"]) if t["ok"])
        assert computed == 32 - kept  # only the missing cells ran
        new = done["result"]["values"]
        assert all(o is None or o == n for ro, rn in zip(old, new) for o, n in zip(ro, rn))


def test_a_failed_thesis_map_keeps_its_state_and_reason_on_its_card(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        jobs = c.app.state.jobs
        spec = presets.get("fig7_8_eta_a")
        busy = c.post("/api/simulations", json=BUSY).json()  # the map's task waits behind it
        job = c.post("/api/sweeps", json={"preset": "fig7_8_eta_a"}).json()
        jobs._fail(job["id"], "time limit exceeded (a task ran past its limit of 9 s)")
        card = next(i for i in c.get("/api/gallery").json()["items"] if i["name"] == "fig7_8_eta_a")
        assert card["status"] == "failed" and card["sweep_id"] == job["id"]
        assert card["error"].startswith("time limit exceeded") and card["n_cells"] == spec.n_cells
        c.delete(busy["url"])


def test_a_queued_sweep_names_the_work_ahead_and_its_eta_holds_it(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        busy = c.post("/api/simulations", json=BUSY).json()
        wait_job(c, busy["url"], until=("running",))
        first = c.post("/api/sweeps", json={"preset": "fig5_5", "count": 4}).json()
        second = c.post("/api/sweeps", json={"preset": "fig5_9", "count": 4}).json()
        try:
            p1 = c.get(first["url"]).json()["progress"]
            p2 = c.get(second["url"]).json()["progress"]
            assert [a["label"] for a in p1["ahead"]] == ["an antagonistic run"]
            assert [a["label"] for a in p2["ahead"]] == ["an antagonistic run", "Fig. 5.5"]
            assert p2["ahead"][1]["id"] == first["id"]
            # The second waits for the run and the first map, then computes its own cells.
            assert 0 < p1["wait_s"] < p2["wait_s"] < p2["eta_s"]
            assert p2["wait_s"] == pytest.approx(p1["eta_s"], abs=1.0)
            own = c.app.state.jobs._sweep_estimate(c.app.state.jobs.job(second["id"]))
            assert p2["eta_s"] - p2["wait_s"] == pytest.approx(own, rel=0.05, abs=1.0)
        finally:
            for j in (second, first, busy):
                c.delete(j["url"])
        assert c.get(second["url"]).json()["progress"]["ahead"] == []
