"""A click on a computed cell reads its stored metrics (GET /api/sweeps/{id}/cells/{index}/metrics)
and runs nothing: over real HTTP to a real server, counted from the store's task log; only the
cell's run, when it is asked for, is a task."""

import sqlite3

import httpx
import pytest

from tests.app.live_server import running_server

pytestmark = pytest.mark.slow  # a server, its workers and MuJoCo cells

NO_VIEWER = {"IJL_VIEWER": "false", "IJL_PRECOMPUTE": "false"}


def _tasks(data_dir) -> list[tuple]:
    db = sqlite3.connect(f"file:{data_dir / 'lab.sqlite3'}?mode=ro", uri=True)
    try:
        return db.execute("SELECT job_id, fn, cells FROM tasks ORDER BY seq").fetchall()
    finally:
        db.close()


def _done(c: httpx.Client, url: str) -> dict:
    from app.polling import wait_for
    return wait_for(lambda: c.get(url).json(), 300, 0.05, url,
                    until=lambda b: b["status"] in ("done", "failed", "cancelled"))


def test_a_computed_cells_metrics_are_read_without_a_task_and_only_its_run_is_one(tmp_path):
    with running_server(tmp_path, env=NO_VIEWER) as server, httpx.Client(base_url=server.url, timeout=60) as c:
        # A costly model whose runs measure every metric (the MuJoCo locust joint), and a cheap one.
        locust = _done(c, c.post("/api/sweeps", json={"preset": "fig5_5", "count": 2}).json()["url"])
        cheap = _done(c, c.post("/api/sweeps", json={"preset": "fig6_4B", "count": 4}).json()["url"])
        assert locust["status"] == cheap["status"] == "done"
        before = _tasks(tmp_path)
        from sim.analysis.sweeps import SweepSpec
        measured = set(SweepSpec.from_dict(locust["result"]["spec"]).measured())
        assert len(measured) > 1
        flag_names = {str(k): v.split(":")[0] for k, v in locust["result"]["flag_names"].items()}
        for k in range(4):
            got = c.get(f"{locust['url']}/cells/{k}/metrics").json()
            assert got["computed"] and got["index"] == k and got["metric"] == "theta_peak"
            assert measured <= set(got["metrics"]), "every metric its run measured"
            row, col = divmod(k, 2)
            assert got["metrics"]["theta_peak"]["value"] == locust["result"]["values"][row][col]
            assert got["metrics"]["theta_peak"]["flag"] == flag_names[str(locust["result"]["flags"][row][col])]
            for name, grid in locust["result"]["extra"].items():
                if name in got["metrics"]:
                    assert got["metrics"][name]["value"] == grid[row][col], name
        for k in (0, 15):
            got = c.get(f"{cheap['url']}/cells/{k}/metrics").json()
            assert got["computed"] and got["metrics"]["theta_p2p"]["value"] == cheap["result"]["values"][k // 4][k % 4]
        assert _tasks(tmp_path) == before, "reading stored metrics ran no task"

        # The run behind a click, when asked for: one task, of that cell's exact run.
        run = c.post("/api/simulations", json=c.get(f"{locust['url']}/cells/3").json()).json()
        assert _done(c, server.url + run["url"].lstrip("/"))["status"] == "done"
        after = _tasks(tmp_path)
        assert after[:len(before)] == before and [t[:2] for t in after[len(before):]] == [(run["id"], "simulation")]

        bad = c.get(f"{locust['url']}/cells/4/metrics")
        assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["path", "index"]


def test_a_cell_not_computed_yet_says_so(tmp_path):
    with running_server(tmp_path, env=NO_VIEWER) as server, httpx.Client(base_url=server.url, timeout=60) as c:
        job = c.post("/api/sweeps", json={"preset": "fig5_5", "count": 8}).json()  # 4 tasks of 16 cells
        c.delete(job["url"])
        body = c.get(job["url"]).json()
        done, total = body["progress"]["done"], body["progress"]["total"]
        assert done < total
        computed = [c.get(f"{job['url']}/cells/{k}/metrics").json()["computed"] for k in range(total)]
        assert sum(computed) == done
