"""Interactive work first (docs/service.md, Priorities): a run, a map click or a fit starts
ahead of every queued sweep task, background precompute last; while the pool keeps a worker
for interactive work, long sweep tasks hold the others only. Orders are read from the pool's
events and the store's task log, never from a clock."""

import threading

import pytest

from app.polling import wait_for
from app.pool import BACKGROUND, INTERACTIVE, SWEEP, LocalPool, Task
from tests.app.conftest import make_client, wait_job

# The tests that start worker processes (imports and JIT caches: seconds on two cores) are slow.


def _run(duration: float) -> dict:
    return {"model": "antagonistic", "duration": duration, "options": {"scheme": "euler", "h_max": 1e-6}}


SHORT = _run(1)  # about 0.25 s of engine time
SWEEP_SPEC = {"model": "antagonistic", "metric": "theta_p2p", "duration": 20,  # 4 tasks of 256 cells, ~0.25 s each
              "stimulus": {"kind": "sine", "f_hat": 1},
              "axes": [{"name": "eta_a", "start": 1, "stop": 1000, "count": 32, "scale": "log"},
                       {"name": "eta_j", "start": 0.1, "stop": 100, "count": 32, "scale": "log"}]}
RUN = {"model": "antagonistic", "params": {"eta_a": 100, "eta_j": 1}, "stimulus": {"kind": "sine", "f_hat": 1},
       "duration": 2}


class Log:
    def __init__(self):
        self.events: list[tuple[str, str]] = []
        self._cv = threading.Condition()

    def on_start(self, task):
        with self._cv:
            self.events.append(("start", task.job_id))

    def on_done(self, task, ok, value):
        with self._cv:
            self.events.append(("done", task.job_id))
            self._cv.notify_all()

    def wait_done(self, n: int):
        with self._cv:
            assert self._cv.wait_for(lambda: sum(e == "done" for e, _ in self.events) >= n, 120), self.events

    def starts(self) -> list[str]:
        return [j for e, j in self.events if e == "start"]

    def most_at_once(self, prefix: str) -> int:
        """The most tasks whose job id starts with ``prefix`` that ran at the same time."""
        running, most = set(), 0
        for e, j in self.events:
            if j.startswith(prefix):
                running = running | {j} if e == "start" else running - {j}
                most = max(most, len(running))
        return most


@pytest.mark.slow
def test_queued_tasks_start_by_priority_then_in_submission_order():
    log = Log()
    pool = LocalPool(1, log.on_start, log.on_done)
    try:
        tasks = [Task(job_id="first", fn="simulation", args=(SHORT,), timeout_s=120, priority=INTERACTIVE),
                 Task(job_id="bg", fn="pack_json", args=({},), timeout_s=60, background=True),
                 Task(job_id="sweep1", fn="pack_json", args=({},), timeout_s=60, priority=SWEEP),
                 Task(job_id="sweep2", fn="pack_json", args=({},), timeout_s=60, priority=SWEEP),
                 Task(job_id="run", fn="pack_json", args=({},), timeout_s=60, priority=INTERACTIVE)]
        for t in tasks:
            pool.submit(t)
        log.wait_done(len(tasks))
        assert log.starts() == ["first", "run", "sweep1", "sweep2", "bg"]
        assert tasks[1].priority == BACKGROUND
    finally:
        pool.close()


# A long sweep task, and the start-up precompute (background), are held to the unreserved
# workers, so a run arriving while they compute starts at once, not after one of them.
@pytest.mark.slow
@pytest.mark.parametrize("prefix, kind", [("long", {"priority": SWEEP, "long": True}),
                                          ("bg", {"background": True})])
def test_long_and_background_tasks_leave_the_reserved_worker_to_interactive_work(prefix, kind):
    log = Log()
    pool = LocalPool(2, log.on_start, log.on_done, reserve=1)
    try:
        for i in range(3):
            pool.submit(Task(job_id=f"{prefix}{i}", fn="simulation", args=(SHORT,), timeout_s=120, **kind))
        wait_for(lambda: log.starts(), 120, what=f"the first {prefix} task to start")
        pool.submit(Task(job_id="run", fn="pack_json", args=({},), timeout_s=60, priority=INTERACTIVE))
        log.wait_done(4)
        # Never two of them at once; the run took the reserved worker as soon as it came.
        assert log.most_at_once(prefix) == 1, log.events
        assert log.starts().index("run") == 1, log.events
    finally:
        pool.close()


