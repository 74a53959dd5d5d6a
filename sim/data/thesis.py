"""The thesis's numbers, each stated once (level 0: imports nothing from sim).

Every value the thesis prints and the models or the reports use lives here, with the table,
section or equation it comes from, so that a reader checks it against the thesis in one place
and a change of reading (a unit, a typo in the thesis) is made once. Units are CGS (cm, g, s)
as in the thesis, except where a table states its own (Tables 5.3 and 7.1: mN mm, ms).
Nothing here is ours: our choices (L_min/L_0, gait, controller gains) live with the models;
where a value is our reading of a statement in words ("P2P ≈ 1"), the comment says so.

``tests/sim/data/test_thesis.py`` fails if one of the key numbers reappears as a literal
elsewhere in ``sim/``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

# ---------- physics (sec. 4.6.1) ----------

#: Gravitational acceleration [cm/s^2]: "g = 981 cm s^-2" (sec. 4.6.1; also the beetle, sec. 4.7).
G_CGS = 981.0


# ---------- the locust tibia and extensor tibiae muscle (sec. 4.6.1) ----------

#: Tibia length [cm]: l_tibia = 22.8 mm (sec. 4.6.1, from [127]).
TIBIA_LENGTH_CM = 2.28
#: Tibia mass [g]: m_tibia = 14.9 mg (sec. 4.6.1).
TIBIA_MASS_G = 0.0149
#: Extensor resting length [cm]: L_0^ext = 20.52 mm (sec. 4.6.1, below eq. 4.17).
EXTENSOR_L0_CM = 2.052
#: Extensor maximal damping [dyn s/cm]: beta_max^ext = 20 dyn s/cm (sec. 4.6.1).
EXTENSOR_BETA_MAX = 20.0
#: Characteristic time [s]: tau = 1 s (sec. 4.6.1).
TAU_S = 1.0
#: The single spike as a square pulse of A_m = 1 for 3 ms [s] (secs. 5.3.1 and 5.3.2).
PULSE_WIDTH_S = 0.003
#: Peak tibial velocities [deg/s] Ache and Matheson measured (sec. 5.2.3): one spike, five at 20 Hz.
MEASURED_PEAK_VELOCITY_DEG_S = {"single_spike": 810.0, "spikes_5_at_20hz": 860.0}


@dataclass(frozen=True)
class Fields:
    """A small frozen record whose fields are a parameter set (names as in ``sim``)."""

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


# ---------- chapter 5: the locust FeTi joint ----------

@dataclass(frozen=True)
class Table5_1(Fields):
    """Table 5.1: the single-MTU joint fitted to the single-spike trace (all dimensionless)."""

    eta_a: float = 66.0
    eta_p: float = 3.0
    mu_j: float = 4.0
    gamma: float = 0.4
    J_hat: float = 1e-4


TABLE_5_1 = Table5_1()
#: Table 5.2 / sec. 5.3.1: the refit to five spikes at 20 Hz changed only eta_p, 3 -> 0.05.
TABLE_5_2_REFIT_ETA_P = 0.05


@dataclass(frozen=True)
class ThetaTau:
    """A reported pair: theta_peak [deg] and tau_relax [s]."""

    theta_peak: float
    tau_relax: float


#: Table 5.2, the simulated rows: eta_p -> protocol ("1": one 3 ms pulse, "5@20": five at 20 Hz).
TABLE_5_2 = {3.0: {"1": ThetaTau(121.81, 0.2064), "5@20": ThetaTau(143.59, 0.2274)},
             0.05: {"1": ThetaTau(125.63, 0.4898), "5@20": ThetaTau(154.93, 0.3614)}}
#: Sec. 5.2.3 (Fig. 5.1C): under five spikes at 20 Hz the tibia "maintained that position for
#: approximately 250 ms" [s] (Ache and Matheson's measurement).
PLATEAU_20HZ_S = 0.25
#: Table 5.2 (and 5.5), the experimental row (Ache and Matheson's traces).
TABLE_5_2_EXPERIMENTAL = {"1": ThetaTau(121.62, 0.1841), "5@20": ThetaTau(155.66, 0.3825)}


@dataclass(frozen=True)
class Table5_3(Fields):
    """Table 5.3: the neuromechanical (MuJoCo) locust joint. kappa_pass [mN mm/rad] and
    beta_pass [mN mm s/rad] (no unit printed; docs/model.md, "Units of Table 5.3"), tau_s and
    C_a [ms], the others dimensionless."""

    eta_a: float = 66.0
    kappa_pass: float = 0.001
    beta_pass: float = 0.29
    tau_s: float = 7.1
    C_a: float = 210.0
    g_a: float = 1.0
    g_u: float = 9.8


TABLE_5_3 = Table5_3()

#: Table 5.4: the groups of the MuJoCo joint, as printed (one significant figure).
TABLE_5_4 = {"eta_pass": 0.003, "mu_j": 29.0, "gamma": 6.0, "J_hat": 0.01}
#: Table 5.5, the simulated row: protocol -> (theta_peak [deg], tau_relax [s]).
TABLE_5_5 = {"single_spike": ThetaTau(121.71, 0.2190), "spikes_5_at_20hz": ThetaTau(155.9, 0.4980)}
#: Fig. 5.10A / sec. 5.3.3: the adaptive deactivation gain g_a after one spike and after five at 20 Hz.
ADAPTIVE_GAIN_AFTER = {1: 1.0, 5: 0.3}
#: Secs. 5.3.2-5.3.3: kappa_pass [mN mm/rad] of the damping- to stiffness-dominated transition,
#: "beyond kappa_pass ≈ 10" under the 3 ms pulse and "around kappa_pass ≈ 1" with activation dynamics.
KAPPA_TRANSITION = {"pulse": 10.0, "activation": 1.0}


# ---------- chapter 6: the antagonistic joint ----------

@dataclass(frozen=True)
class Chapter6Reference(Fields):
    """The reference point of chapter 6 (sec. 6.2.2: "we fix the gravitational and inertial
    parameters to gamma = 1 and J_hat = 0.1 throughout"; mu_c = mu_m = 1, the symmetric case)
    with theta_g = 90 deg [deg]: gravity restoring the joint to rest, as the chapter describes
    it (docs/model.md, gravity)."""

    gamma: float = 1.0
    J_hat: float = 0.1
    mu_c: float = 1.0
    mu_m: float = 1.0
    gravity_zero_deg: float = 90.0


CHAPTER_6_REFERENCE = Chapter6Reference()
#: Sec. 6.2.2 / 7.2.2: the I -> II boundary at "an approximately constant ... eta_j ≈ 10".
I_II_BOUNDARY_ETA_J = 10.0
#: Sec. 6.2.2: Fig. 6.4's yellow star, eta_a = 1000, eta_p = 1, f_hat = 1 (also Fig. 7.3A's default).
FIG6_4_STAR = {"eta_a": 1000.0, "eta_j": 1.0, "f_hat": 1.0}
#: Sec. 6.2.2: Fig. 6.5A's circles of regimes I, II, III (eta_a, eta_j).
FIG6_5_CIRCLES = {"I": (100.0, 0.1), "II": (100.0, 10.0), "III": (1.0, 10.0)}
#: Sec. 6.2.3: "1 < eta_j < 10", where asymmetry leaves the largest excursion.
ASYMMETRY_BEST_ETA_J = (1.0, 10.0)
#: Sec. 6.2.3: the fixed total active capacity eta_a^eff of Fig. 6.6.
FIG6_6_ETA_A_EFF = 1000.0
#: Sec. 5.3.3: Fig. 5.9's crosses, (kappa_pass [mN mm/rad], beta_pass [mN mm s/rad]).
FIG5_9_CROSSES = {"green": (2.0, 0.1), "red": (TABLE_5_3.kappa_pass, TABLE_5_3.beta_pass)}


# ---------- chapter 4.7 and 7: the dung beetle ----------

#: Table 4.2: thorax and abdomen (length, width, height [cm], mass [g]).
TABLE_4_2_BODY = {"thorax": (0.51, 0.91, 0.43, 0.0238), "abdomen": (0.90, 1.03, 0.40, 0.0304)}
#: Table 4.2: (length [cm], width [cm], mass [g]) of coxa, femur, tibia per leg pair.
TABLE_4_2_LEGS = {"front": ((0.24, 0.16, 0.0012), (0.32, 0.18, 0.0028), (0.46, 0.10, 0.0015)),
                  "middle": ((0.21, 0.16, 0.0015), (0.42, 0.20, 0.0022), (0.37, 0.09, 0.0013)),
                  "hind": ((0.40, 0.16, 0.0030), (0.46, 0.24, 0.0026), (0.55, 0.09, 0.0021))}
#: The body length [cm]: thorax + abdomen of Table 4.2, 0.51 + 0.90 (written out, because the
#: float sum is 1.4100000000000001 and "a body length" thresholds compare against it).
BODY_LENGTH_CM = 1.41
#: Table 4.3: torque scale S_m [dyn cm] per pair and joint.
TABLE_4_3 = {"front": {"ThC": 27.0, "CFe": 9.0, "FeTi": 4.0}, "middle": {"ThC": 25.0, "CFe": 8.0, "FeTi": 3.0},
             "hind": {"ThC": 30.0, "CFe": 10.0, "FeTi": 5.0}}
#: Sec. 4.7: ranges of motion [deg]: ThC 95, 115, 160 (front, middle, hind), CFe 90, FeTi 170.
RANGE_DEG = {"front": {"ThC": 95.0, "CFe": 90.0, "FeTi": 170.0},
             "middle": {"ThC": 115.0, "CFe": 90.0, "FeTi": 170.0},
             "hind": {"ThC": 160.0, "CFe": 90.0, "FeTi": 170.0}}
#: Table 7.1: passive stiffness [mN mm/rad] and damping [mN mm s/rad] per pair and joint.
TABLE_7_1 = {"front": {"ThC": (5.1, 0.51), "CFe": (5.0, 0.45), "FeTi": (1.0, 0.25)},
             "middle": {"ThC": (6.4, 0.64), "CFe": (5.0, 0.45), "FeTi": (1.0, 0.25)},
             "hind": {"ThC": (7.9, 0.79), "CFe": (7.0, 0.65), "FeTi": (1.5, 0.30)}}

#: Sec. 7.2.2: the 17 deg peak-to-peak FeTi contour of Fig. 7.3B-D [deg] ("approximately
#: matching the joint excursion reported in [108]").
FETI_P2P_CONTOUR_DEG = 17.0
#: Sec. 7.2.2: the default parameter sets (crosses) of Fig. 7.3: (eta_a, eta_j) for B
#: (nondimensional joint) and C-D (fixed-body limb); A's is Fig. 6.4's star.
FIG7_3_DEFAULTS = {"A": (FIG6_4_STAR["eta_a"], FIG6_4_STAR["eta_j"]), "B": (500.0, 5.0),
                   "C": (100.0, 5.0), "D": (100.0, 5.0)}
#: Sec. 7.2.3: the uneven ground's blocks [cm], "ranging from 0.01 cm and 0.35 cm".
BLOCK_HEIGHTS_CM = (0.01, 0.35)
#: Sec. 7.2.3: the tallest block is "43.75%" of "the torso's centre of mass height" [cm]:
#: 0.35 / 0.4375 = 0.8 (the lowest, 0.01 cm, is then 1.25 %, printed "1.2%").
TORSO_COM_HEIGHT_CM = BLOCK_HEIGHTS_CM[1] / 0.4375
#: Sec. 7.2.3: the stride frequency [Hz] of the walk with accurate CFe tracking (Fig. 7.5).
WALK_F_HZ = 1.2
#: Sec. 7.2.3: the eps = 3 deg contour of CFe tracking (RMSE [deg]) of Figs. 7.5D and 7.6A.
CFE_RMSE_CONTOUR_DEG = 3.0
#: Sec. 7.2.3: "P2P/P2P_target = 1" marks full reproduction of the amplitude; "≈ 1" we read as
#: this band (ours, stated beside every verdict that uses it).
P2P_RATIO_BAND = (0.9, 1.1)
#: Sec. 7.2.3: the region of interest of Fig. 7.6, "f = 0.8-2 Hz and S_mass = 1-10".
ROI_F_HZ, ROI_S_MASS = (0.8, 2.0), (1.0, 10.0)
#: Sec. 7.2.3: the blue cross of Fig. 7.6C-D, a stable run at f = 1 Hz, S_mass = 1.
FIG7_6_BLUE_CROSS = {"f_hz": 1.0, "S_mass": 1.0}
#: Sec. 7.2.3: the speed is roughly linear in f over 0.1-4 Hz [Hz] (Fig. 7.6C).
SPEED_LINEAR_F_HZ = (0.1, 4.0)
#: Sec. 7.2.3: d_fwd turns negative near 4-5 Hz [Hz] (Fig. 7.6D).
BACKWARD_F_HZ = (4.0, 5.0)
#: Sec. 7.2.3: at low mass scales and high frequencies "the RMSE(ε) reaches values between
#: 15° − 20°" [deg] (Fig. 7.6A).
LAG_RMSE_DEG = (15.0, 20.0)
#: Sec. 7.2.3: "P2P/P2P_target drops near zero at high values of S_mass (10–20) and high
#: frequencies (f = 5 − 10 Hz)" (Fig. 7.6B): (S_mass range, f range [Hz]).
P2P_ZERO_S_MASS, P2P_ZERO_F_HZ = (10.0, 20.0), (5.0, 10.0)
#: Sec. 7.2.3: "As S_mass increased beyond ~ 5, added load suppresses forward progression".
SUPPRESS_S_MASS = 5.0
#: Sec. 7.2.3: the speed "reaches its highest values at f ≈ 8–10 Hz" [Hz] (Fig. 7.6C).
FASTEST_F_HZ = (8.0, 10.0)
#: Sec. 7.2.3: "At frequencies above 3 Hz, the error increases" [Hz] (Fig. 7.6A).
ERROR_RISES_F_HZ = 3.0
#: Fig. 7.6E-F: the paths shown, at S_mass = 1 over f [Hz], and at f = 1 Hz over S_mass.
FIG7_6E_F_HZ = (1.0, 4.0, 6.0, 8.0)
FIG7_6F_S_MASS = (1.0, 5.0, 10.0, 20.0)
