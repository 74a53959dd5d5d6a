"""Where the thesis can be read two ways, as switches over existing parameters.

docs/model.md (section 7) records each ambiguity and the reading we chose. Here each one is a
:class:`Reading`: the parameter that switches it (a model parameter, ``where="params"``, or a
stimulus parameter, ``where="stimulus"``), the choices worth comparing (first the one the
chapter 6 presets use; a model may default otherwise, e.g. the beetle's L_min/L_0), the
equation or section it concerns and why it is ambiguous. A reading with no parameter
(``param=None``) is listed so that a reader knows it exists, but no map can switch it; the
models whose equations it concerns list it (:attr:`sim.contract.ModelSpec.readings`). A
reading with a parameter concerns the models that declare that parameter
(:meth:`Reading.concerns`), so that fact is not written twice. ``printed`` is the choice the
thesis's text gives as printed, where it gives one (the "as printed" set of the report).

:func:`applies` tells whether a sweep can take a reading; :func:`apply` gives the sweep's spec
(as a dict, the ``spec`` of GET /api/presets) under one choice.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Literal

from sim.bodies.beetle_body import POSTURES
from sim.data.thesis import TORSO_COM_HEIGHT_CM
from sim.joints.mtu import SIGMA_READING

if TYPE_CHECKING:
    from sim.contract import ModelSpec


@dataclass(frozen=True, kw_only=True)
class Reading:
    name: str
    param: str | None
    where: Literal["params", "stimulus"] = "params"
    choices: tuple = ()
    equation: str
    why: str
    doc: str  # the section of docs/model.md
    printed: object = None  # the choice the thesis prints, where it prints one

    def __post_init__(self):
        if self.printed is not None and self.printed not in self.choices:
            raise ValueError(f"reading {self.name!r}: the printed choice {self.printed!r} is not among its choices")

    def concerns(self, spec: "ModelSpec") -> bool:
        """Whether the model of ``spec`` has this ambiguity: it is named, or it declares the
        reading's parameter (a model parameter, or one of a stimulus kind it takes)."""
        if self.param is None:
            return self.name in spec.readings
        if self.where == "params":
            return self.param in spec.params
        return any(self.param in spec.stimulus_infos(k) for k in spec.stimuli)

    def public(self, registry: Mapping[str, "ModelSpec"] | None = None) -> dict:
        """JSON-ready, with ``models``: the names of the models of ``registry`` (default: every
        model, :data:`sim.models.MODELS`) that it concerns."""
        if registry is None:
            from sim.models import MODELS as registry
        return {**asdict(self), "choices": list(self.choices), "switchable": self.param is not None,
                "models": [name for name, spec in registry.items() if self.concerns(spec)]}


