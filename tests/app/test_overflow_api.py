"""Over HTTP, an overflowing run is never "ok": the two requests of issue 20 are refused (422
naming the field and its declared bound, listed by GET /api/models), and values that each lie
within their ranges but together overflow the engine finish flagged ``overflow``."""

from __future__ import annotations

import pytest

from tests.app.conftest import make_client, wait_job


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("overflow"), workers=1) as c:
        yield c


@pytest.mark.parametrize("params, stimulus, loc, where", [
    ({"eta_a": 1e308, "eta_j": 1}, {"kind": "sine", "f_hat": 1}, ["body", "params", "eta_a"], "params"),
    ({"eta_a": 1, "eta_j": 1}, {"kind": "sine", "f_hat": 1e308}, ["body", "stimulus", "f_hat"], "stimulus"),
])
def test_a_value_past_its_declared_bound_is_refused_naming_it(client, params, stimulus, loc, where):
    r = client.post("/api/simulations", json={"model": "antagonistic", "params": params, "stimulus": stimulus,
                                              "duration": 5})
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert any(d["loc"] == loc and "1e+12" in d["msg"] for d in detail), detail
    model = next(m for m in client.get("/api/models").json()["models"] if m["name"] == "antagonistic")
    listed = (model["params"] if where == "params"
              else next(s for s in client.get("/api/models").json()["stimuli"] if s["kind"] == "sine")["params"])
    assert next(p for p in listed if p["name"] == loc[-1])["max"] == 1e12


@pytest.mark.slow  # a run in a worker
def test_values_within_their_ranges_that_overflow_together_are_flagged_over_http(client):
    codes = client.get("/api/models").json()["flag_codes"]
    assert "overflow" in codes
    r = client.post("/api/simulations", json={"model": "antagonistic", "params": {"mu_c": 1e12, "mu_m": 1e12,
                                              "J_hat": 1e-12}, "stimulus": {"kind": "sine", "f_hat": 1}, "duration": 5})
    assert r.status_code == 202, r.text
    job = wait_job(client, f"/api/simulations/{r.json()['id']}")
    assert job["status"] == "done", job
    result = job["result"]
    assert result["flags"] == codes["overflow"] != codes["ok"] and result["flag_name"] == "overflow"
