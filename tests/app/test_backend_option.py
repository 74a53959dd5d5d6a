"""The beetle's ``backend`` option (cpu | warp) at every door: a run's options, a sweep spec, the
service's default for sweeps, GET /api/models and the CLI; without MuJoCo Warp installed,
"warp" is refused naming the field and what to install (absence simulated by the one check
sim.bodies.backends uses). Cache keys hold the backend."""

import json

import pytest
from pydantic import ValidationError

import sim.bodies.backends as backends
from app.settings import Settings
from sim.analysis import presets
from sim.analysis.sweeps import SweepSpec
from sim.params import ParameterError
from sim.requests import RunRequest
from sim.tools import cli

BEETLE_MAP = "fig7_6_cfe_rmse_deg"


@pytest.fixture
def no_warp(monkeypatch):
    monkeypatch.setattr(backends, "warp_installed", lambda: False)


def _small_sweep(backend=None) -> SweepSpec:
    d = presets.get(BEETLE_MAP).with_count(2).to_dict()
    if backend is not None:
        d["backend"] = backend
    return SweepSpec.from_dict(d)


def test_a_run_without_warp_installed_is_a_422_naming_options_backend_and_what_to_install(client, no_warp):
    r = client.post("/api/simulations", json={"model": "beetle", "duration": 0.1, "options": {"backend": "warp"}})
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert [".".join(map(str, d["loc"])) for d in detail] == ["body.options.backend"]
    assert "pip install '.[gpu]'" in detail[0]["msg"] and "mujoco-warp" in detail[0]["msg"]
    with pytest.raises(ParameterError) as e:
        RunRequest.parse({"model": "beetle", "options": {"backend": "warp"}})
    assert e.value.field == "options.backend"


def test_an_unknown_backend_is_a_422_naming_options_backend(client):
    r = client.post("/api/simulations", json={"model": "beetle", "options": {"backend": "gpu"}})
    assert r.status_code == 422
    assert any("backend" in ".".join(map(str, d["loc"])) for d in r.json()["detail"])


def test_a_model_without_engines_refuses_a_backend(client):
    r = client.post("/api/simulations", json={"model": "antagonistic", "options": {"backend": "cpu"}})
    assert r.status_code == 422
    with pytest.raises(ParameterError) as e:
        SweepSpec.from_dict({**presets.get("fig6_4B").to_dict(), "backend": "cpu"})
    assert e.value.field == "backend"
    assert "backend" not in presets.get("fig6_4B").to_dict()  # its keys are as before


def test_a_sweep_without_warp_installed_is_a_422_naming_backend(client, no_warp):
    spec = presets.get(BEETLE_MAP).with_count(2).to_dict()
    r = client.post("/api/sweeps", json={"spec": {**spec, "backend": "warp"}})
    assert r.status_code == 422, r.text
    assert any(".".join(map(str, d["loc"])).endswith("backend") and "pip install" in d["msg"]
               for d in r.json()["detail"])


def test_the_sweep_backend_reaches_each_cell_run_and_the_cache_keys(client):
    jobs = client.app.state.jobs
    cpu, warp = jobs.with_backend(_small_sweep()), _small_sweep("warp")
    assert cpu.backend == client.app.state.settings.sweep_backend == "cpu"
    assert cpu.cell_request(0)["options"] == {"backend": "cpu"}
    assert warp.cell_request(0)["options"] == {"backend": "warp"}
    assert warp.cell_batch([0]).options.backend == "warp"
    assert jobs._hash("sweep", cpu.to_dict()) != jobs._hash("sweep", warp.to_dict())
    assert jobs.cell_key(cpu, 0) != jobs.cell_key(warp, 0)
    # A spec that names no backend is the service default's sweep: one key for both.
    assert jobs._hash("sweep", jobs.with_backend(_small_sweep()).to_dict()) == \
        jobs._hash("sweep", _small_sweep("cpu").to_dict())
    assert RunRequest.parse({"model": "beetle", "options": {"backend": "cpu"}}).key() != \
        RunRequest.parse({"model": "beetle", "options": {"backend": "warp"}}).key()


@pytest.mark.slow  # a job manager's worker pool starts (about 5 s)
def test_the_service_default_backend_for_sweeps_is_a_checked_setting(tmp_path, monkeypatch):
    from app.jobs import JobManager
    assert Settings(sweep_backend="cpu").sweep_backend == "cpu"
    with pytest.raises(ValidationError, match="must be one of cpu, warp"):
        Settings(sweep_backend="gpu")
    monkeypatch.setattr(backends, "warp_installed", lambda: True)
    jobs = JobManager(Settings(data_dir=tmp_path, viewer=False, sweep_backend="warp", workers=1))
    try:
        assert jobs.with_backend(_small_sweep()).backend == "warp"
        assert jobs.with_backend(_small_sweep("cpu")).backend == "cpu"  # a named backend stays
        assert jobs.with_backend(presets.get("fig6_4B")).backend is None  # a model with one engine
    finally:
        jobs.close()
    monkeypatch.setattr(backends, "warp_installed", lambda: False)
    with pytest.raises(ValidationError, match=r"pip install '\.\[gpu\]'"):
        Settings(sweep_backend="warp")


def test_api_models_names_the_backends(client):
    body = client.get("/api/models").json()
    assert body["backends"]["choices"] == ["cpu", "warp"]
    assert body["backends"]["sweep_default"] == "cpu"
    assert set(body["backends"]["available"]) == set(backends.available()) and "cpu" in body["backends"]["available"]
    beetle = next(m for m in body["models"] if m["name"] == "beetle")
    option = next(o for o in beetle["options"] if o["name"] == "backend")
    assert option["default"] == "cpu" and option["choices"] == ["cpu", "warp"]


@pytest.mark.slow  # a worker starts and runs the beetle (about 5 s)
def test_a_beetle_result_names_its_backend(client):
    from tests.app.conftest import wait_job
    r = client.post("/api/simulations", json={"model": "beetle", "duration": 0.02})
    job = wait_job(client, r.json()["url"])
    assert job["status"] == "done", job
    assert job["result"]["backend"] == "cpu"


def test_the_cli_takes_a_backend_and_refuses_warp_without_it(no_warp, capsys):
    assert cli.main(["sweep", BEETLE_MAP, "--count", "1", "--backend", "warp", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "backend" in err and "pip install '.[gpu]'" in err
    assert cli.main(["simulate", "beetle", "--set", "backend=warp", "--duration", "0.01"]) == 2
    assert "options.backend" in capsys.readouterr().err


def test_the_cli_simulates_on_the_backend_it_names(capsys):
    assert cli.main(["simulate", "beetle", "--set", "backend=cpu", "--duration", "0.02"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["backend"] == "cpu" and out["request"]["options"] == {"backend": "cpu"}


@pytest.mark.slow  # a job manager's worker pool starts (about 5 s)
def test_a_stored_warp_sweep_fails_at_restart_where_warp_is_gone(tmp_path, no_warp):
    """A sweep left queued by a server that had MuJoCo Warp, restarted without it: that job
    fails naming the field, and the server starts."""
    from app.jobs import JobManager
    from app.store import Store
    store = Store(tmp_path)
    request = {**presets.get(BEETLE_MAP).with_count(2).to_dict(), "backend": "warp"}
    job = store.new_job("sweep", "h" * 64, request, "test", 4)
    store.close()
    jobs = JobManager(Settings(data_dir=tmp_path, viewer=False, workers=1))
    try:
        got = jobs.store.job(job["id"])
        assert got["status"] == "failed" and got["error"].startswith("backend: MuJoCo Warp is not installed")
    finally:
        jobs.close()
