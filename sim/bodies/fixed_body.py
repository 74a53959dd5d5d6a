"""Fixed-body mode (sec. 7.2.2): thorax welded, ThC locked, CFe and FeTi driven by
prescribed activation profiles that an optimiser (nevergrad's OnePlusOne) fits over a
stride to track target joint trajectories (default: the tripod targets of
sim.bodies.controllers).

A profile is periodic over one stride: ``knots`` values per muscle, linearly
interpolated. To keep the search small the legs of a pair (front, middle, hind) share a
profile, the right leg's shifted by the tripod's half cycle, so there are
3 pairs x 2 joints x 2 muscles x ``knots`` parameters in [0, 1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.bodies.beetle import simulate
from sim.bodies.beetle_body import LEGS, PAIRS, BeetleParams
from sim.bodies.controllers import TRIPOD_PHASE, PDMuscleController, TripodGait
from sim.params import ParameterError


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


def profile_function(knots: np.ndarray, f_hz: float):
    """activation_profile(t) -> (6 legs, 3 joints, 2 muscles) from the pair knots."""
    knots = np.asarray(knots, dtype=float)
    n = knots.shape[-1]
    grid = np.arange(n + 1) / n

    def profile(t: float) -> np.ndarray:
        out = np.zeros((len(LEGS), 3, 2))
        for i, leg in enumerate(LEGS):
            pair = PAIRS.index({"1": "front", "2": "middle", "3": "hind"}[leg[1]])
            phase = (f_hz * t + TRIPOD_PHASE[leg] / (2 * math.pi)) % 1.0
            for j in (0, 1):  # CFe, FeTi
                for mus in (0, 1):
                    v = knots[pair, j, mus]
                    out[i, j + 1, mus] = np.interp(phase, grid, np.r_[v, v[0]])
        return out

    return profile


def tracking_rmse(knots, gait: TripodGait, duration: float, settle: float, body: BeetleParams) -> float:
    """RMSE [deg] of all CFe and FeTi angles against the gait's targets after ``settle`` [s]."""
    run = simulate(body, gait, PDMuscleController(), duration,
                   activation_profile=profile_function(knots, gait.f_hz), record_every=5)
    keep = run.t >= settle
    err = run.q_deg[keep][:, :, 1:] - run.target_deg[keep][:, :, 1:]
    return float(np.sqrt(np.mean(err ** 2)))


def optimise(gait: TripodGait = TripodGait(ramp_s=0.0), *, budget: int = 200, knots: int = 6,
             strides: float = 2.0, seed: int = 0, initial: float = 0.05) -> FixedBodyFit:
    """Fit the activation knots with nevergrad's OnePlusOne (``budget`` simulations of
    ``strides`` strides each, the first half stride discarded), from all knots at ``initial``."""
    import nevergrad as ng
    if not (1 <= budget <= 100_000 and 2 <= knots <= 64):
        raise ParameterError("budget", "budget must be in 1..100000 and knots in 2..64")
    body = BeetleParams(fixed_body=True, lock_thc=True)
    duration = strides / gait.f_hz
    settle = 0.5 / gait.f_hz
    shape = (len(PAIRS), 2, 2, knots)
    x0 = np.full(shape, initial)
    param = ng.p.Array(init=x0, lower=0.0, upper=1.0)
    param.random_state = np.random.RandomState(seed)
    opt = ng.optimizers.OnePlusOne(parametrization=param, budget=budget)
    history = []
    first = tracking_rmse(x0, gait, duration, settle, body)
    for _ in range(budget):
        cand = opt.ask()
        loss = tracking_rmse(cand.value, gait, duration, settle, body)
        opt.tell(cand, loss)
        history.append(loss)
    best = opt.provide_recommendation().value
    return FixedBodyFit(knots=best, initial_rmse_deg=first,
                        best_rmse_deg=tracking_rmse(best, gait, duration, settle, body), history=history)
