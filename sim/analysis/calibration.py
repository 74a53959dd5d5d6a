"""Calibration against recorded traces: loading a trace, RMSE (eq. 5.1) and the
differential-evolution fit of the single-MTU model's five groups (section 5.3.1).

A trace is a CSV of time [s] and joint angle [deg]. The fit uses SciPy's
``differential_evolution`` with the thesis's settings: bounds (35, 80) for eta_a,
(0.1, 20) for eta_p and mu_j, (0.01, 5) for gamma, (1e-5, 1e-2) for J_hat; best1bin,
15 individuals per parameter, mutation (0.5, 1), recombination 0.7, tol 0.01, at most 1000
generations, Latin hypercube initialisation, L-BFGS-B polish; objective the sum of
squared residuals. Each generation is one batched engine call (``vectorized=True``),
integrated semi-implicitly at the thesis's 0.1 ms (scheme "imex", stable for J_hat down
to 1e-5). A seed makes a run reproducible; an ensemble repeats it with seeds
seed, seed + 1, ... and keeps the best.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import differential_evolution

from sim.joints import engine
from sim.params import ParameterError
from sim.joints.stimuli import Pulses, Stimulus

from sim.joints.single_mtu import FIT_PARAMS  # noqa: F401  (declared with the model it fits)
THESIS_BOUNDS = {"eta_a": (35.0, 80.0), "eta_p": (0.1, 20.0), "mu_j": (0.1, 20.0),
                 "gamma": (0.01, 5.0), "J_hat": (1e-5, 1e-2)}
MAX_TRACE_BYTES = 1_000_000
MAX_TRACE_ROWS = 100_000


@dataclass(frozen=True)
class Trace:
    """A recorded trajectory: ``t`` [s], strictly increasing, and ``theta_deg`` [deg]."""

    t: np.ndarray
    theta_deg: np.ndarray

    def __post_init__(self):
        t, th = np.asarray(self.t, dtype=float), np.asarray(self.theta_deg, dtype=float)
        if t.ndim != 1 or t.shape != th.shape or t.size < 2:
            raise ParameterError("trace", "needs at least two rows of time and angle")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(th))):
            raise ParameterError("trace", "times and angles must be finite numbers")
        if not np.all(np.diff(t) > 0):
            raise ParameterError("trace", "times must be strictly increasing")
        if t[0] < 0:
            raise ParameterError("trace", "times must be >= 0 s")


def load_trace_csv(text: str | bytes) -> Trace:
    """Parse a CSV of two columns, time [s] and angle [deg]; one optional header row."""
    if isinstance(text, bytes):
        if len(text) > MAX_TRACE_BYTES:
            raise ParameterError("trace", f"larger than {MAX_TRACE_BYTES} bytes")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError:
            raise ParameterError("trace", "not UTF-8 text") from None
    if len(text.encode("utf-8")) > MAX_TRACE_BYTES:
        raise ParameterError("trace", f"larger than {MAX_TRACE_BYTES} bytes")
    try:
        rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    except csv.Error as e:  # e.g. a bare carriage return inside a field
        raise ParameterError("trace", f"not a CSV table: {e}") from None
    if rows and rows[0][0].strip().startswith("#"):
        rows = rows[1:]
    data = []
    for n, row in enumerate(rows):
        if len(row) != 2:
            raise ParameterError("trace", f"row {n + 1}: expected 2 columns (time s, angle deg), got {len(row)}")
        try:
            data.append((float(row[0]), float(row[1])))
        except ValueError:
            if n == 0:
                continue  # a header
            raise ParameterError("trace", f"row {n + 1}: not numbers: {row!r}") from None
        if len(data) > MAX_TRACE_ROWS:
            raise ParameterError("trace", f"more than {MAX_TRACE_ROWS} rows")
    if len(data) < 2:
        raise ParameterError("trace", "needs at least two rows of time and angle")
    arr = np.asarray(data)
    return Trace(t=arr[:, 0], theta_deg=arr[:, 1])


#: The integration step of a fit's runs [model time unit] (:func:`simulate_at`), and the
#: population per free parameter of its differential evolution (:func:`fit_single_mtu`).
FIT_H_MAX = 1e-4
FIT_POPSIZE = 15


def fit_steps(trace_t, *, free: int, ensemble: int, maxiter: int, popsize: int = FIT_POPSIZE,
              tau: float = 1.0) -> float:
    """The most model steps a fit may take, what bounds its time: ensemble members x the
    population (``popsize`` x ``free`` fitted parameters) x its generations (``maxiter`` + 1,
    the initial one included) x the steps of :data:`FIT_H_MAX` its trace spans (``trace_t``
    [s] over ``tau``). Differential evolution may stop earlier (its ``tol``); the final polish
    adds a few hundred runs, not counted."""
    return float(max(1, ensemble)) * popsize * max(1, free) * (maxiter + 1) * trace_steps(trace_t, tau)


def trace_steps(trace_t, tau: float = 1.0) -> int:
    """The work of one run over the trace (``trace_t`` [s]) in model steps: the steps of
    :data:`FIT_H_MAX` it spans, plus one per row of the trace, at which the run is read and
    compared. The rows count because a fit's generation costs them too: 242 ms at 60,000 rows
    against 17.5 ms at 100 over the same 0.13 s (1,301 steps; issue 29), about 0.3 of a step
    per row; a whole step per row keeps the bound on the safe side."""
    t = np.asarray(trace_t, dtype=float)
    duration = float(t[-1]) / tau
    return math.ceil(max(duration, 0.0) / FIT_H_MAX) + 1 + int(t.size)


def simulate_at(trace_t: np.ndarray, params: dict, stimulus: Stimulus, *, tau: float = 1.0,
                scheme: str = "imex", h_max: float = FIT_H_MAX) -> np.ndarray:
    """Single-MTU angles [deg] at the trace's times [s] for every cell of ``params``."""
    duration = float(trace_t[-1]) / tau
    dt_out = min(1e-3, duration / 10)
    dt_out = h_max * max(1, round(dt_out / h_max))
    from sim import models  # the engine model whose spec declares the fit (ModelSpec.fit)
    tr = engine.simulate_batch(models.declaring("fit").name, params, stimulus, duration + dt_out, dt_out=dt_out,
                               scheme=scheme, h_max=h_max)
    th = np.degrees(tr.theta)
    return np.stack([np.interp(trace_t / tau, tr.t, row) for row in th])


