"""Measures of batched joint trajectories (chapters 5 and 6): the functions behind the metrics.

Every function takes ``t`` of shape (T,) and angles ``theta`` of shape (B, T) in
radians (a 1-D trajectory is treated as a batch of one) and returns one value per cell
in the unit named in its docstring. A cell whose metric is undefined gets NaN and the
flag ``UNDEFINED``; NaN samples (cells stopped by the engine) are ignored.

Extremes are refined by a parabola through the sample and its two neighbours, so a
peak between two output samples is not underestimated.
"""

from __future__ import annotations

import numpy as np

from sim.flags import NOT_PERIODIC, OK, UNDEFINED


def _batch(theta):
    theta = np.asarray(theta, dtype=float)
    return theta[None, :] if theta.ndim == 1 else theta


def _refined_extreme(y: np.ndarray, sign: float) -> tuple[np.ndarray, np.ndarray]:
    """(value, fractional index) of the max (sign=+1) or min (sign=-1) of each row."""
    z = np.where(np.isnan(y), -np.inf, sign * y)
    i = np.argmax(z, axis=1)
    rows = np.arange(y.shape[0])
    v = z[rows, i]
    frac = i.astype(float)
    inner = (i > 0) & (i < y.shape[1] - 1)
    if np.any(inner):
        r, j = rows[inner], i[inner]
        a, b, c = z[r, j - 1], z[r, j], z[r, j + 1]
        ok = np.isfinite(a) & np.isfinite(c) & (a - 2.0 * b + c < 0)
        a, c = np.where(ok, a, b), np.where(ok, c, b)
        den = np.where(ok, a - 2.0 * b + c, -1.0)
        d = 0.5 * (a - c) / den
        v[inner] = b - 0.25 * (a - c) * d
        frac[inner] = j + d
    v = np.where(np.isfinite(v), sign * v, np.nan)
    return v, frac


def theta_peak(t, theta) -> np.ndarray:
    """Largest joint angle theta_peak [deg] (the extension peak of chapter 5)."""
    return np.degrees(_refined_extreme(_batch(theta), 1.0)[0])


def time_of_peak(t, theta) -> np.ndarray:
    """Time of theta_peak [same unit as t]."""
    _, frac = _refined_extreme(_batch(theta), 1.0)
    return np.interp(frac, np.arange(len(t)), t)


def peak_velocity(t, omega) -> np.ndarray:
    """Largest |angular velocity| [deg per unit of t] (810 deg/s in Ache and Matheson)."""
    w = np.abs(_batch(omega))
    return np.degrees(_refined_extreme(w, 1.0)[0])


def tau_relax(t, theta, reference, *, start: str = "initial", mode: str = "first"):
    """Relaxation time [unit of t]: time for the deviation from ``reference`` [rad] to fall to
    1/e of its starting value.

    ``start="initial"`` measures from t = 0 (passive release, section 6.2.1);
    ``start="peak"`` measures from the largest deviation, as in section 5.3.1 ("decay to
    1/e of its peak value"). ``mode="first"`` takes the first crossing of the 1/e level
    (linearly interpolated); ``mode="settle"`` the last time the deviation is above it,
    which counts ringing of underdamped cells. Returns (values, flags).
    """
    th = _batch(theta)
    ref = np.broadcast_to(np.asarray(reference, dtype=float), (th.shape[0],))[:, None]
    dev = np.abs(th - ref)
    B, T = dev.shape
    if start == "initial":
        i0 = np.zeros(B, dtype=int)
    elif start == "peak":
        i0 = np.argmax(np.where(np.isnan(dev), -np.inf, dev), axis=1)
    else:
        raise ValueError("start must be 'initial' or 'peak'")
    rows = np.arange(B)
    level = dev[rows, i0] / np.e
    idx = np.arange(T)[None, :]
    after = idx > i0[:, None]
    below = after & (dev <= level[:, None])
    out = np.full(B, np.nan)
    if mode == "first":
        hit = below.any(axis=1)
        j = np.argmax(below, axis=1)
    elif mode == "settle":
        above = after & (dev > level[:, None])
        last_above = T - 1 - np.argmax(above[:, ::-1], axis=1)
        hit = below.any(axis=1) & (last_above < T - 1)
        j = np.where(above.any(axis=1), last_above + 1, i0 + 1)
        j = np.minimum(j, T - 1)
    else:
        raise ValueError("mode must be 'first' or 'settle'")
    jm = np.maximum(j - 1, 0)
    d0, d1 = dev[rows, jm], dev[rows, j]
    w = np.where(d0 != d1, (d0 - level) / np.where(d0 != d1, d0 - d1, 1.0), 0.0)
    tc = t[jm] + np.clip(w, 0.0, 1.0) * (t[j] - t[jm])
    out[hit] = (tc - t[i0])[hit]
    flags = np.where(hit, OK, UNDEFINED)
    return out, flags


