"""Fixed-body mode (sec. 7.2.2): thorax welded, ThC locked, CFe and FeTi driven by
prescribed activation profiles that an optimiser (nevergrad's OnePlusOne) fits over a
stride to track target joint trajectories. The thesis's targets are digitised dung beetle
kinematics that it does not publish; ours (:data:`TARGETS`) are the walking gait's CFe
targets with the FeTi flexing 17 deg in swing, the excursion the thesis cites for the
beetle's FeTi (sec. 7.2.2, Fig. 7.3's 17 deg contour).

A profile is periodic over one stride: ``knots`` values per muscle, linearly
interpolated. To keep the search small the legs of a pair (front, middle, hind) share a
profile, the right leg's shifted by the tripod's half cycle, so there are
3 pairs x 2 joints x 2 muscles x ``knots`` parameters in [0, 1] (muscle 0 flexor side,
1 extensor side, as everywhere in the beetle).

The profile the thesis's Fig. 7.3 B-D maps are driven by is fitted once and stored as data
(``sim/data/optimised_profile.json``, :func:`stored_profile`); ``python -m
sim.tools.fit_profile`` fits it again and rewrites the file. Candidates are evaluated in
batches of ``batch`` simulations (one MuJoCo batch; OnePlusOne with ``num_workers = batch``
asks that many before it is told their errors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.bodies import beetle_engine
from sim.bodies.beetle_body import LEGS, PAIRS, BeetleParams
from sim.bodies.controllers import TRIPOD_PHASE, PDMuscleController, TripodGait
from sim.data import optimised_profile, profile_at
from sim.data.thesis import FETI_P2P_CONTOUR_DEG
from sim.params import ParameterError

#: The fixed-body target trajectories (docs/model.md, "Fixed body"); the FeTi flexes in swing by
#: the thesis's FeTi excursion of 17 deg (sec. 7.2.2, from [108]).
TARGETS = TripodGait(ramp_s=0.0, feti_swing_deg=FETI_P2P_CONTOUR_DEG)
_PAIR_OF_LEG = np.array([int(leg[1]) - 1 for leg in LEGS])
_PHASE_OF_LEG = np.array([TRIPOD_PHASE[leg] / (2 * math.pi) for leg in LEGS])


@dataclass
class FixedBodyFit:
    """Best knots (3 pairs, 2 joints, 2 muscles, knots), the tracking RMSE [deg] before
    (all muscles at the initial guess) and after, and the error of every evaluation."""

    knots: np.ndarray
    initial_rmse_deg: float
    best_rmse_deg: float
    history: list

    def profile(self, f_hz: float):
        return profile_function(self.knots, f_hz)


def profile_function(knots: np.ndarray, f_hz: float, joints=(1, 2)):
    """activation_profile(t [s]) -> (6 legs, 3 joints, 2 muscles) from the pair knots, on the
    given joints (1 CFe, 2 FeTi; the others get no activation)."""
    per_leg = np.asarray(knots, dtype=float)[_PAIR_OF_LEG]  # (6 legs, 2 joints, 2 muscles, knots)
    on = np.zeros((1, 3, 1))
    on[0, list(joints)] = 1.0

    def profile(t: float) -> np.ndarray:
        out = np.zeros((len(LEGS), 3, 2))
        out[:, 1:] = profile_at(per_leg, (f_hz * t + _PHASE_OF_LEG)[:, None, None])
        return out * on

    return profile


#: The readings (docs/model.md 7q) each stored profile was fitted under, by length reading; the
#: Fig. 7.3 maps that drive the limb with one run under them too (refit: sim.tools.fit_profile).
PROFILE_READINGS = {"rest": {"length_convention": "rest", "contact_exclusions": "all_pairs", "posture": "ours"},
                    "printed": {"length_convention": "printed", "contact_exclusions": "contralateral",
                                "posture": "ours"}}


def tracking_rmse(knot_sets, gait: TripodGait, duration: float, settle: float, body: BeetleParams,
                  nthread: int = 1, printed: bool = False) -> np.ndarray:
    """RMSE [deg] of all CFe and FeTi angles against the gait's targets after ``settle`` [s],
    one per set of knots, all simulated in one batch (``printed``: the printed length reading)."""
    cells = [beetle_engine.Cell(body=body, gait=gait, controller=PDMuscleController(),
                                profile=profile_function(k, gait.f_hz), printed=printed) for k in knot_sets]
    runs = beetle_engine.run(cells, duration, record_every=5, nthread=nthread)
    out = []
    for run in runs:
        keep = run.t >= settle
        err = run.q_deg[keep][:, :, 1:] - run.target_deg[keep][:, :, 1:]
        out.append(float(np.sqrt(np.mean(err ** 2))))
    return np.array(out)


def optimise(gait: TripodGait = TARGETS, *, budget: int = 200, knots: int = 6,
             strides: float = 2.0, seed: int = 0, initial: float = 0.05, batch: int = 1,
             nthread: int = 1, lengths: str = "rest") -> FixedBodyFit:
    """Fit the activation knots with nevergrad's OnePlusOne (``budget`` simulations of
    ``strides`` strides each, the first half stride discarded), from all knots at
    ``initial``, ``batch`` candidates per round on ``nthread`` threads, under the readings
    :data:`PROFILE_READINGS` holds for the length reading ``lengths``."""
    import nevergrad as ng
    if not (1 <= budget <= 100_000 and 2 <= knots <= 64 and 1 <= batch <= 256):
        raise ParameterError("budget", "budget must be in 1..100000, knots in 2..64 and batch in 1..256")
    readings = PROFILE_READINGS[lengths]
    printed = readings["length_convention"] == "printed"
    body = BeetleParams(fixed_body=True, lock_thc=True, contact_exclusions=readings["contact_exclusions"],
                        posture=readings["posture"])
    duration = strides / gait.f_hz
    settle = 0.5 / gait.f_hz
    shape = (len(PAIRS), 2, 2, knots)
    x0 = np.full(shape, initial)
    param = ng.p.Array(init=x0, lower=0.0, upper=1.0)
    param.random_state = np.random.RandomState(seed)
    opt = ng.optimizers.OnePlusOne(parametrization=param, budget=budget, num_workers=batch)
    history: list[float] = []
    first = float(tracking_rmse([x0], gait, duration, settle, body, printed=printed)[0])
    while len(history) < budget:
        cands = [opt.ask() for _ in range(min(batch, budget - len(history)))]
        losses = tracking_rmse([c.value for c in cands], gait, duration, settle, body, nthread, printed)
        for c, loss in zip(cands, losses):
            opt.tell(c, float(loss))
        history.extend(float(x) for x in losses)
    best = opt.provide_recommendation().value
    return FixedBodyFit(knots=best, initial_rmse_deg=first,
                        best_rmse_deg=float(tracking_rmse([best], gait, duration, settle, body,
                                                          printed=printed)[0]),
                        history=history)


@dataclass(frozen=True)
class StoredProfile:
    """The optimised profile of :data:`sim.data.OPTIMISED_PROFILE`: knots (3 pairs, 2 joints [CFe, FeTi],
    2 muscles [flexor, extensor], knots), the stride frequency it was fitted at [Hz], the
    fit's settings and its tracking RMSE [deg] before and after."""

    knots: np.ndarray
    f_hz: float
    settings: dict
    initial_rmse_deg: float
    best_rmse_deg: float


def stored_profile(lengths: str = "rest") -> StoredProfile:
    """The profile fitted under the length reading ``lengths`` and shipped with the package
    (:mod:`sim.data`; not re-fitted at run time)."""
    d = optimised_profile(lengths)
    return StoredProfile(knots=np.asarray(d["knots"], dtype=float), f_hz=float(d["f_hz"]),
                         settings=d["settings"], initial_rmse_deg=float(d["initial_rmse_deg"]),
                         best_rmse_deg=float(d["best_rmse_deg"]))
