"""GET /api/sweeps/ID/thesis: the thesis's claims a map can show and our own regime labels;
POST /api/sweeps with a reading; /api/models lists the readings."""

import numpy as np
import pytest

from sim.analysis import readings, regimes, thesis_claims
from tests.app.conftest import make_client, wait_job

COUNT = 16


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("data")) as c:
        yield c


def test_models_list_the_readings(client):
    got = client.get("/api/models").json()["readings"]
    assert [r["name"] for r in got] == [r.name for r in readings.READINGS]
    lmin = next(r for r in got if r["param"] == "lmin_ratio")
    # The first choice is the one the chapter 6 presets use: the antagonistic joint's default.
    from sim.joints.antagonistic import AntagonisticParams
    assert lmin["switchable"] and lmin["choices"][0] == AntagonisticParams().lmin_ratio and lmin["why"]
    assert any(not r["switchable"] for r in got)


def test_fig6_4B_overlay_has_the_thesis_claims_and_our_labels_from_our_map(client):
    job = wait_job(client, client.post("/api/sweeps", json={"preset": "fig6_4B", "count": COUNT}).json()["url"])
    over = client.get(f"/api/sweeps/{job['id']}/thesis").json()
    assert over["preset"] == "fig6_4B" and over["figure"] == "Fig. 6.4B"
    assert [c["label"] for c in over["claims"]] == [c.label for c in thesis_claims.FIGURES["fig6_4B"].claims]
    res = job["result"]
    names = [a["name"] for a in res["spec"]["axes"]]
    values = np.array([[np.nan if v is None else v for v in row] for row in res["values"]])
    cls = regimes.classify(values, np.array(res["flags"]) == 0)
    labels = over["regimes"]["labels"]
    assert labels and over["regimes"]["criterion"] == regimes.CRITERION
    for lab in labels:
        i = res["axes"][names[0]].index(lab["at"][names[0]])
        j = res["axes"][names[1]].index(lab["at"][names[1]])
        assert cls[i, j] == regimes.NAMES.index(lab["name"])  # the label sits in its own class
        assert lab["cells"] == int((cls == regimes.NAMES.index(lab["name"])).sum())
    # Not at the thesis's representative points: those are claims of Fig. 6.5A, not labels.
    assert all(c["kind"] != "point" or c["label"] == "Fig. 6.4 star" for c in over["claims"])


def test_a_custom_sweep_over_other_axes_has_no_claims(client):
    spec = {"model": "antagonistic", "metric": "theta_p2p", "duration": 2, "stimulus": {"kind": "sine"},
            "axes": [{"name": "eta_a", "start": 1, "stop": 100, "count": 3, "scale": "log"},
                     {"name": "gamma", "start": 0.1, "stop": 1, "count": 3, "scale": "log"}]}
    job = wait_job(client, client.post("/api/sweeps", json={"spec": spec}).json()["url"])
    over = client.get(f"/api/sweeps/{job['id']}/thesis").json()
    assert over["claims"] == [] and over["regimes"]["labels"] == []


def test_a_reading_sets_its_parameter_and_keeps_the_preset(client):
    a = wait_job(client, client.post("/api/sweeps", json={"preset": "fig6_4B", "count": 4}).json()["url"])
    b = wait_job(client, client.post("/api/sweeps", json={
        "preset": "fig6_4B", "count": 4, "reading": {"name": "L_min/L_0", "choice": 0.25}}).json()["url"])
    assert b["result"]["spec"]["fixed"]["lmin_ratio"] == 0.25
    assert b["result"]["spec"]["title"] == a["result"]["spec"]["title"]
    assert b["result"]["values"] != a["result"]["values"]
    over = client.get(f"/api/sweeps/{b['id']}/thesis").json()
    assert over["preset"] == "fig6_4B"


@pytest.mark.parametrize("reading, field", [
    ({"name": "L_min/L_0", "choice": 2.0}, "reading.choice"),
    ({"name": "no such", "choice": 1}, "reading.name"),
    ({"name": "sinusoid's form", "choice": "square"}, "reading.choice"),
])
def test_bad_readings_name_the_field(client, reading, field):
    r = client.post("/api/sweeps", json={"preset": "fig6_4B", "count": 4, "reading": reading})
    assert r.status_code == 422
    assert field in {".".join(str(p) for p in d["loc"] if p != "body") for d in r.json()["detail"]}


def test_a_reading_the_model_lacks_is_refused(client):
    r = client.post("/api/sweeps", json={"preset": "fig7_8_alpha", "reading": {"name": "gravity reference",
                                                                               "choice": 0.0}})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"][-2:] == ["reading", "name"]
