"""Maps fill coarse to fine: the store's task log shows that a 20 x 20 map's first task computes
every 4th row and column (the whole map, coarsely) and a preset with a thesis region of
interest queues that region's coarse cells first."""

import numpy as np
import pytest

from app.jobs import JobManager
from sim.analysis import presets
from tests.app.conftest import make_client, wait_job

SPEC = {"model": "antagonistic", "metric": "theta_p2p", "duration": 5, "stimulus": {"kind": "sine", "f_hat": 1},
        "axes": [{"name": "eta_a", "start": 1, "stop": 1000, "count": 20, "scale": "log"},
                 {"name": "eta_j", "start": 0.1, "stop": 100, "count": 20, "scale": "log"}]}


@pytest.mark.slow  # a worker's start-up
def test_the_first_cells_computed_of_a_20_by_20_map_cover_every_4th_row_and_column(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        job = c.post("/api/sweeps", json={"spec": SPEC}).json()
        assert wait_job(c, job["url"])["status"] == "done"
        log = c.app.state.jobs.store.tasks(job["id"])
    assert [t["fn"] for t in log] == ["sweep_cells", "sweep_cells"]  # 256 cells, then 144
    first = {divmod(cell, 20) for cell in log[0]["cells"]}
    every_4th = {(i, j) for i in range(0, 20, 4) for j in range(0, 20, 4)}
    assert every_4th <= first
    rows, cols = zip(*first)
    assert {*range(0, 20, 2), 19} <= set(rows) & set(cols)  # the whole map, not its first 12 rows
    assert sorted(log[0]["cells"] + log[1]["cells"]) == list(range(400))


def test_fig7_6_computes_its_region_of_interest_first():
    spec = presets.get("fig7_6_cfe_rmse_deg")
    order = JobManager.cell_order(spec)
    f, s = spec.axis_values()["f_hz"], spec.axis_values()["S_mass"]
    head = [(f[c // 20], s[c % 20]) for c in order[:3]]
    assert all(0.8 <= fi <= 2.0 and 1.0 <= si <= 10.0 for fi, si in head), head
    # then the rest of the coarse level: the first 36 cells are every 4th row and column (and the edges)
    coarse = {(i, j) for i in (*range(0, 20, 4), 19) for j in (*range(0, 20, 4), 19)}
    assert {divmod(int(c), 20) for c in order[:36]} == coarse
    assert sorted(np.asarray(order).tolist()) == list(range(400))
