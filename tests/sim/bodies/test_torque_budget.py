"""The torque budget (sim.bodies.torque_budget) and the self-contacts of a run: the parts sum
to M q̈ at every record (a real MuJoCo forward pass, with ground contacts, self-contacts and
joint limits in play), the MTU part is the torque the engine applied, the shares sum to 1,
the self-contacts that docs/model.md and PLATFORM.md report appear (and none with all pairs
excluded), and the JSON of ``python -m sim simulate`` carries it all."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sim.bodies import beetle, beetle_engine, locust, locust_model
from sim.bodies.torque_budget import PARTS, SHARE_PARTS

ROOT = Path(__file__).resolve().parents[3]
REL = 1e-6


def _identity_error(budget: dict) -> float:
    """The largest |sum of the parts - M q̈| relative to the joint's largest part over the run
    (per record it would divide rounding noise by zero forces: a joint at rest, 1e-32 dyn cm)."""
    parts = np.stack([np.asarray(budget[p]) for p in PARTS])
    scale = np.abs(parts).max(axis=(0, 1))
    err = np.abs(parts[:-1].sum(axis=0) - parts[-1])
    return float(np.max(err / np.where(scale > 0, scale, 1.0)))


@pytest.fixture(scope="module")
def walk() -> beetle_engine.BeetleRun:
    """The 1.2 Hz walk on flat ground with our placement (contralateral exclusions: self-contacts
    happen; the solved default posture has none)."""
    return beetle.run_flat({"posture": "ours"}, 2.0)


@pytest.fixture(scope="module")
def walk_all_pairs() -> beetle_engine.BeetleRun:
    return beetle.run_flat({"contact_exclusions": "all_pairs", "posture": "ours"}, 2.0)


def test_beetle_budget_sums_to_the_inertia_term(walk):
    assert list(walk.budget) == list(PARTS)
    for part in PARTS:
        assert walk.budget[part].shape == walk.q_deg.shape
        assert np.all(np.isfinite(walk.budget[part]))
    assert _identity_error(walk.budget) < REL
    # the forces are there: the feet carry the body, gravity loads the joints, the muscles act
    for part in ("mtu", "spring", "damper", "contact", "bias", "inertia"):
        assert np.abs(walk.budget[part]).max() > 0, part


def test_beetle_mtu_part_is_the_recorded_mtu_torque(walk):
    """The MTU part is eq. 4.18's pair torque the engine computed (motor plus MTU damping)."""
    np.testing.assert_allclose(walk.budget["mtu"], walk.mtu_torque, rtol=1e-9,
                               atol=1e-9 * np.abs(walk.mtu_torque).max())


def test_limit_constraints_are_split_out():
    """The fixed body's open-loop FeTi limb locks the ThC and CFe (ranges of +-1e-6 rad): their
    joint-limit torques hold the legs, and the identity still holds."""
    run = beetle.run_flat({"mode": "fixed", "drive": "sine", "limb": "feti"}, 0.5)
    assert _identity_error(run.budget) < REL
    locked = run.budget["limit"][:, :, :2]
    assert np.abs(locked).max() > 0
    assert np.abs(run.budget["contact"]).max() == 0  # held in the air: nothing touches


def test_shares_sum_to_one(walk):
    shares = walk.metrics["torque_budget_share"]
    assert set(shares) == {f"{leg}_{j}" for leg in beetle_engine.LEGS for j in beetle_engine.JOINTS}
    for joint, s in shares.items():
        assert list(s) == list(SHARE_PARTS)
        assert all(v >= 0 for v in s.values())
        assert sum(s.values()) == pytest.approx(1.0, abs=1e-12), joint
    assert walk.metrics["rh_cfe_share_mtu"] == shares["R3_CFe"]["mtu"]


def test_the_solved_default_walks_without_self_contact():
    """The solved posture was solved for no self-contact over the nominal gait (docs/model.md §10):
    the default walk records none, under the thesis's contralateral exclusions."""
    run = beetle.run_flat({}, 2.0)
    assert run.metrics["self_contacts"] == {} and run.metrics["self_contact_fraction"] == 0.0


def test_self_contacts_of_our_placements_walk(walk):
    """PLATFORM.md: on our placement's walk the hind femurs touch the abdomen and the middle femurs
    the hind coxae; every pair recorded is a pair of the beetle's own geoms."""
    contacts = walk.metrics["self_contacts"]
    assert any(k in contacts for k in ("L3_femur|abdomen", "R3_femur|abdomen"))
    for pair, fraction in contacts.items():
        a, b = pair.split("|")
        assert a < b and 0 < fraction <= 1
        assert "floor" not in pair and "ground" not in pair
    assert 0 < walk.metrics["self_contact_fraction"] <= 1
    # the fraction with any contact is at least that of the most frequent pair
    assert walk.metrics["self_contact_fraction"] >= max(contacts.values())
    for pair, touch in walk.self_contacts.items():
        assert touch.shape == walk.t.shape and touch.dtype == bool and touch.any()


def test_all_pairs_excluded_records_no_self_contact(walk_all_pairs):
    assert walk_all_pairs.self_contacts == {}
    assert walk_all_pairs.metrics["self_contacts"] == {}
    assert walk_all_pairs.metrics["self_contact_fraction"] == 0.0
    assert _identity_error(walk_all_pairs.budget) < REL


