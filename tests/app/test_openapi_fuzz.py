"""Fuzz the HTTP API against its own OpenAPI document (schemathesis, in process over ASGI).

Every operation gets schema-valid (positive) and schema-invalid (negative) requests; operations
with a job id in their path get them both with random ids and with ids of real jobs, so the
documented result bodies are checked too. A response passes when it is no 5xx (the viewer's 503,
documented, is its answer while disabled), its status code and content type are documented,
its body and headers match the documented schema, and schema-invalid input is refused with a 4xx.
"""

from __future__ import annotations

import os
from collections import Counter

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis.errors import Unsatisfiable
from schemathesis import GenerationMode
from schemathesis.checks import not_a_server_error
from schemathesis.errors import FailureGroup
from schemathesis.python.asgi import shutdown_lifespans
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    negative_data_rejection,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from app.main import create_app
from app.polling import wait_for
from app.settings import Settings

pytestmark = pytest.mark.slow  # about 30 s: thousands of cases

CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance, response_schema_conformance,
          response_headers_conformance, negative_data_rejection]
#: Cases per operation and generation mode; about 27 operations x 2 modes (x 2 with real ids).
EXAMPLES = int(os.environ.get("IJL_FUZZ_EXAMPLES", 40))
MIN_CASES = 1000

#: The viewer is off in this app, so its routes answer their documented 503.
CONFIG = """
[[operations]]
include-path-regex = "^/api/viewer"
checks.not_a_server_error.expected-statuses = ["2xx", "3xx", "4xx", "503"]
"""

TRACE_CSV = "t,theta_deg\n0,90\n0.01,95.2\n0.02,99.8\n0.03,101.5\n0.04,102\n"


def _wait_done(client: TestClient, url: str, timeout_s: float = 120) -> dict:
    body = wait_for(lambda: client.get(url).json(), timeout_s, 0.05, f"{url} to finish",
                    until=lambda b: b["status"] not in ("queued", "running"))
    assert body["status"] == "done", body
    return body


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    # Limits that keep every simulation the fuzzer manages to get accepted cheap.
    settings_ = Settings(data_dir=tmp_path_factory.mktemp("fuzz"), viewer=False, workers=1, max_queue=8,
                         job_timeout_s=20, max_duration=20, max_duration_mujoco_s=0.5, max_cells=256)
    return create_app(settings_)


def _seed(app) -> dict[str, list[dict]]:
    """Real jobs and a trace, made through the API, so fuzzed requests also name existing ids:
    path -> the path parameters to try besides random ones."""
    client = TestClient(app)  # no lifespan of its own: requests share the one schemathesis started
    post = lambda url, body: client.post(url, json=body).json()  # noqa: E731
    sim = post("/api/simulations", {"model": "antagonistic", "params": {"eta_a": 10, "eta_j": 1},
                                    "stimulus": {"kind": "sine", "f_hat": 1}, "duration": 2})
    replay = post("/api/simulations", {"model": "locust_joint", "duration": 0.2, "options": {"replay_fps": 30}})
    sweep = post("/api/sweeps", {"preset": "fig6_4B", "count": 3})
    trace = client.post("/api/traces", content=TRACE_CSV, headers={"content-type": "text/csv"}).json()
    fit = post("/api/fits", {"trace_id": trace["id"], "maxiter": 1})
    # Queued behind the others, then cancelled: a job that never gets a result.
    gone_sim = post("/api/simulations", {"model": "antagonistic", "duration": 20})
    gone_sweep = post("/api/sweeps", {"preset": "fig6_5_mu_c5", "count": 4})
    for job in (gone_sim, gone_sweep):
        assert client.delete(job["url"]).json()["status"] == "cancelled"
    for job in (sim, replay, sweep, fit):
        _wait_done(client, job["url"])
    sims = [{"job_id": j["id"]} for j in (sim, replay, gone_sim)]
    sweeps = [{"job_id": j["id"]} for j in (sweep, gone_sweep)]
    return {"/api/simulations/{job_id}": sims, "/api/simulations/{job_id}/replay": sims,
            "/api/sweeps/{job_id}": sweeps, "/api/sweeps/{job_id}/events": sweeps,
            "/api/sweeps/{job_id}/result": sweeps, "/api/sweeps/{job_id}/cells/{index}": sweeps,
            "/api/fits/{job_id}": [{"job_id": fit["id"]}], "/api/traces/{trace_id}": [{"trace_id": trace["id"]}],
            "/api/viewer/standalone/{simulation_id}": [{"simulation_id": replay["id"]}]}


def _fuzz(strategy, max_examples: int, tally: Counter) -> None:
    """Send ``max_examples`` cases of ``strategy`` through every check; count them by status."""

    @settings(max_examples=max_examples, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(case=strategy)
    def run(case):
        response = case.call_and_validate(checks=CHECKS)
        tally[f"{case.operation.label} {response.status_code}"] += 1

    run()


def test_openapi_fuzz(app):
    schema = schemathesis.openapi.from_asgi("/openapi.json", app, config=schemathesis.Config.from_str(CONFIG))
    try:
        known = _seed(app)
        tally: Counter[str] = Counter()
        failures: list[str] = []
        for result in schema.get_all_operations():
            op = result.ok()
            # The document's own examples, twice (the second answer may come from the store), then
            # generated cases, with random path parameters and with those of real jobs.
            runs = [("example", s, 1) for s in op.get_strategies_from_examples() * 2]
            for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE):
                for ids in [None, *known.get(op.path, [])]:
                    runs.append((f"{mode.value}{', real ids' if ids else ''}",
                                 op.as_strategy(generation_mode=mode, path_parameters=ids), EXAMPLES))
            for what, strategy, n in runs:
                try:
                    _fuzz(strategy, n, tally)
                except Unsatisfiable:
                    assert what.startswith("negative"), (op.label, what)  # nothing schema-invalid to send
                except (Exception, FailureGroup) as exc:  # collected, so one run reports every operation
                    failures.append(f"{op.label} [{what}]: {exc}")
        cases = sum(tally.values())
        print(f"{cases} cases; responses by operation and status:")
        for key, n in sorted(tally.items()):
            print(f"  {key}: {n}")
        assert not failures, "\n\n".join(failures)
        assert cases >= MIN_CASES
    finally:
        shutdown_lifespans()
