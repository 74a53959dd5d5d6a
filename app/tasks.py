"""The work a job's tasks do, run in worker processes (local or Dask). Plain data in and out:
a task never touches the store, so a worker can run anywhere."""

from __future__ import annotations

import os
import time

import numpy as np

from app.results import npz_bytes, pack_json


def warm_up() -> None:
    """Load the models and their compiled kernels (from numba's cache) once per worker."""
    from sim.requests import RunRequest
    from sim import models
    for spec in models.MODELS.values():
        if not spec.costly:
            RunRequest.parse({"model": spec.name, "duration": 0.01}).run()


def simulation(request: dict) -> dict:
    """One run: its JSON result (gzip) and replay (npz) as bytes, and how long it took [s]."""
    from sim.requests import RunRequest
    t0 = time.perf_counter()
    out = RunRequest(**request).run()
    replay = out.replay
    return {"result": pack_json(out.to_json()),
            "replay": npz_bytes(replay) if replay is not None else None,
            "elapsed_s": time.perf_counter() - t0}


def sweep_cells(spec: dict, cells: list[int], threads: int | None = None) -> dict:
    """Value, flag and the other metrics of the given flat cells of a sweep; a batched model's
    batch is stepped on ``threads`` threads (default: the worker's)."""
    from sim.analysis.sweeps import SweepSpec, run_sweep
    s = SweepSpec.from_dict(spec)
    idx = np.asarray(cells, dtype=int)
    # In this process, on the worker's threads (the pool sets NUMBA_NUM_THREADS to them): a
    # batch of beetles is stepped on them too.
    if threads is None:
        threads = int(os.environ.get("NUMBA_NUM_THREADS", "1"))
    threads = threads if s.model_spec.batched else 1
    if s.model_spec.records_every_metric:
        return _every_metric(s, idx, threads)
    r = run_sweep(s, cells=idx, workers=threads)
    return {"cells": idx.tolist(), "values": r.values.ravel()[idx].tolist(),
            "flags": r.flags.ravel()[idx].tolist(),
            "extra": {k: v.ravel()[idx].tolist() for k, v in r.extra.items()}}


def _every_metric(s, idx: np.ndarray, threads: int) -> dict:
    """:func:`sweep_cells` of a model whose runs measure every metric at once, chunked as
    ``run_sweep`` chunks them, with each metric's value and flag kept too (``metrics``: the
    service's cell store serves them to the other maps over the same runs) and, where the model
    draws its runs small, each cell's sketch (``sketches``, None for a model without)."""
    from sim.analysis.sweeps.runner import extra_metrics, run_chunk
    model = s.model_spec
    chunk = model.sweep_chunk if model.batched else max(1, min(model.sweep_chunk, -(-len(idx) // 16)))
    names = extra_metrics(s)
    out = {"cells": idx.tolist(), "values": [], "flags": [], "extra": {k: [] for k in names}, "metrics": {},
           "sketches": []}
    for i in range(0, len(idx), chunk):
        res = run_chunk(s.to_dict(), idx[i:i + chunk].tolist(), threads)
        out["values"] += np.asarray(res.values[s.metric], dtype=float).tolist()
        out["flags"] += np.asarray(res.flags[s.metric], dtype=np.int64).tolist()
        for k in names:
            out["extra"][k] += np.asarray(res.values[k] if k in res.values else res.extra[k], dtype=float).tolist()
        out["sketches"] += res.sketches if res.sketches is not None else [None] * len(res.values[s.metric])
        for k in res.values:
            v, f = out["metrics"].setdefault(k, ([], []))
            v += np.asarray(res.values[k], dtype=float).tolist()
            f += np.asarray(res.flags[k], dtype=np.int64).tolist()
        for k in res.extra:
            v, f = out["metrics"].setdefault(k, ([], []))
            v += np.asarray(res.extra[k], dtype=float).tolist()
            f += [0] * len(res.extra[k])
    return out


def fit(trace: dict, options: dict) -> dict:
    """Differential-evolution fit of the single-MTU groups to a trace (section 5.3.1)."""
    from sim.analysis.calibration import Trace, fit_single_mtu
    t0 = time.perf_counter()
    r = fit_single_mtu(Trace(t=np.asarray(trace["t"]), theta_deg=np.asarray(trace["theta_deg"])), **options)
    return {"result": pack_json({"params": r.params, "sse": r.sse, "rmse_deg": r.rmse, "nfev": r.nfev,
                                 "members": [{"seed": s, "params": p, "sse": e} for s, p, e in r.members]}),
            "replay": None, "elapsed_s": time.perf_counter() - t0}
