"""A beetle run drawn small, kept with its sweep cell so that a map of a few conditions (Fig.
7.8) can draw each one's body path and gait diagram without running it again: the thorax path
at most :data:`PATH_POINTS` samples [cm] and each leg's stance bars [s] (the debounced stance
the gait metrics read, :mod:`sim.bodies.gait_analysis`). About 10 kB of JSON per 10 s run."""

from __future__ import annotations

import numpy as np

from sim.bodies.beetle_body import LEGS

#: Samples of the path kept (evenly spaced, the first and the last included): at the 10 ms
#: record interval a 10 s walk has 1000; 200 keep every stride's sway (about 12 strides).
PATH_POINTS = 200
#: Decimals kept: 1e-4 cm (1 um) and 1e-3 s (a tenth of the record interval).
CM_DECIMALS, S_DECIMALS = 4, 3


def path_rows(path: np.ndarray, points: int = PATH_POINTS) -> np.ndarray:
    """At most ``points`` rows of ``path`` (T, 3), evenly spaced, the first and the last kept."""
    n = len(path)
    if n <= points:
        return path
    return path[np.unique(np.linspace(0, n - 1, points).round().astype(int))]


def stance_bars(t: np.ndarray, stance: np.ndarray) -> dict[str, list[list[float]]]:
    """Per leg, [start, end] [s] of each stance; a stance still on at the end closes one record
    interval after the last sample (as a bar drawn over its interval)."""
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    out = {}
    for i, leg in enumerate(LEGS):
        s = np.r_[False, stance[:, i].astype(bool), False]
        edges = np.flatnonzero(np.diff(s.astype(np.int8)))
        starts, stops = edges[::2], edges[1::2]
        ends = [float(t[k]) if k < len(t) else float(t[-1]) + dt for k in stops]
        out[leg] = [[round(float(t[a]), S_DECIMALS), round(b, S_DECIMALS)] for a, b in zip(starts, ends)]
    return out


def sketch(run) -> dict:
    """The drawing of one run (:class:`sim.bodies.beetle_engine.BeetleRun`): ``t_end`` [s],
    ``path`` rows [x, y, z] [cm] (x forward, y left, z up) and ``stance`` {leg: [[start, end], ...]} [s]."""
    rows = np.round(path_rows(np.asarray(run.path, dtype=float)), CM_DECIMALS)
    t = np.asarray(run.t, dtype=float)
    return {"t_end": round(float(t[-1]), S_DECIMALS) if len(t) else 0.0,
            "path": [[None if not np.isfinite(v) else float(v) for v in row] for row in rows],
            "stance": stance_bars(t, np.asarray(run.stance))}
