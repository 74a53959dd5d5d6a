"""One ETA from a cost model (docs/service.md, ETA): before any task of its model has ended a
sweep's ETA is its cells x their simulated time x the model's benchmark cost (its ModelSpec.cell_cost_s, read by app.costs) over
the tasks that run at once; once tasks end, the measured rate replaces it; every reader (the
gallery card, the sweep's JOB object) reads one estimate that counts down."""

import pytest

from app import costs
from tests.app.conftest import make_client, wait_job


BUSY = {"model": "antagonistic", "duration": 100, "options": {"scheme": "euler", "h_max": 1e-6}}  # ~25 s


@pytest.mark.slow  # a worker's start-up and a few MuJoCo cells
def test_eta_from_the_prior_then_from_measured_rates_and_one_number_for_every_reader(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        jobs = c.app.state.jobs
        busy = c.post("/api/simulations", json=BUSY).json()
        wait_job(c, busy["url"], until=("running",))
        # The whole Fig. 5.9-like map of the locust joint, queued behind the busy run: the prior.
        sweep = c.post("/api/sweeps", json={"preset": "fig5_5"}).json()
        spec = jobs.spec(jobs.job(sweep["id"]))
        want = spec.n_cells * spec.duration * costs.prior("locust_joint", 1) / 1
        assert jobs._sweep_estimate(jobs.job(sweep["id"])) == pytest.approx(want)
        view = c.get(sweep["url"]).json()["progress"]
        first = view["eta_s"]
        card = next(i for i in c.get("/api/gallery").json()["items"] if i["sweep_id"] == sweep["id"])
        again = c.get(sweep["url"]).json()["progress"]["eta_s"]
        assert 0 < again <= card["eta_s"] <= first  # one estimate, counting down
        # ... of the work ahead (the busy run, named) and then its own
        assert [a["id"] for a in view["ahead"]] == [busy["id"]]
        assert first - view["wait_s"] == pytest.approx(want, rel=1e-6, abs=0.5)
        c.delete(sweep["url"])
        c.delete(busy["url"])

        # A small map measures the model's rate; the next map's estimate starts from it.
        small = c.post("/api/sweeps", json={"preset": "fig5_5", "count": 2}).json()
        assert wait_job(c, small["url"])["progress"]["eta_s"] is None
        rate = jobs._rate[("locust_joint", 1)]
        assert rate > 0
        busy = c.post("/api/simulations", json={**BUSY, "duration": 99}).json()
        wait_job(c, busy["url"], until=("running",))
        nxt = c.post("/api/sweeps", json={"preset": "fig5_5", "count": 3}).json()
        job = jobs.job(nxt["id"])  # its four corners come from the cell store: five cells left
        assert job["total"] - job["done"] == 5
        assert jobs._sweep_estimate(job) == pytest.approx(5 * jobs.spec(job).duration * rate)
        c.delete(nxt["url"])
        c.delete(busy["url"])


def test_the_prior_is_the_cost_each_model_declares():
    from sim import models
    for spec in models.MODELS.values():
        if spec.sweepable:  # every sweepable model of the registry carries its benchmark's cost
            assert spec.cell_cost_s and all(v > 0 for v in spec.cell_cost_s.values()), spec.name
            assert costs.prior(spec.name, 1) == spec.cell_cost_s[min(spec.cell_cost_s)]
    beetle = models.get("beetle").cell_cost_s
    assert costs.prior("beetle", 2) == beetle[2] < beetle[1] == costs.prior("beetle", 1)
    assert costs.prior("beetle", 8) == beetle[2]  # the most threads measured up to 8
    assert costs.prior("antagonistic_dimensional") is None and costs.prior("no such model") is None


def test_the_service_costs_a_task_by_its_cells_own_lengths():
    """A beetle map's task costs its cells' own simulated time (a 0.1 Hz walk lasts 32 s to hold
    3 steady strides: ModelSpec.seconds), and so does a single run; not cells x the duration."""
    from types import SimpleNamespace

    from app.jobs import JobManager
    from app.pool import Task
    from sim.analysis import presets
    spec = presets.get("fig7_6_cfe_rmse_deg").with_count(2)  # f = 0.1 and 10 Hz
    fake = SimpleNamespace(_specs={}, _rate={}, _run_rate={}, _task_s=1.0,
                           settings=SimpleNamespace(threads_per_worker=1))
    fake._task_seconds = lambda t: JobManager._task_seconds(fake, t)
    task = Task(job_id="j", fn="sweep_cells", args=(spec.to_dict(), [0, 1, 2, 3], 1), timeout_s=60.0)
    assert JobManager._task_seconds(fake, task) == pytest.approx(2 * 32.01 + 2 * 10.0)
    assert JobManager._task_cost(fake, task) == pytest.approx(costs.prior("beetle", 1) * 84.02)
    run = Task(job_id="k", fn="simulation", args=({"model": "beetle", "params": {"f_hz": 0.1, "min_steady_strides": 3}, "duration": 10.0},), timeout_s=60.0)
    assert JobManager._task_seconds(fake, run) == pytest.approx(32.01)
