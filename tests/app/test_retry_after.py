"""Retry-After of a full queue comes from the measured drain (docs/service.md, Back-pressure):
the mean busy time between task ends, from the store's task log, times the tasks held; not
a task's mean duration over the number of workers. No clock is read here: the expected value
is computed from the times the service logged."""

import math
import os
import signal

import pytest

from app.jobs import DRAIN_WINDOW
from app.polling import wait_for
from sim.analysis import presets
from tests.app.conftest import make_client, wait_job

pytestmark = pytest.mark.slow  # MuJoCo sweep tasks of a second or more


def _locust_sweep(counts: tuple[int, int], duration: float) -> dict:
    """A custom MuJoCo locust-joint sweep: tasks of 16 cells (its sweep_chunk), long tasks that
    the interactive reserve keeps to one worker of two."""
    spec = presets.get("fig5_9").to_dict()
    spec.pop("preset")
    spec.pop("title")
    spec["duration"] = duration
    spec["axes"][0]["count"], spec["axes"][1]["count"] = counts
    return {"spec": spec}


def _measured_drain(log: list[dict]) -> list[float]:
    """Each finished task's busy interval, as the service measures it: from the previous end,
    or from the task's start if it started after that end."""
    out, last = [], -math.inf
    for t in sorted((t for t in log if t["finished"] is not None), key=lambda t: t["finished"]):
        out.append(max(0.0, t["finished"] - max(last, t["started"])))
        last = max(last, t["finished"])
    return out[-DRAIN_WINDOW:]


def test_retry_after_of_a_full_queue_is_the_measured_drain_times_the_tasks_held(tmp_path):
    # Two workers, one kept for interactive work: the sweep tasks drain one at a time, half
    # as fast as "mean task time / 2 workers" would say.
    with make_client(tmp_path, workers=2, interactive_reserve=1, max_queue=1) as c:
        jobs, store = c.app.state.jobs, c.app.state.jobs.store
        measured = wait_job(c, c.post("/api/sweeps", json=_locust_sweep((4, 12), 2.0)).json()["url"], timeout=300)
        assert measured["status"] == "done"
        held = c.post("/api/sweeps", json=_locust_sweep((4, 16), 5.0)).json()  # 4 tasks, the queue is full
        wait_for(lambda: [t for t in store.tasks(held["id"]) if t["finished"] is None], 120, 0.01,
                 "the held sweep's first task to run", until=bool)
        workers = jobs.pool.worker_pids()
        for pid in workers:  # nothing ends while we look: the drain and the tasks held stay as they are
            os.kill(pid, signal.SIGSTOP)
        try:
            refused = c.post("/api/simulations", json={"model": "antagonistic", "duration": 2})
            log, pending = store.tasks(), jobs.pool.pending()
        finally:
            for pid in workers:
                os.kill(pid, signal.SIGCONT)
        assert refused.status_code == 429
        drain = _measured_drain(log)
        assert len(drain) >= 3, "the first sweep's three tasks were measured"
        want = max(1, math.ceil(pending * (sum(drain) / len(drain))))
        assert int(refused.headers["retry-after"]) == want
        # What the mean task time over the workers would have said: about half of it here.
        took = [t["finished"] - t["started"] for t in log if t["finished"] is not None]
        assert pending * (sum(took) / len(took)) / 2 < 0.75 * pending * sum(drain) / len(drain)
        c.delete(held["url"])
