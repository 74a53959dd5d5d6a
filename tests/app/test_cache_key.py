"""A job's identity includes the versions of mujoco, numba and numpy beside the code version:
another version of a numerical library computes afresh instead of answering from the store,
and each job records the versions it was computed with."""

import importlib.metadata

import pytest

import app.jobs
from tests.app.conftest import wait_job

LIBRARIES = ("mujoco", "numba", "numpy")
#: A version set no real installation has here, so the store holds nothing for it yet.
OLD = {"mujoco": "3.0.0", "numba": "0.60.0", "numpy": "2.0.0"}


def use_versions(monkeypatch, versions: dict) -> None:
    monkeypatch.setattr(app.jobs, "library_versions", lambda: dict(versions))


def _installed(name: str) -> bool:
    try:
        importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


def test_the_versions_are_the_installed_ones():
    """The backend warp's libraries join the identity where they are installed (the extra gpu)."""
    assert app.jobs.NUMERICAL_LIBRARIES == LIBRARIES
    assert app.jobs.OPTIONAL_NUMERICAL_LIBRARIES == ("mujoco-warp", "warp-lang")
    names = [*LIBRARIES, *(n for n in app.jobs.OPTIONAL_NUMERICAL_LIBRARIES if _installed(n))]
    assert app.jobs.library_versions() == {name: importlib.metadata.version(name) for name in names}


@pytest.mark.parametrize("changed", LIBRARIES)
def test_each_library_version_is_part_of_the_key(client, monkeypatch, changed):
    jobs = client.app.state.jobs
    request = {"model": "antagonistic", "params": {"eta_a": 10.0}}
    use_versions(monkeypatch, OLD)
    key = jobs._hash("simulation", request)
    assert jobs._hash("simulation", request) == key  # the same set: the same key
    use_versions(monkeypatch, dict(reversed(OLD.items())))
    assert jobs._hash("simulation", request) == key  # in any order
    use_versions(monkeypatch, {**OLD, changed: OLD[changed] + ".post1"})
    assert jobs._hash("simulation", request) != key


def test_another_library_version_recomputes_and_each_job_records_its_versions(client, monkeypatch):
    body = {"model": "single_mtu", "duration": 1.5}
    use_versions(monkeypatch, OLD)
    first = wait_job(client, client.post("/api/simulations", json=body).json()["url"])
    assert first["status"] == "done"
    assert first["code_version"].endswith(" mujoco=3.0.0 numba=0.60.0 numpy=2.0.0")
    again = client.post("/api/simulations", json=body)
    assert again.status_code == 200 and again.json()["cached"] and again.json()["id"] == first["id"]

    use_versions(monkeypatch, {**OLD, "numpy": "2.0.1"})
    other = client.post("/api/simulations", json=body)
    assert other.status_code == 202 and not other.json()["cached"] and other.json()["id"] != first["id"]
    second = wait_job(client, other.json()["url"])
    assert second["status"] == "done" and second["code_version"].endswith(" numpy=2.0.1")
    assert second["code_version"].split()[0] == first["code_version"].split()[0]  # the same code
    assert second["result"] == first["result"]  # (the libraries did not really change)
    assert client.get(first["url"]).json()["code_version"] == first["code_version"]

    use_versions(monkeypatch, OLD)
    back = client.post("/api/simulations", json=body)
    assert back.status_code == 200 and back.json()["id"] == first["id"]


def test_a_job_records_the_installed_versions(client):
    r = client.post("/api/simulations", json={"model": "single_mtu", "duration": 1.25})
    job = wait_job(client, r.json()["url"])
    for name in LIBRARIES:
        assert f" {name}={importlib.metadata.version(name)}" in job["code_version"]
