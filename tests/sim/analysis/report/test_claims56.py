"""The further chapter 5-6 claims of the report (sim.analysis.report.claims56): each check
function gives complete rows with a named verdict, and each measurement behaves as its physics
says (a synthetic plateau, a stiffer or more damped joint, the mirror symmetry of the passive
joint and of swapped muscles, the length-equilibrium ceiling of theta_p2p)."""

import math

import numpy as np
import pytest

from sim.analysis.report import claims56 as c56
from sim.analysis.report.rows import VERDICTS
from sim.data import thesis


def assert_rows(checks, count):
    """``count`` complete checks, each with a verdict from the named set (whether it is
    reproduced is the data's business)."""
    assert len(checks) == count
    for c in checks:
        for key in ("claim", "section", "quote", "thesis", "ours", "criterion", "verdict"):
            assert isinstance(getattr(c, key), str) and getattr(c, key).strip(), (key, c)
        assert c.verdict in VERDICTS and c.verdict != "n/a", c


# ---------- 1. the 20 Hz plateau ----------

def test_plateau_of_a_trapezoid_is_where_it_stays_in_the_band():
    """Rise 90 -> 130 deg over 0-0.1 s, hold to 0.35 s, fall to 90 deg by 0.45 s: within 10 % of
    the 40 deg excursion (above 126 deg) from 0.09 to 0.36 s."""
    t = np.linspace(0.0, 1.0, 10001)
    th = np.interp(t, [0.0, 0.1, 0.35, 0.45, 1.0], [90.0, 130.0, 130.0, 90.0, 90.0])
    start, end = c56.plateau(t, th, 90.0, 0.1)
    assert start == pytest.approx(0.09, abs=1e-9) and end == pytest.approx(0.36, abs=1e-9)
    wide = c56.plateau(t, th, 90.0, 0.5)
    assert wide[1] - wide[0] > end - start  # a wider band holds longer


def test_plateau_is_undefined_when_the_run_ends_on_it():
    t = np.linspace(0.0, 1.0, 101)
    th = np.interp(t, [0.0, 0.2, 1.0], [90.0, 130.0, 130.0])
    assert all(math.isnan(v) for v in c56.plateau(t, th, 90.0))


def test_20hz_plateau_holds_the_peak_past_the_last_spike():
    """The MuJoCo joint's plateau contains its peak and outlasts the stimulation (sec. 5.3.3:
    the plateau 'after the cessation of electrical stimulation'); a narrower band is shorter."""
    p, narrow = c56.plateau_run(), c56.plateau_run(band=c56.PLATEAU_BAND / 2)
    assert 90.0 < p.peak and p.start < p.last_spike < p.end
    assert p.start < narrow.start < narrow.end < p.end
    assert_rows(c56.plateau_20hz(), 1)


# ---------- 2. Fig. 5.9B's crosses ----------

def test_a_stiffer_joint_returns_faster_and_a_more_damped_one_moves_slower():
    """Single spike, Table 5.3 joint: kappa_pass 0.001 -> 20 mN mm/rad shortens the flexion;
    beta_pass 0.29 -> 2.9 mN mm s/rad lengthens both the extension and the flexion."""
    k, b = thesis.FIG5_9_CROSSES["red"]
    base, stiff, damped = c56.phase_times(k, b), c56.phase_times(20.0, b), c56.phase_times(k, 10.0 * b)
    assert stiff["flexion"] < base["flexion"]
    assert damped["extension"] > base["extension"] and damped["flexion"] > base["flexion"]
    assert damped["velocity"] < base["velocity"]


def test_fig5_9_crosses_row():
    (c,) = c56.fig5_9_crosses()
    assert_rows((c,), 1)
    assert "green / red" in c.ours and c.detail("θ_peak green / red").count("°") == 2


# ---------- 3. Figs. 6.2-6.3 ----------

