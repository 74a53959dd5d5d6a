"""Fig. 7.4's ramps: how the PD muscle controller approaches its targets, per joint."""

import numpy as np
import pytest

from sim.bodies import controller_tuning as T
from sim.bodies.controllers import PDMuscleController


def test_ramps_are_overdamped_and_a_p_controller_leaves_an_error_that_gain_shrinks():
    """Rest lengths (gain_scan's default), the body fixed, at alpha = 1: no joint overshoots by 1 % of its step and each
    settles within 50 ms of the ramp's end; the settled error of ThC and CFe falls as K_p rises
    (the muscles' viscosity dominates these light segments, so damping is never the limit)."""
    rows = T.gain_scan(kps=(4.0, 10.0, 25.0), kds=(0.02,))
    for _, _, row in rows:
        for r in row.values():
            assert r["overshoot_pct"] < 1.0 and r["settle_s"] < 0.05
    for joint in ("ThC", "CFe"):
        errors = [abs(row[joint]["error_deg"]) for _, _, row in rows]
        assert errors[0] > errors[1] > errors[2]


def test_feti_flexion_saturates_where_the_flexor_is_fully_active():
    """A flexion of 40 deg is out of reach at L_min/L_0 = 0.5: from K_p = 10 on the FeTi
    settles at the same angle, the flexor-side muscle fully active. A shorter L_min (the
    beetle's 0.3) lets the same gains pull further."""
    (_, _, low), (_, _, high) = T.gain_scan(kps=(10.0, 25.0), kds=(0.02,), lmin_ratio=0.5)
    assert abs(low["FeTi"]["error_deg"] - high["FeTi"]["error_deg"]) < 0.05 and high["FeTi"]["error_deg"] > 5.0
    (_, _, strong), = T.gain_scan(kps=(25.0,), kds=(0.02,), lmin_ratio=0.3)
    assert strong["FeTi"]["error_deg"] < high["FeTi"]["error_deg"] - 2.0
    from sim.bodies import beetle_engine
    from sim.bodies.beetle_body import BeetleParams
    c = PDMuscleController(kp_feti=25.0)
    r = beetle_engine.run([beetle_engine.Cell(body=BeetleParams(fixed_body=True, contact_exclusions="all_pairs"),
                                              gait=T.Ramp(2, -40.0), controller=c, lmin_ratio=0.5, printed=False)],
                          1.0)[0]
    assert np.isclose(r.activation[-1, T.R3, 2, 0], 1.0, atol=1e-3)  # (flexor side, extensor side)


@pytest.mark.slow
def test_the_tuning_procedure_reruns_to_the_committed_gains():
    """TUNED_KP is the procedure's output (docs/model.md §10): Fig. 7.4's ramps over the grid at
    the committed L_min/L_0 give back each length reading's committed gains."""
    from sim.bodies import beetle_engine
    from sim.bodies.controllers import TUNED_KP
    for convention, committed in TUNED_KP.items():
        got = T.tune(convention, lmin_ratio=beetle_engine.LMIN_RATIO, nthread=2)
        assert got.kp == committed, convention
        assert got.lmin_ratio == beetle_engine.LMIN_RATIO


def test_the_pick_takes_the_smallest_gain_within_the_band_per_joint():
    """The criterion per joint: settled error and overshoot within SETTLE_BAND of the step, settled
    before the final window; the smallest such K_p; none: the smallest error, ties to the smaller K_p."""
    band = T.SETTLE_BAND

    def resp(share, overshoot=0.0, settle=0.0, goal=1.0):
        return {"error_deg": -share * goal, "overshoot_pct": overshoot, "settle_s": settle}

    goals = T.GOALS_DEG

    def row(thc, cfe, feti):
        return {"ThC": {**thc, "error_deg": thc["error_deg"] * goals["ThC"]},
                "CFe": {**cfe, "error_deg": cfe["error_deg"] * goals["CFe"]},
                "FeTi": {**feti, "error_deg": feti["error_deg"] * abs(goals["FeTi"])}}

    rows = [(1.0, row(resp(3 * band), resp(1.5 * band), resp(0.5 * band))),
            (2.0, row(resp(0.9 * band, overshoot=300 * band), resp(0.99 * band), resp(0.1 * band))),
            (4.0, row(resp(0.5 * band, settle=5.0), resp(0.5 * band), resp(0.1 * band))),
            (8.0, row(resp(0.4 * band), resp(0.2 * band), resp(0.1 * band)))]
    kp, ok = T.pick(rows)
    assert kp == (8.0, 2.0, 1.0) and ok == (True, True, True)  # overshoot and late settling fail ThC at 2 and 4
    stuck = [(k, row(resp(5 * band), resp(5 * band - k * T.TIE_SHARE / 10), resp(9 * band / k))) for k in (1.0, 2.0, 4.0)]
    kp, ok = T.pick(stuck)
    assert ok == (False, False, False)
    assert kp == (1.0, 1.0, 4.0)  # equal errors (within TIE_SHARE) go to the smaller K_p