READINGS: tuple[Reading, ...] = (
    Reading(name="L_min/L_0", param="lmin_ratio", choices=(0.05, 0.5, 0.25, 0.1),
            equation="eq. 4.6 / A.11 (sec. 4.2)", doc="docs/model.md 7b",
            why="L_min, 'the minimum spring length during full activation', is never given a value; it "
                "bounds the extension an activation can hold."),
    # Eq. 4.13 is the antagonistic joint's MTU force; the locust joint's torque (eq. 4.16) and
    # the beetle's (eq. 4.18) take their forces from it. The single-MTU joint's force is eq.
    # 4.8 and the dimensional joints' sec. 4.2's κ_max σ(A_m), β_max σ(A_m): printed with the factor.
    Reading(name=SIGMA_READING, param=None, choices=("with σ", "without σ"),
            equation="eq. 4.13 (sec. 4.4) against A.11 and 4.8", doc="docs/model.md 7c",
            why="Eq. 4.13 prints F̂_i = η_a(L̂_t − L̂_m) − L̂_m without σ(A_m), A.11 and 4.8 carry it; without "
                "it the muscles would be permanently active. No parameter switches it."),
    Reading(name="sinusoid's form", param="shape", where="stimulus", choices=("offset", "rectified"),
            equation="sec. 6.2.2 and 4.3", doc="docs/model.md 7d",
            why="The MTUs are 'driven by alternating sinusoidal activations' with no formula; an activation must "
                "lie in [0, 1]: A(1 ± sin)/2 (co-contraction) or the strict half-wave anti-phase A·max(±sin, 0)."),
    Reading(name="gravity reference", param="gravity_zero_deg", choices=(90.0, 0.0),
            equation="eqs. 4.4–4.15 (−γ sin θ) against sec. 6.2.1", doc="docs/model.md 7i",
            why="−γ sin θ vanishes at θ = 0, not at rest (90°); chapter 6 calls gravity a restoring torque that "
                "makes flexion and extension identical, which holds only for −γ sin(θ − 90°)."),
    Reading(name="length convention", param="length_convention", choices=("rest", "printed"), printed="printed",
            equation="sec. 4.2, 4.4 (L_m = cos θ) and eq. 4.9", doc="docs/model.md 7a",
            why="As printed, the MTU lengths are 0 at the resting angle, not the rest length 1: the passive "
                "spring is not relaxed at rest and the extensor flexes the joint. In the MuJoCo models (no "
                "passive MTU element) the printed lengths hold with the angle measured so the extensor "
                "extends: activation then sets a force, not a target length."),
    Reading(name="unit of S_m", param="S_m_unit", choices=("dyn_cm", "mN_mm"), printed="mN_mm",
            equation="Table 4.3 (S_m, no unit printed) against Table 7.1 (mN mm)", doc="docs/model.md 7q",
            why="Table 4.3's torque scales carry no unit; Table 7.1's joint values are in mN mm (10 dyn cm)."),
    Reading(name="what S_mass scales", param="mass_scaling", choices=("trunk", "body_weight", "all_segments"),
            printed="body_weight",
            equation="sec. 7.2.3 and the Fig. 7.6 caption", doc="docs/model.md 7q",
            why="The text scales the body mass ('S_mass x m_body') and blames 'the greater gravitational and "
                "inertial demands placed on the legs'; the caption gives S_mass in 'multiples of the insect body "
                "weight', which adds (S_mass - 1) whole-body weights to the trunk; every segment's mass and "
                "inertia times S_mass loads the legs' own swing as well."),
    Reading(name="posture", param="posture", choices=("ours", "solved"), printed="solved",
            equation="sec. 4.7 (Blender armature, passive support, contralateral exclusions) and sec. 7.2.3 "
                     "(blocks as a share of the centre-of-mass height)", doc="docs/model.md 10",
            why="The thesis built its legs from an armature whose numbers it does not print; its blocks of 0.01 "
                f"and 0.35 cm 'correspond to 1.2% and 43.75%' of the torso's centre-of-mass height, "
                f"{TORSO_COM_HEIGHT_CM:g} cm. Ours stands at {POSTURES['ours'].height_cm:g} cm and its legs touch "
                f"the body under contralateral exclusions; 'solved' is the placement closest to ours that stands "
                f"at {POSTURES['solved'].height_cm:g} cm on its passive joints with no self-contact over the "
                "1.2 Hz gait."),
    Reading(name="contact exclusions", param="contact_exclusions", choices=("all_pairs", "contralateral"),
            printed="contralateral",
            equation="sec. 4.7", doc="docs/model.md 7q",
            why="Sec. 4.7 excludes 'contralateral leg-segment pairs' from collision; we excluded every "
                "body-leg and leg-leg pair."),
)

BY_NAME = {r.name: r for r in READINGS}


def applies(reading: Reading, model_params: set[str], stimulus_kind: str | None,
            stimulus_params: dict[str, set[str]], axes: set[str]) -> bool:
    """Whether a sweep of a model with ``model_params``, driven by ``stimulus_kind`` (whose
    kinds' parameters are ``stimulus_params``), can take ``reading``: it has the parameter and
    does not sweep it."""
    if reading.param is None or reading.param in axes:
        return False
    if reading.where == "params":
        return reading.param in model_params
    return reading.param in stimulus_params.get(stimulus_kind or "", set())


def apply(spec: dict, reading: Reading, choice) -> dict:
    """``spec`` (a sweep spec as a dict) with ``reading``'s parameter set to ``choice``."""
    if reading.param is None:
        raise ValueError(f"{reading.name}: no parameter switches this reading")
    out = dict(spec)
    if reading.where == "params":
        out["fixed"] = {**spec.get("fixed", {}), reading.param: choice}
    else:
        out["stimulus"] = {**(spec.get("stimulus") or {}), reading.param: choice}
    return out
