"""Parameter sweeps: a spec (data) in, a gridded result (array with its axes) out.

A :class:`SweepSpec` names the model, its fixed parameters, the stimulus, one or two
axes (any model or stimulus parameter, linear or log spaced) and the metric. The sweep
runs the cells in chunks through the batched engine, reporting progress after each
chunk, and returns a :class:`SweepResult` with per-cell values and flags, the spec and
the code version. Nothing here knows about HTTP or plotting.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Literal

import numpy as np

from sim import code_version, models

from sim.analysis import metrics

from sim.joints import engine
from sim.joints.engine import OK, UNDEFINED
from sim.params import ParameterError

METRICS = ("theta_peak", "peak_velocity", "tau_relax", "theta_p2p", "theta_ext", "theta_fl",
           "theta_final", "rmse")
METRIC_UNITS = {"theta_peak": "deg", "peak_velocity": "deg/τ", "tau_relax": "τ", "theta_p2p": "deg",
                "theta_ext": "deg", "theta_fl": "deg", "theta_final": "deg", "rmse": "deg"}
ENGINE_MODELS = ("single_mtu", "antagonistic")
PHYSICS_METRICS = ("theta_peak", "peak_velocity", "tau_relax", "theta_final", "rmse")
BEETLE_METRICS = ("cfe_rmse_deg", "p2p_ratio", "mean_speed_cm_s", "forward_distance_cm",
                  "min_thorax_height_cm", "max_tilt_deg", "lateral_drift_cm", "feti_p2p_deg")
METRICS = METRICS + BEETLE_METRICS
METRIC_UNITS.update({"cfe_rmse_deg": "deg", "p2p_ratio": "1", "mean_speed_cm_s": "cm/s",
                     "forward_distance_cm": "cm", "min_thorax_height_cm": "cm", "max_tilt_deg": "deg",
                     "lateral_drift_cm": "cm", "feti_p2p_deg": "deg"})
PROCESS_MODELS = ("locust_joint", "beetle")
SWEEP_MODELS = ENGINE_MODELS + PROCESS_MODELS


@dataclass(frozen=True, kw_only=True)
class Axis:
    """One sweep axis: ``count`` values of parameter ``name`` from ``start`` to ``stop``."""

    name: str
    start: float
    stop: float
    count: int
    scale: Literal["linear", "log"] = "log"

    def __post_init__(self):
        if self.scale not in ("linear", "log"):
            raise ParameterError(f"axes.{self.name}.scale", "must be 'linear' or 'log'")
        if not (isinstance(self.count, int) and 1 <= self.count <= 4096):
            raise ParameterError(f"axes.{self.name}.count", "must be an integer in 1..4096")
        if not (math.isfinite(self.start) and math.isfinite(self.stop)):
            raise ParameterError(f"axes.{self.name}", "start and stop must be finite")
        if self.scale == "log" and (self.start <= 0 or self.stop <= 0):
            raise ParameterError(f"axes.{self.name}", "log axes need start and stop > 0")

    def values(self) -> np.ndarray:
        if self.scale == "log":
            return np.logspace(math.log10(self.start), math.log10(self.stop), self.count)
        return np.linspace(self.start, self.stop, self.count)


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """What to sweep. ``stimulus`` is {"kind": name, **parameters}; ``metric_options`` are
    passed to the metric (tau_relax: reference, start, mode; theta_p2p: cycles)."""

    model: str
    axes: tuple[Axis, ...]
    metric: str
    fixed: dict = field(default_factory=dict)
    stimulus: dict = field(default_factory=lambda: {"kind": "none"})
    duration: float = 5.0
    dt_out: float = 2e-3
    scheme: str = "rk4"
    h_max: float | None = None
    metric_options: dict = field(default_factory=dict)
    title: str = ""

    def __post_init__(self):
        if self.model not in SWEEP_MODELS:
            raise ParameterError("model", f"sweeps support {SWEEP_MODELS}, got {self.model!r}")
        if self.metric not in METRICS:
            raise ParameterError("metric", f"unknown metric {self.metric!r}; known: {', '.join(METRICS)}")
        if not 1 <= len(self.axes) <= 2:
            raise ParameterError("axes", "need one or two axes")
        names = [a.name for a in self.axes]
        if len(set(names)) != len(names):
            raise ParameterError("axes", "axis names must differ")
        if self.metric == "rmse" and self.trace() is None:
            raise ParameterError("metric_options.trace", "rmse needs a reference trace {t, theta_deg}")
        if self.model == "locust_joint":
            self._validate_physics(names)
            return
        if self.model == "beetle":
            self._validate_beetle(names)
            return
        kind = self.stimulus.get("kind", "none")
        known = set(models.get(self.model).params) | set(models.stimulus_params(kind)
                                                          if kind in models.STIMULI else {})
        for n in names:
            if n not in known:
                raise ParameterError(f"axes.{n}", f"not a parameter of {self.model} or of stimulus {kind!r}")
        if self.metric == "theta_p2p" and kind != "sine":
            raise ParameterError("metric", "theta_p2p needs the sine stimulus (it is measured per period)")
        # Build once to validate fixed parameters and stimulus early.
        self.cell_inputs(np.zeros(0, dtype=int))

    def _validate_physics(self, names):
        from sim.bodies import locust
        if self.metric not in PHYSICS_METRICS:
            raise ParameterError("metric", f"locust_joint sweeps measure {PHYSICS_METRICS}")
        if self.stimulus.get("kind") != "protocol":
            raise ParameterError("stimulus.kind", "locust_joint sweeps take {'kind': 'protocol', 'name', 'drive'}")
        locust.protocol(self.stimulus.get("name", "single_spike"), self.stimulus.get("drive", "activation"))
        known = locust.parameter_infos()
        for n in names:
            if n not in known:
                raise ParameterError(f"axes.{n}", "not a parameter of locust_joint")
        locust.from_flat({**self.fixed, **{a.name: a.start for a in self.axes}})

    def _validate_beetle(self, names):
        from sim.bodies import beetle
        if self.metric not in BEETLE_METRICS:
            raise ParameterError("metric", f"beetle sweeps measure {BEETLE_METRICS}")
        known = beetle.parameter_infos()
        for n in names:
            if n not in known:
                raise ParameterError(f"axes.{n}", "not a numeric parameter of beetle")
        if not 0 < self.duration <= 60:
            raise ParameterError("duration", "beetle sweeps run 0-60 s per cell")
        for k, v in self.fixed.items():
            if k not in known and k not in ("terrain", "mode", "drive", "limb"):
                raise ParameterError(f"fixed.{k}", "not a parameter of beetle")

    def trace(self):
        """The reference trace (t [s or tau], theta [deg]) of metric_options, if any."""
        tr = self.metric_options.get("trace")
        if tr is None:
            return None
        t = np.asarray(tr.get("t", ()), dtype=float)
        th = np.asarray(tr.get("theta_deg", ()), dtype=float)
        if t.ndim != 1 or t.shape != th.shape or t.size < 2 or not np.all(np.diff(t) > 0):
            raise ParameterError("metric_options.trace", "needs equal-length t (increasing) and theta_deg")
        return t, th

    def with_count(self, n: int) -> "SweepSpec":
        """The same sweep with ``n`` cells along every axis (a coarse preview or a finer map)."""
        return dataclasses.replace(self, axes=tuple(dataclasses.replace(a, count=n) for a in self.axes))

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.count for a in self.axes)

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.shape))

    def grid(self) -> dict[str, np.ndarray]:
        """Flattened per-cell axis values (C order: the last axis varies fastest)."""
        mesh = np.meshgrid(*[a.values() for a in self.axes], indexing="ij")
        return {a.name: m.ravel() for a, m in zip(self.axes, mesh)}

    def cell_inputs(self, cells: np.ndarray):
        """(params, stimulus) for the given flat cell indices."""
        kind = self.stimulus.get("kind", "none")
        stim_names = set(models.stimulus_params(kind)) if kind in models.STIMULI else set()
        grid = {k: v[cells] for k, v in self.grid().items()} if len(cells) else {}
        params = dict(self.fixed)
        stim_values = {k: v for k, v in self.stimulus.items() if k != "kind"}
        for name, values in grid.items():
            (stim_values if name in stim_names else params)[name] = values
        if not len(cells):  # validation only: scalars
            for a in self.axes:
                (stim_values if a.name in stim_names else params)[a.name] = a.start
        stimulus = models.make_stimulus(kind, stim_values)
        if not len(cells):
            engine.pack_params(self.model, params, 1)
        return params, stimulus

    def cell_request(self, index: int | tuple[int, ...]) -> dict:
        """The single run behind one cell (flat index or one index per axis), as
        {model, params, stimulus, duration, options}: what a click on a map re-simulates or
        replays (options: the integration settings, so the re-run is the same computation)."""
        flat = int(np.ravel_multi_index(index, self.shape)) if isinstance(index, tuple) else int(index)
        if not 0 <= flat < self.n_cells:
            raise ParameterError("cell", f"must be in 0..{self.n_cells - 1}")
        point = {k: float(v[flat]) for k, v in self.grid().items()}
        stimulus = dict(self.stimulus)
        params = dict(self.fixed)
        stim_names = (set(models.stimulus_params(stimulus.get("kind", "none")))
                      if self.model in ENGINE_MODELS else set())
        for k, v in point.items():
            (stimulus if k in stim_names else params)[k] = v
        options = ({"dt_out": self.dt_out, "scheme": self.scheme, "h_max": self.h_max}
                   if self.model in ENGINE_MODELS else {})
        return {"model": self.model, "params": params, "stimulus": stimulus, "duration": self.duration,
                "options": options}

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["axes"] = [dataclasses.asdict(a) for a in self.axes]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "SweepSpec":
        d = dict(d)
        d["axes"] = tuple(Axis(**a) for a in d.get("axes", ()))
        unknown = set(d) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParameterError(sorted(unknown)[0], "unknown field of a sweep spec")
        return cls(**d)


@dataclass
class SweepResult:
    """Per-cell ``values`` (shape = spec.shape, NaN where undefined) and integer ``flags``;
    ``extra`` holds the other metrics where a run yields several (physics joint)."""

    spec: SweepSpec
    values: np.ndarray
    flags: np.ndarray
    axes: dict[str, np.ndarray]
    unit: str
    code_version: str = field(default_factory=code_version)
    elapsed_s: float = 0.0
    extra: dict = field(default_factory=dict)

    def iso_line(self, level: float, of: str | None = None) -> list[tuple[float, float]]:
        """Points (x, y) where metric ``of`` (default: the sweep's metric) crosses ``level``, by
        linear interpolation along both grid directions (in log space on log axes). For a
        two-axis map; x is the first axis. E.g. equal peak amplitude to a target peak."""
        field_ = self.values if of in (None, self.spec.metric) else self.extra[of]
        if len(self.spec.axes) != 2:
            raise ValueError("iso lines need two axes")
        ax = [a.values() for a in self.spec.axes]
        tf = [np.log10 if a.scale == "log" else (lambda v: v) for a in self.spec.axes]
        inv = [(lambda v: 10 ** v) if a.scale == "log" else (lambda v: v) for a in self.spec.axes]
        u, v = tf[0](ax[0]), tf[1](ax[1])
        z = field_ - level
        pts = []
        for i in range(len(u)):
            for j in range(len(v)):
                for di, dj in ((1, 0), (0, 1)):
                    i2, j2 = i + di, j + dj
                    if i2 >= len(u) or j2 >= len(v):
                        continue
                    a, b = z[i, j], z[i2, j2]
                    if np.isfinite(a) and np.isfinite(b) and a != b and (a <= 0 < b or b <= 0 < a):
                        w = a / (a - b)
                        pts.append((float(inv[0](u[i] + w * (u[i2] - u[i]))),
                                    float(inv[1](v[j] + w * (v[j2] - v[j])))))
        return pts

    def to_json(self) -> dict:
        target = self.spec.metric_options.get("target_peak_deg")
        iso = {}
        if target is not None and len(self.spec.axes) == 2:
            peak = "theta_peak" if self.spec.metric == "theta_peak" or "theta_peak" in self.extra else None
            if peak:
                iso = {"iso_line": {"metric": "theta_peak", "level": target,
                                    "points": self.iso_line(target, of=peak)}}
        return {**iso, "spec": self.spec.to_dict(), "unit": self.unit, "code_version": self.code_version,
                "elapsed_s": self.elapsed_s,
                "axes": {k: v.tolist() for k, v in self.axes.items()},
                "values": np.where(np.isfinite(self.values), self.values, None).tolist(),
                "flags": self.flags.tolist(), "flag_names": engine.FLAG_NAMES,
                "extra": {k: np.where(np.isfinite(v), v, None).tolist() for k, v in self.extra.items()}}

    @classmethod
    def load(cls, path) -> "SweepResult":
        """Read a result written by :meth:`save` (a .npz or .json path, or an open binary npz file)."""
        if str(path).endswith(".json"):
            with open(path) as f:
                d = json.load(f)
            values = np.array([[np.nan if x is None else x for x in row] if isinstance(row, list)
                               else (np.nan if row is None else row) for row in d["values"]], dtype=float)
            return cls(spec=SweepSpec.from_dict(d["spec"]), values=values,
                       flags=np.asarray(d["flags"], dtype=np.int64),
                       axes={k: np.asarray(v) for k, v in d["axes"].items()}, unit=d["unit"],
                       code_version=d["code_version"], elapsed_s=d["elapsed_s"],
                       extra={k: np.array(v, dtype=float) for k, v in d.get("extra", {}).items()})
        with np.load(path, allow_pickle=False) as z:
            axes = {k[5:]: z[k] for k in z.files if k.startswith("axis_")}
            extra = {k[6:]: z[k] for k in z.files if k.startswith("extra_")}
            return cls(spec=SweepSpec.from_dict(json.loads(str(z["spec"]))), values=z["values"],
                       flags=z["flags"], axes=axes, unit=str(z["unit"]), code_version=str(z["code_version"]),
                       elapsed_s=float(z["elapsed_s"]) if "elapsed_s" in z.files else 0.0, extra=extra)

    def save(self, path) -> None:
        """Write to a .json or .npz path, or as npz to an open binary file."""
        if str(path).endswith(".json"):
            with open(path, "w") as f:
                json.dump(self.to_json(), f)
            return
        np.savez_compressed(path, values=self.values, flags=self.flags,
                            spec=json.dumps(self.spec.to_dict()), code_version=self.code_version,
                            unit=self.unit, elapsed_s=self.elapsed_s, **{f"axis_{k}": v for k, v in self.axes.items()},
                            **{f"extra_{k}": v for k, v in self.extra.items()})


def passive_equilibrium(model: str, full: dict) -> np.ndarray:
    """Angle [rad] where the passive torque (no activation, no velocity) vanishes, per cell.

    Found by bisection between theta_rest and the gravity-free angle theta_g, where the
    passive elements and gravity pull in opposite directions; theta_rest when gravity is
    off or vanishes at rest. ``full`` are the per-cell arrays of :func:`engine.pack_params`."""
    P, _ = engine.pack_params(model, full, len(full["gamma"]))
    model_id = engine.MODELS[model][0]
    rest = P[:, engine.P_TH_REST]
    g0 = P[:, engine.P_GRAV0]
    lo = np.where(g0 < rest, g0 + 1e-9, rest)
    hi = np.where(g0 < rest, rest, g0 - 1e-9)
    f_lo = engine.static_torque(model_id, P, lo)
    # Without a sign change the passive elements cannot hold the joint against gravity
    # (e.g. eta_j = 0): it settles where gravity vanishes.
    holds = np.sign(f_lo) != np.sign(engine.static_torque(model_id, P, hi))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        f_mid = engine.static_torque(model_id, P, mid)
        same = np.sign(f_mid) == np.sign(f_lo)
        lo = np.where(same, mid, lo)
        f_lo = np.where(same, f_mid, f_lo)
        hi = np.where(same, hi, mid)
    eq = np.where(holds, 0.5 * (lo + hi), g0)
    return np.where((full["gamma"] > 0) & (g0 != rest), eq, rest)


def evaluate_metric(spec: SweepSpec, tr: engine.Trajectories, stimulus) -> tuple[np.ndarray, np.ndarray]:
    """The spec's metric for every cell of ``tr``; returns (values, flags)."""
    opts = dict(spec.metric_options)
    m = spec.metric
    n = tr.theta.shape[0]
    flags = np.full(n, OK)
    if m == "theta_peak":
        v = metrics.theta_peak(tr.t, tr.theta)
    elif m == "peak_velocity":
        v = metrics.peak_velocity(tr.t, tr.omega)
    elif m == "theta_final":
        v = np.degrees(tr.theta[:, -1])
    elif m == "tau_relax":
        ref = opts.get("reference", "equilibrium")
        if ref == "equilibrium":
            r = passive_equilibrium(spec.model, tr.params)
        elif ref == "rest":
            r = np.radians(tr.params["theta_rest_deg"])
        elif ref == "initial":
            r = tr.theta[:, 0]
        else:
            raise ParameterError("metric_options.reference", "must be equilibrium, rest or initial")
        v, flags = metrics.tau_relax(tr.t, tr.theta, r, start=opts.get("start", "initial"),
                                     mode=opts.get("mode", "first"))
    elif m == "rmse":
        v = metrics.rmse(tr.t, tr.theta, *spec.trace())
    else:
        period = 1.0 / np.broadcast_to(np.asarray(stimulus.f_hat, dtype=float), (n,))
        p2p, ext, fl, flags = metrics.theta_p2p(tr.t, tr.theta, period, cycles=int(opts.get("cycles", 2)))
        v = {"theta_p2p": p2p, "theta_ext": ext, "theta_fl": fl}[m]
    flags = np.where(tr.flags != OK, tr.flags, flags)
    v = np.where(np.isin(flags, (OK, engine.NOT_PERIODIC)), v, np.nan)
    flags = np.where((flags == OK) & ~np.isfinite(v), UNDEFINED, flags)
    return v, flags


def _physics_chunk(spec_dict: dict, cells: list[int]) -> list[dict]:
    """Worker: metrics of the physics joint or the beetle for the given flat cell indices."""
    from sim.bodies import beetle, locust
    spec = SweepSpec.from_dict(spec_dict)
    grid = spec.grid()
    values = [{**spec.fixed, **{k: float(v[c]) for k, v in grid.items()}} for c in cells]
    if spec.model == "beetle":
        return beetle.run_cells(values, spec.duration)
    st = spec.stimulus
    return locust.run_cells(values, st.get("name", "single_spike"), st.get("drive", "activation"),
                            spec.duration, spec.trace())


def _run_physics(spec: SweepSpec, todo: np.ndarray, chunk: int, workers: int, progress):
    """Cells of a locust_joint sweep, in chunks over ``workers`` processes (1: in process)."""
    metrics_by_cell: dict[int, dict] = {}
    chunks = [todo[i:i + chunk].tolist() for i in range(0, len(todo), chunk)]
    done = 0
    if workers <= 1:
        for c in chunks:
            for cell, m in zip(c, _physics_chunk(spec.to_dict(), c)):
                metrics_by_cell[cell] = m
            done += len(c)
            if progress:
                progress(done, len(todo))
        return metrics_by_cell
    from concurrent.futures import as_completed
    pool = process_pool(workers)
    futures = {pool.submit(_physics_chunk, spec.to_dict(), c): c for c in chunks}
    for fut in as_completed(futures):
        c = futures[fut]
        for cell, m in zip(c, fut.result()):
            metrics_by_cell[cell] = m
        done += len(c)
        if progress:
            progress(done, len(todo))
    return metrics_by_cell


_POOLS: dict = {}


def _die_with_parent() -> None:
    """Worker initialiser: on Linux, ask the kernel to end this worker when its parent dies, so
    a killed sweep leaves no orphan processes computing on (seen when a benchmark was killed)."""
    import ctypes
    import signal
    import sys
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except OSError:
            pass


def process_pool(workers: int):
    """A process pool of ``workers`` spawned interpreters, kept for later sweeps so that each
    sweep does not pay the workers' start-up (imports, JIT cache loading) again."""
    import atexit
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    pool = _POOLS.get(workers)
    if pool is None or getattr(pool, "_broken", False):
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_die_with_parent)
        _POOLS[workers] = pool
        if len(_POOLS) == 1:
            atexit.register(lambda: [p.shutdown(wait=False, cancel_futures=True) for p in _POOLS.values()])
    return pool


