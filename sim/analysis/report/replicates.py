"""Replicated walks: a walk is chaotic, so every chapter 7 number of the report is a median and
range over replicates, and a verdict holds only if the median and at least four fifths of the
replicates satisfy its criterion.

A replicate on flat ground is a seeded perturbation of the initial joint angles
(``replicate``, N(0, 1e-6 rad)); on uneven ground it is the terrain (``terrain_seed``), as the
thesis's terrain is one random draw of block heights (sec. 7.2.3).

With ``IJL_REPORT_CACHE`` set to a folder (``python -m sim reproduce --cache DIR``), each batch
of walks is kept there under a key of its cells, its duration, the simulation code (every
source and data file of ``sim`` but the report's own) and the numerical libraries' versions,
so a second report after a change to its prose or criteria walks nothing again.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

#: Replicates per condition (the issue's "at least 5").
REPLICATES = 5
#: The share of replicates that must satisfy a verdict's criterion (4 of 5).
SHARE = 0.8


def works_of(n: int) -> int:
    """How many of ``n`` replicates must satisfy a criterion (4 of 5, 8 of 10)."""
    return max(1, math.ceil(SHARE * n - 1e-9))


@dataclass(frozen=True)
class Spread:
    """A chaotic quantity over replicates: its median, range and the replicates' values."""

    values: tuple[float, ...]

    @property
    def finite(self) -> tuple[float, ...]:
        return tuple(v for v in self.values if math.isfinite(v))

    @property
    def median(self) -> float:
        return float(np.median(self.finite)) if self.finite else float("nan")

    @property
    def lo(self) -> float:
        return min(self.finite) if self.finite else float("nan")

    @property
    def hi(self) -> float:
        return max(self.finite) if self.finite else float("nan")

    def text(self, digits: int = 2) -> str:
        """"median (lo-hi)", with the number of undefined replicates if any."""
        if not self.finite:
            return "undefined"
        s = f"{self.median:.{digits}f} ({self.lo:.{digits}f} to {self.hi:.{digits}f})"
        missing = len(self.values) - len(self.finite)
        return s + (f", {missing} of {len(self.values)} undefined" if missing else "")

    def holds(self, ok) -> bool:
        """The criterion ``ok(value)`` holds for the median and for at least :func:`works_of`
        of the replicates (an undefined replicate does not satisfy it)."""
        return (bool(self.finite) and ok(self.median)
                and sum(1 for v in self.finite if ok(v)) >= works_of(len(self.values)))

    def count(self, ok) -> int:
        return sum(1 for v in self.finite if ok(v))


@dataclass(frozen=True)
class Walks:
    """One condition's replicates: the raw records (:func:`sim.bodies.beetle_metrics.record`)
    and every scalar metric as a :class:`Spread` (``walks["cfe_rmse_deg"]``)."""

    records: tuple[dict, ...]

    def __getitem__(self, key: str) -> Spread:
        return Spread(tuple(float(r[key]) for r in self.records))

    def __len__(self) -> int:
        return len(self.records)


def replicate_cells(p: dict, n: int) -> list[dict]:
    """The ``n`` replicates of a parameter set: terrain seeds 0..n-1 on uneven ground, else
    initial-posture perturbations ``replicate`` = 0..n-1 (replicate 0 is the unperturbed walk)."""
    key = "terrain_seed" if p.get("terrain") == "uneven" else "replicate"
    return [{**p, key: k} for k in range(n)]


def replicated(params: list[dict], duration: float = 10.0, n: int = REPLICATES) -> list[Walks | None]:
    """Per parameter set, its ``n`` replicates' walks (all in one batch on every core); a set
    the model refuses (e.g. legs that cannot reach the ground) gives None."""
    from sim.bodies import beetle, beetle_body
    runnable = []
    for p in params:
        try:
            beetle_body.compile_model(beetle.setup_flat(p).body)
            runnable.append(p)
        except ValueError:
            pass
    cells = [c for p in runnable for c in replicate_cells(p, n)]
    records = _cached(cells, duration, lambda: beetle.run_records(cells, duration, nthread=os.cpu_count() or 1)
                      if cells else [])
    out, i = [], 0
    for p in params:
        if p not in runnable:
            out.append(None)
            continue
        out.append(Walks(tuple(records[i * n:(i + 1) * n])))
        i += 1
    return out


@cache
def simulation_digest() -> str:
    """What a walk's numbers depend on: every file of ``sim`` outside the report and the
    tools, and the numerical libraries' versions."""
    import importlib.metadata
    root = Path(__file__).resolve().parents[2]
    h = hashlib.sha256()
    for f in sorted(root.rglob("*")):
        rel = f.relative_to(root).as_posix()
        if f.is_file() and f.suffix in (".py", ".json", ".xml") and not rel.startswith(("analysis/report/", "tools/")):
            h.update(rel.encode() + b"\0" + f.read_bytes())
    for lib in ("mujoco", "numba", "numpy"):
        h.update(f"{lib}={importlib.metadata.version(lib)}".encode())
    return h.hexdigest()


def _cached(cells: list[dict], duration: float, compute) -> list[dict]:
    folder = os.environ.get("IJL_REPORT_CACHE")
    if not folder or not cells:
        return compute()
    key = hashlib.sha256(json.dumps({"cells": cells, "duration": duration, "code": simulation_digest()},
                                    sort_keys=True).encode()).hexdigest()
    path = Path(folder) / f"walks-{key[:32]}.json"
    if path.exists():
        return json.loads(path.read_text())
    records = compute()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(records))
    tmp.replace(path)
    return records
