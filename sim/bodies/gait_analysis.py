"""Gait analysis of a beetle run (Fig. 7.5C): stance bars, duty factors, leg phases, tripod
coordination, stride length and heading drift.

Stance is recorded per 10 ms interval from the tibias' contact force (sim.bodies.beetle_engine:
any step above 1 % of the body weight). Contacts chatter at this stiffness, so the recorded
signal is debounced, a hysteresis in time: a swing shorter than :func:`debounce_window` is
closed (the leg stayed down), then a stance shorter than it is dropped (a brush, not a step).
The window is 20 % of a stride (40 ms without a gait): the front legs lift for 50-110 ms in
mid-stance at 1.2 Hz (6-13 % of the 830 ms stride), longer at 2 Hz, while real swings last
about 45 % of it.
"""

from __future__ import annotations

import math

import numpy as np

from sim.bodies.beetle_body import LEGS

#: The tripods: legs in phase with L1 (expected phase 0 deg) and the others (180 deg).
EXPECTED_PHASE_DEG = {"L1": 0.0, "R2": 0.0, "L3": 0.0, "R1": 180.0, "L2": 180.0, "R3": 180.0}


#: The debounce window as a fraction of a stride: stance and swing each last about half a
#: stride, so anything under a fifth of one is a bounce of the foot (0.15 left the front legs
#: chattering at 2 Hz with L_min/L_0 = 0.3; 0.25 merges real stances at 1.2 Hz; docs/model.md).
DEBOUNCE_STRIDE_FRACTION = 0.2


def debounce_window(f_hz: float | None) -> float:
    """The debounce window [s]: :data:`DEBOUNCE_STRIDE_FRACTION` of a stride, 40 ms without a gait."""
    return 0.04 if not f_hz else DEBOUNCE_STRIDE_FRACTION / f_hz


def _runs(x: np.ndarray):
    """(start, stop, value) of the runs of equal values of a 1-D boolean array."""
    edges = np.flatnonzero(np.diff(x.astype(np.int8))) + 1
    starts = np.r_[0, edges]
    stops = np.r_[edges, len(x)]
    return zip(starts, stops, x[starts])


def _fill(x: np.ndarray, value: bool, shorter_than: int) -> np.ndarray:
    """``x`` with the inner runs of ``value`` shorter than ``shorter_than`` samples flipped."""
    out = x.copy()
    for a, b, v in _runs(x):
        if v == value and b - a < shorter_than and a > 0 and b < len(x):
            out[a:b] = not value
    return out


def debounce(stance: np.ndarray, dt: float, window_s: float) -> np.ndarray:
    """Debounced stance (T, legs): swings then stances shorter than ``window_s`` removed."""
    n = max(1, int(round(window_s / dt)))
    out = np.empty_like(stance)
    for i in range(stance.shape[1]):
        out[:, i] = _fill(_fill(stance[:, i], False, n), True, n)
    return out


def stance_bars(stance: np.ndarray) -> list[int]:
    """Number of stance bars per leg (runs of stance)."""
    return [sum(1 for _, _, v in _runs(stance[:, i]) if v) for i in range(stance.shape[1])]


def gait_metrics(t: np.ndarray, stance: np.ndarray, f_hz: float | None, path: np.ndarray,
                 heading: np.ndarray) -> dict:
    """Over the steady state (after the first 2 s, or half the run):

    * ``duty_factor`` per leg: the fraction of time in stance;
    * ``phase_deg`` per leg relative to L1 (0 deg): the phase of the stance signal's component
      at the stride frequency, in [0, 360);
    * ``tripod_index``: the mean over the other five legs of cos(phase - expected), expected
      0 deg for R2 and L3 and 180 deg for R1, L2, R3; 1 is a perfect tripod, 0 no coordination;
    * ``stride_length_cm``: the thorax's horizontal displacement per stride;
    * ``heading_drift_deg``: the change of the body's heading (its x axis in the horizontal
      plane), positive to the left.

    Without a stride frequency (no gait) the phases, the index and the stride length are NaN."""
    steady = t >= min(t[-1] / 2, 2.0)
    ts, st = t[steady], stance[steady].astype(float)
    duty = {leg: float(st[:, i].mean()) for i, leg in enumerate(LEGS)}
    nan = float("nan")
    phase = {leg: nan for leg in LEGS}
    index = stride = nan
    if f_hz and len(ts) > 1:
        z = (st - st.mean(axis=0)).T @ np.exp(-2j * math.pi * f_hz * ts)
        ref = z[LEGS.index("L1")]
        if abs(ref) > 0:
            phase = {leg: float(np.degrees(np.angle(z[i] / ref)) % 360.0) if abs(z[i]) > 0 else nan
                     for i, leg in enumerate(LEGS)}
            others = [leg for leg in LEGS if leg != "L1"]
            index = float(np.mean([math.cos(math.radians(phase[leg] - EXPECTED_PHASE_DEG[leg])) for leg in others]))
        strides = f_hz * (ts[-1] - ts[0])
        if strides > 0:
            stride = float(np.linalg.norm(path[steady][-1, :2] - path[steady][0, :2]) / strides)
    yaw = np.unwrap(np.arctan2(heading[:, 1], heading[:, 0]))
    drift = float(np.degrees(yaw[steady][-1] - yaw[steady][0])) if steady.any() else nan
    return {"duty_factor": duty, "phase_deg": phase, "tripod_index": index, "stride_length_cm": stride,
            "heading_drift_deg": drift}
