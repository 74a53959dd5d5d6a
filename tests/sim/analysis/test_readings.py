"""The ambiguity switches name parameters the models declare, with valid choices."""

import pytest

from sim import models
from sim.analysis import presets, readings
from sim.analysis.sweeps import SweepSpec
from sim.params import ParameterError


def declared(reading):
    out = []
    for m in models.MODELS.values():
        infos = m.params if reading.where == "params" else \
            {n: i for k in m.stimuli for n, i in m.stimulus_infos(k).items()}
        if reading.param in infos:
            out.append((m, infos[reading.param]))
    return out


@pytest.mark.parametrize("reading", [r for r in readings.READINGS if r.param], ids=lambda r: r.name)
def test_a_switch_names_a_declared_parameter_and_its_choices_are_valid(reading):
    found = declared(reading)
    assert found, f"{reading.param} is no parameter of any model"
    for _, info in found:
        for c in reading.choices:
            if info.kind == "choice":
                assert c in info.choices
            else:
                assert info.lo <= c <= info.hi
    assert len(set(reading.choices)) >= 2 and reading.why and reading.doc.startswith("docs/model.md")


@pytest.mark.parametrize("reading", readings.READINGS, ids=lambda r: r.name)
def test_a_reading_names_the_existing_models_it_concerns(reading):
    named = reading.public()["models"]
    assert named and set(named) <= set(models.MODELS)
    if reading.param is not None:  # a parameter's reading: the models that declare it, no list of its own
        assert named == [m.name for m, _ in declared(reading)]
    else:  # no parameter: the models that list it (ModelSpec.readings)
        assert named == [n for n, spec in models.MODELS.items() if reading.name in spec.readings]


def test_a_model_lists_only_declared_readings():
    for spec in models.MODELS.values():
        assert set(spec.readings) <= set(readings.BY_NAME), spec.name  # a name that is no reading is a typo


def test_sigma_in_eq_4_13_concerns_the_models_built_on_that_force():
    r = readings.BY_NAME["σ in eq. 4.13"]
    assert [n for n, spec in models.MODELS.items() if r.concerns(spec)] == ["antagonistic", "locust_joint", "beetle"]


def test_a_printed_choice_is_one_of_the_readings_choices():
    with pytest.raises(ValueError, match="printed"):
        readings.Reading(name="x", param="lmin_ratio", choices=(0.5, 0.1), printed=0.3, equation="eq. 1", why="w",
                         doc="docs/model.md 7b")


def test_the_standing_heights_are_the_postures_declared_heights():
    """The posture reading's words take the two heights from their one declaration."""
    from sim.bodies.beetle_body import POSTURES
    from sim.data.thesis import TORSO_COM_HEIGHT_CM
    why = readings.BY_NAME["posture"].why
    assert f"stands at {POSTURES['ours'].height_cm:g} cm" in why
    assert POSTURES["solved"].height_cm == TORSO_COM_HEIGHT_CM and f"{TORSO_COM_HEIGHT_CM:g} cm" in why


def test_a_reading_without_a_parameter_is_listed_but_not_switchable():
    r = next(r for r in readings.READINGS if r.param is None)
    assert r.public()["switchable"] is False
    with pytest.raises(ValueError):
        readings.apply({}, r, r.choices[0])


def _preset_for(reading) -> str:
    """Fig. 6.4B for the joints' readings; Fig. 7.6A for those only the beetle has."""
    return "fig6_4B" if reading.param in models.MODELS["antagonistic"].params or reading.where == "stimulus" \
        else "fig7_6_cfe_rmse_deg"


@pytest.mark.parametrize("reading", [r for r in readings.READINGS if r.param], ids=lambda r: r.name)
def test_applying_a_choice_to_a_preset_gives_a_valid_sweep_that_differs_only_there(reading):
    spec = presets.PRESETS[_preset_for(reading)]
    m = models.MODELS[spec.model]
    stim = {k: set(m.stimulus_infos(k)) for k in m.stimuli}
    assert readings.applies(reading, set(m.params), spec.stimulus.get("kind"), stim, {a.name for a in spec.axes})
    d = spec.to_dict()
    for choice in reading.choices:
        out = readings.apply(d, reading, choice)
        SweepSpec.from_dict(out)  # validates
        where = out["fixed"] if reading.where == "params" else out["stimulus"]
        assert where[reading.param] == choice
        assert {k: v for k, v in out.items() if k not in ("fixed", "stimulus")} == \
            {k: v for k, v in d.items() if k not in ("fixed", "stimulus")}


def test_a_swept_parameter_cannot_be_switched():
    r = readings.BY_NAME["L_min/L_0"]
    assert not readings.applies(r, {"lmin_ratio"}, None, {}, {"lmin_ratio"})
    assert not readings.applies(r, {"eta_a"}, None, {}, set())


def test_a_bad_choice_is_refused_by_the_spec():
    r = readings.BY_NAME["L_min/L_0"]
    with pytest.raises(ParameterError):
        SweepSpec.from_dict(readings.apply(presets.PRESETS["fig6_4B"].to_dict(), r, 2.0))


def test_the_beetles_readings_are_the_declared_ones_with_a_printed_choice():
    """The report's rule takes the readings from READINGS: each (parameter, printed, other)."""
    from sim.analysis.report.readings import AS_PRINTED, BEETLE_READINGS
    beetle = models.MODELS["beetle"]
    want = [r for r in readings.READINGS if r.printed is not None and r.param in beetle.params]
    assert [(r.param, r.printed, r.choices[0]) for r in want] == list(BEETLE_READINGS)
    assert all(AS_PRINTED[p] == printed != other for p, printed, other in BEETLE_READINGS)
