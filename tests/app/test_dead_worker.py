"""A dead worker costs one task (docs/service.md, Security and faults): a task whose worker
process is killed is retried once on a new worker, and the sweep's grid equals an
uninterrupted run's; killed again, only that task's cells are lost (flag ``lost``, the reason in
the job's error) while the sweep goes on, and the same sweep posted again computes only those.
Real worker processes killed with SIGKILL; counted from the store's task log, never a clock."""

import os
import signal

import numpy as np
import pytest

from app.polling import wait_for
from sim import flags
from sim.analysis import presets
from sim.analysis.sweeps import SweepSpec, run_sweep
from tests.app.conftest import make_client, wait_job

pytestmark = pytest.mark.slow  # MuJoCo cells and worker restarts

# 32 cells of the MuJoCo locust joint, 5 s each: two tasks of 16 cells (its sweep_chunk),
# seconds each here, so a worker killed while its task runs finds it running.
_SPEC = presets.get("fig5_9").to_dict()
_SPEC.pop("preset")
_SPEC.pop("title")
_SPEC["duration"] = 5.0
_SPEC["axes"][0]["count"], _SPEC["axes"][1]["count"] = 4, 8
BODY = {"spec": _SPEC}


@pytest.fixture(scope="module")
def uninterrupted():
    return run_sweep(SweepSpec.from_dict(_SPEC), workers=1)


def _grid(result: dict) -> np.ndarray:
    return np.array([[np.nan if v is None else v for v in row] for row in result["values"]], dtype=float)


def _running(store, job_id: str, after: dict | None = None) -> dict:
    """The job's task now running (a later start of ``after``'s cells, if given), from the task log."""
    def now():
        rows = [t for t in store.tasks(job_id) if t["finished"] is None
                and (after is None or (t["seq"] > after["seq"] and t["cells"] == after["cells"]))]
        return rows[0] if rows else None
    return wait_for(now, 120, 0.01, "a task of the sweep to run", until=lambda t: t is not None)


def _kill_the_worker(client) -> None:
    (pid,) = client.app.state.jobs.pool.worker_pids()
    os.kill(pid, signal.SIGKILL)


def test_a_worker_killed_mid_sweep_costs_one_retry_and_the_grid_equals_an_uninterrupted_run(tmp_path,
                                                                                          uninterrupted):
    with make_client(tmp_path, workers=1) as c:
        store = c.app.state.jobs.store
        job = c.post("/api/sweeps", json=BODY).json()
        _running(store, job["id"])
        _kill_the_worker(c)
        final = wait_job(c, job["url"], timeout=300)
        assert final["status"] == "done", final.get("error")
        log = store.tasks(job["id"])
        (died,) = [t for t in log if t["ok"] == 0]
        retried = [t for t in log if t["seq"] > died["seq"] and t["cells"] == died["cells"]]
        assert [t["ok"] for t in retried] == [1], "the killed task ran once more, on a new worker"
        assert sorted(c for t in log if t["ok"] for c in t["cells"]) == list(range(32)), "each cell once"
    assert np.array_equal(_grid(final["result"]), uninterrupted.values, equal_nan=True)
    assert final["result"]["flags"] == uninterrupted.flags.tolist()


def test_a_task_whose_worker_dies_twice_loses_only_its_cells_and_posting_again_computes_only_those(
        tmp_path, uninterrupted):
    with make_client(tmp_path, workers=1) as c:
        store = c.app.state.jobs.store
        job = c.post("/api/sweeps", json=BODY).json()
        first = _running(store, job["id"])
        _kill_the_worker(c)
        _running(store, job["id"], after=first)  # its retry, on the replacement worker
        _kill_the_worker(c)
        failed = wait_job(c, job["url"], timeout=300)
        lost = sorted(first["cells"])
        assert failed["status"] == "failed"
        assert f"{len(lost)} of 32 cells lost" in failed["error"] and "worker process died" in failed["error"]
        # The sweep went on: every other cell was computed, as an uninterrupted run computes it.
        got, want = _grid(failed["result"]), uninterrupted.values
        cell_flags = np.array(failed["result"]["flags"]).ravel()
        assert sorted(np.flatnonzero(cell_flags == flags.LOST)) == lost
        kept = np.setdiff1d(np.arange(32), lost)
        assert np.array_equal(got.ravel()[kept], want.ravel()[kept], equal_nan=True)
        assert np.all(np.isnan(got.ravel()[lost]))

        again = c.post("/api/sweeps", json=BODY)
        assert again.status_code == 202 and again.json()["id"] != job["id"]
        done = wait_job(c, again.json()["url"], timeout=300)
        assert done["status"] == "done", done.get("error")
        (task,) = store.tasks(again.json()["id"])
        assert sorted(task["cells"]) == lost, "only the lost cells were computed again"
    assert np.array_equal(_grid(done["result"]), uninterrupted.values, equal_nan=True)
    assert done["result"]["flags"] == uninterrupted.flags.tolist()
