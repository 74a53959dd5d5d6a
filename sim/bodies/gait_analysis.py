"""Gait analysis of a beetle run (Fig. 7.5C): stance bars, duty factors, leg phases, tripod
coordination, stride length, heading drift, per-joint tracking and the path's straightness.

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

from sim.bodies.beetle_body import JOINTS, LEGS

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


#: The transient the steady-state measures leave out [s] (half the run if that is shorter).
TRANSIENT_S = 2.0


def steady_state(t: np.ndarray) -> np.ndarray:
    """The samples after the first :data:`TRANSIENT_S` (2 s), or after half the run if it is
    shorter than twice that."""
    return t >= min(t[-1] / 2, TRANSIENT_S)


def run_for_steady(steady_s: float, dt: float = 0.0) -> float:
    """The shortest run [s] whose steady part (:func:`steady_state`) lasts ``steady_s`` [s]:
    twice it while that is under twice the transient, else the transient plus it. Recorded
    every ``dt`` [s], it gets one record more (the steady part starts at the first record at or
    after its start, and a record's time, summed step by step, may fall a rounding short of
    it) and is rounded up to whole records."""
    if steady_s < TRANSIENT_S:
        d = 2.0 * (steady_s + dt)
    else:
        d = TRANSIENT_S + steady_s + dt
    return math.ceil(d / dt - 1e-9) * dt if dt > 0 else d


def leg_phases(t: np.ndarray, stance: np.ndarray, f_hz: float | None) -> dict:
    """Per leg, the phase [deg, 0-360) of its steady stance signal's component at the stride
    frequency relative to L1's; NaN without a stride frequency or without L1's component."""
    steady = steady_state(t)
    ts, st = t[steady], stance[steady].astype(float)
    nan = float("nan")
    if not f_hz or len(ts) <= 1:
        return {leg: nan for leg in LEGS}
    z = (st - st.mean(axis=0)).T @ np.exp(-2j * math.pi * f_hz * ts)
    ref = z[LEGS.index("L1")]
    if not abs(ref) > 0:
        return {leg: nan for leg in LEGS}
    return {leg: float(np.degrees(np.angle(z[i] / ref)) % 360.0) if abs(z[i]) > 0 else nan
            for i, leg in enumerate(LEGS)}


def tripod_index(phase: dict) -> float:
    """The mean over the legs other than L1 of cos(phase - expected tripod phase): 1 a perfect
    tripod, 0 no coordination; NaN where the phases are."""
    if not math.isfinite(phase["L1"]):
        return float("nan")
    others = [leg for leg in LEGS if leg != "L1"]
    return float(np.mean([math.cos(math.radians(phase[leg] - EXPECTED_PHASE_DEG[leg])) for leg in others]))


def stride_length(t: np.ndarray, f_hz: float | None, path: np.ndarray) -> float:
    """The thorax's steady horizontal displacement per stride [cm]; NaN without a gait."""
    steady = steady_state(t)
    ts = t[steady]
    if not f_hz or len(ts) <= 1:
        return float("nan")
    strides = f_hz * (ts[-1] - ts[0])
    if not strides > 0:
        return float("nan")
    return float(np.linalg.norm(path[steady][-1, :2] - path[steady][0, :2]) / strides)


def heading_drift(t: np.ndarray, heading: np.ndarray) -> float:
    """The steady change of the body's heading (its x axis in the horizontal plane) [deg],
    positive to the left."""
    steady = steady_state(t)
    yaw = np.unwrap(np.arctan2(heading[:, 1], heading[:, 0]))
    return float(np.degrees(yaw[steady][-1] - yaw[steady][0])) if steady.any() else float("nan")


def duty_factors(t: np.ndarray, stance: np.ndarray) -> dict:
    """Per leg, the steady fraction of time in stance."""
    st = stance[steady_state(t)].astype(float)
    return {leg: float(st[:, i].mean()) for i, leg in enumerate(LEGS)}


def joint_rmse(t: np.ndarray, q_deg: np.ndarray, target_deg: np.ndarray) -> dict:
    """Per leg, the steady tracking RMSE [deg] of its joints (ThC, CFe, FeTi), as in Fig. 7.5D."""
    steady = steady_state(t)
    err = q_deg[steady] - target_deg[steady]
    rmse = np.sqrt(np.mean(err ** 2, axis=0)) if steady.any() else np.full(q_deg.shape[1:], np.nan)
    return {leg: dict(zip(JOINTS, map(float, rmse[i]))) for i, leg in enumerate(LEGS)}


def horizontal_steps(t: np.ndarray, path: np.ndarray, window_s: float = 0.1) -> tuple[np.ndarray, float]:
    """The horizontal lengths [cm] of a path's steps between samples ``window_s`` [s] apart, and
    that interval [s] (none with fewer than two samples): at the 10 ms record interval the
    leg-contact vibration of the body would dominate a path's length and speed."""
    if len(t) < 2:
        return np.zeros(0), 0.0
    dt = float(np.median(np.diff(t)))
    if not dt > 0:  # MuJoCo reset an unstable run's clock to 0 (the run is flagged): no steps
        return np.zeros(0), 0.0
    w = max(1, int(round(window_s / dt)))
    return np.linalg.norm(np.diff(path[::w, :2], axis=0), axis=1), w * dt


def straightness(t: np.ndarray, path: np.ndarray, window_s: float = 0.1) -> float:
    """The thorax's net horizontal displacement over the horizontal length of its path, both
    over the whole run, the path sampled every ``window_s`` [s] (:func:`horizontal_steps`, as
    the mean speed is): 1 a straight path, near 0 an erratic or circling one; NaN if the body
    did not move."""
    length = float(np.sum(horizontal_steps(t, path, window_s)[0]))
    return float(np.linalg.norm(path[-1, :2] - path[0, :2]) / length) if length > 0 else float("nan")