def _window(t, th, t0, t1=None):
    """Samples of ``th`` with t0 <= t <= t1 (scalar or per-cell bounds); outside is NaN. With
    scalar bounds this is a slice, not a copy."""
    t1 = t[-1] if t1 is None else t1
    if np.ndim(t0) == 0 and np.ndim(t1) == 0:
        i0 = int(np.searchsorted(t, t0 - 1e-12, side="left"))
        i1 = int(np.searchsorted(t, t1 + 1e-12, side="right"))
        return th[:, i0:i1]
    t0 = np.atleast_1d(np.asarray(t0, dtype=float))[:, None]
    t1 = np.atleast_1d(np.asarray(t1, dtype=float))[:, None]
    m = (t[None, :] >= t0 - 1e-12) & (t[None, :] <= t1 + 1e-12)
    return np.where(m, th, np.nan)


def _p2p_in(t, th, t0, t1=None):
    w = _window(t, th, t0, t1)
    hi, lo = _refined_extreme(w, 1.0)[0], _refined_extreme(w, -1.0)[0]
    return np.degrees(hi), np.degrees(lo)


def extremes(t, theta, start=0.0) -> tuple[np.ndarray, np.ndarray]:
    """(theta_ext, theta_fl) [deg]: largest and smallest angle at or after ``start``
    (scalar or per cell)."""
    return _p2p_in(t, _batch(theta), start)


def theta_p2p(t, theta, period, *, cycles: int = 2, rtol: float = 0.01, atol_deg: float = 0.05):
    """Peak-to-peak excursion theta_p2p [deg] after transients, with its extremes and flags.

    Transients are discarded by analysing only the last ``cycles`` full periods of the
    drive (``period`` [unit of t], scalar or per cell); everything earlier is transient.
    The cell is flagged NOT_PERIODIC when the excursion of the last period differs from
    that of the one before by more than ``rtol`` (relative) and ``atol_deg``.
    Returns (p2p, theta_ext, theta_fl, flags).
    """
    th = _batch(theta)
    period = np.asarray(period, dtype=float)
    if np.ndim(period) and np.all(period == period.flat[0]):
        period = float(period.flat[0])  # one period for all cells: windows are slices
    t_end = t[-1]
    ext, fl = _p2p_in(t, th, t_end - cycles * period)
    p2p = ext - fl
    too_short = np.broadcast_to(t_end - cycles * period < t[0] - 1e-12, p2p.shape)
    flags = np.where(np.isnan(p2p) | too_short, UNDEFINED, OK)
    last_hi, last_lo = _p2p_in(t, th, t_end - period)
    prev_hi, prev_lo = _p2p_in(t, th, t_end - 2 * period, t_end - period)
    last, prev = last_hi - last_lo, prev_hi - prev_lo
    changed = np.abs(last - prev) > np.maximum(rtol * np.abs(last), atol_deg)
    flags = np.where((flags == OK) & changed & np.isfinite(prev), NOT_PERIODIC, flags)
    return p2p, ext, fl, flags


def rmse(t, theta, t_ref, theta_ref_deg) -> np.ndarray:
    """Root-mean-square error [deg] against a reference trace (eq. 5.1).

    The simulated angle is linearly interpolated at the reference times ``t_ref``; the
    reference is in degrees. Reference samples outside the simulated time are ignored.
    """
    th = np.degrees(_batch(theta))
    t_ref = np.asarray(t_ref, dtype=float)
    ref = np.asarray(theta_ref_deg, dtype=float)
    keep = (t_ref >= t[0]) & (t_ref <= t[-1])
    t_ref, ref = t_ref[keep], ref[keep]
    sim = np.stack([np.interp(t_ref, t, row) for row in th])
    return np.sqrt(np.mean((sim - ref[None, :]) ** 2, axis=1))
