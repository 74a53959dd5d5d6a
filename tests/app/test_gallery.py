"""GET /api/gallery: every preset with its figure and caption, ready or not, a thumbnail of our
finished map; GET /api/presets carries the thesis's claims; the ETA of a MuJoCo sweep."""

import numpy as np
import pytest

from sim.analysis import presets, thesis_claims
from tests.app.conftest import make_client, wait_job

SMALL = 8


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("data"), workers=1) as c:
        yield c


def items(client):
    return {i["name"]: i for i in client.get("/api/gallery").json()["items"]}


def test_every_preset_is_in_the_gallery_with_its_figure_and_not_ready(client):
    body = client.get("/api/gallery").json()
    got = {i["name"]: i for i in body["items"]}
    assert sorted(got) == sorted(presets.PRESETS)
    # The thesis's order: chapters 5, 6, 7, figures by number, panels by letter (Fig. 7.3A,
    # the Fig. 6.4B map under its own caption, before 7.3B).
    figures = [it["figure"] for it in body["items"]]
    key = [tuple(int(n) for n in f.split()[1].rstrip("ABCD").split(".")) + (f[-1] if f[-1].isalpha() else "",)
           for f in figures]
    assert key == sorted(key) and [k[0] for k in key][0] == 5 and key[-1][0] == 7
    assert figures.index("Fig. 7.3A") + 1 == figures.index("Fig. 7.3B")
    assert got["fig7_3A"]["caption"].endswith("(adopted from Fig. 6.4)")
    assert presets.PRESETS["fig7_3A"].axes == presets.PRESETS["fig6_4B"].axes
    assert body["reference"] in got
    assert client.get("/api/presets").json()["reference"] == body["reference"]
    for name, it in got.items():
        fig = thesis_claims.figure_of(name, presets.PRESETS[name].title)
        assert (it["figure"], it["caption"]) == (fig.figure, fig.caption)
        assert it["n_cells"] == presets.PRESETS[name].n_cells
    ref = got[body["reference"]]
    assert ref["status"] is None and ref["thumbnail"] is None and ref["costly"] is False


@pytest.mark.slow  # over 3 s on two cores (--durations)
def test_a_finished_preset_shows_ready_with_a_thumbnail_of_its_values(client):
    job = client.post("/api/sweeps", json={"preset": "fig6_4B"}).json()
    done = wait_job(client, job["url"])
    it = items(client)["fig6_4B"]
    assert (it["status"], it["sweep_id"]) == ("done", job["id"])
    th = next(i for i in client.get("/api/gallery", params={"size": SMALL}).json()["items"] if i["name"] == "fig6_4B")
    th = th["thumbnail"]
    res = done["result"]
    names = [a["name"] for a in res["spec"]["axes"]]
    assert len(th["x"]) == SMALL and len(th["y"]) == SMALL and len(th["z"]) == SMALL
    # z[j][i] is the result's value at the sampled axis values
    i = res["axes"][names[0]].index(th["x"][3])
    j = res["axes"][names[1]].index(th["y"][5])
    v = res["values"][i][j]
    assert (th["z"][5][3] is None) == (v is None or res["flags"][i][j] != 0)
    if th["z"][5][3] is not None:
        assert th["z"][5][3] == pytest.approx(v)
    # The other presets are unaffected.
    assert items(client)["fig6_4C"]["status"] is None


def test_presets_carry_figure_caption_claims_and_regimes(client):
    got = {p["name"]: p for p in client.get("/api/presets").json()["presets"]}
    b = got["fig6_4B"]
    fig = thesis_claims.FIGURES["fig6_4B"]
    assert b["figure"] == fig.figure and [c["label"] for c in b["claims"]] == [c.label for c in fig.claims]
    assert all(c["quote"] and c["section"] for c in b["claims"])
    assert [r["name"] for r in b["regimes"]] == ["I", "II", "III"]


def test_a_mujoco_sweep_has_an_eta_from_the_measured_time_per_cell(client):
    # A first sweep measures the model's time per cell; the next one's ETA comes from it.
    first = client.post("/api/sweeps", json={"preset": "fig5_5", "count": 2}).json()
    wait_job(client, first["url"])
    # The answer to the POST carries it: true however soon the sweep ends afterwards.
    job = client.post("/api/sweeps", json={"preset": "fig5_5", "count": 3}).json()
    assert job["status"] in ("queued", "running") and job["progress"]["eta_s"] > 0
    later = client.get(job["url"]).json()  # still computing, with an ETA, or done, without one
    assert later["progress"]["eta_s"] > 0 if later["status"] in ("queued", "running") else \
        later["status"] == "done" and later["progress"]["eta_s"] is None
    done = wait_job(client, job["url"])
    assert done["status"] == "done" and done["progress"]["eta_s"] is None
