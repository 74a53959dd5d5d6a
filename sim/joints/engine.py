"""Batched, JIT-compiled integration of the nondimensional joint models.

One call integrates one parameter set or a whole grid: each cell of the batch is an
independent trajectory, and numba's ``prange`` spreads the cells over the cores.

Schemes
-------
``"rk4"`` (default)
    Classical Runge-Kutta with a per-cell step h = min(h_max, safety / rho), where rho
    bounds the spectral radius of the linearised dynamics (c / J_hat + sqrt(k / J_hat),
    with k and c the stiffness and damping bounds of the model) and the stimulus
    time scale. Stiff cells (tiny J_hat, huge eta_a) therefore take small steps and soft
    cells large ones, and every cell is stable. Agreement with a converged reference is
    shown in tests/sim/test_engine.py and docs/benchmarks.md.
``"euler"``
    Explicit Euler at a fixed step (the thesis's method, 0.1 ms = 1e-4 tau with tau = 1 s).
    No stability control: cells that blow up are flagged, as they would in the thesis.
``"imex"``
    Semi-implicit Euler at a fixed step (default 1e-4) with the viscous torque taken
    implicitly (the torque is affine in the velocity). First order, but stable however
    small J_hat is; made for the heavily overdamped single-MTU fits (J_hat down to 1e-5),
    where RK4 needs steps of 1e-6. Agreement with RK4 is tested.

Flags (per cell, never raised): :mod:`sim.flags`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from sim.lazy import njit, prange

from sim.joints import antagonistic, single_mtu
from sim.joints.mtu import FAST_MATH as _FAST, length_offsets
from sim.flags import NONFINITE, OK, UNBOUNDED
from sim.params import ParameterError, Validated, check_batch, param
from sim.joints.stimuli import (KIND_NONE, KIND_PULSES, KIND_SAMPLED, KIND_SINE, S_AMP, S_COUNT, S_FREQ,
                         S_ONSET, S_PHASE, S_SHAPE, S_TARGET, S_WIDTH, Stimulus, kernel_inputs)

MODEL_SINGLE, MODEL_ANTAGONISTIC = 0, 1
MODELS = {"single_mtu": (MODEL_SINGLE, single_mtu.SingleMTUParams),
          "antagonistic": (MODEL_ANTAGONISTIC, antagonistic.AntagonisticParams)}
SCHEMES = {"rk4": 0, "euler": 1, "imex": 2}

# Kernel parameter vector layout (a superset of both models' groups).
(P_ETA_A, P_ETA_P, P_MU_J, P_ETA_J, P_MU_C, P_MU_M, P_GAMMA, P_J, P_LMIN, P_TH_REST, P_TH0, P_OM0,
 P_TH_LO, P_TH_HI, P_GRAV0, P_OFF_EXT, P_OFF_FL, P_VALID_LO, P_VALID_HI) = range(19)
N_P = 19

H_MAX_DEFAULT = 2e-3


@dataclass(frozen=True, kw_only=True)
class EngineOptions(Validated):
    """How a nondimensional run is integrated and sampled (times in tau)."""

    dt_out: float = param(1e-3, symbol="Δt_out", unit="τ", lo=0.0, lo_open=True, doc="output interval")
    scheme: str = param("rk4", symbol="scheme", choices=tuple(SCHEMES),
                        doc="rk4 (adaptive per cell), euler (the thesis's), imex (stiff single-MTU fits)")
    h_max: float | None = param(None, symbol="h_max", unit="τ", lo=0.0, lo_open=True, hi=1.0, kind="float",
                                optional=True, doc="largest internal step; null: 2e-3 for rk4, 1e-4 otherwise")
SAFETY_DEFAULT = 1.0


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def _sine_split(amp, shape, x):
    """(A_fl, A_ext) of the anti-phase sine with sin(phase) = x (see _activation)."""
    if shape == 0.0:
        return 0.5 * amp * (1.0 - x), 0.5 * amp * (1.0 + x)
    return amp * max(-x, 0.0), amp * max(x, 0.0)


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def _activation(kind, s, t, samp_t, samp_a, idx):
    """(A_fl, A_ext) at time t for one cell."""
    if kind == KIND_NONE:
        return 0.0, 0.0
    if kind == KIND_PULSES:
        a = 0.0
        dt = t - s[S_ONSET]
        if dt >= 0.0:
            # The last pulse lasts its full width even when width exceeds the period.
            k = min(math.floor(dt * s[S_FREQ]), s[S_COUNT] - 1.0)
            if k >= 0.0 and dt - k / s[S_FREQ] < s[S_WIDTH]:
                a = s[S_AMP]
        if s[S_TARGET] == 0.0:
            return 0.0, a
        return a, 0.0
    if kind == KIND_SINE:
        if t < s[S_ONSET]:
            return 0.0, 0.0
        x = math.sin(2.0 * math.pi * s[S_FREQ] * (t - s[S_ONSET]) + s[S_PHASE])
        return _sine_split(s[S_AMP], s[S_SHAPE], x)
    # sampled: linear interpolation, zero outside
    n = samp_t.shape[0]
    if t < samp_t[0] or t > samp_t[n - 1]:
        return 0.0, 0.0
    j = np.searchsorted(samp_t, t) - 1
    if j < 0:
        j = 0
    if j > n - 2:
        j = n - 2
    w = (t - samp_t[j]) / (samp_t[j + 1] - samp_t[j])
    return ((1 - w) * samp_a[idx, j, 0] + w * samp_a[idx, j + 1, 0],
            (1 - w) * samp_a[idx, j, 1] + w * samp_a[idx, j + 1, 1])


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def _accel(model, p, cos_g, sin_g, a_fl, a_ext, th, om):
    if model == MODEL_SINGLE:
        T = single_mtu.torque_hat(th, om, a_ext, p[P_ETA_A], p[P_ETA_P], p[P_MU_J], p[P_GAMMA],
                                  p[P_LMIN], p[P_OFF_EXT], cos_g, sin_g)
    else:
        T = antagonistic.torque_hat(th, om, a_fl, a_ext, p[P_ETA_A], p[P_ETA_J], p[P_MU_C],
                                    p[P_MU_M], p[P_GAMMA], p[P_LMIN], p[P_TH_REST], p[P_OFF_EXT],
                                    p[P_OFF_FL], cos_g, sin_g)
    return T / p[P_J]


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def _run_cell(model, p, s, kind, samp_t, samp_a, idx, n_out, n_sub, h, scheme, out_th, out_om):
    th = p[P_TH0]
    om = p[P_OM0]
    cos_g = math.cos(p[P_GRAV0])
    sin_g = math.sin(p[P_GRAV0])
    out_th[0] = th
    out_om[0] = om
    t = 0.0
    f0, e0 = _activation(kind, s, t, samp_t, samp_a, idx)
    # A sine that starts at t = 0 is advanced by rotation (angle addition) instead of a sin()
    # call per half step; it is re-synchronised exactly at every output sample.
    rotate = kind == KIND_SINE and s[S_ONSET] == 0.0
    w = 2.0 * math.pi * s[S_FREQ]
    ch, sh = math.cos(0.5 * w * h), math.sin(0.5 * w * h)
    for i in range(n_out):
        if rotate:
            sx = math.sin(w * t + s[S_PHASE])
            cx = math.cos(w * t + s[S_PHASE])
        for _ in range(n_sub):
            # Activation at the start, middle and end of the step; the end is the next start.
            if rotate:
                sm, cm = sx * ch + cx * sh, cx * ch - sx * sh
                sx, cx = sm * ch + cm * sh, cm * ch - sm * sh
                f1, e1 = _sine_split(s[S_AMP], s[S_SHAPE], sx)
                fm, em = _sine_split(s[S_AMP], s[S_SHAPE], sm)
            else:
                f1, e1 = _activation(kind, s, t + h, samp_t, samp_a, idx)
                fm, em = _activation(kind, s, t + 0.5 * h, samp_t, samp_a, idx)
            if scheme == 0:
                k1v = _accel(model, p, cos_g, sin_g, f0, e0, th, om)
                om2 = om + 0.5 * h * k1v
                k2v = _accel(model, p, cos_g, sin_g, fm, em, th + 0.5 * h * om, om2)
                om3 = om + 0.5 * h * k2v
                k3v = _accel(model, p, cos_g, sin_g, fm, em, th + 0.5 * h * om2, om3)
                om4 = om + h * k3v
                k4v = _accel(model, p, cos_g, sin_g, f1, e1, th + h * om3, om4)
                th = th + h / 6.0 * (om + 2.0 * om2 + 2.0 * om3 + om4)
                om = om + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
            elif scheme == 1:
                acc = _accel(model, p, cos_g, sin_g, f0, e0, th, om)
                th = th + h * om
                om = om + h * acc
            else:
                # Semi-implicit Euler with the viscous term implicit: the torque is affine in
                # the velocity, T = T0 - c omega, so c follows from two evaluations.
                a0 = _accel(model, p, cos_g, sin_g, f1, e1, th, 0.0)
                c = a0 - _accel(model, p, cos_g, sin_g, f1, e1, th, 1.0)
                om = (om + h * a0) / (1.0 + h * c)
                th = th + h * om
            f0, e0 = f1, e1
            # Range-of-motion stops are perfectly inelastic.
            if th < p[P_TH_LO]:
                th = p[P_TH_LO]
                if om < 0.0:
                    om = 0.0
            elif th > p[P_TH_HI]:
                th = p[P_TH_HI]
                if om > 0.0:
                    om = 0.0
            t += h
        t = (i + 1) * n_sub * h  # no drift of the output clock
        if not (math.isfinite(th) and math.isfinite(om)):
            for j in range(i + 1, n_out + 1):
                out_th[j] = np.nan
                out_om[j] = np.nan
            return NONFINITE
        out_th[i + 1] = th
        out_om[i + 1] = om
        if th < p[P_VALID_LO] or th > p[P_VALID_HI]:
            for j in range(i + 2, n_out + 1):
                out_th[j] = np.nan
                out_om[j] = np.nan
            return UNBOUNDED
    return OK


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def static_torque(model, P, theta):
    """Net torque per cell at angle ``theta`` [rad] with no activation and no velocity, divided
    by J_hat (the passive restoring acceleration)."""
    out = np.empty(P.shape[0])
    for b in range(P.shape[0]):
        g = P[b, P_GRAV0]
        out[b] = _accel(model, P[b], math.cos(g), math.sin(g), 0.0, 0.0, theta[b], 0.0)
    return out


@njit(parallel=True, cache=True, error_model="numpy", fastmath=_FAST)
def _integrate(model, P, S, kind, samp_t, samp_a, n_out, n_sub, h, scheme, out_th, out_om, flags):
    for b in prange(P.shape[0]):
        idx = 0
        if samp_a.shape[0] > 1:
            idx = np.int64(b)
        flags[b] = _run_cell(model, P[b], S[b], kind, samp_t, samp_a, idx, n_out, n_sub[b], h[b],
                             scheme, out_th[b], out_om[b])


@dataclass(frozen=True)
class Trajectories:
    """A batch of trajectories on a common output grid.

    ``t`` [tau], shape (T,); ``theta`` [rad] and ``omega`` [rad/tau], shape (B, T);
    ``flags`` per cell (:mod:`sim.flags`); ``params`` the per-cell parameter arrays used;
    ``steps`` the internal step of each cell [tau].
    """

    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    flags: np.ndarray
    params: dict = field(repr=False)
    steps: np.ndarray = field(repr=False)

    @property
    def theta_deg(self) -> np.ndarray:
        return np.degrees(self.theta)


def _broadcast(values: dict, n: int) -> dict:
    return {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy() for k, v in values.items()}


def batch_size(*mappings) -> int:
    """Number of cells implied by the array-valued entries of ``mappings`` (1 if all scalar)."""
    sizes = {np.size(v) for m in mappings for v in m.values() if np.ndim(v) > 0}
    sizes.discard(1)
    if len(sizes) > 1:
        raise ParameterError("params", f"array parameters must share one length, got {sorted(sizes)}")
    return sizes.pop() if sizes else 1


def pack_params(model: str, params: dict, n: int) -> tuple[np.ndarray, dict]:
    """Validate ``params`` (name -> scalar or array) against the model's defaults and build the
    kernel's parameter matrix. Returns the matrix and the full per-cell parameter arrays."""
    if model not in MODELS:
        raise ParameterError("model", f"unknown model {model!r}; known: {', '.join(MODELS)}")
    _, cls = MODELS[model]
    numeric = {k: v for k, v in params.items() if k != "length_convention"}
    for k, none in (("theta_min_deg", -np.inf), ("theta_max_deg", np.inf)):
        # A stop of the engine's own per-cell arrays (Trajectories.params, packed again by the
        # metrics): its "none" is infinity inside, read back as null.
        if k in numeric and numeric[k] is not None and np.all(np.asarray(numeric[k], dtype=float) == none):
            numeric[k] = None
    convention = params.get("length_convention", "rest")
    defaults = cls(length_convention=convention)  # validates the convention too
    full = {k: v for k, v in defaults.as_dict().items() if k != "length_convention"}
    full.update(check_batch(cls, numeric))
    for k, none in (("theta_min_deg", -np.inf), ("theta_max_deg", np.inf)):  # null: no stop
        if full.get(k) is None:
            full[k] = none
    full = _broadcast(full, n)
    if np.any(full["theta_min_deg"] >= full["theta_max_deg"]):
        raise ParameterError("theta_min_deg", "must be below theta_max_deg")
    if np.any(full["valid_min_deg"] >= full["valid_max_deg"]):
        raise ParameterError("valid_min_deg", "must be below valid_max_deg")
    P = np.zeros((n, N_P))
    rad = np.radians
    if model == "single_mtu":
        P[:, P_ETA_A] = full["eta_a"]
        P[:, P_ETA_P] = full["eta_p"]
        P[:, P_MU_J] = full["mu_j"]
    else:
        full["eta_a"] = antagonistic.effective_eta_a(full["eta_a"], full["eta_a_eff"], full["mu_m"])
        P[:, P_ETA_A] = full["eta_a"]
        P[:, P_ETA_J] = full["eta_j"]
        P[:, P_MU_C] = full["mu_c"]
        P[:, P_MU_M] = full["mu_m"]
    P[:, P_GAMMA] = full["gamma"]
    P[:, P_J] = full["J_hat"]
    P[:, P_LMIN] = full["lmin_ratio"]
    P[:, P_TH_REST] = rad(full["theta_rest_deg"])
    P[:, P_TH0] = rad(full["theta0_deg"])
    P[:, P_OM0] = full["omega0"]
    P[:, P_TH_LO] = rad(full["theta_min_deg"])
    P[:, P_TH_HI] = rad(full["theta_max_deg"])
    P[:, P_GRAV0] = rad(full["gravity_zero_deg"])
    offs = np.array([length_offsets(tr, convention) for tr in P[:, P_TH_REST]])
    P[:, P_OFF_EXT] = offs[:, 0]
    P[:, P_OFF_FL] = offs[:, 1]
    P[:, P_VALID_LO] = rad(full["valid_min_deg"])
    P[:, P_VALID_HI] = rad(full["valid_max_deg"])
    full["length_convention"] = convention
    return P, full


