"""The fixed-body optimiser (sec. 7.2.2), its stored profile and the open-loop drive that
the Fig. 7.3 C-D maps use."""

import numpy as np
import pytest

from sim.bodies import beetle, fixed_body
from sim.bodies.beetle_body import BeetleParams, LEGS
from sim.data import profile_at


def test_periodic_interpolation_hits_the_knots_and_wraps():
    knots = np.array([[0.0, 1.0, 0.5, 0.2]])
    phases = np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.25, -0.75, 0.125, 0.875])
    got = profile_at(knots[0], phases)
    assert got == pytest.approx([0.0, 1.0, 0.5, 0.2, 0.0, 1.0, 1.0, 0.5, 0.1])


def test_the_right_legs_profile_is_the_left_legs_half_a_stride_later():
    knots = np.random.default_rng(1).random((3, 2, 2, 6))
    prof = fixed_body.profile_function(knots, 1.2)
    half = 0.5 / 1.2
    for t in (0.0, 0.13, 0.61):
        a, b = prof(t), prof(t + half)
        for pair in range(3):
            left, right = LEGS.index(f"L{pair + 1}"), LEGS.index(f"R{pair + 1}")
            assert b[right] == pytest.approx(a[left]) and not np.any(a[:, 0])  # ThC never driven


@pytest.mark.slow
def test_batched_optimiser_lowers_the_tracking_error():
    """nevergrad's OnePlusOne, four candidates per MuJoCo batch, finds CFe/FeTi profiles that
    track the tripod targets better than the initial constant profile."""
    fit = fixed_body.optimise(budget=24, knots=4, strides=1.5, seed=0, batch=4)
    assert fit.best_rmse_deg < fit.initial_rmse_deg - 0.2
    assert len(fit.history) == 24 and fit.knots.shape == (3, 2, 2, 4)
    assert np.all((fit.knots >= 0) & (fit.knots <= 1))


@pytest.mark.parametrize("lengths", ["rest", "printed"])
def test_the_stored_profile_tracks_as_well_as_its_file_says(lengths):
    """Each shipped profile is what the optimiser found under its readings: re-simulated, it
    gives the tracking error recorded with it, far below the initial guess's."""
    s = fixed_body.stored_profile(lengths)
    readings = fixed_body.PROFILE_READINGS[lengths]
    assert s.settings.get("readings", fixed_body.PROFILE_READINGS["rest"]) == readings
    gait = fixed_body.TARGETS
    assert s.settings["targets"] == gait.as_dict()
    assert s.f_hz == gait.f_hz and s.knots.shape == (3, 2, 2, s.settings["knots"])
    rmse = fixed_body.tracking_rmse([s.knots], gait, s.settings["strides"] / gait.f_hz, 0.5 / gait.f_hz,
                                    BeetleParams(fixed_body=True, lock_thc=True,
                                                 contact_exclusions=readings["contact_exclusions"],
                                                 posture=readings["posture"]),
                                    printed=readings["length_convention"] == "printed")[0]
    assert rmse == pytest.approx(s.best_rmse_deg, rel=1e-3)
    assert rmse < 0.5 * s.initial_rmse_deg


def test_profile_drive_moves_only_the_limbs_joints():
    """drive=profile, fixed body: limb=feti locks the CFe (Fig. 7.3C), cfe_feti moves both (7.3D)."""
    rh = LEGS.index("R3")
    feti = beetle.run_flat({"mode": "fixed", "drive": "profile", "limb": "feti"}, 2.0)
    both = beetle.run_flat({"mode": "fixed", "drive": "profile", "limb": "cfe_feti"}, 2.0)
    steady = feti.t > 1.0
    assert np.ptp(feti.q_deg[steady, rh, 1]) < 0.5 < 3.0 < feti.metrics["feti_p2p_deg"]
    assert np.ptp(both.q_deg[steady, rh, 1]) > 10.0
    assert np.ptp(feti.q_deg[steady, :, 0]) < 0.5  # ThC locked
