"""The whole-body dung beetle (level 4): model checks, passive standing, tripod walking on flat
and uneven ground, PD tracking."""

import math

import mujoco
import numpy as np
import pytest

from sim.bodies import beetle, beetle_body as B
from sim.bodies.controllers import PDMuscleController, TripodGait

BODY_LENGTH_CM = 1.41  # thorax 0.51 + abdomen 0.90 (Table 4.2)
#: The walking tests' controller: the gains of the 5 % band (2/rad, docs/model.md §10), with which
#: the default body walks. With the tuning procedure's gains (TUNED_KP, 2 % band) it leans beyond
#: 30 deg at 1.2 Hz (issue 27, recorded in docs/model.md §10); these tests are of the walk's mechanics.
WALKING = PDMuscleController(kp_thc=2.0, kp_cfe=2.0, kp_feti=2.0)


@pytest.fixture(scope="module")
def walk():
    return beetle.simulate(controller=WALKING, duration=10.0)


def test_compiles_and_steps_under_random_activations_without_warnings():
    """Two seconds of seeded random muscle activations raise no MuJoCo warning."""
    rng = np.random.default_rng(0)
    profile = lambda t: rng.uniform(0, 1, size=(6, 3, 2))  # noqa: E731  (new values every step)
    run = beetle.simulate(gait=None, duration=2.0, activation_profile=profile)
    assert run.warnings == 0
    assert np.all(np.isfinite(run.path))


def test_all_segments_scales_every_body_s_mass_times():
    """mass_scaling="all_segments": each of the 20 bodies' mass and principal inertia is S_mass
    times the S_mass = 1 model's (legs included), and the total is S_mass times Table 4.2's sum."""
    from sim.data.thesis import TABLE_4_2_BODY, TABLE_4_2_LEGS
    table_sum = (TABLE_4_2_BODY["thorax"][3] + TABLE_4_2_BODY["abdomen"][3]
                 + 2 * sum(m for segs in TABLE_4_2_LEGS.values() for _, _, m in segs))
    one = B.compile_model(B.BeetleParams(mass_scaling="all_segments"))
    for s_mass in (0.5, 3.0, 10.0):
        p = B.BeetleParams(S_mass=s_mass, mass_scaling="all_segments")
        m = B.compile_model(p)
        assert m.nbody == one.nbody
        np.testing.assert_allclose(m.body_mass[1:], s_mass * one.body_mass[1:], rtol=1e-12)
        np.testing.assert_allclose(m.body_inertia[1:], s_mass * one.body_inertia[1:], rtol=1e-9)
        assert m.body_mass.sum() == pytest.approx(s_mass * table_sum, rel=1e-12)
        assert B.total_mass(p) == pytest.approx(s_mass * table_sum, rel=1e-12)
    legs = [i for i in range(1, one.nbody) if one.body(i).name not in ("thorax", "abdomen")]
    trunk_only = B.compile_model(B.BeetleParams(S_mass=3.0, mass_scaling="body_weight"))
    np.testing.assert_array_equal(trunk_only.body_mass[legs], one.body_mass[legs])  # the other readings leave the legs


def test_model_structure_and_total_mass():
    """20 bodies, 18 hinges with their ranges, 18 motors; mass is Table 4.2's sum (S_mass scales the body)."""
    m = B.compile_model()
    assert m.nbody == 21 and m.nu == 18 and m.njnt == 19  # world + 20 bodies; free joint + 18 hinges
    assert m.body_mass.sum() == pytest.approx(0.0906, abs=1e-9)
    assert B.compile_model(B.BeetleParams(S_mass=3.0, mass_scaling="trunk")).body_mass.sum() == pytest.approx(
        0.0906 + 2 * (0.0238 + 0.0304), abs=1e-9)
    assert B.compile_model(B.BeetleParams(S_mass=3.0)).body_mass.sum() == pytest.approx(3 * 0.0906, abs=1e-9)
    assert math.degrees(np.ptp(m.joint("R3_ThC").range)) == pytest.approx(160.0)
    assert math.degrees(np.ptp(m.joint("L1_ThC").range)) == pytest.approx(95.0)
    assert math.degrees(np.ptp(m.joint("L2_CFe").range)) == pytest.approx(90.0)
    assert math.degrees(np.ptp(m.joint("R1_FeTi").range)) == pytest.approx(170.0)
    assert m.jnt_stiffness[m.joint("R3_CFe").id] == pytest.approx(70.0)  # 7.0 mN mm/rad
    assert m.opt.noslip_iterations == 3 and m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert m.opt.timestep == 1e-3 and m.opt.gravity[2] == -981.0
    assert "<mujoco" in B.to_mjcf()


