"""Fits are jobs like sweeps: ``fixed`` values are checked by the declarations of the fitted
model's run parameters (a 422 naming ``fixed.NAME`` before anything is queued), a fit's size
(members x population x generations x the trace's steps) is bounded by the limits
(settings ``max_fit_steps``), and DELETE /api/fits/{id} cancels a fit, stopping its worker, so
other work goes on."""

from __future__ import annotations

import pytest

from tests.app.conftest import make_client, wait_job


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("fits"), workers=1) as c:
        yield c


@pytest.fixture(scope="module")
def trace_id(client):
    csv = "\n".join(f"{0.002 * k:.4f},{90 + 10 * (k % 50) / 50:.3f}" for k in range(2000))
    r = client.post("/api/traces", content=csv, headers={"content-type": "text/csv"})
    assert r.status_code == 201, r.text
    return r.json()["id"]


@pytest.mark.parametrize("fixed, loc", [
    ({"eta_a": -5}, ["body", "fixed", "eta_a"]),
    ({"theta0_deg": 1e6}, ["body", "fixed", "theta0_deg"]),
    ({"J_hat": 0}, ["body", "fixed", "J_hat"]),
    ({"lmin_ratio": 0.5}, ["body", "fixed", "lmin_ratio"]),
])
def test_fixed_values_are_checked_by_the_run_declarations(client, trace_id, fixed, loc):
    before = len(client.get("/api/fits").json()["items"]) if client.get("/api/fits").status_code == 200 else None
    r = client.post("/api/fits", json={"trace_id": trace_id, "fixed": fixed})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == loc
    if before is not None:
        assert len(client.get("/api/fits").json()["items"]) == before


def test_valid_fixed_values_are_accepted(client, trace_id):
    r = client.post("/api/fits", json={"trace_id": trace_id, "fixed": {"theta0_deg": 90, "J_hat": 1e-3},
                                       "maxiter": 1})
    assert r.status_code == 202, r.text
    client.delete(f"/api/fits/{r.json()['id']}")


def test_a_fit_larger_than_the_limit_is_refused_naming_maxiter(client, trace_id):
    from sim.analysis.calibration import FIT_PARAMS, FIT_POPSIZE, trace_steps
    limit = client.app.state.jobs.settings.limits.max_fit_steps
    steps = trace_steps([0.002 * k for k in range(2000)])  # the trace's times [s]: its span and its rows
    population = FIT_POPSIZE * len(FIT_PARAMS)
    most = int(limit // (population * steps)) - 1  # the most iterations within the limit
    assert 1 <= most < 1000
    fits = lambda: len(client.app.state.jobs.store.jobs("fit"))  # noqa: E731
    before = fits()
    for body in ({"ensemble": 10, "maxiter": 1000}, {"maxiter": most + 1}):  # the fit; one generation too many
        r = client.post("/api/fits", json={"trace_id": trace_id, **body})
        assert r.status_code == 422, r.text
        (err,) = r.json()["detail"]
        assert err["loc"] == ["body", "maxiter"], err
        assert f"a population of {population}" in err["msg"] and f"{steps} steps of one run over the trace" in err["msg"]
        assert "+ 2000 rows" in err["msg"]
    assert fits() == before, "nothing was queued"
    ok = client.post("/api/fits", json={"trace_id": trace_id, "maxiter": most})
    assert ok.status_code == 202, ok.text
    client.delete(f"/api/fits/{ok.json()['id']}")
    # Fixing a parameter makes the population smaller: the same iterations fit again.
    fixed = client.post("/api/fits", json={"trace_id": trace_id, "maxiter": most + 1, "fixed": {"gamma": 0.5}})
    assert fixed.status_code == 202, fixed.text
    client.delete(f"/api/fits/{fixed.json()['id']}")


@pytest.mark.slow
def test_delete_cancels_a_running_fit_and_frees_its_worker(client, trace_id):
    # The default fit's size limit allows 300 generations of this 4 s trace: minutes of work.
    r = client.post("/api/fits", json={"trace_id": trace_id, "maxiter": 300, "seed": 7})
    assert r.status_code == 202, r.text
    url = f"/api/fits/{r.json()['id']}"
    wait_job(client, url, until=("running",))
    cancelled = client.delete(url)
    assert cancelled.status_code == 200 and cancelled.json()["status"] == "cancelled"
    # The only worker was the fit's: a small run finishes now, not after the fit.
    run = client.post("/api/simulations", json={"model": "single_mtu", "duration": 0.3})
    assert wait_job(client, run.json()["url"])["status"] == "done"
    assert client.get(url).json()["status"] == "cancelled"
    assert client.delete("/api/fits/nope").status_code == 404
