"""Data shipped with the package, loaded without importing any model level.

``optimised_profile.json``: the fixed-body optimiser's activation profiles (sec. 7.2.2),
fitted by ``python -m sim.tools.fit_profile`` (:mod:`sim.bodies.fixed_body`): knots
(3 pairs [front, middle, hind], 2 joints [CFe, FeTi], 2 muscles [flexor, extensor], knots),
one period of a stride, the stride frequency it was fitted at, the fit's settings and its
tracking error. They drive the Fig. 7.3 B-D maps.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

OPTIMISED_PROFILE = Path(__file__).with_name("optimised_profile.json")
#: The first two axes of the profile's knots.
PROFILE_PAIRS = ("front", "middle", "hind")
PROFILE_JOINTS = ("cfe", "feti")


@lru_cache(maxsize=1)
def optimised_profile() -> dict:
    """The stored profile as a dict (``knots`` a nested list, see the module docstring)."""
    return json.loads(OPTIMISED_PROFILE.read_text())
