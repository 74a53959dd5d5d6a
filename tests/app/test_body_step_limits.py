"""The MuJoCo bodies' work over real HTTP (issue 29 item 3): a locust joint's and a beetle's
runs and sweeps predict their MuJoCo steps (duration / timestep, replicates counted); past
``IJL_MAX_MUJOCO_RUN_STEPS`` / ``IJL_MAX_MUJOCO_SWEEP_STEPS`` a 422 names the field and spells
out the product; within them the run is accepted; the ETA scales with 1 / timestep."""

from __future__ import annotations

import pytest

from tests.app.live_server import running_server
from tests.app.test_work_limits import refusal  # one reading of a single-error 422

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with running_server(tmp_path_factory.mktemp("steps"), env={"IJL_VIEWER": "false", "IJL_WORKERS": "1",
                                                               "IJL_PRECOMPUTE": "false"}) as s:
        yield s


@pytest.mark.parametrize("body, product", [
    ({"model": "locust_joint", "params": {"timestep": 1e-5}, "duration": 1.0},
     "100000 MuJoCo steps (duration 1 s / timestep 1e-05 s) = 1e+05 integrator steps"),
    ({"model": "beetle", "params": {"timestep": 1e-4}, "duration": 10.0},
     "100000 MuJoCo steps (duration 10 s / timestep 0.0001 s) = 1e+05 integrator steps"),
])
def test_a_body_run_past_the_step_limit_names_its_timestep_and_the_product(server, body, product):
    with server.api() as c:
        err = refusal(c.post("/api/simulations", json=body))
        assert err["loc"] == ["body", "params", "timestep"]
        assert product in err["msg"] and "at most 6e+04 in one run" in err["msg"]
        ok = c.post("/api/simulations", json={**body, "duration": body["duration"] / 2})  # 5e4 steps
        assert ok.status_code in (200, 201, 202), ok.text
        c.delete(f"/api/simulations/{ok.json()['id']}")


def test_a_beetle_sweep_past_the_step_limit_counts_its_replicates(server):
    spec = {"model": "beetle", "metric": "forward_distance_cm", "duration": 6.0, "fixed": {"timestep": 1e-4},
            "replicates": 2, "axes": [{"name": "f_hz", "start": 1.0, "stop": 2.0, "count": 16, "scale": "linear"},
                                      {"name": "S_mass", "start": 1.0, "stop": 2.0, "count": 16, "scale": "linear"}]}
    with server.api() as c:
        err = refusal(c.post("/api/sweeps", json={"spec": spec}))
        assert err["loc"] == ["body", "spec", "fixed", "timestep"]
        assert err["msg"].startswith("256 cells x 2 replicates x (60000 MuJoCo steps (duration 6 s / timestep 0.0001 s)) = 3.07e+07")
        assert "at most 2e+07 in one sweep" in err["msg"]
        locust = {"model": "locust_joint", "metric": "theta_peak", "duration": 1.0,
                  "axes": [{"name": "timestep", "start": 1e-5, "stop": 1e-3, "count": 4, "scale": "log"}]}
        err = refusal(c.post("/api/sweeps", json={"spec": locust}))
        assert err["loc"] == ["body", "spec", "axes", "timestep"] and "100000 MuJoCo steps" in err["msg"]


def test_a_body_runs_eta_scales_with_one_over_its_timestep(server):
    """Behind a beetle walk that holds the one worker, a 12 s walk at the default 1 ms, one at
    0.2 ms and another at 1 ms queue in that order: the differences of their ETAs are each one's
    own estimate, and the 0.2 ms walk's is 5 times the 1 ms walk's."""
    walk = {"model": "beetle", "duration": 12.0}
    with server.api() as c:
        jobs = [c.post("/api/simulations", json=b).json() for b in (
            {**walk, "duration": 30.0}, walk, {**walk, "params": {"timestep": 2e-4}}, {**walk, "duration": 12.5})]
        etas = [c.get(f"/api/simulations/{j['id']}").json()["progress"]["eta_s"] for j in jobs[1:]]
        for j in jobs:
            c.delete(f"/api/simulations/{j['id']}")
    light, heavy = etas[0], etas[1] - etas[0]
    later = (etas[2] - etas[1]) * 12.0 / 12.5  # the third walk's own, per 12 s
    assert heavy / later == pytest.approx(5.0, rel=0.05), etas
    assert light > later  # the first one's ETA holds the blocking walk's remaining time too