def stimulus_step(kind: int, S: np.ndarray, samp_t: np.ndarray) -> np.ndarray:
    """Per cell, the largest RK4 step the stimulus allows [τ] (inf: no bound): a hundredth of a
    sine's period, a tenth of a pulse's width, a sampled stimulus's shortest interval."""
    n = S.shape[0]
    with np.errstate(divide="ignore"):
        if kind == KIND_SINE:
            return 1.0 / (100.0 * S[:, S_FREQ])
        if kind == KIND_PULSES:
            return S[:, S_WIDTH] / 10.0
    if kind == KIND_SAMPLED:
        return np.full(n, float(np.min(np.diff(samp_t))))
    return np.full(n, np.inf)


def predicted_steps(stimulus: Stimulus, duration: float, dt_out: float, scheme: str,
                    h_max: float | None) -> tuple[float, str]:
    """(integrator steps, how they multiply) of one run, from what sets them before the
    parameters do: the output samples (``duration`` / ``dt_out``) times the steps per sample
    (Euler and IMEX: ``dt_out`` / ``h_max``; RK4: ``dt_out`` over the smaller of ``h_max`` and
    the stimulus's bound, :func:`stimulus_step`). The parameters' stiffness bound only makes
    RK4's step smaller still, so this is what the run costs at least."""
    if h_max is None:
        h_max = H_MAX_DEFAULT if scheme == "rk4" else 1e-4
    n_out = max(1, int(round(duration / dt_out)))
    if scheme in ("euler", "imex"):
        h = dt_out / max(1, int(round(dt_out / h_max)))
        why = f"h_max {h_max:g}"
    else:
        kind, S, samp_t, _ = kernel_inputs(stimulus, 1, duration)
        bound = float(stimulus_step(kind, S, samp_t)[0])
        h = min(h_max, bound)
        why = f"h_max {h_max:g}" if h_max <= bound else f"the stimulus's bound {bound:g} (h_max {h_max:g})"
    n_sub = max(1.0, math.ceil(dt_out / h - 1e-9)) if h > 0 else math.inf
    steps = n_out * n_sub
    return steps, (f"{n_out} output samples (duration {duration:g} / dt_out {dt_out:g}) x {n_sub:.4g} {scheme} "
                   f"steps each (step {dt_out / n_sub:.3g}: {why})")


