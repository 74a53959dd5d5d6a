"""The report's criteria give a "partly" only where a stated part of the thesis's claim holds:
each criterion function on synthetic replicates."""

from sim.analysis.report import chapter7 as ch7
from sim.analysis.report.fig7_3 import HIGHER_DEG, d_verdict
from sim.analysis.report.fig7_8 import traverses_not_straight
from sim.analysis.report.readings import ramp_verdict
from sim.analysis.report.replicates import Spread, Walks
from sim.analysis.report.rows import verdict_of_claim

NOT, PARTLY, YES = "not reproduced", "partly reproduced", "reproduced"


def S(*v):
    return Spread(tuple(float(x) for x in v))


def test_a_claim_whose_condition_fails_is_not_reproduced_whatever_its_qualifiers():
    assert verdict_of_claim(False, [True, True]) == NOT
    assert verdict_of_claim(True, [True, False]) == PARTLY
    assert verdict_of_claim(True, [True, True]) == YES


def test_a_path_drifting_left_in_4_of_5_replicates_does_not_tilt_slightly_right():
    left = S(2.6, 1.0, 5.4, 3.0, -3.9)  # + is left
    assert ch7.tilt_right_verdict(left, S(-12, 3, 8, -5, -31)) == NOT  # slight, but to the left
    right = S(-2.6, -1.0, -5.4, -3.0, 3.9)
    assert ch7.tilt_right_verdict(right, S(-12, 3, 8, -5, -10)) == YES
    assert ch7.tilt_right_verdict(right, S(-60, -70, 8, -50, -40)) == PARTLY  # right, not slightly


def test_tracking_needs_eps_or_p2p_and_an_upright_body_is_no_part_of_it():
    upright = S(18, 15, 28, 16, 17)
    assert ch7.tracking_verdict(S(3.85, 3.85, 3.85, 3.85, 3.85), S(.83, .82, .84, .83, .83), upright) == NOT
    assert ch7.tracking_verdict(S(5.5, 5.5, 5.5, 5.5, 5.5), S(.95, .94, .96, .95, .95), upright) == PARTLY
    assert ch7.tracking_verdict(S(2, 2, 2, 2, 2), S(1, 1, 1, 1, 1), upright) == YES
    assert ch7.tracking_verdict(S(2, 2, 2, 2, 2), S(1, 1, 1, 1, 1), S(90, 120, 180, 95, 100)) == NOT


def test_the_blue_cross_must_be_the_straightest_before_the_trends_count():
    e = ((1.0, 1.0), (4.0, 1.0), (6.0, 1.0), (8.0, 1.0))
    f = ((1.0, 1.0), (1.0, 5.0), (1.0, 10.0), (1.0, 20.0))
    # the printed lengths' medians: the cross is the least straight of E, F falls with S_mass
    st = {(1.0, 1.0): S(.50), (4.0, 1.0): S(.84), (6.0, 1.0): S(.73), (8.0, 1.0): S(.70),
          (1.0, 5.0): S(.30), (1.0, 10.0): S(.33), (1.0, 20.0): S(.20)}
    assert ch7.paths_verdict(st, (1.0, 1.0), e, f) == NOT
    falling = {**st, (1.0, 1.0): S(.95), (4.0, 1.0): S(.60), (6.0, 1.0): S(.50), (8.0, 1.0): S(.40),
               (1.0, 10.0): S(.25)}
    assert ch7.paths_verdict(falling, (1.0, 1.0), e, f) == YES
    # the cross straightest, but beyond it E's paths straighten as f rises
    assert ch7.paths_verdict({**falling, (4.0, 1.0): S(.4), (8.0, 1.0): S(.9)}, (1.0, 1.0), e, f) == PARTLY


def test_a_rise_above_3_hz_from_an_inaccurate_baseline_is_only_partly():
    eps = {1.0: S(6.89, 6.89), 3.0: S(8.64, 8.64), 5.0: S(10.29, 10.29), 8.0: S(11.49, 11.49)}
    assert ch7.rise_verdict(eps, 3.0) == PARTLY
    assert ch7.rise_verdict({**eps, 1.0: S(1.0, 1.1), 3.0: S(2.0, 2.2)}, 3.0) == YES
    flat = {1.0: S(1.0, 1.1), 3.0: S(2.0, 2.1), 5.0: S(1.5, 1.6), 8.0: S(2.5, 2.6)}
    assert ch7.rise_verdict(flat, 3.0) == NOT  # accurate, but it does not rise above 3 Hz


def _walks(d_fwd, tilt, heading):
    return Walks(tuple({"forward_distance_cm": d, "max_tilt_deg": t, "heading_drift_deg": h}
                       for d, t, h in zip(d_fwd, tilt, heading)))


def test_a_walk_ending_on_its_back_does_not_traverse_however_it_turns():
    base = _walks([3, 1, 4.6, 0.9, 3], [20] * 5, [-15, -87, 88, 10, -20])
    on_back = _walks([9.6, -3.8, -6.0, 5.0, 8.0], [180] * 5, [346, -1458, 927, 500, 600])
    assert traverses_not_straight(on_back, base) == NOT
    turning = _walks([5, 6, 7, 5.5, 6.5], [25] * 5, [200, 250, -300, 220, 260])
    assert traverses_not_straight(turning, base) == YES
    straight = _walks([5, 6, 7, 5.5, 6.5], [25] * 5, [1, 2, -3, 2, 1])
    assert traverses_not_straight(straight, base) == PARTLY


def test_fig_7_3d_needs_more_p2p_at_low_eta_a_not_just_cs_structure():
    assert d_verdict(1.00, 0.2) == NOT  # D is C: the free CFe changes nothing
    assert d_verdict(0.95, HIGHER_DEG + 0.5) == YES
    assert d_verdict(0.3, HIGHER_DEG + 0.5) == PARTLY


def test_a_ramp_band_that_chose_the_gains_gives_at_most_partly():
    assert ramp_verdict(True, True, gains_from_the_band=True) == PARTLY
    assert ramp_verdict(True, True, gains_from_the_band=False) == YES
    assert ramp_verdict(False, True, gains_from_the_band=True) == NOT


def test_fastest_at_8_to_10_hz_in_half_the_columns_is_partly():
    from sim.analysis.report.rows import share
    assert share(5, 10) == PARTLY and share(6, 10) == YES and share(0, 10) == NOT
