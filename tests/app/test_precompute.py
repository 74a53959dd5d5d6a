"""At start-up the server computes the cheap thesis maps the store lacks, in the background;
the setting turns it off (every other test runs with it off)."""

import pytest

from app.polling import wait_for
from app.precompute import Precompute, cheap_presets
from sim import models
from sim.analysis import presets, thesis_claims
from tests.app.conftest import make_client


def test_cheap_presets_are_the_nondimensional_ones_reference_first():
    names = cheap_presets()
    assert names[0] == thesis_claims.REFERENCE
    assert set(names) == {n for n, s in presets.PRESETS.items() if models.MODELS[s.model].kind == "nondimensional"}


@pytest.mark.slow
def test_off_in_tests_and_by_the_setting(tmp_path):
    with make_client(tmp_path) as c:
        assert c.app.state.precompute is None
        assert all(i["status"] is None for i in c.get("/api/gallery").json()["items"])


@pytest.mark.slow
def test_on_it_computes_the_reference_map_then_the_next_and_skips_what_the_store_has(tmp_path):
    first, second = cheap_presets()[:2]
    with make_client(tmp_path, precompute=True) as c:
        status = lambda: {i["name"]: i["status"] for i in c.get("/api/gallery").json()["items"]}  # noqa: E731
        wait_for(status, 300, 0.2, "the first two cheap maps", until=lambda s: s[first] == s[second] == "done")
        mujoco = [n for n, s in presets.PRESETS.items() if models.MODELS[s.model].kind == "mujoco"]
        assert all(status()[n] is None for n in mujoco)  # MuJoCo maps compute on demand only
        c.app.state.precompute.close()
    with make_client(tmp_path) as c:  # a restart: the store has both, nothing is submitted again
        again = Precompute(c.app.state.jobs, names=[first, second])
        again._thread.join(timeout=30)
        assert not again._thread.is_alive() and again.submitted == []
