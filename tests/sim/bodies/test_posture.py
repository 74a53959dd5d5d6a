"""The posture reading (docs/model.md §10, "The posture as a reading"): each criterion of the
solved posture, tested on it; our placement fails some of them (so the measures can fail);
re-solving reproduces the stored angles; the CLI echoes the reading."""

import json
import math

import numpy as np
import pytest

from sim.bodies import beetle, beetle_body as B, beetle_engine, posture as P
from sim.data import thesis
from sim.params import ParameterError

SOLVED = B.POSTURES["solved"]


@pytest.fixture(scope="module")
def model():
    return B.compile_model(B.BeetleParams(posture="solved", contact_exclusions="contralateral"))


@pytest.fixture(scope="module")
def values():
    return P.measure(SOLVED)


def test_1_the_thorax_centre_stands_at_the_thesis_height():
    """Sec. 7.2.3: 0.35 cm is 43.75 % of the torso's centre-of-mass height, so 0.8 cm; the
    solved posture is built there, level, every foot on the ground."""
    assert thesis.TORSO_COM_HEIGHT_CM == pytest.approx(0.8)
    assert thesis.BLOCK_HEIGHTS_CM[0] / thesis.TORSO_COM_HEIGHT_CM == pytest.approx(0.0125)
    p = B.BeetleParams(posture="solved")
    assert B.posture_of(p).height_cm == pytest.approx(0.8)
    for leg in B.LEGS:
        assert B.rest_points(leg, p)[3][2] == pytest.approx(-0.8, abs=1e-9)
    assert min(P.reach_cm(SOLVED.geometry).values()) >= 0
    # ours cannot stand there (the reading's reason)
    with pytest.raises(ParameterError, match="stand_height_cm"):
        B.compile_model(B.BeetleParams(posture="ours", stand_height_cm=0.8))


def test_2_the_body_weight_is_carried_passively_within_the_sag():
    """Sec. 4.7: passive support. 2 s with no activation: the thorax centre ends within
    [0.8 - 0.08, 0.8 + 0.01] cm, within 5 deg of level, on six feet."""
    run = beetle.simulate(B.BeetleParams(posture="solved"), gait=None, duration=P.SAG_STAND_S)
    h = thesis.TORSO_COM_HEIGHT_CM
    assert h - P.SAG_MAX_CM <= run.path[-1, 2] <= h + P.RISE_MAX_CM
    assert run.metrics["max_tilt_deg"] <= P.SAG_TILT_MAX_DEG
    assert run.stance[-1].all()


def test_3_no_self_contact_over_the_nominal_gait(model, values):
    """Sec. 4.7's contralateral exclusions: over 96 target poses of the 1.2 Hz gait, body held
    at 0.8 cm, every collidable pair is at least 0.02 cm apart and mj_forward finds no contact."""
    assert values["clearance_cm"] >= P.CLEARANCE_MIN_CM
    assert P.self_contacts(model, SOLVED.height_cm) == []


def test_3_the_measure_finds_our_placements_contacts():
    """Our placement at 0.42 cm: the hind femurs hit the abdomen in about half the poses (the
    walk's 47-49 %, platform notes), so the kinematic check can fail."""
    m = B.compile_model(B.BeetleParams(posture="ours", contact_exclusions="contralateral"))
    hits = P.self_contacts(m, 0.42)
    share = sum(1 for pair in hits if set(pair) == {"L3_femur", "abdomen"}) / P.GAIT_SAMPLES
    assert 0.3 < share < 0.7
    assert P.gait_clearance(m, 0.42)[0] < 0


def test_4_every_joint_inside_its_range(model, values):
    """Sec. 4.7's ranges (centred on the rest): every gait target 5 deg inside them, and the
    rest's interior angles at least half the range plus 5 deg (no fold through the parent)."""
    for leg in B.LEGS:
        pair = B.PAIRS[int(leg[1]) - 1]
        for joint in B.JOINTS:
            span = math.degrees(np.ptp(model.joint(f"{leg}_{joint}").range))
            assert span == pytest.approx(thesis.RANGE_DEG[pair][joint])
    assert values["range_margin_deg"] >= P.RANGE_MARGIN_DEG
    for pair, (cfe, feti) in values["interior_deg"].items():
        assert cfe >= thesis.RANGE_DEG[pair]["CFe"] / 2 + P.RANGE_MARGIN_DEG
        assert feti >= thesis.RANGE_DEG[pair]["FeTi"] / 2 + P.RANGE_MARGIN_DEG


def test_5_only_the_tibiae_touch_the_ground_at_rest(values):
    assert values["ground_cm"] >= P.GROUND_CLEARANCE_CM


def test_6_a_sprawl(values):
    """Fig. 4.5B in words: every foot outside the body's widest half-width, and the centre of
    mass inside each tripod's foot triangle by 0.05 cm."""
    assert values["foot_min_y_cm"] >= P.SPRAWL_MIN_Y_CM == pytest.approx(1.03 / 2)
    assert values["tripod_margin_cm"] >= P.TRIPOD_MARGIN_CM


def test_the_default_posture_is_the_rules_and_each_stands_at_its_height():
    """The default is the rule's (docs/model.md 7q, the rule over whole sets): the solved posture."""
    p = B.BeetleParams()
    assert p.posture == "solved" and B.posture_of(p).height_cm == pytest.approx(thesis.TORSO_COM_HEIGHT_CM)
    assert B.posture_of(B.BeetleParams(posture="ours")).height_cm == pytest.approx(0.42)
    assert B.posture_of(B.BeetleParams(stand_height_cm=0.4)).height_cm == 0.4
    with pytest.raises(ParameterError, match="posture"):
        B.BeetleParams(posture="thesis")


def test_the_cli_echoes_the_posture(capsys):
    """`python -m sim simulate beetle --set posture=solved --format json` echoes the reading."""
    from sim.tools import cli
    assert cli.main(["simulate", "beetle", "--set", "posture=solved", "--duration", "0.02", "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["params"]["posture"] == "solved" and out["request"]["params"]["posture"] == "solved"
    assert out["params"]["stand_height_cm"] is None


@pytest.mark.slow
def test_re_solving_reproduces_the_stored_posture():
    """python -m sim.tools.solve_posture's solve gives the stored angles within 0.5 deg."""
    again = P.solve()
    for pair in B.PAIRS:
        a, b = again.geometry[pair], SOLVED.geometry[pair]
        for k in ("yaw_deg", "coxa_down_deg", "femur_up_deg"):
            assert getattr(a, k) == pytest.approx(getattr(b, k), abs=0.5)


def test_a_batch_of_both_postures_equals_their_single_runs():
    """Each simulation of a batch starts from its own model's pose: the solved posture stands
    0.38 cm higher than ours, and batched behind ours it once started with its legs in the ground."""
    cells = [{"f_hz": 1.2, "posture": "ours"}, {"f_hz": 1.2, "posture": "solved"}]
    batched = beetle_engine.run([beetle.cell_of(c) for c in cells], 0.3)
    for c, b in zip(cells, batched):
        (single,) = beetle_engine.run([beetle.cell_of(c)], 0.3)
        np.testing.assert_array_equal(b.q_deg, single.q_deg)
        np.testing.assert_array_equal(b.path, single.path)
    assert batched[1].path[0, 2] > batched[0].path[0, 2] + 0.3
