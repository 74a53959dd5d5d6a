"""One computation per cell (docs/service.md, Cell store): a cell's run is stored once with
every metric it measures, and any map over the same runs reads it. Counted from the store's
task log, never from a clock."""

import numpy as np
import pytest

from sim.analysis import presets
from sim.analysis.sweeps import SweepSpec, run_sweep
from tests.app.conftest import make_client, wait_job

pytestmark = pytest.mark.slow  # a worker's start-up and MuJoCo cells


def _grid(rows) -> np.ndarray:
    return np.array([[np.nan if v is None else v for v in row] for row in rows], dtype=float)


def test_a_sweep_over_half_computed_cells_runs_only_the_missing_ones_and_another_metric_none(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        store = c.app.state.jobs.store
        small = wait_job(c, c.post("/api/sweeps", json={"preset": "fig5_5", "count": 2}).json()["url"])
        big = wait_job(c, c.post("/api/sweeps", json={"preset": "fig5_5", "count": 3}).json()["url"])
        assert small["status"] == big["status"] == "done"
        # The 3 x 3 grid shares its four corners with the 2 x 2: five cells were computed.
        (task,) = store.tasks(big["id"])
        assert sorted(task["cells"]) == [1, 3, 4, 5, 7]
        s, b = _grid(small["result"]["values"]), _grid(big["result"]["values"])
        assert np.array_equal(b[::2, ::2], s)

        # Another metric of the same runs: no task at all, the numbers of a direct computation.
        spec = presets.get("fig5_5").with_count(3).to_dict()
        other = {**spec, "metric": "peak_velocity"}
        other.pop("preset", None)
        job = c.post("/api/sweeps", json={"spec": {k: v for k, v in other.items() if k not in ("title",)}}).json()
        got = wait_job(c, job["url"])
        assert got["status"] == "done" and store.tasks(job["id"]) == []
        want = run_sweep(SweepSpec.from_dict(other), workers=1)
        assert np.array_equal(_grid(got["result"]["values"]), want.values, equal_nan=True)
        assert got["result"]["flags"] == want.flags.tolist()


def test_fig7_6B_after_7_6A_runs_no_simulation(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        store = c.app.state.jobs.store
        a = wait_job(c, c.post("/api/sweeps", json={"preset": "fig7_6_cfe_rmse_deg", "count": 2}).json()["url"],
                     timeout=300)
        b = wait_job(c, c.post("/api/sweeps", json={"preset": "fig7_6_p2p_ratio", "count": 2}).json()["url"])
        assert a["status"] == b["status"] == "done"
        assert len(store.tasks(a["id"])) == 1 and store.tasks(b["id"]) == []
        assert np.array_equal(_grid(b["result"]["values"]), _grid(a["result"]["extra"]["p2p_ratio"]), equal_nan=True)
        assert np.array_equal(_grid(b["result"]["extra"]["cfe_rmse_deg"]), _grid(a["result"]["values"]),
                              equal_nan=True)
