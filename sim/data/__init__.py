"""Data shipped with the package, loaded without importing any model level.

:mod:`sim.data.thesis`: the thesis's numbers, each stated once with the table, section or
equation it comes from (every model default and report value that is the thesis's imports it).

``optimised_profile.json``: the fixed-body optimiser's activation profiles (sec. 7.2.2),
fitted by ``python -m sim.tools.fit_profile`` (:mod:`sim.bodies.fixed_body`): knots
(3 pairs [front, middle, hind], 2 joints [CFe, FeTi], 2 muscles [flexor, extensor], knots),
one period of a stride, the stride frequency it was fitted at, the fit's settings and its
tracking error. They drive the Fig. 7.3 B-D maps. ``optimised_profile_printed.json``: the
same fit under the printed length reading (docs/model.md 7q), which drives those maps there.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np

OPTIMISED_PROFILE = Path(__file__).with_name("optimised_profile.json")
#: The stored profile per length reading of the beetle (``length_convention``).
PROFILE_FILES = {"rest": OPTIMISED_PROFILE, "printed": Path(__file__).with_name("optimised_profile_printed.json")}
#: The first two axes of the profile's knots.
PROFILE_PAIRS = ("front", "middle", "hind")
PROFILE_JOINTS = ("cfe", "feti")


@lru_cache(maxsize=2)
def optimised_profile(lengths: str = "rest") -> dict:
    """The profile stored for the length reading ``lengths`` as a dict (``knots`` a nested list,
    see the module docstring)."""
    return json.loads(PROFILE_FILES[lengths].read_text())


def profile_at(values: np.ndarray, phase) -> np.ndarray:
    """How the stored knots are read: linear interpolation of one period of knots
    ``values[..., k]`` (knot k at phase k / knots) at ``phase`` [strides, any real, taken
    modulo 1]; ``phase`` broadcasts against ``values.shape[:-1]``."""
    values = np.asarray(values, dtype=float)
    n = values.shape[-1]
    shape = np.broadcast_shapes(values.shape[:-1], np.shape(phase))
    values = np.broadcast_to(values, shape + (n,))
    x = np.broadcast_to((np.asarray(phase, dtype=float) % 1.0) * n, shape)[..., None]
    k = np.floor(x).astype(int) % n
    w = x - np.floor(x)
    return ((1 - w) * np.take_along_axis(values, k, -1) + w * np.take_along_axis(values, (k + 1) % n, -1))[..., 0]