@pytest.mark.slow
def test_a_run_submitted_after_a_multi_task_sweep_finishes_before_its_last_task_starts(tmp_path):
    with make_client(tmp_path, workers=2) as c:
        sweep = c.post("/api/sweeps", json={"spec": SWEEP_SPEC}).json()
        wait_job(c, sweep["url"], until=("running", "done"))
        run = c.post("/api/simulations", json=RUN).json()
        assert run["status"] == "queued" or run["status"] == "running"
        assert wait_job(c, run["url"])["status"] == "done"
        assert wait_job(c, sweep["url"])["status"] == "done"
        store = c.app.state.jobs.store
        sweep_tasks = store.tasks(sweep["id"])
        run_task, = store.tasks(run["id"])
        assert len(sweep_tasks) == 4
        assert run_task["seq"] < sweep_tasks[-1]["seq"]
        # It waited for no sweep task but those running when it came (at most one per worker).
        assert sum(t["seq"] < run_task["seq"] for t in sweep_tasks) <= 2 + sum(
            t["started"] < run["created"] for t in sweep_tasks)


@pytest.mark.slow
def test_a_queued_job_reports_its_position_and_eta(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        busy = c.post("/api/simulations", json=_run(100)).json()  # ~25 s: cancelled below
        wait_job(c, busy["url"], until=("running",))
        sweep = c.post("/api/sweeps", json={"spec": SWEEP_SPEC}).json()
        a = c.post("/api/simulations", json=RUN).json()
        b = c.post("/api/simulations", json={**RUN, "duration": 3}).json()
        assert a["progress"]["position"] == 0 and b["progress"]["position"] == 1
        assert c.get(sweep["url"]).json()["progress"]["position"] == 2  # both runs go first
        # b first: the running task's time left counts down between the two reads (its ETA now
        # counts its h_max's work), which can only lower a's.
        eta_b, eta_a = (c.get(j["url"]).json()["progress"]["eta_s"] for j in (b, a))
        assert eta_a is not None and eta_b is not None and 0 <= eta_a <= eta_b
        assert c.get(busy["url"]).json()["progress"]["position"] is None  # running
        c.delete(busy["url"])
        for j in (a, b):
            assert wait_job(c, j["url"])["status"] == "done"
        done = c.get(a["url"]).json()["progress"]
        assert done["position"] is None and done["eta_s"] is None
        c.delete(sweep["url"])
        order = [t["job_id"] for t in c.app.state.jobs.store.tasks()]
        assert order[:3] == [busy["id"], a["id"], b["id"]]


def test_dask_gets_the_same_priorities():
    """Dask runs higher priorities first: interactive +1, sweep 0, background -1."""
    from app.pool import DaskPool

    class Client:
        def __init__(self):
            self.priorities = {}

        def submit(self, fn, *args, pure, priority):
            self.priorities[args[0]] = priority

            class Future:
                def add_done_callback(self, cb):
                    pass
            return Future()

        def close(self):
            pass

    client = Client()
    pool = DaskPool("tcp://unused", on_start=lambda t: None, on_done=lambda *a: None, client=client)
    try:
        for name, kw in (("run", {}), ("cells", {"priority": SWEEP}), ("bg", {"background": True})):
            pool.submit(Task(job_id=name, fn="pack_json", args=(name,), timeout_s=60, **kw))
    finally:
        pool.close()
    assert client.priorities == {"run": 1, "cells": 0, "bg": -1}


def test_a_long_beetle_task_steps_its_batch_on_the_reserved_workers_threads():
    from types import SimpleNamespace

    from app.jobs import JobManager
    from app.settings import Settings
    from sim.analysis import presets
    me = SimpleNamespace(pool=SimpleNamespace(reserve=1), settings=Settings(workers=2, threads_per_worker=1))
    assert JobManager._batch_threads(me, presets.get("fig7_6_cfe_rmse_deg")) == 2  # 1 long slot, 2 threads
    assert JobManager._batch_threads(me, presets.get("fig5_9")) is None  # the locust joint is not batched
    assert JobManager._batch_threads(me, presets.get("fig6_4B")) is None  # nor long
    me.pool.reserve = 0
    assert JobManager._batch_threads(me, presets.get("fig7_6_cfe_rmse_deg")) is None
