"""Over HTTP, an overflowing run is never "ok": the two requests of issue 20 finish flagged
``overflow`` (GET /api/models lists the flag), and the result is valid JSON."""

from __future__ import annotations

import pytest

from tests.app.conftest import make_client, wait_job


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("overflow"), workers=1) as c:
        yield c


@pytest.mark.slow  # a run in a worker
@pytest.mark.parametrize("params, stimulus", [
    ({"eta_a": 1e308, "eta_j": 1}, {"kind": "sine", "f_hat": 1}),
    ({"eta_a": 1, "eta_j": 1}, {"kind": "sine", "f_hat": 1e308}),
])
def test_an_overflowing_run_is_flagged_over_http(client, params, stimulus):
    codes = client.get("/api/models").json()["flag_codes"]
    assert "overflow" in codes
    r = client.post("/api/simulations", json={"model": "antagonistic", "params": params, "stimulus": stimulus,
                                              "duration": 5})
    assert r.status_code == 202, r.text
    job = wait_job(client, f"/api/simulations/{r.json()['id']}")
    assert job["status"] == "done", job
    result = job["result"]
    assert result["flags"] == codes["overflow"] != codes["ok"] and result["flag_name"] == "overflow"
