"""A refusal is small, whatever the request: lists have declared maximum lengths, checked
before their elements; a long list of bad elements is refused at its first; a refusal lists
at most app.api.errors.MAX_ERRORS errors and says how many more; refused input is echoed
bounded; JSON of any depth that cannot be read is a 422 like every other refusal."""

from __future__ import annotations

import json

import pytest

from app.api.errors import MAX_ERRORS
from sim.analysis.sweeps.schema import MAX_TRACE_SAMPLES
from tests.app.conftest import make_client

SPEC = {"model": "antagonistic", "metric": "rmse", "axes": [{"name": "eta_a", "start": 1, "stop": 10, "count": 2}]}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("bounded"), workers=1) as c:
        yield c


def trace_spec(t, theta):
    return {"spec": {**SPEC, "metric_options": {"trace": {"t": t, "theta_deg": theta}}}}


def test_a_long_list_of_bad_samples_is_refused_at_its_first(client):
    r = client.post("/api/sweeps", json=trace_spec(["x"] * MAX_TRACE_SAMPLES, ["y"] * MAX_TRACE_SAMPLES))
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert [d["loc"][-2:] for d in detail] == [["t", 0], ["theta_deg", 0]]
    assert len(r.content) < 2000


def test_a_list_over_its_declared_length_is_refused_before_its_elements(client):
    r = client.post("/api/sweeps", json=trace_spec(["x"] * (MAX_TRACE_SAMPLES + 1), [0.0]))
    assert r.status_code == 422
    [d] = r.json()["detail"]
    assert d["type"] == "too_long" and d["loc"][-1] == "t"
    assert len(r.content) < 2000


def test_a_refusal_lists_a_few_errors_and_counts_the_rest(client):
    bad_axis = {"name": "eta_a", "start": "x", "stop": "y", "count": "z", "scale": 5, "q": 1}
    spec = {"model": "antagonistic", "metric": "theta_final", "axes": [bad_axis, {**bad_axis, "name": "eta_j"}]}
    r = client.post("/api/sweeps", json={"spec": spec})
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert len(detail) == MAX_ERRORS + 1
    assert detail[-1]["type"] == "more_errors" and "and 5 more errors" in detail[-1]["msg"]
    assert all(d["type"] != "more_errors" for d in detail[:-1])


def test_many_unknown_fields_make_a_small_refusal(client):
    params = {f"p{i}": 1 for i in range(5_000)}
    r = client.post("/api/simulations", json={"model": "antagonistic", "params": params})
    assert r.status_code == 422
    assert len(r.json()["detail"]) == MAX_ERRORS + 1 and len(r.content) < 3000


def test_refused_input_is_echoed_bounded(client):
    r = client.post("/api/simulations", json={"model": "antagonistic", "params": {"eta_a": ["x" * 1000] * 1000}})
    assert r.status_code == 422
    assert len(r.content) < 3000


@pytest.mark.parametrize("depth", [1, 100, 900, 1000, 3000, 10_000, 100_000])
@pytest.mark.parametrize("shape", ["list", "object", "inside a field"])
def test_json_of_any_depth_is_a_422(client, depth, shape):
    if shape == "list":
        body = "[" * depth + "]" * depth
    elif shape == "object":
        body = '{"a":' * depth + "1" + "}" * depth
    else:
        body = '{"model": "antagonistic", "params": ' + '{"a":' * depth + "1" + "}" * depth + "}"
    r = client.post("/api/simulations", content=body.encode(), headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text[:300]
    assert len(r.content) < 3000
    json.loads(r.content)


def test_a_live_run_takes_a_bounded_set_of_parameters(client):
    r = client.post("/api/viewer/live", json={"params": {f"p{i}": 1 for i in range(65)}, "duration": 1})
    assert r.status_code == 422 and r.json()["detail"][0]["type"] == "too_long"


HUGE = 1_900_000  # characters: under the 2 MB body limit, so the body is read and refused field by field


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    from tests.app.live_server import running_server
    with running_server(tmp_path_factory.mktemp("bounded-http"), env={"IJL_WORKERS": "1"}) as s:
        yield s


@pytest.mark.parametrize("url,body", [
    ("/api/simulations", {"model": "x" * HUGE}),  # a union's tag: pydantic repeats it in its message
    ("/api/sweeps", {"spec": {"model": "x" * HUGE}}),
    ("/api/simulations", {"model": "antagonistic", "stimulus": {"kind": "x" * HUGE}}),
    ("/api/simulations", {"model": "antagonistic", "params": {"x" * HUGE: 1}}),  # a field's name in loc
    ("/api/simulations", {"model": "antagonistic", "params": {"eta_a": "x" * HUGE}}),  # check_value's reason
    ("/api/fits", {"model": "x" * (HUGE // 2), "trace_id": "y" * (HUGE // 2)}),
    ("/api/simulations", {"model": "antagonistic", "params": {f"p{i}": {f"q{j}": "x" * 300 for j in range(10)}
                                                             for i in range(10)}}),  # wide echoes
    ("/api/viewer/live", {"model": "x" * HUGE, "duration": 1}),
])
def test_every_refusal_over_http_stays_under_2_kb_whatever_the_body(server, url, body):
    from app.api.errors import MAX_REFUSAL_BYTES
    with server.api() as api:
        r = api.post(url, json=body)
    assert r.status_code == 422, r.text[:300]
    assert len(r.content) <= MAX_REFUSAL_BYTES <= 2048
    detail = r.json()["detail"]
    assert detail and all(isinstance(d["msg"], str) and d["loc"][0] == "body" for d in detail)
    assert "x" * 300 not in r.text
