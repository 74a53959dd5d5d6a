"""Activation inputs A_m(t) for the joint models.

Times are in the model's time unit: nondimensional time t_hat = t / tau for the
nondimensional models, seconds for the dimensional ones (with tau = 1 s, as in the
thesis, the two coincide). Every numeric field may be an array, one value per cell of a
batch, so a sweep can run along a stimulus axis such as ``f_hat``.

Kinds:
  * :class:`NoStimulus` - passive release (section 6.2.1);
  * :class:`Pulses` - square pulses, e.g. one 3 ms pulse at A_m = 1 (section 5.3.1) or
    N pulses at F per time unit;
  * :class:`Sine` - anti-phase flexor/extensor sinusoids (section 6.2.2); ``shape="offset"``
    gives A_ext = A (1 + sin(2 pi f t + phi)) / 2, A_fl = A (1 - sin(...)) / 2, ``"rectified"``
    gives A_ext = A max(sin, 0), A_fl = A max(-sin, 0);
  * :class:`Spikes` - motor-neuron spikes through the activation model of section 4.8
    (eqs. 4.19-4.21), on the extensor;
  * :class:`BeetleProfile` - the dung beetle's optimised activation profile of one joint
    (sec. 7.2.2, :mod:`sim.data`), repeated at ``f_hat`` strides per time unit: the drive of
    Fig. 7.3B;
  * :class:`Sampled` - any activation signal given as samples (linear interpolation,
    zero outside the samples).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Union

import numpy as np

from sim.contract import StimulusKind
from sim.data import PROFILE_FILES, PROFILE_JOINTS, PROFILE_PAIRS, optimised_profile, profile_at
from sim.data.thesis import PULSE_WIDTH_S
from sim.joints.activation import ActivationParams, activation_trace, spike_train
from sim.params import ParameterError, Validated, param

KIND_NONE, KIND_PULSES, KIND_SINE, KIND_SAMPLED = 0, 1, 2, 3
TARGETS = ("ext", "fl")
SHAPES = ("offset", "rectified")

# Per-cell stimulus vector layout used by the engine.
S_AMP, S_FREQ, S_PHASE, S_ONSET, S_WIDTH, S_COUNT, S_SHAPE, S_TARGET = range(8)
N_SLOTS = 8


@dataclass(frozen=True, kw_only=True)
class NoStimulus(Validated):
    """No activation: the joint moves only under its passive elements and gravity."""

    kind: ClassVar[str] = "none"


@dataclass(frozen=True, kw_only=True)
class Pulses(Validated):
    """``count`` square pulses of height ``amplitude`` and length ``width`` at ``rate``."""

    kind: ClassVar[str] = "pulse"
    amplitude: float = param(1.0, symbol="A", unit="1", lo=0.0, doc="pulse height (activation)")
    width: float = param(PULSE_WIDTH_S, symbol="w", unit="τ", lo=0.0, lo_open=True,
                         doc="pulse length (3 ms for the single-spike protocol, tau = 1 s)")
    count: int = param(1, symbol="N", unit="1", lo=0, hi=10**6, doc="number of pulses")
    rate: float = param(20.0, symbol="F", unit="1/τ", lo=0.0, lo_open=True,
                        doc="pulse rate (Hz when tau = 1 s)")
    onset: float = param(0.0, symbol="t_on", unit="τ", lo=0.0, doc="time of the first pulse")
    target: str = param("ext", symbol="target", choices=TARGETS, doc="the muscle pulsed: extensor or flexor")


@dataclass(frozen=True, kw_only=True)
class Sine(Validated):
    """Anti-phase sinusoidal activation of flexor and extensor (section 6.2.2)."""

    kind: ClassVar[str] = "sine"
    amplitude: float = param(1.0, symbol="A", unit="1", lo=0.0, doc="activation amplitude")
    f_hat: float = param(1.0, symbol="f̂", unit="1/τ", lo=0.0, lo_open=True,
                         doc="dimensionless activation frequency")
    phase: float = param(0.0, symbol="φ", unit="rad", doc="phase of the extensor sinusoid")
    onset: float = param(0.0, symbol="t_on", unit="τ", lo=0.0, doc="start of the activation")
    shape: str = param("offset", symbol="shape", choices=SHAPES,
                       doc="offset: A (1 ± sin) / 2; rectified: A max(±sin, 0) (section 6.2.2)")


@dataclass(frozen=True, kw_only=True)
class Sampled:
    """An activation signal given by samples: times ``t`` and activations per muscle; ``g_a``
    [1], when the activation came from eqs. 4.19-4.21, the deactivation rate at each sample
    (read for output only)."""

    kind: ClassVar[str] = "sampled"
    t: np.ndarray
    a_ext: np.ndarray
    a_fl: np.ndarray | None = None
    g_a: np.ndarray | None = None

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0) or not np.all(np.isfinite(t)):
            raise ParameterError("t", "must be at least two finite, strictly increasing times")
        for name in ("a_ext", "a_fl", "g_a"):
            a = getattr(self, name)
            if a is None:
                continue
            a = np.asarray(a, dtype=float)
            if a.shape != t.shape or not np.all(np.isfinite(a)):
                raise ParameterError(name, "must be finite and have one value per time")


@dataclass(frozen=True, kw_only=True)
class Spikes(Validated):
    """Motor-neuron spikes driving the extensor through the activation model (sec. 4.8)."""

    kind: ClassVar[str] = "spikes"
    count: int = param(1, symbol="N", unit="1", lo=0, hi=10**4, doc="number of spikes")
    rate: float = param(20.0, symbol="F", unit="Hz", lo=0.0, lo_open=True, doc="spike rate")
    onset: float = param(0.0, symbol="t_on", unit="s", lo=0.0, doc="time of the first spike")
    tau: float = param(1.0, symbol="τ", unit="s", lo=0.0, lo_open=True,
                       doc="characteristic time mapping seconds to model time (t_hat = t / tau)")
    activation: ActivationParams = field(default_factory=lambda: ActivationParams.table_5_3())

    def sampled(self, duration: float) -> Sampled:
        """The activation this spike train produces, sampled over ``duration`` model time units."""
        spikes = spike_train(int(self.count), self.rate, self.onset)
        tr = activation_trace(spikes, duration * self.tau, self.activation)
        return Sampled(t=tr.t / self.tau, a_ext=tr.A, g_a=tr.g_a)


@dataclass(frozen=True, kw_only=True)
class BeetleProfile(Validated):
    """The flexor and extensor activations the fixed-body optimiser found for one joint of the
    dung beetle (sec. 7.2.2, stored in :mod:`sim.data`), one stride per 1 / ``f_hat`` time
    units, scaled by ``amplitude``: Fig. 7.3B drives the nondimensional joint with the FeTi
    profile."""

    kind: ClassVar[str] = "beetle_profile"
    f_hat: float = param(1.0, symbol="f̂", unit="1/τ", lo=0.0, lo_open=True,
                         doc="strides per time unit (1, as Fig. 7.3A's sine; docs/model.md)")
    pair: str = param("hind", symbol="leg pair", choices=PROFILE_PAIRS, doc="the legs whose profile drives")
    joint: str = param("feti", symbol="joint", choices=PROFILE_JOINTS, doc="the joint whose profile drives")
    amplitude: float = param(1.0, symbol="A", unit="1", lo=0.0, doc="scale of the stored activations")
    phase: float = param(0.0, symbol="φ", unit="stride", doc="start within the stride")
    lengths: str = param("rest", symbol="fitted under", choices=tuple(PROFILE_FILES),
                         doc="the beetle's length reading the profile was fitted under (docs/model.md 7q)")

    def sampled(self, duration: float) -> Sampled:
        """The profile over ``duration`` time units, sampled 16 times per knot interval so that
        every knot is a sample and the linear interpolation between knots is exact."""
        knots = np.asarray(optimised_profile(self.lengths)["knots"], dtype=float)
        k = knots[PROFILE_PAIRS.index(self.pair), PROFILE_JOINTS.index(self.joint)]  # (flexor, extensor) x knots
        n = k.shape[-1]
        dt = 1.0 / (self.f_hat * n * 16)
        t = np.arange(int(np.ceil(duration / dt)) + 1) * dt
        a_fl, a_ext = self.amplitude * profile_at(k[:, None, :], (self.f_hat * t + self.phase)[None, :])
        return Sampled(t=t, a_ext=a_ext, a_fl=a_fl)


Stimulus = Union[NoStimulus, Pulses, Sine, Sampled, Spikes, BeetleProfile]
STIMULI = {cls.kind: cls for cls in (NoStimulus, Pulses, Sine, Spikes, BeetleProfile)}


def stimulus_infos(kind: str) -> dict:
    """The parameters of a stimulus kind under their request names; the spikes' activation
    model (Table 5.3, adaptive) is part of the spikes stimulus."""
    from sim.params import infos
    out = infos(STIMULI[kind])
    if kind == "spikes":
        out.update(ActivationParams.table_5_3_infos())
    return out


def build(kind: str, values: dict) -> Stimulus:
    """A stimulus from its kind and checked request values (see :func:`stimulus_infos`)."""
    if kind not in STIMULI:
        raise ParameterError("stimulus.kind", f"unknown stimulus {kind!r}; known: {', '.join(STIMULI)}")
    cls = STIMULI[kind]
    if kind == "spikes":
        from sim.params import pick
        act = {k: v for k, v in values.items() if k not in pick(values, cls)}
        own = pick(values, cls)
        return cls(**own, activation=ActivationParams(**{**ActivationParams.table_5_3().as_dict(), **act}))
    return cls(**values)


def kernel_inputs(stim: Stimulus, n_cells: int, duration: float):
    """Translate a stimulus into the engine's (kind, per-cell slots, sample times, samples)."""
    S = np.zeros((n_cells, N_SLOTS))
    samp_t = np.zeros(2)
    samp_a = np.zeros((1, 2, 2))
    if isinstance(stim, (Spikes, BeetleProfile)):
        stim = stim.sampled(duration)
    if isinstance(stim, NoStimulus):
        return KIND_NONE, S, samp_t, samp_a
    if isinstance(stim, Pulses):
        S[:, S_AMP] = stim.amplitude
        S[:, S_FREQ] = stim.rate
        S[:, S_ONSET] = stim.onset
        S[:, S_WIDTH] = stim.width
        S[:, S_COUNT] = np.floor(stim.count)
        S[:, S_TARGET] = TARGETS.index(stim.target)
        return KIND_PULSES, S, samp_t, samp_a
    if isinstance(stim, Sine):
        S[:, S_AMP] = stim.amplitude
        S[:, S_FREQ] = stim.f_hat
        S[:, S_PHASE] = stim.phase
        S[:, S_ONSET] = stim.onset
        S[:, S_SHAPE] = SHAPES.index(stim.shape)
        return KIND_SINE, S, samp_t, samp_a
    if isinstance(stim, Sampled):
        t = np.asarray(stim.t, dtype=float)
        a = np.zeros((1, t.size, 2))
        a[0, :, 1] = np.asarray(stim.a_ext, dtype=float)
        if stim.a_fl is not None:
            a[0, :, 0] = np.asarray(stim.a_fl, dtype=float)
        return KIND_SAMPLED, S, t, a
    raise TypeError(f"not a stimulus: {stim!r}")


