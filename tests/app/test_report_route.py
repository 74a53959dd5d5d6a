"""GET /api/report/checks over real HTTP: the committed report's checks, all or one figure's;
a missing or damaged file is a 503 naming it; and the committed data cannot drift from the
committed report (same code digest)."""

from __future__ import annotations

import json

import httpx
import pytest

from app.api.routes.report import REPORT_FILE, REPORT_NAME, figures_named
from app.local_server import REPO_ROOT
from sim.tools.digest import parse_digest
from tests.app.conftest import make_client
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)


def get(server, params=None) -> httpx.Response:
    with server.api() as c:
        return c.get("/api/report/checks", params=params)


def committed() -> dict:
    return json.loads(REPORT_FILE.read_text(encoding="utf-8"))


def test_the_committed_data_and_report_share_one_code_digest():
    """docs/data/reproduction.json and docs/reproduction.md come from one run: the same digest."""
    report = parse_digest((REPO_ROOT / "docs" / "reproduction.md").read_text(encoding="utf-8"))
    assert report is not None, "docs/reproduction.md's header carries no code digest"
    data = committed()
    assert data["digest"] == report[0]
    assert data["manifest"] == report[1]


def test_every_check_over_http_as_committed(live_server):
    r = get(live_server)
    assert r.status_code == 200
    body = r.json()
    data = committed()
    assert body["file"] == REPORT_NAME and body["digest"] == data["digest"] and body["figure"] is None
    assert [c["claim"] for c in body["checks"]] == [c["claim"] for c in data["checks"]]
    assert body["checks"][0]["verdict"] in body["verdicts"]


def test_a_figures_checks_name_it_or_quote_its_statements(live_server):
    from sim.analysis import thesis_claims
    data = committed()
    body = get(live_server, {"figure": "Fig. 7.6A"}).json()
    got = body["checks"]
    assert got and body["figure"] == "Fig. 7.6A"
    quotes = {c.quote for c in thesis_claims.FIGURES["fig7_6_cfe_rmse_deg"].claims}
    for c in got:  # each names Fig. 7.6 (this panel or none) or quotes a statement drawn on Fig. 7.6A
        refs = [letters for num, letters in figures_named(f"{c['section']} {c['claim']}") if num == (7, 6)]
        assert c["quote"] in quotes or any(letters is None or "A" in letters for letters in refs), c["claim"]
    # The checks of the ε = 3° contour (the sentence the overlay quotes) are among them, and none of Fig. 7.6C's.
    eps = [c["claim"] for c in data["checks"] if c["quote"] == thesis_claims.EPSILON_3.quote]
    assert eps and set(eps) <= {c["claim"] for c in got}
    assert not any("Fig. 7.6C" in c["claim"] for c in got)
    whole = get(live_server, {"figure": "Fig. 7.6"}).json()
    assert {c["claim"] for c in got} < {c["claim"] for c in whole["checks"]}
    assert any("Fig. 7.6C" in c["claim"] for c in whole["checks"])


def test_a_figure_not_as_the_thesis_numbers_it_is_a_422_naming_the_field(live_server):
    r = get(live_server, {"figure": "seven"})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["query", "figure"]


def test_figure_references_with_panels_and_ranges():
    assert figures_named("sec. 6.2.1 (Figs. 6.2-6.3)") == [((6, 2), None), ((6, 3), None)]
    assert figures_named("Fig. 7.6E-F") == [((7, 6), {"E", "F"})]
    assert figures_named("best η_j (Fig. 6.6B/D)") == [((6, 6), {"B", "D"})]
    assert figures_named("sec. 7.2.3") == []


@pytest.mark.parametrize("content,why", [(None, "missing"), ("{not json", "damaged"),
                                        (json.dumps({"digest": "x", "checks": [{"claim": 1}]}), "damaged")])
def test_a_missing_or_damaged_file_is_a_503_naming_it(tmp_path, content, why):
    path = tmp_path / "reproduction.json"
    if content is not None:
        path.write_text(content, encoding="utf-8")
    with make_client(tmp_path / "data") as c:
        c.app.state.report_file = path
        r = c.get("/api/report/checks")
        assert r.status_code == 503
        assert r.json()["detail"].startswith(f"{REPORT_NAME} {why}")
        # Once the file is whole, it is read (once) and served.
        path.write_text(REPORT_FILE.read_text(encoding="utf-8"), encoding="utf-8")
        assert c.get("/api/report/checks").status_code == 200
        path.unlink()
        assert c.get("/api/report/checks").status_code == 200  # read once: kept