def test_passive_standing_holds_the_body_up():
    """With no activation the beetle stands on its passive joints for 5 s (sec. 7.2.1): the
    thorax stays above 0.3 cm and barely moves."""
    run = beetle.simulate(gait=None, duration=5.0)
    assert run.metrics["min_thorax_height_cm"] > 0.3
    assert np.linalg.norm(run.path[-1, :2] - run.path[0, :2]) < 0.2
    assert run.stance[-1].all()  # all six feet on the ground


def test_walks_forward_on_flat_ground(walk):
    """At 1.2 Hz it covers at least three body lengths in 10 s and stays upright."""
    assert walk.metrics["forward_distance_cm"] > 3 * BODY_LENGTH_CM
    assert walk.metrics["max_tilt_deg"] < 30.0
    assert walk.metrics["min_thorax_height_cm"] > 0.2
    assert walk.warnings == 0


def test_tripod_contact_pattern():
    """Stance phases: L1, R2, L3 move together and in anti-phase with R1, L2, R3. Our placement
    (posture "ours"): the solved default's front feet do not reach the ground while it walks
    (docs/model.md §10), so it has no front stance phases to compare."""
    walk = beetle.simulate(p=B.BeetleParams(posture="ours"), controller=WALKING, duration=10.0)
    st = walk.stance[walk.t > 2.0].astype(float)
    c = np.corrcoef(st.T)
    idx = {leg: i for i, leg in enumerate(B.LEGS)}
    same = [("L1", "R2"), ("L1", "L3"), ("R2", "L3"), ("R1", "L2"), ("R1", "R3"), ("L2", "R3")]
    cross = [("L1", "R1"), ("L2", "R2"), ("L3", "R3"), ("L1", "L2"), ("L2", "L3")]
    assert np.mean([c[idx[a], idx[b]] for a, b in same]) > 0.2
    assert np.mean([c[idx[a], idx[b]] for a, b in cross]) < -0.2


@pytest.mark.slow
def test_the_flat_ground_gait_crosses_uneven_ground():
    """One gait and controller for every ground (sec. 7.2.3: "without any retuning"): on seeded
    15 x 15 boxes (0.01-0.35 cm) the beetle walks at least a body length in 10 s on at least 4
    of the terrain seeds 0-4, never lying on its side (tilt < 90 deg). Which seed falls short is
    chaotic (docs/model.md, the engine), so the bound is on the count. With the walking tests'
    gains (WALKING: the tuned gains cross 3 of 5, docs/model.md §10) and our placement (the solved
    default posture walks on four legs and crosses 3 of 5 with them; the report gives its count)."""
    kp = {"kp_thc": WALKING.kp_thc, "kp_cfe": WALKING.kp_cfe, "kp_feti": WALKING.kp_feti, "posture": "ours"}
    runs = beetle.run_records([{"terrain": "uneven", "terrain_seed": k, **kp} for k in range(5)], 10.0, nthread=2)
    assert sum(r["forward_distance_cm"] > BODY_LENGTH_CM for r in runs) >= 4
    assert all(r["max_tilt_deg"] < 90.0 and r["warnings"] == 0 for r in runs)


class _Ramp:
    """Targets: every joint at rest except the right hind leg, ramped to its goals."""

    def __init__(self, goal_deg):
        self.goal = np.radians(goal_deg)

    def targets(self, t):
        out = np.zeros((6, 3))
        out[B.LEGS.index("R3")] = self.goal * min(1.0, t / 0.5)
        return out