def activation_of(stim: Stimulus, t: np.ndarray, duration: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(A_fl, A_ext) at times ``t`` for a scalar stimulus, in numpy (for output and the
    dimensional reference models)."""
    t = np.asarray(t, dtype=float)
    if isinstance(stim, (Spikes, BeetleProfile)):
        stim = stim.sampled(duration if duration is not None else float(t[-1]))
    zero = np.zeros_like(t)
    if isinstance(stim, NoStimulus):
        return zero, zero
    if isinstance(stim, Pulses):
        k = np.minimum(np.floor((t - stim.onset) * stim.rate), np.floor(stim.count) - 1)
        on = (t >= stim.onset) & (k >= 0) & ((t - stim.onset - k / stim.rate) < stim.width)
        a = np.where(on, stim.amplitude, 0.0)
        return (zero, a) if stim.target == "ext" else (a, zero)
    if isinstance(stim, Sine):
        s = np.sin(2.0 * np.pi * stim.f_hat * (t - stim.onset) + stim.phase)
        on = t >= stim.onset
        if stim.shape == "offset":
            a_ext, a_fl = 0.5 * stim.amplitude * (1 + s), 0.5 * stim.amplitude * (1 - s)
        else:
            a_ext, a_fl = stim.amplitude * np.maximum(s, 0), stim.amplitude * np.maximum(-s, 0)
        return np.where(on, a_fl, 0.0), np.where(on, a_ext, 0.0)
    if isinstance(stim, Sampled):
        a_ext = np.interp(t, stim.t, stim.a_ext, left=0.0, right=0.0)
        a_fl = zero if stim.a_fl is None else np.interp(t, stim.t, stim.a_fl, left=0.0, right=0.0)
        return a_fl, a_ext
    raise TypeError(f"not a stimulus: {stim!r}")


def deactivation_rate_of(stim: Stimulus, t: np.ndarray, duration: float | None = None) -> np.ndarray | None:
    """The deactivation rate g_a [1] (eq. 4.21) behind the activation of ``stim`` at times ``t``,
    or None when the stimulus prescribes its activation directly (no eqs. 4.19-4.21)."""
    t = np.asarray(t, dtype=float)
    if isinstance(stim, Spikes):
        stim = stim.sampled(duration if duration is not None else float(t[-1]))
    if not isinstance(stim, Sampled) or stim.g_a is None:
        return None
    return np.interp(t, stim.t, stim.g_a)


def kinds() -> dict:
    """The joint stimuli as the model contract names them (:class:`sim.contract.StimulusKind`)."""
    return {k: StimulusKind(infos=lambda k=k: stimulus_infos(k), build=lambda v, k=k: build(k, v)) for k in STIMULI}
