"""GET /api/sweeps/ID/sketches: a beetle map's cells drawn small (body path, stance bars),
stored at sweep time with the cell store, so another map over the same runs has them too; a
map whose model keeps none answers an empty list; a bad `cells` query is a 422 naming it."""

import pytest

from sim.analysis import presets
from sim.bodies import beetle_sketch
from sim.bodies.beetle_body import LEGS
from tests.app.conftest import make_client, wait_job

pytestmark = pytest.mark.slow  # a worker's start-up and three 1 s beetle runs


def _short_fig7_8(metric: str = "forward_distance_cm") -> dict:
    spec = {k: v for k, v in presets.get("fig7_8_alpha").to_dict().items() if k not in ("title", "preset")}
    return {**spec, "duration": 1.0, "metric": metric}


def test_a_fig7_8_maps_cells_have_their_paths_and_stance_and_a_map_over_the_same_runs_too(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        job = wait_job(c, c.post("/api/sweeps", json={"spec": _short_fig7_8()}).json()["url"])
        assert job["status"] == "done"
        got = c.get(f"/api/sweeps/{job['id']}/sketches")
        assert got.status_code == 200
        cells = got.json()["cells"]
        assert [s["cell"] for s in cells] == [0, 1, 2]
        alphas = job["result"]["axes"]["alpha"]
        for s, alpha, d_fwd in zip(cells, alphas, job["result"]["values"]):
            assert s["params"] == {"alpha": pytest.approx(alpha)}
            assert 10 < len(s["path"]) <= beetle_sketch.PATH_POINTS
            # The cell's own run: its forward distance is the path's displacement along x.
            assert s["path"][-1][0] - s["path"][0][0] == pytest.approx(d_fwd, abs=2e-4)
            assert set(s["stance"]) == set(LEGS)
            assert all(0 <= a < b <= s["t_end"] + 0.011 for bars in s["stance"].values() for a, b in bars)
        assert c.get(f"/api/sweeps/{job['id']}/sketches", params={"cells": "2"}).json()["cells"] == cells[2:]

        # Another metric over the same runs is answered from the cell store, sketches included.
        other = wait_job(c, c.post("/api/sweeps", json={"spec": _short_fig7_8("max_tilt_deg")}).json()["url"])
        assert c.app.state.jobs.store.tasks(other["id"]) == []
        assert c.get(f"/api/sweeps/{other['id']}/sketches").json()["cells"] == cells

        for bad, why in (("x", "separated by commas"), ("0,7", "0..2"), (",".join(map(str, range(70))), "at most")):
            r = c.get(f"/api/sweeps/{job['id']}/sketches", params={"cells": bad})
            assert r.status_code == 422
            (d,) = r.json()["detail"]
            assert d["loc"] == ["query", "cells"] and why in d["msg"]


def test_a_map_of_a_model_without_sketches_has_none(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        job = wait_job(c, c.post("/api/sweeps", json={"preset": "fig6_4B", "count": 4}).json()["url"])
        assert c.get(f"/api/sweeps/{job['id']}/sketches").json() == {"cells": []}
        big = wait_job(c, c.post("/api/sweeps", json={"preset": "fig6_4B", "count": 9}).json()["url"])
        r = c.get(f"/api/sweeps/{big['id']}/sketches")
        assert r.status_code == 422 and "81 cells" in r.json()["detail"][0]["msg"]
