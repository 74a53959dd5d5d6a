"""The thesis's words behind chapter 7's walking claims (sec. 7.2.3 and the captions of
Figs. 7.5, 7.6 and 7.8), each quoted once for every check that rests on it, and the
constants those checks share."""

from __future__ import annotations

from sim.data import thesis

SEC = "sec. 7.2.3"
#: The same section, naming the figure its whole-map checks are read from (the page lists a
#: figure's checks by the figure its section or claim names).
SEC_FIG7_6 = SEC + ", Fig. 7.6"
BODY = thesis.BODY_LENGTH_CM
EPS = thesis.CFE_RMSE_CONTOUR_DEG
P2P_LOW, P2P_HIGH = thesis.P2P_RATIO_BAND
QUOTE_TRACKING = ("Across low mass scales [...] the RMSE(ε) remains small for target frequencies between 0.5 "
                   "and 2 Hz, consistent with the accurate tracking observed at f = 1.2 Hz in Fig. 7.5.")
QUOTE_UNEVEN = ("By using the unchanged controller and joint passive properties, the model reliably overcome induced "
                 "disturbances in the terrain and maintain a stable walking gait.")
QUOTE_TRIPOD = ("A gait diagram (Fig. 7.5C) confirms that the model reproduces a tripod gait, with three legs "
                 "in stance phase [...] while the remaining three legs are lifted in swing phase.")
QUOTE_LINEAR = ("Across low to moderate mass scales, v̄ increases with f and exhibits an approximately linear trend "
                 "between f ≈ 0.1–4 Hz.")
QUOTE_MASS = "As S_mass increases, v̄ declines because the additional load slows the system"
QUOTE_BACKWARD = ("Notably, around f ≈ 4 − 5 Hz, d_fwd becomes negative, indicating that the model ends the simulation "
                   "behind its initial position. This does not imply backward walking; instead, the model follows a "
                   "curved trajectory due to the rightward tilt observed earlier in Fig. 7.5B (top panel), and its "
                   "final position lies behind the starting point.")
#: A path that curves back: its heading turned by more than this [deg] (the thesis: negative
#: distances "reflect lateral drift and curved motion rather than backward stepping").
CURVED_BACK_DEG = 90.0
QUOTE_ROI = ("This region of interest occurs at the intersection roughly between f = 0.8–2 Hz and S_mass = 1–10 "
              "(indicated by cyan dashed lines in Fig. 7.6C and D).")
QUOTE_EPS = ("To highlight the transition between accurate and degraded tracking, a contour line at RMSE(ε) = 3° "
              "is included (white dashed line).")
QUOTE_P2P = ("Because the amplitude ratio reaches values close to one at both low and high frequencies for low mass "
              "scales, in subsequent analyses we focus on the parameter region where the amplitude ratio remains "
              "close to one and the error is below 3°.")


QUOTE_COLLAPSE = ("However, once the legs begin to move under the optimised activation patterns, the body quickly "
                  "collapses onto the ground.")
QUOTE_TILT_RIGHT = "The model tilts slightly to the right while walking."
QUOTE_FETI = ("Joint motions closely follow their targets, with the largest deviations observed at the FeTi joints, "
              "where the controller attempts to maintain a near-static leg position.")
QUOTE_PATHS = ("Simulations outside the region of interest show increasingly erratic and curved trajectories as "
               "frequency rises or load increases, whereas the simulation marked by the blue cross (f = 1 Hz and "
               "S_mass = 1) exhibits a stable locomotor path.")
#: "ε converges to zero" (Fig. 7.6 at 0.1 Hz): under this [deg].
ZERO_EPS_DEG = 1.0
#: "P2P/P2P_target drops near zero" (Fig. 7.6 at high S_mass and f): under this.
P2P_NEAR_ZERO = 0.2
QUOTE_ZERO = "Overall, the RMSE(ε) converges to zero at the lowest tested frequency 0.1 Hz."
QUOTE_LAG = ("Interestingly, at low mass scales and high frequencies, the amplitude ratio remains close to one, "
             "indicating that the joint can still achieve excursions close to the target. However, in this region, "
             "the RMSE(ε) reaches values between 15° − 20°.")
QUOTE_P2P_ZERO = ("Conversely, P2P/P2P_target drops near zero at high values of S_mass (10–20) and high frequencies "
                  "(f = 5 − 10 Hz).")
QUOTE_SUPPRESS = "As S_mass increased beyond ~ 5, added load suppresses forward progression almost entirely"
QUOTE_FASTEST = "Although walking speed continues to rise and reaches its highest values at f ≈ 8–10 Hz"
QUOTE_TORQUE = ("At frequencies above 3 Hz, the error increases as the system is unable to generate the rapid torque "
                "changes required for faster oscillations.")
