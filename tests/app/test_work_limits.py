"""Work is estimated from everything that sets it (issue 29), over real HTTP: a run's and a
sweep cell's predicted steps count h_max, dt_out, the scheme and the stimulus's step bound
(``ModelSpec.steps``), a dimensional run's its substeps, and a fit's model steps count the
trace's rows; past the limits a 422 names the field and spells out the product; the ETA scales
with the same estimate (``Task.work``)."""

from __future__ import annotations

import httpx
import pytest

from app.jobs import FIT_STEP_S
from sim.analysis.calibration import FIT_PARAMS, FIT_POPSIZE, fit_steps
from tests.app.live_server import running_server

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with running_server(tmp_path_factory.mktemp("work"), env={"IJL_VIEWER": "false", "IJL_WORKERS": "1"}) as s:
        yield s


def refusal(r: httpx.Response) -> dict:
    assert r.status_code == 422, r.text
    (err,) = r.json()["detail"]
    return err


@pytest.mark.parametrize("body, loc, product", [
    ({"model": "antagonistic", "duration": 100, "options": {"h_max": 1e-12}}, ["options", "h_max"],
     "100000 output samples (duration 100 / dt_out 0.001) x 1e+09 rk4 steps each"),
    ({"model": "antagonistic", "duration": 100, "options": {"scheme": "euler", "h_max": 1e-9}}, ["options", "h_max"],
     "x 1e+06 euler steps each"),
    ({"model": "antagonistic", "duration": 100, "stimulus": {"kind": "sine", "f_hat": 1e6}}, ["stimulus"],
     "the stimulus's bound 1e-08"),
    ({"model": "single_mtu_dimensional", "duration": 60, "options": {"dt_out": 1e-4, "substeps": 1000}},
     ["options", "dt_out"], "600000 output samples (duration 60 / dt_out 0.0001) x 1000 substeps"),
])
def test_a_run_past_the_step_limit_is_refused_naming_the_field_and_the_product(server, body, loc, product):
    with server.api() as c:
        err = refusal(c.post("/api/simulations", json=body))
    assert err["loc"] == ["body", *loc]
    assert product in err["msg"] and "integrator steps; at most 2e+08 in one run" in err["msg"]


def test_a_sweep_past_the_step_limit_is_refused_naming_its_h_max(server):
    spec = {"model": "antagonistic", "metric": "theta_final", "duration": 100, "h_max": 1e-12,
            "axes": [{"name": "eta_a", "start": 1, "stop": 10, "count": 256},
                     {"name": "eta_j", "start": 1, "stop": 10, "count": 256}]}
    with server.api() as c:
        err = refusal(c.post("/api/sweeps", json={"spec": spec}))
        assert err["loc"] == ["body", "spec", "h_max"] and "1e+14 integrator steps" in err["msg"]
        err = refusal(c.post("/api/sweeps", json={"spec": {**spec, "h_max": 1e-5}}))  # each cell fits, all do not
        assert err["loc"] == ["body", "spec", "h_max"] and err["msg"].startswith("65536 cells x (")
        assert "in one sweep" in err["msg"]


def test_a_fit_counts_the_rows_of_its_trace(server):
    """The issue's fit: 60,000 rows over 0.13 s, 10 members x 1000 iterations (9.8e8 steps by
    the span alone, under the 1e9 limit) is refused once the rows count."""
    rows = 60_000
    csv = "\n".join(f"{0.13 * k / (rows - 1):.7f},{90 + (k % 50) / 5:.2f}" for k in range(rows))
    with server.api() as c:
        trace = c.post("/api/traces", content=csv, headers={"content-type": "text/csv"})
        assert trace.status_code == 201, trace.text
        err = refusal(c.post("/api/fits", json={"trace_id": trace.json()["id"], "ensemble": 10, "maxiter": 1000}))
    assert err["loc"] == ["body", "maxiter"] and f"+ {rows} rows" in err["msg"]


def test_the_eta_scales_with_the_predicted_steps(server):
    """A run whose h_max makes 50 steps of each output interval is estimated at 50 times a
    default run of the same model and duration: read while it runs, its ETA and that of a
    default run queued behind it (one worker) differ by that default run's own estimate."""
    base = {"model": "antagonistic", "duration": 20.0}
    with server.api() as c:
        first = c.post("/api/simulations", json=base).json()  # the server times the model's runs
        from app.polling import wait_for
        wait_for(lambda: c.get(f"/api/simulations/{first['id']}").json()["status"], 120, 0.05, "the first run",
                 until=lambda s: s == "done")
        heavy = c.post("/api/simulations", json={**base, "options": {"h_max": 2e-5}}).json()
        behind = c.post("/api/simulations", json={**base, "duration": 20.5}).json()
        # Behind first: the heavy run's count-down between the two reads can only lower the ratio.
        eta_behind = c.get(f"/api/simulations/{behind['id']}").json()["progress"]["eta_s"]
        eta_heavy = c.get(f"/api/simulations/{heavy['id']}").json()["progress"]["eta_s"]
    own = eta_behind - eta_heavy  # the default run's own estimate: the model's rate x 20.5
    assert own > 0
    ratio = eta_heavy / (own * 20.0 / 20.5)
    assert 40 <= ratio <= 50, (eta_heavy, eta_behind)  # 50, less what the heavy run has done meanwhile


def test_a_fits_eta_is_its_model_steps_at_the_time_per_step(tmp_path):
    rows = 200
    csv = "\n".join(f"{0.002 * k:.4f},{90 + 10 * (k % 50) / 50:.3f}" for k in range(rows))
    with running_server(tmp_path, env={"IJL_VIEWER": "false", "IJL_WORKERS": "1"}) as s, s.api() as c:
        trace = c.post("/api/traces", content=csv, headers={"content-type": "text/csv"}).json()
        fit = c.post("/api/fits", json={"trace_id": trace["id"], "maxiter": 30}).json()
        eta = c.get(f"/api/fits/{fit['id']}").json()["progress"]["eta_s"]
        c.delete(f"/api/fits/{fit['id']}")
    steps = fit_steps([0.002 * k for k in range(rows)], free=len(FIT_PARAMS), ensemble=1, maxiter=30)
    assert steps == FIT_POPSIZE * len(FIT_PARAMS) * 31 * (round(0.002 * (rows - 1) / 1e-4) + 1 + rows)
    assert eta is not None and 0.5 * FIT_STEP_S * steps <= eta <= FIT_STEP_S * steps
