"""Ground for the beetle: a flat plane, or the uneven ground of section 7.2.3 (a 15 x 15
grid of boxes with random heights 0.01-0.35 cm, seeded). CGS.

A terrain is a callable ``terrain(world, friction=..., solref=...)`` that adds its geoms to
the world body (contype 1 / conaffinity 2, so legs and body touch it and nothing else).
"""

from __future__ import annotations

from dataclasses import dataclass

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)
import numpy as np

from sim.params import Validated, param


@dataclass(frozen=True, kw_only=True)
class Flat(Validated):
    """An infinite-looking plane at z = 0."""

    def __call__(self, world, *, friction, solref):
        world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[40, 40, 0.1], contype=1,
                       conaffinity=2, condim=6, friction=friction, solref=solref, rgba=[0.82, 0.78, 0.7, 1])


@dataclass(frozen=True, kw_only=True)
class UnevenBoxes(Validated):
    """``n x n`` boxes of side ``cell`` [cm] with heights uniform in [h_min, h_max] [cm], on a
    plane, starting ``x0`` [cm] from the origin along x (the beetle starts on the grid)."""

    n: int = param(15, symbol="n", unit="1", lo=1, hi=60, doc="boxes per side")
    cell: float = param(0.6, symbol="a", unit="cm", lo=0.05, hi=5.0, doc="box side")
    h_min: float = param(0.01, symbol="h_min", unit="cm", lo=0.0, hi=2.0, doc="lowest box")
    h_max: float = param(0.35, symbol="h_max", unit="cm", lo=0.0, hi=2.0, doc="highest box")
    seed: int = param(0, symbol="seed", unit="1", lo=0, hi=2**31 - 1, doc="random heights seed")
    x0: float = param(-2.0, symbol="x_0", unit="cm", doc="x of the grid's rear edge")

    def heights(self) -> np.ndarray:
        rng = np.random.default_rng(int(self.seed))
        n = int(self.n)
        return rng.uniform(self.h_min, self.h_max, size=(n, n))

    def __call__(self, world, *, friction, solref):
        Flat()(world, friction=friction, solref=solref)
        n = int(self.n)
        h = self.heights()
        y0 = -n * self.cell / 2
        for i in range(n):
            for j in range(n):
                world.add_geom(name=f"box_{i}_{j}", type=mujoco.mjtGeom.mjGEOM_BOX,
                               size=[self.cell / 2, self.cell / 2, h[i, j] / 2],
                               pos=[self.x0 + (i + 0.5) * self.cell, y0 + (j + 0.5) * self.cell, h[i, j] / 2],
                               contype=1, conaffinity=2, condim=6, friction=friction, solref=solref,
                               rgba=[0.55 + 0.3 * h[i, j], 0.5, 0.4, 1])


TERRAINS = {"flat": Flat, "uneven": UnevenBoxes}