def test_pd_tracks_a_ramp_to_its_target():
    """Fig. 7.4: with the body fixed, ramps of the right hind ThC, CFe and FeTi reach their
    targets and the error settles to within 2 deg."""
    goal = np.array([25.0, 20.0, -30.0])
    # The walking gains hold a leg loosely; a ramp is tracked with the global scale alpha = 6.
    run = beetle.simulate(B.BeetleParams(fixed_body=True), _Ramp(goal), PDMuscleController(alpha=6.0),
                          duration=1.5)
    i = B.LEGS.index("R3")
    final = run.q_deg[-1, i]
    np.testing.assert_allclose(final, goal, atol=2.0)
    act = run.activation[-1, i]
    assert np.all(act[:, 0] * act[:, 1] <= 0.25)  # anti-phase: not both muscles strongly on


def test_gait_targets_are_tripod_and_shaped():
    """Targets: the two tripods are half a cycle apart; tanh shaping dwells near the extremes."""
    g = TripodGait(f_hz=1.0, ramp_s=0.0)
    a = g.targets(0.2)
    b = g.targets(0.7)
    np.testing.assert_allclose(a[B.LEGS.index("L1")], b[B.LEGS.index("R1")], atol=1e-12)
    ts = np.linspace(0, 1, 1001)
    thc = np.array([g.targets(t)[0, 0] for t in ts])
    near = np.mean(np.abs(thc) > 0.8 * math.radians(g.thc_amp_deg))
    assert near > 0.45  # a plain sine spends 41% of the cycle there


def test_bad_parameters():
    from sim.params import ParameterError
    with pytest.raises(ParameterError, match="terrain"):
        beetle.run_flat({"terrain": "lava"}, 1.0)
    with pytest.raises(ParameterError, match="S_mass"):
        beetle.run_flat({"S_mass": -1}, 1.0)
    with pytest.raises(ParameterError, match="duration"):
        beetle.simulate(duration=0.0)


def test_speed_and_distance_grow_with_stride_frequency():
    """At nominal mass, a faster stride walks faster (sec. 7.2.3's linear range)."""
    slow = beetle.simulate(gait=TripodGait(f_hz=0.6), controller=WALKING, duration=6.0)
    fast = beetle.simulate(gait=TripodGait(f_hz=1.2), controller=WALKING, duration=6.0)
    assert fast.metrics["forward_distance_cm"] > 1.3 * slow.metrics["forward_distance_cm"] > 0
    assert fast.metrics["mean_speed_cm_s"] > slow.metrics["mean_speed_cm_s"]


@pytest.mark.slow
def test_beetle_sweep_runs_cells_in_parallel():
    """A 2 x 2 Fig. 7.6 map gives the same values on two processes as on one, with every metric."""
    import dataclasses
    from sim.analysis import presets, sweeps
    spec = presets.get("fig7_6_forward_distance_cm")
    spec = dataclasses.replace(spec.with_count(2), duration=2.0)
    par = sweeps.run_sweep(spec, workers=2)
    ser = sweeps.run_sweep(spec, workers=1)
    np.testing.assert_allclose(par.values, ser.values)
    assert {"cfe_rmse_deg", "p2p_ratio", "mean_speed_cm_s"} <= set(par.extra)
    assert np.all(par.extra["warnings"] == 0)


@pytest.mark.slow
def test_fig_7_3_limb_regimes():
    """Fig. 7.3C: in the fixed-body limb driven by the optimised profiles, the FeTi excursion
    grows with the active ratio eta_a and shrinks with the passive ratio eta_j (regimes I-III)."""
    import dataclasses
    from sim.analysis import presets, sweeps
    spec = presets.get("fig7_3C")
    spec = dataclasses.replace(spec, duration=3.0, axes=(
        dataclasses.replace(spec.axes[0], start=2.0, stop=500.0, count=2),
        dataclasses.replace(spec.axes[1], start=0.1, stop=100.0, count=2)))
    r = sweeps.run_sweep(spec, workers=1)
    v = r.values  # [eta_a, eta_j]
    assert v[1, 0] > 3 * v[0, 0] + 3  # more active stiffness, more excursion
    assert v[1, 1] < v[1, 0]  # a stiffer joint attenuates
    assert np.all(r.extra["warnings"] == 0)
