"""The MuJoCo models' structural readings (docs/model.md 7q): under each, the extensor extends
under positive activation and its velocity term dissipates; a batch equals its single runs;
replicates of one cell differ and a sweep's value is their median; each switch does what its
words say."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.analysis.sweeps import Axis, SweepSpec, run_sweep
from sim.bodies import beetle, beetle_body, beetle_engine, locust
from sim.bodies.beetle_body import BeetleParams, total_mass
from sim.bodies.locust import LocustFeTi
from sim.params import ParameterError

CONVENTIONS = ("rest", "printed")


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_the_locust_extensor_extends_and_its_velocity_term_dissipates(convention):
    p = LocustFeTi.table_5_3()
    printed = convention == "printed"
    for theta in np.radians([60.0, 90.0, 120.0]):
        still = locust.extensor_torque(p, theta, 0.0, 0.5, 0.5, math.pi / 2, printed)
        moving = locust.extensor_torque(p, theta, 1.0, 0.5, 0.5, math.pi / 2, printed)
        assert moving < still  # -dT/domega > 0
    assert locust.extensor_torque(p, math.pi / 2, 0.0, 0.5, 0.5, math.pi / 2, printed) > 0.0
    assert locust.extensor_torque(p, math.pi / 2, 0.0, 0.0, 0.5, math.pi / 2, printed) == 0.0


def _extensor_side_profile(t):
    """Every joint's extensor-side MTU at 0.5, the flexor side off."""
    out = np.zeros((6, 3, 2))
    out[..., 1] = 0.5
    return out


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_the_beetle_extensor_side_extends_every_joint(convention):
    """Fixed body, prescribed activations: the extensor-side muscles (protractor, levator,
    extensor) move every joint in the positive direction under both readings."""
    cell = beetle_engine.Cell(body=BeetleParams(fixed_body=True), gait=None, profile=_extensor_side_profile,
                              printed=convention == "printed")
    run = beetle_engine.run([cell], 0.3)[0]
    assert np.all(run.q_deg[-1] > run.q_deg[0] + 1.0)


@pytest.mark.slow
def test_a_batch_of_readings_equals_its_single_runs():
    # 1 s as asked (min_steady_strides 0: the walks' metrics are not the point here)
    cells = [{"f_hz": 1.2, "length_convention": c, "S_m_unit": u, "min_steady_strides": 0}
             for c in CONVENTIONS for u in ("dyn_cm", "mN_mm")]
    together = beetle.run_records(cells, 1.0, nthread=2)
    for c, t in zip(cells, together):
        alone = beetle.run_records([c], 1.0)[0]
        assert alone["cfe_rmse_deg"] == t["cfe_rmse_deg"] and alone["forward_distance_cm"] == t["forward_distance_cm"]


@pytest.mark.slow
def test_replicates_differ_and_a_sweep_reports_their_median():
    spec = SweepSpec(model="beetle", axes=(Axis(name="f_hz", start=1.2, stop=1.2, count=1, scale="linear"),),
                     metric="forward_distance_cm", fixed={"terrain": "flat"}, duration=3.0, replicates=3)
    res = run_sweep(spec, workers=2)
    singles = [r["forward_distance_cm"] for r in beetle.run_records(
        [{"f_hz": 1.2, "terrain": "flat", "replicate": k} for k in range(3)], 3.0, nthread=2)]
    assert len(set(singles)) == 3  # a 1e-6 rad nudge is enough to change a chaotic walk
    assert res.values.ravel()[0] == pytest.approx(np.median(singles), abs=1e-12)
    assert res.extra["forward_distance_cm_min"].ravel()[0] == pytest.approx(min(singles), abs=1e-12)
    assert res.extra["forward_distance_cm_max"].ravel()[0] == pytest.approx(max(singles), abs=1e-12)


def test_replicates_need_a_replicate_parameter():
    with pytest.raises(ParameterError, match="replicates"):
        SweepSpec(model="antagonistic", axes=(Axis(name="eta_a", start=1, stop=10, count=2),), metric="theta_final",
                  replicates=3)


def test_the_switches_do_what_their_words_say():
    assert beetle.cell_of({"S_m_unit": "mN_mm"}).s_m_scale == 10.0 and beetle.cell_of({}).s_m_scale == 1.0
    assert not beetle.cell_of({"length_convention": "rest"}).printed and beetle.cell_of({}).printed
    one = total_mass(BeetleParams())
    assert total_mass(BeetleParams(S_mass=3.0, mass_scaling="body_weight")) == pytest.approx(3.0 * one)
    assert total_mass(BeetleParams(S_mass=3.0, mass_scaling="trunk")) < 3.0 * one  # the legs are not scaled
    excluded = beetle_body.compile_model(BeetleParams(contact_exclusions="contralateral")).nexclude
    assert excluded == beetle_body.compile_model(BeetleParams(contact_exclusions="all_pairs")).nexclude + 3 ** 4
    with pytest.raises(ParameterError, match="stand_height_cm"):
        beetle_body.compile_model(BeetleParams(posture="ours", stand_height_cm=0.8))


def test_the_gains_follow_the_length_reading_unless_set():
    from sim.bodies.controllers import TUNED_KP, PDMuscleController
    c = PDMuscleController()
    assert c.proportional("printed") == TUNED_KP["printed"] and c.proportional("rest") == TUNED_KP["rest"]
    assert PDMuscleController(kp_cfe=9.0).proportional("printed") == (TUNED_KP["printed"][0], 9.0,
                                                                      TUNED_KP["printed"][2])


@pytest.mark.slow
def test_the_printed_default_walks_a_tripod_upright():
    """The default readings (printed lengths, contralateral exclusions) at 1.2 Hz with the 5 %
    band's gains (2/rad, docs/model.md §10: with the tuning procedure's 4/5/4 this body leans beyond 30 deg): a
    tripod-like gait, the body within 30 deg of level, the CFe amplitude near its target. With
    every body pair excluded from contact the printed lengths also track within 3 deg RMSE;
    with contralateral exclusions the ipsilateral legs touch and the error grows
    (docs/model.md 7q). Our placement (posture "ours"): the solved default's front feet stay up
    while it walks, and it has no self-contact to make the error grow (docs/model.md §10)."""
    kp = {"kp_thc": 2.0, "kp_cfe": 2.0, "kp_feti": 2.0, "posture": "ours"}
    walks = beetle.run_records([{"f_hz": 1.2, **kp}, {"f_hz": 1.2, "contact_exclusions": "all_pairs", **kp}], 6.0,
                               nthread=2)
    m, alone = walks
    assert m["tripod_index"] > 0.9 and all(0.3 < d < 0.8 for d in m["duty_factor"].values())
    assert m["max_tilt_deg"] < 30.0 and 0.9 <= m["p2p_ratio"] <= 1.1 and m["forward_distance_cm"] > 0
    assert alone["cfe_rmse_deg"] < 3.0 < m["cfe_rmse_deg"]
