"""Insect joint neuromechanics: the model hierarchy of the thesis, as pure numerical code.

Levels: :mod:`sim.mtu` (muscle-tendon unit), :mod:`sim.activation` (spikes to activation),
:mod:`sim.single_mtu` and :mod:`sim.antagonistic` (joint models), :mod:`sim.groups`
(Table 4.1 converters), :mod:`sim.engine` (batched JIT integration), :mod:`sim.metrics`,
:mod:`sim.sweeps` and :mod:`sim.presets`. Nothing here imports FastAPI, viser or plotly.
"""

__version__ = "0.1.0"