def test_batches_record_no_budget_unless_asked():
    """Sweeps (batches) skip the extra forward pass unless a metric needs it."""
    cell = beetle.cell_of({})
    plain, = beetle_engine.run([cell], 0.1)
    assert plain.budget is None and plain.self_contacts is None
    assert "torque_budget_share" not in plain.metrics
    assert np.isnan(plain.metrics["self_contact_fraction"])
    with_budget, = beetle_engine.run([cell], 0.1, budget=True)
    # the probe only reads the state: the walk itself is the same
    np.testing.assert_array_equal(plain.q_deg, with_budget.q_deg)


def test_sweep_measuring_a_budget_metric_records_it():
    from sim.contract import CellBatch, MetricContext
    batch = CellBatch(n=1, params={}, stimulus=None, duration=0.5, options=beetle.BeetleOptions(),
                      metrics=("self_contact_fraction", "rh_cfe_share_contact"),
                      context=MetricContext(model="beetle"))
    res = beetle.SPEC.run_cells(batch)
    assert 0 <= res.values["self_contact_fraction"][0] <= 1
    assert 0 < res.values["rh_cfe_share_contact"][0] < 1


@pytest.mark.parametrize("theta0_deg", [90.0, 170.0])
def test_locust_budget_sums_to_the_inertia_term(theta0_deg):
    """The locust joint, from rest and from beyond its 160 deg stop (the limit pushes back)."""
    o = locust.PhysicsJointOptions(theta0_deg=theta0_deg)
    run = locust.simulate(locust.LocustFeTi(), locust.protocol("spikes_5_at_20hz"), 0.5, o, budget=True)
    assert list(run.budget) == list(PARTS)
    assert _identity_error(run.budget) < REL
    np.testing.assert_array_equal(run.budget["mtu"], run.torque)
    assert np.abs(run.budget["mtu"]).max() > 0
    # no implicit MTU stiffness: what is left of MuJoCo's damping is rounding
    assert np.abs(run.budget["mtu_implicit"]).max() < 1e-12 * np.abs(run.budget["mtu"]).max()
    assert np.all(run.budget["contact"] == 0)
    beta = locust.LocustFeTi().beta_pass_cgs
    np.testing.assert_allclose(run.budget["damper"], -beta * run.omega, rtol=1e-12, atol=1e-15)
    if theta0_deg > o.theta_max_deg:
        assert run.budget["limit"][0] < 0  # pushes the tibia back into its range
    else:
        assert np.all(run.budget["limit"] == 0)


def test_locust_result_json_carries_the_budget():
    res = locust_model.SPEC.run({}, locust.protocol("single_spike"), 0.2, locust_model.ReplayOptions())
    js = res.to_json()
    assert list(js["torque_budget"]) == list(PARTS)
    assert np.asarray(js["torque_budget"]["inertia"]).shape == (len(js["t"]), 1)
    assert js["torque_unit"] == "dyn cm"
    assert sum(js["metrics"]["torque_budget_share"]["FeTi"].values()) == pytest.approx(1.0)


def test_cli_json_carries_budget_and_self_contacts():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-m", "sim", "simulate", "beetle", "--duration", "1", "--format", "json"],
                         capture_output=True, text=True, check=True, cwd=ROOT, env=env).stdout
    res = json.loads(out)
    assert list(res["torque_budget"]) == list(PARTS)
    budget = {k: np.asarray(v, dtype=float) for k, v in res["torque_budget"].items()}
    assert budget["mtu"].shape == (len(res["t"]), len(res["joint_names"]))
    assert _identity_error(budget) < REL
    assert res["torque_unit"] == "dyn cm"
    assert isinstance(res["metrics"]["self_contacts"], dict)
    assert 0 <= res["metrics"]["self_contact_fraction"] <= 1
    assert sum(res["metrics"]["torque_budget_share"]["R3_CFe"].values()) == pytest.approx(1.0)


def test_a_beetle_sweep_measures_the_budget_metrics_only_when_it_maps_one():
    """The budget metrics are on demand: a map of another metric measures every other metric
    but them (its cells run without the budget's forward passes), a map of one measures it."""
    from sim.analysis import presets
    from sim.analysis.sweeps import SweepSpec
    from sim.bodies.beetle_metrics import BUDGET_METRICS
    d = presets.get("fig7_6_mean_speed_cm_s").with_count(2).to_dict()
    plain = SweepSpec.from_dict(d).measured()
    assert "cfe_rmse_deg" in plain and not set(BUDGET_METRICS) & set(plain)
    mapped = SweepSpec.from_dict({**d, "metric": "self_contact_fraction"}).measured()
    assert mapped[0] == "self_contact_fraction" and "cfe_rmse_deg" in mapped
    assert not set(BUDGET_METRICS[1:]) & set(mapped)


def test_uneven_grounds_boxes_are_not_self_contacts():
    """The terrain's boxes belong to the world body, as the plane does: on uneven ground every
    recorded pair is still two of the beetle's own geoms, and the feet's box contacts are in
    the contact part of the budget."""
    from sim.bodies.beetle_body import compile_model
    values = {"terrain": "uneven", "terrain_seed": 1}
    run = beetle.run_flat(values, 1.0)
    f = beetle.setup_flat(values)
    m = compile_model(f.body, f.terrain)
    own = {m.geom(i).name for i in range(m.ngeom) if m.geom_bodyid[i] != 0}
    assert all(set(pair.split("|")) <= own for pair in run.self_contacts)
    assert _identity_error(run.budget) < REL
    assert np.abs(run.budget["contact"]).max() > 0
