"""A sweep's result: per-cell values and flags on the spec's grid, with its JSON and NPZ files."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from sim import code_version
from sim.analysis.sweeps.spec import SweepSpec
from sim.flags import FLAG_NAMES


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
        """Points where metric ``of`` (default: the sweep's) crosses ``level``: :func:`~sim.analysis.sweeps.iso.iso_line`."""
        from sim.analysis.sweeps.iso import iso_line
        field_ = self.values if of in (None, self.spec.metric) else self.extra[of]
        return iso_line(self.spec.axes, field_, level)

    def _iso(self) -> dict:
        """The iso line a two-axis map asks for: of the first metric it records whose declared
        ``iso_option`` (sim.contract.Metric) is set among its metric options, at that level."""
        if len(self.spec.axes) != 2:
            return {}
        for m in self.spec.model_spec.metrics:
            level = self.spec.metric_options.get(m.iso_option) if m.iso_option else None
            if level is not None and (m.name == self.spec.metric or m.name in self.extra):
                return {"iso_line": {"metric": m.name, "level": level, "points": self.iso_line(level, of=m.name)}}
        return {}

    def to_json(self) -> dict:
        return {**self._iso(), "spec": self.spec.to_dict(), "unit": self.unit, "code_version": self.code_version,
                "elapsed_s": self.elapsed_s,
                "axes": {k: v.tolist() for k, v in self.axes.items()},
                "values": np.where(np.isfinite(self.values), self.values, None).tolist(),
                "flags": self.flags.tolist(), "flag_names": FLAG_NAMES,
                "extra": {k: np.where(np.isfinite(v), v, None).tolist() for k, v in self.extra.items()}}

    def to_csv(self) -> str:
        """One row per cell: its flat index, axis values, the metric, its flag and the other
        recorded metrics (empty where undefined); the header gives each quantity's unit,
        ``eta_a [1]``, ``theta_p2p [deg]`` (the flag is a code of :data:`sim.flags.FLAG_NAMES`)."""
        names = list(self.axes)
        grid = self.spec.grid()
        extra = sorted(self.extra)
        lines = [",".join(["cell", *(self._column(n) for n in names), f"{self.spec.metric} [{self.unit or '1'}]",
                           "flag", *(self._column(k) for k in extra)])]
        vals, flags = self.values.ravel(), self.flags.ravel()
        ex = {k: self.extra[k].ravel() for k in extra}
        f = lambda v: "" if not np.isfinite(v) else f"{v:.9g}"  # noqa: E731
        for c in range(self.spec.n_cells):
            lines.append(",".join([str(c), *(f(grid[n][c]) for n in names), f(vals[c]), str(int(flags[c])),
                                   *(f(ex[k][c]) for k in extra)]))
        return "\n".join(lines) + "\n"

    def _column(self, name: str) -> str:
        """An axis or a recorded metric as a CSV column, ``"name [unit]"``: its declared unit, a
        metric's in the model's time unit; the warning count and a metric's range as counted or
        as the metric."""
        model = self.spec.model_spec
        known = {**model.params, **model.stimulus_infos(self.spec.stimulus.get("kind", "none"))}
        if name in known:
            return f"{name} [{known[name].unit or '1'}]"
        base = name.removesuffix("_min").removesuffix("_max")
        metrics = {m.name: m for m in model.metrics}
        if name in metrics or base in metrics:
            return f"{name} [{metrics[name if name in metrics else base].unit_in(model.time_unit) or '1'}]"
        return f"{name} [count]" if name == "warnings" else name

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
