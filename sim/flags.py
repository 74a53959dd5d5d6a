"""What a cell's or a run's flag means: one named code per outcome, never raised.

The codes are small integers because the numba engine writes them per cell; everything else
(results, metrics, the service, the page through ``GET /api/models``) reads them by name here.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Flag:
    """One outcome: ``code`` (stored per cell), ``name`` (what the API and the page use) and
    what it means."""

    code: int
    name: str
    description: str

    @property
    def label(self) -> str:
        return self.name if self.name == "ok" else f"{self.name}: {self.description}"

    def public(self) -> dict:
        return {"code": self.code, "name": self.name, "description": self.description}


OK, NONFINITE, UNBOUNDED, UNDEFINED, NOT_PERIODIC, OVERFLOW, LOST = 0, 1, 2, 3, 4, 5, 6
FLAGS = (
    Flag(OK, "ok", "computed"),
    Flag(NONFINITE, "nonfinite", "the integration produced NaN or infinity, or MuJoCo reported the "
                                 "simulation unstable and reset it (numerically unstable)"),
    Flag(UNBOUNDED, "unbounded", "the angle left its valid range (the run's lowest and highest valid angle)"),
    Flag(UNDEFINED, "undefined", "the metric's event never happened within the duration"),
    Flag(NOT_PERIODIC, "not_periodic", "the last two cycles differ; the response has not settled"),
    Flag(OVERFLOW, "overflow", "a parameter or stimulus value overflowed the engine (its step, torque or "
                               "activation is not a finite number); nothing was integrated"),
    Flag(LOST, "lost", "not computed: the process computing it died, twice; computing the map again "
                       "computes it (and reuses the other cells)"),
)
#: code -> "name: description" (the result JSON's ``flag_names``).
FLAG_NAMES = {f.code: f.label for f in FLAGS}
BY_NAME = {f.name: f for f in FLAGS}


def of_physics(finite: bool, mujoco_warnings: int) -> int:
    """A MuJoCo run's flag: not ok when its state is not finite or when MuJoCo warned (a NaN,
    infinity or huge acceleration, after which MuJoCo resets the state and goes on, or a full
    contact buffer): the numbers after a warning are not the model's."""
    return OK if finite and mujoco_warnings == 0 else NONFINITE


def public() -> list[dict]:
    return [f.public() for f in FLAGS]
