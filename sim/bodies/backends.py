"""Which engine steps the beetles of a run or a sweep: "cpu", C MuJoCo's batch on the CPU's
threads (:mod:`sim.bodies.beetle_engine`, the default), or "warp", MuJoCo Warp on a GPU or on
Warp's CPU device (:mod:`sim.bodies.beetle_warp`, the optional extra ``gpu``). Both take the
same cells and return the same records; Warp's physics is float32 (docs/model.md)."""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from typing import Callable

from sim.bodies.replay import ReplayOptions
from sim.params import ParameterError, param

BACKENDS = ("cpu", "warp")
#: What "warp" needs and how to get it.
WARP_INSTALL = "pip install '.[gpu]' (mujoco-warp and warp-lang)"


def warp_installed() -> bool:
    """Whether MuJoCo Warp and Warp can be imported (checked without importing them)."""
    return all(importlib.util.find_spec(name) is not None for name in ("mujoco_warp", "warp"))


def available() -> tuple[str, ...]:
    """The backends this installation can run."""
    return tuple(b for b in BACKENDS if b != "warp" or warp_installed())


def check(backend: str) -> None:
    """Refuse a backend this installation cannot run, naming what to install."""
    if backend == "warp" and not warp_installed():
        raise ParameterError("backend", f"MuJoCo Warp is not installed: {WARP_INSTALL}")


def engine(backend: str) -> Callable:
    """The ``run(cells, duration, ...)`` of a backend (sim.bodies.beetle_engine.run's contract)."""
    check(backend)
    if backend == "warp":
        from sim.bodies import beetle_warp
        return beetle_warp.run
    from sim.bodies import beetle_engine
    return beetle_engine.run


@dataclass(frozen=True, kw_only=True)
class BeetleOptions(ReplayOptions):
    """A beetle run's options: its replay and the engine that steps it."""

    backend: str = param("cpu", symbol="backend", choices=BACKENDS,
                         doc="cpu: C MuJoCo (float64, deterministic); warp: MuJoCo Warp on a GPU or Warp's CPU "
                             "device (float32; not bit-deterministic on a GPU); needs the extra gpu")

    def __post_init__(self):
        super().__post_init__()
        check(self.backend)
