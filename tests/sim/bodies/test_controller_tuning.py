"""Fig. 7.4's ramps: how the PD muscle controller approaches its targets, per joint."""

import numpy as np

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