@dataclass
class FitResult:
    """Best parameters, their sum of squared residuals [deg^2] and RMSE [deg], and every
    ensemble member as (seed, params, sse)."""

    params: dict
    sse: float
    rmse: float
    nfev: int
    members: list = field(default_factory=list)


def fit_single_mtu(trace: Trace, stimulus: Stimulus = Pulses(width=0.003), *, fixed: dict | None = None,
                   bounds: dict | None = None, seed: int = 0, ensemble: int = 1, popsize: int = FIT_POPSIZE,
                   maxiter: int = 1000, tol: float = 0.01, polish: bool = True) -> FitResult:
    """Fit the single-MTU groups to ``trace`` by differential evolution (module docstring).

    ``fixed`` holds other model parameters (e.g. theta0_deg); ``bounds`` overrides the
    thesis's bounds per parameter; ``ensemble`` independent runs, the best is kept."""
    bounds = {**THESIS_BOUNDS, **(bounds or {})}
    fixed = dict(fixed or {})
    names = [n for n in FIT_PARAMS if n not in fixed]
    for n in names:
        lo, hi = bounds[n]
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
            raise ParameterError(f"bounds.{n}", "need finite 0 <= low < high")
    t = np.asarray(trace.t, dtype=float)
    ref = np.asarray(trace.theta_deg, dtype=float)
    counter = {"n": 0}

    def sse(x):
        x = np.asarray(x, dtype=float)
        single = x.ndim == 1
        X = x[:, None] if single else x
        params = {**fixed, **{n: X[i] for i, n in enumerate(names)}}
        sim = simulate_at(t, params, stimulus)
        counter["n"] += X.shape[1]
        err = np.sum((sim - ref[None, :]) ** 2, axis=1)
        err = np.where(np.isfinite(err), err, 1e12)  # flagged cells lose
        return float(err[0]) if single else err

    members = []
    for k in range(max(1, ensemble)):
        res = differential_evolution(sse, [bounds[n] for n in names], strategy="best1bin",
                                     popsize=popsize, mutation=(0.5, 1.0), recombination=0.7,
                                     tol=tol, maxiter=maxiter, init="latinhypercube", polish=polish,
                                     seed=seed + k, vectorized=True, updating="deferred")
        members.append((seed + k, dict(zip(names, map(float, res.x))), float(res.fun)))
    best = min(members, key=lambda m: m[2])
    return FitResult(params={**fixed, **best[1]}, sse=best[2], rmse=math.sqrt(best[2] / len(t)),
                     nfev=counter["n"], members=members)