def run_sweep(spec: SweepSpec, *, chunk: int = 256,
              progress: Callable[[int, int], None] | None = None,
              cells: np.ndarray | None = None, workers: int | None = None) -> SweepResult:
    """Compute every cell of ``spec`` (or only ``cells``, flat indices; the others stay NaN
    with flag UNDEFINED). ``progress(done, total)`` is called after each chunk. Engine models
    use numba's threads; the physics joint runs its cells on ``workers`` processes
    (default: every core)."""
    t0 = time.perf_counter()
    total = spec.n_cells
    todo = np.arange(total) if cells is None else np.asarray(cells, dtype=int)
    values = np.full(total, np.nan)
    flags = np.full(total, UNDEFINED, dtype=np.int64)
    extra = {}
    if spec.model in PROCESS_MODELS:
        import os
        workers = workers if workers is not None else (os.cpu_count() or 1)
        per = max(1, min(chunk, -(-len(todo) // (16 * max(workers, 1)))))
        if spec.model == "beetle":
            # One run per task: beetle cells cost 1-10 s each and differ by up to 3x across a map
            # (heavy bodies, fast gaits), so larger chunks leave one worker idle at the end.
            per = 1
        got = _run_physics(spec, todo, per, workers, progress)
        extra = {m: np.full(total, np.nan) for m in (spec.metric,) + extra_metrics(spec)}
        for cell, m in got.items():
            for k in extra:
                extra[k][cell] = m.get(k, np.nan)
        values = extra[spec.metric].copy()
        flags[todo] = np.where(np.isfinite(values[todo]), OK, UNDEFINED)
        extra = {k: v.reshape(spec.shape) for k, v in extra.items() if k != spec.metric}
    else:
        done = 0
        for i in range(0, len(todo), chunk):
            idx = todo[i:i + chunk]
            params, stimulus = spec.cell_inputs(idx)
            tr = engine.simulate_batch(spec.model, params, stimulus, spec.duration, dt_out=spec.dt_out,
                                       scheme=spec.scheme, h_max=spec.h_max)
            values[idx], flags[idx] = evaluate_metric(spec, tr, stimulus)
            done += len(idx)
            if progress:
                progress(done, len(todo))
    axes = {a.name: a.values() for a in spec.axes}
    return SweepResult(spec=spec, values=values.reshape(spec.shape), flags=flags.reshape(spec.shape),
                       axes=axes, unit=metric_unit(spec), elapsed_s=time.perf_counter() - t0, extra=extra)


def sweep_metrics(model: str) -> tuple[str, ...]:
    """The metrics a sweep of ``model`` can map (none for the models sweeps do not run)."""
    if model == "beetle":
        return BEETLE_METRICS
    if model == "locust_joint":
        return PHYSICS_METRICS
    if model in ENGINE_MODELS:
        return tuple(m for m in METRICS if m not in BEETLE_METRICS)
    return ()


def metric_unit(spec: SweepSpec) -> str:
    """The unit of the sweep's metric (the physics joint measures in s, not tau)."""
    if spec.model == "locust_joint" and spec.metric == "tau_relax":
        return "s"
    if spec.model == "locust_joint" and spec.metric == "peak_velocity":
        return "deg/s"
    return METRIC_UNITS[spec.metric]


def extra_metrics(spec: SweepSpec) -> tuple[str, ...]:
    """The metrics besides ``spec.metric`` that a sweep of this model records per cell."""
    if spec.model == "beetle":
        names = BEETLE_METRICS + ("warnings",)
    elif spec.model == "locust_joint":
        names = tuple(m for m in PHYSICS_METRICS if m != "rmse" or spec.trace() is not None)
    else:
        names = ()
    return tuple(n for n in names if n != spec.metric)
