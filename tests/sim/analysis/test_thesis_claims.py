"""The thesis's claims: every name a claim uses is a parameter or metric of its preset's model,
every claim quotes a sentence with its section, and claims are found by a map's
axes and metric."""

import pytest

from sim import models
from sim.analysis import presets
from sim.analysis.thesis_claims import FIGURES, Contour, Line, Point, Region, claims_on, figure_of


def test_every_entry_is_a_preset():
    assert set(FIGURES) <= set(presets.PRESETS)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_claims_name_the_presets_own_parameters_and_metrics(name):
    spec = presets.PRESETS[name]
    model = models.MODELS[spec.model]
    params = set(model.params) | {p for k in model.stimuli for p in model.stimulus_infos(k)}
    metrics = {m.name for m in model.metrics}
    fig = FIGURES[name]
    assert fig.figure.startswith("Fig. ") and fig.caption
    for c in fig.claims:
        assert c.quote.endswith(".") and c.section.startswith("sec. ")
        if isinstance(c, Contour):
            assert c.metric in metrics
        else:
            assert c.names() <= params, (c.label, c.names() - params)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_every_claim_of_a_preset_is_drawn_on_its_own_map(name):
    """A claim written for a preset must be showable on it (axes match, or the metric is the
    map's or one its cells record besides)."""
    spec = presets.PRESETS[name]
    axes = [a.name for a in spec.axes]
    from sim.analysis.sweeps.runner import extra_metrics
    shown = claims_on(name, axes, {spec.metric, *extra_metrics(spec)})
    assert shown == list(FIGURES[name].claims)


def test_the_claims_the_issue_names_are_there():
    b = {type(c): c for c in FIGURES["fig6_4B"].claims}
    assert b[Line].param == "eta_j" and b[Line].value == 10 and "approximately constant" in b[Line].quote
    assert b[Point].at["eta_a"] == 1000
    roi = next(c for c in FIGURES["fig7_6_mean_speed_cm_s"].claims if isinstance(c, Region))
    assert roi.bounds == {"f_hz": (0.8, 2.0), "S_mass": (1.0, 10.0)}
    eps = next(c for c in FIGURES["fig7_6_cfe_rmse_deg"].claims if isinstance(c, Contour))
    assert (eps.metric, eps.level) == ("cfe_rmse_deg", 3.0)
    circles = [c for c in FIGURES["fig6_5_mu_c5"].claims if isinstance(c, Point)]
    assert [(c.at["eta_a"], c.at["eta_j"]) for c in circles] == [(100, 0.1), (100, 10), (1, 10)]


def test_claims_follow_the_axes():
    assert [c.label for c in claims_on("fig6_4B", ["eta_a", "eta_j"], "theta_p2p")] == \
        [c.label for c in FIGURES["fig6_4B"].claims]
    # The line at eta_j = 10 needs eta_j on an axis; the star needs both axes among its names.
    assert claims_on("fig6_4B", ["eta_a", "J_hat"], "theta_p2p") == []
    assert [type(c) for c in claims_on("fig6_4D", ["eta_j", "f_hat"], "theta_p2p")] == [Point]


def test_a_preset_without_an_entry_takes_its_title():
    f = figure_of("no_such", "Fig. 7.3B: θ_p2p over η_a × η_j")
    assert (f.figure, f.caption, f.claims) == ("Fig. 7.3B", "θ_p2p over η_a × η_j", ())
