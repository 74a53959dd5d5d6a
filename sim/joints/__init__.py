"""Levels 1 and 2 of the thesis: the muscle-tendon unit and the joints it drives.

:mod:`~sim.joints.mtu` (eqs. 4.1-4.5: activation-dependent spring-damper with a passive
spring-damper), :mod:`~sim.joints.activation` (motor-neuron spikes to activation with
adaptive deactivation, eqs. 4.19-4.21), :mod:`~sim.joints.stimuli` (activation inputs),
:mod:`~sim.joints.joint` (what every joint shares), :mod:`~sim.joints.single_mtu` and
:mod:`~sim.joints.antagonistic` (one MTU, and a flexor/extensor pair on a viscoelastic joint,
eqs. 4.8-4.15), :mod:`~sim.joints.groups` (Table 4.1: dimensional to nondimensional and back),
:mod:`~sim.joints.reference` (a plain dimensional integrator the tests hold the engine to) and
:mod:`~sim.joints.engine` (the nondimensional models integrated in batches, JIT-compiled).
Pure numpy and numba.
"""

from sim.joints import activation, antagonistic, engine, groups, joint, mtu, reference, single_mtu, stimuli
from sim.joints.activation import ActivationParams
from sim.joints.antagonistic import AntagonisticParams, AntagonisticPhysical
from sim.joints.engine import simulate_batch
from sim.joints.mtu import MTUParams
from sim.joints.single_mtu import SingleMTUParams, SingleMTUPhysical
from sim.joints.stimuli import NoStimulus, Pulses, Sampled, Sine, Spikes

__all__ = ["activation", "antagonistic", "engine", "groups", "joint", "mtu", "reference", "single_mtu",
           "stimuli", "ActivationParams", "AntagonisticParams", "AntagonisticPhysical", "MTUParams",
           "SingleMTUParams", "SingleMTUPhysical", "NoStimulus", "Pulses", "Sampled", "Sine", "Spikes",
           "simulate_batch"]
