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

from sim import code_version, engine, metrics, models
from sim.engine import OK, UNDEFINED
from sim.params import ParameterError

METRICS = ("theta_peak", "peak_velocity", "tau_relax", "theta_p2p", "theta_ext", "theta_fl",
           "theta_final")
METRIC_UNITS = {"theta_peak": "deg", "peak_velocity": "deg/τ", "tau_relax": "τ", "theta_p2p": "deg",
                "theta_ext": "deg", "theta_fl": "deg", "theta_final": "deg"}
SWEEP_MODELS = ("single_mtu", "antagonistic")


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
    """Per-cell ``values`` (shape = spec.shape, NaN where undefined) and integer ``flags``."""

    spec: SweepSpec
    values: np.ndarray
    flags: np.ndarray
    axes: dict[str, np.ndarray]
    unit: str
    code_version: str = field(default_factory=code_version)
    elapsed_s: float = 0.0

    def to_json(self) -> dict:
        return {"spec": self.spec.to_dict(), "unit": self.unit, "code_version": self.code_version,
                "elapsed_s": self.elapsed_s,
                "axes": {k: v.tolist() for k, v in self.axes.items()},
                "values": np.where(np.isfinite(self.values), self.values, None).tolist(),
                "flags": self.flags.tolist(), "flag_names": engine.FLAG_NAMES}

    @classmethod
    def load(cls, path: str) -> "SweepResult":
        """Read a result written by :meth:`save` (.npz or .json)."""
        if str(path).endswith(".json"):
            with open(path) as f:
                d = json.load(f)
            values = np.array([[np.nan if x is None else x for x in row] if isinstance(row, list)
                               else (np.nan if row is None else row) for row in d["values"]], dtype=float)
            return cls(spec=SweepSpec.from_dict(d["spec"]), values=values,
                       flags=np.asarray(d["flags"], dtype=np.int64),
                       axes={k: np.asarray(v) for k, v in d["axes"].items()}, unit=d["unit"],
                       code_version=d["code_version"], elapsed_s=d["elapsed_s"])
        with np.load(path) as z:
            axes = {k[5:]: z[k] for k in z.files if k.startswith("axis_")}
            return cls(spec=SweepSpec.from_dict(json.loads(str(z["spec"]))), values=z["values"],
                       flags=z["flags"], axes=axes, unit=str(z["unit"]), code_version=str(z["code_version"]))

    def save(self, path: str) -> None:
        if str(path).endswith(".json"):
            with open(path, "w") as f:
                json.dump(self.to_json(), f)
            return
        np.savez_compressed(path, values=self.values, flags=self.flags,
                            spec=json.dumps(self.spec.to_dict()), code_version=self.code_version,
                            unit=self.unit, **{f"axis_{k}": v for k, v in self.axes.items()})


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
    else:
        period = 1.0 / np.broadcast_to(np.asarray(stimulus.f_hat, dtype=float), (n,))
        p2p, ext, fl, flags = metrics.theta_p2p(tr.t, tr.theta, period, cycles=int(opts.get("cycles", 2)))
        v = {"theta_p2p": p2p, "theta_ext": ext, "theta_fl": fl}[m]
    flags = np.where(tr.flags != OK, tr.flags, flags)
    v = np.where(np.isin(flags, (OK, engine.NOT_PERIODIC)), v, np.nan)
    flags = np.where((flags == OK) & ~np.isfinite(v), UNDEFINED, flags)
    return v, flags


def run_sweep(spec: SweepSpec, *, chunk: int = 256,
              progress: Callable[[int, int], None] | None = None,
              cells: np.ndarray | None = None) -> SweepResult:
    """Compute every cell of ``spec`` (or only ``cells``, flat indices; the others stay NaN
    with flag UNDEFINED). ``progress(done, total)`` is called after each chunk."""
    t0 = time.perf_counter()
    total = spec.n_cells
    todo = np.arange(total) if cells is None else np.asarray(cells, dtype=int)
    values = np.full(total, np.nan)
    flags = np.full(total, UNDEFINED, dtype=np.int64)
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
                       axes=axes, unit=METRIC_UNITS[spec.metric],
                       elapsed_s=time.perf_counter() - t0)
