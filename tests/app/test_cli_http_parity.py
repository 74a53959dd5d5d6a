"""One request, two doors: for every model, ``python -m sim simulate MODEL`` and
``POST /api/simulations {"model": MODEL}`` (every optional field left out) run the same
request, with the registry's defaults, and give the same result."""

import json
import subprocess
import sys

import pytest

from sim import models
from tests.app.conftest import wait_job


# Over about 3 s each on two cores (their default runs are long).
SLOW_DEFAULTS = {"beetle", "single_mtu_dimensional", "antagonistic_dimensional", "single_mtu", "antagonistic"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW_DEFAULTS else n
                                  for n in models.MODELS])
def test_cli_and_http_runs_of_the_defaults_agree(client, name):
    p = subprocess.run([sys.executable, "-m", "sim", "simulate", name], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    cli = json.loads(p.stdout)
    job = wait_job(client, client.post("/api/simulations", json={"model": name}).json()["url"], timeout=300)
    assert job["status"] == "done", job["error"]
    http = job["result"]
    spec = models.get(name)
    assert cli["request"] == job["request"]
    assert cli["request"]["duration"] == spec.default_duration
    assert cli["request"]["stimulus"] == spec.default_stimulus
    assert cli["t"] == http["t"] and cli["t"][-1] == pytest.approx(spec.default_duration)
    if "joint_deg" in http:  # the beetle: its joint angles
        assert cli["joint_deg"] == http["joint_deg"]
    else:
        assert cli["theta_deg"] == http["theta_deg"]
    # the beetle's gait metrics, and the MuJoCo models' torque budgets and their shares
    for key in ("metrics", "torque_budget"):
        assert (key in cli) == (key in http) and cli.get(key) == http.get(key), key
    assert cli["params"] == http["params"]


@pytest.mark.parametrize("value, reason", [("-1", "must be >= 0"), ("fast", "must be a number, got 'fast'")])
def test_cli_and_http_word_a_refusal_alike(client, value, reason):
    """The same bad value: the CLI exits 2 with one line naming the field, HTTP answers 422
    with loc naming it, and both give the same reason."""
    p = subprocess.run([sys.executable, "-m", "sim", "simulate", "antagonistic", "--set", f"eta_a={value}"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().splitlines() == [f"error: params.eta_a: {reason}"]
    body = {"model": "antagonistic", "params": {"eta_a": -1 if value == "-1" else value}}
    r = client.post("/api/simulations", json=body)
    assert r.status_code == 422
    err = r.json()["detail"][0]
    assert err["loc"][-2:] == ["params", "eta_a"] and err["msg"] == reason
