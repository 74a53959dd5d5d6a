"""The model registry: it collects the :class:`~sim.contract.ModelSpec` that each model module
exports beside its model (``SPEC`` or ``SPECS``) and checks them; it knows nothing about any
one model.

Modules: :mod:`sim.joints.models` (the nondimensional and dimensional joints),
:mod:`sim.bodies.locust_model` (the MuJoCo locust joint) and :mod:`sim.bodies.beetle` (the
MuJoCo dung beetle). More can be added without changing this package: the environment variable
``IJL_MODELS`` names further importable modules (comma-separated), each exporting its own spec.
Running a model is :func:`sim.requests.run`.
"""

from __future__ import annotations

import importlib
import os
from typing import Any

from sim.contract import ModelSpec
from sim.params import ParameterError

#: The project's own model modules, in the order the API lists them.
MODULES = ("sim.joints.models", "sim.bodies.locust_model", "sim.bodies.beetle")


def _specs_of(module_name: str) -> tuple[ModelSpec, ...]:
    module = importlib.import_module(module_name)
    specs = getattr(module, "SPECS", None) or ((module.SPEC,) if hasattr(module, "SPEC") else ())
    if not specs or not all(isinstance(s, ModelSpec) for s in specs):
        raise ValueError(f"model module {module_name!r} exports no ModelSpec (SPEC or SPECS)")
    return tuple(specs)


def collect(module_names) -> dict[str, ModelSpec]:
    """Every spec of the named modules by name; two models of one name are an error."""
    out: dict[str, ModelSpec] = {}
    for name in module_names:
        for spec in _specs_of(name):
            if spec.name in out:
                raise ValueError(f"model {spec.name!r} is declared twice ({name})")
            out[spec.name] = spec
    return out


def extra_modules() -> tuple[str, ...]:
    return tuple(m.strip() for m in os.environ.get("IJL_MODELS", "").split(",") if m.strip())


MODELS: dict[str, ModelSpec] = collect(MODULES + extra_modules())


def get(name: Any) -> ModelSpec:
    if not isinstance(name, str) or name not in MODELS:
        raise ParameterError("model", f"unknown model {name!r}; known: {', '.join(MODELS)}")
    return MODELS[name]


def declaring(capability: str) -> ModelSpec:
    """The one model whose spec declares ``capability`` (a ModelSpec field: ``fit``, ``live``):
    what a fit fits, what the live viewer runs. None or two: an error of the registry."""
    found = [spec for spec in MODELS.values() if getattr(spec, capability) is not None]
    if len(found) != 1:
        raise LookupError(f"one model must declare {capability}; {[s.name for s in found] or 'none'} do")
    return found[0]


def protocols() -> tuple[str, ...]:
    """Every named stimulus protocol some model takes (ModelSpec.protocols), in registry order."""
    return tuple(dict.fromkeys(p for spec in MODELS.values() for p in spec.protocols))
