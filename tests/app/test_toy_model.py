"""A model added in one module (tests/models/damped_pendulum.py) with its ModelSpec, and
nothing else changed: named by ``IJL_MODELS``, it appears in GET /api/models, runs over HTTP
and the CLI, sweeps, and the dashboard draws its map and a clicked cell's trajectory."""

from __future__ import annotations

import base64
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from app.local_server import REPO_ROOT, running_server
from app.polling import wait_for

MODELS_DIR = REPO_ROOT / "tests" / "models"
ENV = {"IJL_MODELS": "damped_pendulum",
       "PYTHONPATH": os.pathsep.join(p for p in (str(MODELS_DIR), os.environ.get("PYTHONPATH", "")) if p)}
NAME = "damped_pendulum"

pytestmark = pytest.mark.slow  # a server of its own: about 10 s on two cores


@pytest.fixture(scope="module")
def toy_server(tmp_path_factory):
    with running_server(tmp_path_factory.mktemp("toy-data"), env=ENV) as server:
        yield server


def _finished(client, path: str) -> dict:
    body = {}

    def done():
        nonlocal body
        body = client.get(path).json()
        assert body["status"] not in ("failed", "cancelled"), body
        return body["status"] == "done"
    wait_for(done, 120, 0.1, f"{path} to finish")
    return body


def decayed_amplitude_deg(theta0_deg: float, omega0: float, zeta: float, t: float) -> float:
    """Small swings of a damped pendulum decay as exp(-zeta omega0 t)."""
    return theta0_deg * math.exp(-zeta * omega0 * t)


def test_the_toy_model_is_published_and_runs_over_http(toy_server):
    with toy_server.api() as c:
        catalog = c.get("/api/models").json()
        toy = next(m for m in catalog["models"] if m["name"] == NAME)
        assert [p["name"] for p in toy["params"]] == ["omega0", "zeta", "theta0_deg"]
        assert toy["sweepable"] and [m["name"] for m in toy["metrics"]] == ["theta_final", "swing_deg"]
        r = c.post("/api/simulations", json={"model": NAME, "params": {"theta0_deg": 5.0, "zeta": 0.05},
                                             "duration": 3.0})
        assert r.status_code in (200, 202), r.text
        res = _finished(c, f"/api/simulations/{r.json()['id']}")["result"]
        t, th = np.asarray(res["t"]), np.asarray(res["theta_deg"])
        # After two periods of the damped oscillation the swing is at its decayed amplitude.
        period = 2 * math.pi / (6.0 * math.sqrt(1 - 0.05 ** 2))
        near = np.abs(t - 2 * period) < 0.05
        assert th[near].max() == pytest.approx(decayed_amplitude_deg(5.0, 6.0, 0.05, 2 * period), rel=0.01)
        bad = c.post("/api/simulations", json={"model": NAME, "params": {"zeta": -1}})
        assert bad.status_code == 422 and "zeta" in bad.text


def test_the_toy_model_sweeps(toy_server):
    with toy_server.api() as c:
        example = next(m for m in c.get("/api/models").json()["models"] if m["name"] == NAME)["sweep_example"]
        r = c.post("/api/sweeps", json={"spec": {"model": NAME, **example}})
        assert r.status_code in (200, 202), r.text
        res = _finished(c, f"/api/sweeps/{r.json()['id']}")["result"]
        values = np.asarray(res["values"], dtype=float)
        assert values.shape == (6, 5) and np.all(np.isfinite(values))
        # Undamped (zeta = 0), a pendulum released at 30 deg swings between +30 and -30 deg once
        # the run lasts half a period (pi / omega0 <= 2 s: every omega0 of the axis but its first, 1 rad/s).
        omega0 = np.asarray(res["axes"]["omega0"])
        assert values[omega0 >= math.pi / 2, 0] == pytest.approx(60.0, rel=0.01)
        assert values[0, 0] < 60.0
        assert np.all(np.diff(values, axis=1) < 0)  # more damping, less swing


def test_the_toy_model_runs_from_the_cli():
    p = subprocess.run([sys.executable, "-m", "sim", "simulate", NAME, "--set", "zeta=0", "--duration", "1",
                        "--format", "json"], capture_output=True, text=True, cwd=REPO_ROOT,
                       env={**os.environ, **ENV}, timeout=120)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["model"] == NAME and max(out["theta_deg"]) == pytest.approx(30.0, abs=0.01)


@pytest.mark.browser
def test_the_dashboard_draws_the_toy_map_and_a_clicked_cell(toy_server):
    from playwright.sync_api import sync_playwright

    from tests.app.browser import launch_browser
    with toy_server.api() as c:
        example = next(m for m in c.get("/api/models").json()["models"] if m["name"] == NAME)["sweep_example"]
    spec = {"model": NAME, **example}
    hash_ = "#spec=" + base64.urlsafe_b64encode(json.dumps(spec).encode()).decode().rstrip("=")
    with sync_playwright() as pw:
        context = launch_browser(pw)
        try:
            page = context.new_page()
            page.set_viewport_size({"width": 1440, "height": 1000})
            errors = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(toy_server.url + hash_)
            page.wait_for_function("window.__dashboardReady === true")
            page.wait_for_function("window.dashboardState().sweepStatus === 'done' && "
                                   "document.getElementById('map').data && "
                                   "document.getElementById('map').data[0].type === 'contour'", timeout=120_000)
            z = page.evaluate("document.getElementById('map').data[0].z")
            assert len(z) == 5 and len(z[0]) == 6
            box = page.locator("#map .nsewdrag").first.bounding_box()
            page.mouse.click(box["x"] + 0.5 * box["width"], box["y"] + 0.5 * box["height"])
            page.wait_for_function("(() => { const c = window.dashboardState().clicked; "
                                   "return c.length === 1 && c[0].status === 'done'; })()", timeout=120_000)
            assert errors == []
        finally:
            context.close()
