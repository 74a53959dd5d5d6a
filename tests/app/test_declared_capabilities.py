"""What a model does is declared in its spec (fit, scale, live run, protocols, readings) and the
service asks it; the settings and sim.requests.Limits share one set of names, the live run's
bound among them (issue 30, items 1 and 2)."""

from __future__ import annotations

import dataclasses

import pytest

from app import viewer_live
from app.settings import RENAMED, Settings, get_settings
from sim import models
from sim.params import ParameterError
from sim.requests import Limits


def test_the_models_api_publishes_what_each_spec_declares(client):
    body = client.get("/api/models").json()
    by_name = {m["name"]: m for m in body["models"]}
    for name, spec in models.MODELS.items():
        m = by_name[name]
        assert m["fittable"] == (spec.fit is not None) and m["live"] == (spec.live is not None)
        assert m["protocols"] == list(spec.protocols) and m["readings"] == list(spec.readings)
        assert m["kind"] == spec.kind and m["scalable"] == (spec.scale is not None)
    assert body["protocols"] == [p for spec in models.MODELS.values() for p in spec.protocols]


def test_scale_takes_only_a_model_that_declares_one(client):
    unscalable = next(n for n, s in models.MODELS.items() if s.scale is None)
    r = client.post("/api/scale", json={"model": unscalable, "physical": {}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "model"]
    assert client.post("/api/scale", json={"physical": {}}).status_code == 422  # no model: no default to guess


@pytest.mark.parametrize("name", [n for n, s in models.MODELS.items() if s.scale is not None])
def test_scale_converts_by_the_models_own_scale(client, name):
    scale = models.get(name).scale
    physical = {k: i.default for k, i in scale.inputs.items()}
    got = client.post("/api/scale", json={"model": name, "physical": physical}).json()
    assert got["groups"] == pytest.approx(scale.to_groups(physical, "exact"), nan_ok=True)


def test_a_fit_fixes_only_what_the_fitted_model_declares(client):
    fit = models.declaring("fit").fit
    r = client.post("/api/fits", json={"trace_id": "none", "fixed": {"not_a_param": 1.0}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "fixed", "not_a_param"]
    assert all(name in r.text for name in fit.fixable)


def test_the_live_model_and_its_form_are_the_live_specs():
    spec = models.declaring("live")
    assert viewer_live.LIVE_MODEL == spec.name and viewer_live.LIVE_FORM == spec.live.form
    assert set(spec.live.form) <= set(spec.params)


def test_a_live_run_is_bounded_by_the_limits_max_live_s():
    spec = models.declaring("live")
    viewer_live.check_live_request({}, 2.0, Limits(max_live_s=2.0))
    with pytest.raises(ParameterError, match=r"\(0, 2\]") as e:
        viewer_live.check_live_request({}, 2.5, Limits(max_live_s=2.0))
    assert e.value.field == "duration"
    assert viewer_live.MAX_LIVE_S == get_settings().max_live_s == get_settings().limits.max_live_s
    with pytest.raises(ParameterError):
        viewer_live.check_live_request({"no_such_param": 1}, 1.0, Limits())
    assert spec.costly  # a live run is a costly model's: its own bound replaces max_duration_costly_s


def test_the_settings_carry_the_limits_names():
    s = Settings(max_duration_costly_s=7.0, max_costly_sweep_s=70.0, max_costly_run_steps=700.0,
                 max_costly_sweep_steps=7000.0, max_live_s=3.0)
    limits = s.limits
    shared = [f.name for f in dataclasses.fields(Limits) if f.name in Settings.model_fields]
    assert {"max_duration_costly_s", "max_costly_sweep_s", "max_costly_run_steps", "max_costly_sweep_steps",
            "max_live_s", "max_duration", "max_cells", "max_fit_steps"} <= set(shared)
    assert all(getattr(limits, n) == getattr(s, n) for n in shared)
    assert limits.max_live_s == 3.0 and limits.for_live().max_duration_costly_s == 3.0


def test_the_old_setting_names_still_set_the_new_ones(monkeypatch):
    assert Settings(max_duration_mujoco_s=0.5).max_duration_costly_s == 0.5
    for old, new in RENAMED.items():
        monkeypatch.setenv(f"IJL_{old.upper()}", "12.5")
        assert getattr(Settings(), new) == 12.5, old
        monkeypatch.setenv(f"IJL_{new.upper()}", "25")  # the new name wins
        assert getattr(Settings(), new) == 25.0, new
        monkeypatch.delenv(f"IJL_{old.upper()}")
        monkeypatch.delenv(f"IJL_{new.upper()}")
    assert Settings().max_duration_costly_s == Settings.model_fields["max_duration_costly_s"].default
