"""Fit the fixed-body activation profiles again (sec. 7.2.2) and rewrite the stored ones
(``sim/data/optimised_profile.json``, or ``optimised_profile_printed.json`` with
``--lengths printed``; the Fig. 7.3 B-D maps use them):
``python -m sim.tools.fit_profile [--lengths rest|printed --budget N --seed K ...]``. Minutes on 2 cores."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sim.bodies.fixed_body import PROFILE_READINGS, TARGETS, optimise
from sim.data import PROFILE_FILES


def main(argv=None) -> None:
    import nevergrad as ng
    ap = argparse.ArgumentParser(prog="python -m sim.tools.fit_profile", description=__doc__)
    ap.add_argument("--budget", type=int, default=1200, help="simulations of the optimiser")
    ap.add_argument("--knots", type=int, default=6, help="knots per muscle and stride")
    ap.add_argument("--strides", type=float, default=2.0, help="strides per simulation")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--batch", type=int, default=8, help="candidates simulated together")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--lengths", choices=tuple(PROFILE_FILES), default="rest",
                    help="the length reading to fit under (its readings: fixed_body.PROFILE_READINGS)")
    ap.add_argument("--out", type=Path, default=None, help="default: the stored file of --lengths")
    a = ap.parse_args(argv)
    out = a.out or PROFILE_FILES[a.lengths]
    gait = TARGETS
    fit = optimise(gait, budget=a.budget, knots=a.knots, strides=a.strides, seed=a.seed, batch=a.batch,
                   nthread=a.threads, lengths=a.lengths)
    settings = {"readings": PROFILE_READINGS[a.lengths],
                "budget": a.budget, "knots": a.knots, "strides": a.strides, "seed": a.seed, "batch": a.batch,
                "optimiser": f"nevergrad {ng.__version__} OnePlusOne", "targets": {k: v for k, v in gait.as_dict().items()}}
    out.write_text(json.dumps({"f_hz": gait.f_hz, "settings": settings,
                                 "initial_rmse_deg": fit.initial_rmse_deg, "best_rmse_deg": fit.best_rmse_deg,
                                 "knots": np.round(fit.knots, 6).tolist()}, indent=1) + "\n")
    print(f"tracking RMSE {fit.initial_rmse_deg:.2f} -> {fit.best_rmse_deg:.2f} deg; wrote {out.name}")


if __name__ == "__main__":
    main()