def step_sizes(model: str, full: dict, S: np.ndarray, kind: int, samp_t: np.ndarray,
               dt_out: float, scheme: str, h_max: float, safety: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-cell (substeps per output interval, step) for ``scheme``."""
    n = S.shape[0]
    if scheme in ("euler", "imex"):
        n_sub = max(1, int(round(dt_out / h_max)))
        return np.full(n, n_sub, dtype=np.int64), np.full(n, dt_out / n_sub)
    bound = single_mtu.stiffness_bound if model == "single_mtu" else antagonistic.stiffness_bound
    k, c = bound(full)
    J = full["J_hat"]
    rho = c / J + np.sqrt(k / J)
    h = np.minimum(np.minimum(h_max, safety / rho), stimulus_step(kind, S, samp_t))
    with np.errstate(invalid="ignore"):  # a count past int64 wraps; the cell is flagged overflow
        n_sub = np.maximum(1, np.ceil(dt_out / h - 1e-9)).astype(np.int64)
    return n_sub, dt_out / n_sub


def simulate_batch(model: str, params: dict, stimulus: Stimulus, duration: float, *,
                   dt_out: float = 1e-3, scheme: str = "rk4", h_max: float | None = None,
                   safety: float = SAFETY_DEFAULT) -> Trajectories:
    """Integrate ``model`` ("single_mtu" or "antagonistic") for every cell of ``params``.

    ``params`` maps parameter names to scalars or equal-length arrays (cells); the
    stimulus's numeric fields may be arrays of the same length. ``duration`` and
    ``dt_out`` (output interval) are in units of tau. ``h_max`` is the largest internal
    step (rk4, default 2e-3) or the fixed step (euler, default 1e-4).
    """
    if scheme not in SCHEMES:
        raise ParameterError("scheme", f"must be one of {tuple(SCHEMES)}")
    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError("duration", "must be a positive finite number")
    if not (math.isfinite(dt_out) and 0 < dt_out <= duration):
        raise ParameterError("dt_out", "must be positive and at most the duration")
    if h_max is None:
        h_max = H_MAX_DEFAULT if scheme == "rk4" else 1e-4
    stim_fields = {k: v for k, v in getattr(stimulus, "__dict__", {}).items()
                   if isinstance(v, (np.ndarray, list, tuple)) and k not in ("t", "a_ext", "a_fl")}
    n = batch_size(params, stim_fields)
    P, full = pack_params(model, params, n)
    kind, S, samp_t, samp_a = kernel_inputs(stimulus, n, duration)
    n_out = int(round(duration / dt_out))
    n_sub, h = step_sizes(model, full, S, kind, samp_t, dt_out, scheme, h_max, safety)
    th = np.empty((n, n_out + 1))
    om = np.empty((n, n_out + 1))
    flags = np.zeros(n, dtype=np.int64)
    _integrate(MODELS[model][0], P, S, kind, samp_t, samp_a, n_out, n_sub, h, SCHEMES[scheme],
               th, om, flags)
    t = np.arange(n_out + 1) * dt_out
    return Trajectories(t=t, theta=th, omega=om, flags=flags, params=full, steps=h)


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def _torque_series(model, p, theta, omega, a_fl, a_ext):
    cos_g = math.cos(p[P_GRAV0])
    sin_g = math.sin(p[P_GRAV0])
    out = np.empty(theta.shape[0])
    for i in range(theta.shape[0]):
        out[i] = p[P_J] * _accel(model, p, cos_g, sin_g, a_fl[i], a_ext[i], theta[i], omega[i])
    return out


def net_torque(model: str, params: dict, theta, omega, a_fl, a_ext) -> np.ndarray:
    """Net nondimensional joint torque along a trajectory (eq. 4.11 or 4.14; J_hat times the
    angular acceleration), at angles ``theta`` [rad] and rates ``omega`` [rad/tau]."""
    P, _ = pack_params(model, params, 1)
    code = MODEL_SINGLE if model == "single_mtu" else MODEL_ANTAGONISTIC
    f = lambda x: np.ascontiguousarray(x, dtype=float)  # noqa: E731
    return _torque_series(code, P[0], f(theta), f(omega), f(a_fl), f(a_ext))


def passive_equilibrium(model: str, full: dict) -> np.ndarray:
    """Angle [rad] where the passive torque (no activation, no velocity) vanishes, per cell.

    The root between theta_rest and the gravity-free angle theta_g, where the passive
    elements and gravity pull in opposite directions, found by scipy's bracketing root
    finder; theta_rest when gravity is off or vanishes at rest, and theta_g where the passive
    elements cannot hold the joint (no sign change, e.g. eta_j = 0). ``full`` are the
    per-cell arrays of :func:`pack_params`."""
    from scipy.optimize.elementwise import find_root
    P, _ = pack_params(model, full, len(full["gamma"]))
    model_id = MODELS[model][0]
    rest = P[:, P_TH_REST]
    g0 = P[:, P_GRAV0]
    lo = np.where(g0 < rest, g0 + 1e-9, rest)
    hi = np.where(g0 < rest, rest, g0 - 1e-9)

    def torque(theta, *columns):  # find_root hands over only the cells still searching
        return static_torque(model_id, np.ascontiguousarray(np.stack(columns, axis=-1)), theta)

    holds = np.sign(torque(lo, *P.T)) != np.sign(torque(hi, *P.T))
    eq = g0.copy()
    if holds.any():
        root = find_root(torque, (lo[holds], hi[holds]), args=tuple(P[holds].T),
                         tolerances={"xatol": 1e-12, "xrtol": 1e-12})
        eq[holds] = root.x
    return np.where((full["gamma"] > 0) & (g0 != rest), eq, rest)
