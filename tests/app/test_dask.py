"""The Dask executor: a real cluster of two worker processes gives the HTTP API the same results,
value for value and flag for flag, as the embedded local pool."""

import queue

import numpy as np
import pytest
from distributed import LocalCluster

from app.pool import DaskPool, Task
from tests.app.conftest import make_client, wait_job

pytestmark = pytest.mark.slow  # a local cluster of two worker processes

SWEEP = {"preset": "fig6_4B", "count": 8}
SIMULATION = {"model": "antagonistic", "params": {"eta_a": 100, "eta_j": 1}, "stimulus": {"kind": "sine", "f_hat": 1},
              "duration": 3}
ARRAYS = ("t", "theta_deg", "omega", "a_fl", "a_ext", "torque")


@pytest.fixture(scope="module")
def cluster():
    # Worker processes, as in a deployment; everything on loopback, the HTTP port a free one.
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=":0") as c:
        yield c


def _grid(rows) -> np.ndarray:
    return np.array([[np.nan if v is None else v for v in row] for row in rows], dtype=float)


def _run_both(client) -> tuple[dict, dict]:
    sweep = client.post("/api/sweeps", json=SWEEP)
    sim = client.post("/api/simulations", json=SIMULATION)
    assert sweep.status_code == 202 and sim.status_code == 202, (sweep.text, sim.text)
    return wait_job(client, sweep.json()["url"]), wait_job(client, sim.json()["url"])


def test_dask_executor_gives_the_local_results(cluster, tmp_path):
    with make_client(tmp_path / "local", workers=2) as local:
        want_sweep, want_sim = _run_both(local)
    with make_client(tmp_path / "dask", executor=cluster.scheduler_address) as dask:
        assert isinstance(dask.app.state.jobs.pool, DaskPool) and len(cluster.workers) == 2
        got_sweep, got_sim = _run_both(dask)

    assert want_sweep["status"] == got_sweep["status"] == "done", (want_sweep["error"], got_sweep["error"])
    assert got_sweep["progress"] == {"done": 64, "total": 64, "eta_s": None, "position": None, "wait_s": None, "ahead": []}
    w, g = _grid(want_sweep["result"]["values"]), _grid(got_sweep["result"]["values"])
    assert w.shape == (8, 8) and np.isfinite(w).all()
    np.testing.assert_allclose(g, w, rtol=0, atol=1e-12)
    assert got_sweep["result"]["flags"] == want_sweep["result"]["flags"]
    assert got_sweep["result"]["axes"] == want_sweep["result"]["axes"]

    assert want_sim["status"] == got_sim["status"] == "done", (want_sim["error"], got_sim["error"])
    for name in ARRAYS:
        np.testing.assert_allclose(np.array(got_sim["result"][name], dtype=float),
                                   np.array(want_sim["result"][name], dtype=float), rtol=0, atol=1e-12, err_msg=name)
    assert got_sim["result"]["flags"] == want_sim["result"]["flags"]
    assert got_sim["result"]["flag_name"] == want_sim["result"]["flag_name"]


def _pool(cluster) -> tuple[DaskPool, queue.Queue]:
    """A pool on the cluster whose finished tasks arrive in the queue as (job id, ok, value)."""
    done = queue.Queue()
    pool = DaskPool(cluster.scheduler_address, on_start=lambda task: None,
                    on_done=lambda task, ok, value: done.put((task.job_id, ok, value)))
    return pool, done


def test_dask_pool_fails_a_task_with_the_reason_the_local_pool_gives(cluster):
    pool, done = _pool(cluster)
    try:
        pool.submit(Task(job_id="bad", fn="simulation", args=({"model": "nope"},), timeout_s=60))
        job_id, ok, reason = done.get(timeout=60)
        assert (job_id, ok) == ("bad", False)
        assert reason.startswith("model: unknown model 'nope'"), reason
    finally:
        pool.close()


def test_dask_pool_cancels_and_times_out(cluster):
    pool, done = _pool(cluster)
    # Several seconds of engine time (1e8 Euler steps): still running when cancelled or late.
    slow = {"model": "antagonistic", "duration": 100, "options": {"scheme": "euler", "h_max": 1e-6}}
    try:
        pool.submit(Task(job_id="late", fn="simulation", args=(slow,), timeout_s=1))
        pool.submit(Task(job_id="gone", fn="simulation", args=(slow,), timeout_s=60))
        pool.cancel_job("gone")
        got = {done.get(timeout=60)[0:3:2] for _ in range(2)}
        assert {(j, r if r == "cancelled" else r.split(" (")[0]) for j, r in got} == {("late", "time limit exceeded"), ("gone", "cancelled")}
        assert pool.pending() == 0
    finally:
        pool.close()
