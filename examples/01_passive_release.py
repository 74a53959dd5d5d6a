"""Passive release of the antagonistic joint (section 6.2.1): relaxation time over stiffness.

The tibia is released from 140 deg with no muscle activation; stiffer joints (larger
eta_j) return faster. Prints eta_j and tau_relax (in units of tau).
"""

import numpy as np

from sim.joints import measures

from sim.joints import engine
from sim.joints.stimuli import NoStimulus

eta_j = np.array([0.3, 1.0, 3.0, 10.0])
tr = engine.simulate_batch("antagonistic", {"eta_j": eta_j, "gamma": 0.0, "theta0_deg": 140.0},
                           NoStimulus(), duration=20.0)
tau, flags = measures.tau_relax(tr.t, tr.theta, np.radians(90.0))
for e, t in zip(eta_j, tau):
    print(f"eta_j = {e:5.1f}   tau_relax = {t:.3f}")