def test_agreeing_and_faster_count_only_cells_defined_in_both():
    a = np.array([1.0, 2.0, np.nan, 4.0])
    b = np.array([1.05, 3.0, 1.0, np.nan])
    assert c56.agreeing(a, b, 0.1) == (1, 2)
    assert c56.faster(a, b) == (0, 2) and c56.faster(b, a) == (2, 2)


def test_passive_symmetry_is_the_gravity_reading_not_the_measurement():
    """With gravity vanishing at rest (theta_g = 90 deg) flexion from 140 deg and extension from
    40 deg mirror each other exactly; under the printed -gamma sin(theta) they differ."""
    flex, ext = (c56.relaxation_map(f, "1", 3).values for f in ("6_2", "6_3"))
    assert c56.agreeing(flex, ext, 1e-9) == (9, 9)
    pflex, pext = (c56.relaxation_map(f, "1", 3, gravity_zero_deg=0.0).values for f in ("6_2", "6_3"))
    hits, cells = c56.agreeing(pflex, pext, c56.SYMMETRY_RTOL)
    assert cells > 0 and hits < cells


def test_relaxation_map_rows():
    assert_rows(c56.relaxation_maps(2), 7)


# ---------- 4. Fig. 6.5 ----------

def test_rises_to_interpolates_in_log_x():
    x = np.logspace(-1, 3, 5)  # 0.1 ... 1000
    y = np.log10(x) * 10.0 + 20.0  # 10, 20, 30, 40, 50
    assert c56.rises_to(x, y, 25.0) == pytest.approx(10 ** 0.5)
    assert math.isnan(c56.rises_to(x, y, 60.0)) and math.isnan(c56.rises_to(x, y, 5.0))


def test_no_eta_a_reaches_past_the_muscles_length_equilibria():
    """Each muscle pulls the joint only to its own length-equilibrium (60 and 120 deg at
    L_min/L_0 = 0.5), so theta_p2p never reaches 90 deg however strong the muscles."""
    assert math.isnan(c56.eta_a_reaching("5", 1.0, 5, 90.0, lmin_ratio=0.5))
    assert c56.eta_a_reaching("5", 1.0, 5, c56.COMPARABLE_P2P_DEG, lmin_ratio=0.5) > 0


def test_regime_i_amplitude_does_not_depend_on_the_passive_joint():
    """At Fig. 6.5A's regime I circle (eta_a = 100) a ten times softer joint leaves theta_p2p
    within 1 %: the range is set by the active properties."""
    a, j = thesis.FIG6_5_CIRCLES["I"]
    v, f = c56.p2p_at("fig6_5_mu_c5", eta_a=a, eta_j=j)
    soft, _ = c56.p2p_at("fig6_5_mu_c5", eta_a=a, eta_j=j / 10.0)
    assert f == 0 and soft == pytest.approx(v, rel=0.01)


def test_mu_c_rows():
    assert_rows(c56.mu_c_shift(5, 3), 5)
    assert_rows(c56.fig6_5_traces(3), 4)


# ---------- 5. sec. 6.3 ----------

def test_symmetric_margin_ignores_flagged_cells():
    mu = np.array([0.5, 1.0, 2.0])
    assert c56.symmetric_margin(mu, np.array([40.0, 50.0, 60.0]), np.array([0, 0, 2])) == pytest.approx(10.0)
    assert math.isnan(c56.symmetric_margin(mu, np.array([40.0, 50.0, 60.0]), np.array([0, 2, 0])))


@pytest.mark.parametrize("gamma", ["1", "100"])
def test_swapping_the_muscles_mirrors_the_joint(gamma):
    """mu_m -> 1/mu_m at fixed eta_a^eff swaps the two muscles' strengths; with gravity
    vanishing at rest the joint is its mirror image, so at the slowest drive theta_p2p is the
    same for each asymmetry and its inverse."""
    r = c56.p2p_by_asymmetry(gamma)
    col = r.values[:, 0]
    assert np.all(r.flags[:, 0] == 0)
    np.testing.assert_allclose(col, col[::-1], rtol=1e-3)


def test_symmetry_rows():
    assert_rows(c56.symmetry_outperforms(), 2)
