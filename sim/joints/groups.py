"""Converters between physical parameters (CGS) and the dimensionless groups of Table 4.1.

Two conventions, because the thesis's Table 4.1 and its own equations disagree twice
(docs/model.md, "Dimensionless groups"):

``"exact"`` (default)
    The groups that make the nondimensional equations 4.12 and 4.15 *exactly* the
    dimensional equations 4.5 and 4.7 rescaled. Single MTU: eq. 4.10 scales the MTU force
    by L_0 beta_p / tau (A.6), so the torque scale is L_0^2 beta_p / tau and gamma and
    J_hat carry beta_p. Antagonistic: eq. 4.15 multiplies (F_fl r_fl + mu_m F_ext r_ext),
    both normalised by the flexor's scale, so mu_c = (L_0^fl)^2 beta_max^fl / beta_j
    (appendix A.1.3 before it is "extended").
``"table_4_1"``
    The formulas exactly as printed in Table 4.1 (beta_max in gamma and J_hat of the
    single-MTU model; mu_c summed over both MTUs). Dimensional and nondimensional runs
    then differ; offered to compare with the thesis's numbers.
"""

from __future__ import annotations

import dataclasses
import functools
import math

from sim.contract import Scale
from sim.data.thesis import EXTENSOR_BETA_MAX, EXTENSOR_L0_CM, G_CGS, TAU_S, TIBIA_LENGTH_CM, TIBIA_MASS_G
from sim.joints.antagonistic import AntagonisticParams, AntagonisticPhysical
from sim.joints.mtu import MTUParams
from sim.joints.joint import DistalLink
from sim.params import ParameterError, ParamInfo, Validated, infos, param, renamed
from sim.joints.single_mtu import SingleMTUParams, SingleMTUPhysical

CONVENTIONS = ("exact", "table_4_1")

#: 1 mN mm = 1e-3 N * 1e-3 m = 1e-6 N m = 10 dyn cm.
MN_MM_IN_DYN_CM = 10.0


def _check_convention(convention):
    if convention not in CONVENTIONS:
        raise ParameterError("convention", f"must be one of {CONVENTIONS}")


def single_mtu_groups(q: SingleMTUPhysical, tau: float = TAU_S, convention: str = "exact") -> dict:
    """Groups (eta_a, eta_p, mu_j, gamma, J_hat, lmin_ratio) of a physical single-MTU joint.

    ``tau`` [s] is the characteristic time."""
    _check_convention(convention)
    mus = q.muscle
    if mus.beta_p <= 0:
        raise ParameterError("beta_p", "must be > 0 for the single-MTU groups")
    beta_scale = mus.beta_p if convention == "exact" else mus.beta_max
    return {
        "eta_a": mus.kappa_max * tau / mus.beta_max,
        "eta_p": mus.kappa_p * tau / mus.beta_p,
        "mu_j": mus.beta_max / mus.beta_p,
        "gamma": q.m * q.g * q.l * tau / (2.0 * mus.L0 ** 2 * beta_scale),
        "J_hat": q.J / (mus.L0 ** 2 * beta_scale * tau),
        "lmin_ratio": mus.lmin_ratio,
    }


def single_mtu_physical(p: SingleMTUParams, *, L0: float = EXTENSOR_L0_CM, beta_max: float = EXTENSOR_BETA_MAX,
                        tau: float = TAU_S, l: float = TIBIA_LENGTH_CM, g: float = G_CGS) -> SingleMTUPhysical:
    """A physical joint (exact convention) whose groups are ``p``, given the scales L_0 [cm],
    beta_max [dyn s/cm], tau [s], link length l [cm] and g [cm/s^2]."""
    beta_p = beta_max / p.mu_j
    muscle = MTUParams(kappa_max=p.eta_a * beta_max / tau, beta_max=beta_max,
                       kappa_p=p.eta_p * beta_p / tau, beta_p=beta_p, L0=L0, lmin_ratio=p.lmin_ratio)
    m = 2.0 * p.gamma * L0 ** 2 * beta_p / (g * l * tau)
    J = p.J_hat * L0 ** 2 * beta_p * tau
    return SingleMTUPhysical(muscle=muscle, m=m, l=l, J=J, g=g)


def antagonistic_groups(q: AntagonisticPhysical, tau: float = TAU_S, convention: str = "exact") -> dict:
    """Groups (eta_a, eta_j, mu_c, mu_m, gamma, J_hat, lmin_ratio) of a physical joint.

    The nondimensional model has one eta_a and one L_min/L_0 for both MTUs, so the two
    muscles must agree on them."""
    _check_convention(convention)
    fl, ext = q.flexor, q.extensor
    eta_fl, eta_ext = fl.kappa_max * tau / fl.beta_max, ext.kappa_max * tau / ext.beta_max
    if not math.isclose(eta_fl, eta_ext, rel_tol=1e-9):
        raise ParameterError("kappa_max", "flexor and extensor need equal kappa_max/beta_max "
                                          f"(eta_a {eta_fl:g} vs {eta_ext:g})")
    if not math.isclose(fl.lmin_ratio, ext.lmin_ratio, rel_tol=1e-12):
        raise ParameterError("lmin_ratio", "flexor and extensor need the same L_min/L_0")
    c_fl, c_ext = fl.L0 ** 2 * fl.beta_max, ext.L0 ** 2 * ext.beta_max
    mu_c = c_fl / q.beta_j if convention == "exact" else (c_fl + c_ext) / q.beta_j
    return {
        "eta_a": eta_fl,
        "eta_j": q.kappa_j * tau / q.beta_j,
        "mu_c": mu_c,
        "mu_m": c_ext / c_fl,
        "gamma": q.m * q.g * q.l * tau / (2.0 * q.beta_j),
        "J_hat": q.J / (q.beta_j * tau),
        "lmin_ratio": fl.lmin_ratio,
    }


def antagonistic_physical(p: AntagonisticParams, *, L0_fl: float = EXTENSOR_L0_CM,
                          beta_max_fl: float = EXTENSOR_BETA_MAX, L0_ext: float = EXTENSOR_L0_CM,
                          tau: float = TAU_S, l: float = TIBIA_LENGTH_CM, g: float = G_CGS) -> AntagonisticPhysical:
    """A physical joint (exact convention) whose groups are ``p``, given the flexor's scales
    L_0 [cm], beta_max [dyn s/cm], the extensor's L_0 [cm], tau [s], l [cm] and g [cm/s^2]."""
    from sim.joints.antagonistic import effective_eta_a
    eta_a = float(effective_eta_a(p.eta_a, p.eta_a_eff, p.mu_m))
    if p.mu_c <= 0:
        raise ParameterError("mu_c", "must be > 0 to build a physical joint")
    beta_j = L0_fl ** 2 * beta_max_fl / p.mu_c
    beta_max_ext = p.mu_m * L0_fl ** 2 * beta_max_fl / L0_ext ** 2
    flexor = MTUParams(kappa_max=eta_a * beta_max_fl / tau, beta_max=beta_max_fl, L0=L0_fl,
                       lmin_ratio=p.lmin_ratio)
    extensor = MTUParams(kappa_max=eta_a * beta_max_ext / tau, beta_max=beta_max_ext, L0=L0_ext,
                         lmin_ratio=p.lmin_ratio)
    m = 2.0 * p.gamma * beta_j / (g * l * tau)
    return AntagonisticPhysical(flexor=flexor, extensor=extensor, kappa_j=p.eta_j * beta_j / tau,
                                beta_j=beta_j, m=m, l=l, J=p.J_hat * beta_j * tau, g=g)


def physics_joint_groups(kappa_pass: float, beta_pass: float, *, unit: str = "mN mm",
                         m: float = TIBIA_MASS_G, l: float = TIBIA_LENGTH_CM, L0: float = EXTENSOR_L0_CM,
                         beta_max: float = EXTENSOR_BETA_MAX, tau: float = TAU_S) -> dict:
    """Table 5.4's groups of the MuJoCo locust joint from its passive stiffness and damping.

    ``unit`` is the unit of ``kappa_pass`` [unit/rad] and ``beta_pass`` [unit s/rad]:
    "mN mm" (what makes Table 5.4 consistent with Table 5.3, docs/model.md) or "dyn cm".
    Tibia: mass ``m`` [g], length ``l`` [cm], J = m l^2 / 3.
    """
    scale = {"mN mm": MN_MM_IN_DYN_CM, "dyn cm": 1.0}.get(unit)
    if scale is None:
        raise ParameterError("unit", "must be 'mN mm' or 'dyn cm'")
    k, b = kappa_pass * scale, beta_pass * scale
    J = m * l ** 2 / 3.0
    return {
        "eta_pass": k * tau / b,
        "mu_j": beta_max * L0 ** 2 / b,
        "gamma": m * G_CGS * l * tau / (2.0 * b),
        "J_hat": J / (b * tau),
        "kappa_pass_dyn_cm": k,
        "beta_pass_dyn_cm_s": b,
    }


# --- flat names (HTTP "where does my joint sit") ---

_LINK = ("m", "l", "J", "g")


def _muscle(values: dict, base: MTUParams, suffix: str = "") -> MTUParams:
    names = [f.name for f in dataclasses.fields(MTUParams)]
    kw = {n: float(values[n]) for n in names if n in values}
    kw.update({n: float(values[n + suffix]) for n in names if suffix and n + suffix in values})
    try:
        return dataclasses.replace(base, **kw)
    except ParameterError as e:  # named as it was given: L0_fl, not L0
        raise ParameterError(e.field + suffix if e.field + suffix in values else e.field, e.reason) from None


def _finite(fn):
    """A converter whose input overflows its arithmetic (Python floats raise OverflowError on
    ``x ** 2``; products go to inf) refuses it as ``physical`` instead of failing or returning
    non-finite numbers."""
    @functools.wraps(fn)
    def checked(*args, **kwargs) -> dict:
        try:
            out = fn(*args, **kwargs)
        except OverflowError:
            out = None
        if out is None or not all(math.isfinite(v) for v in out.values() if isinstance(v, (int, float))):
            raise ParameterError("physical", "values too large or too small: the conversion is not finite")
        return out
    return checked


def _tau_of(physical: dict) -> float:
    tau = float(physical.get("tau", TAU_S))
    if not tau > 0:
        raise ParameterError("tau", "must be > 0 s")
    return tau


def _known(physical: dict, known: set) -> None:
    for k in physical:
        if k not in known:
            raise ParameterError(f"physical.{k}", f"unknown; known: {', '.join(sorted(known))}")


def _scales(scales: dict) -> dict:
    allowed = {"L0", "beta_max", "tau", "l", "g"}
    for k in scales:
        if k not in allowed:
            raise ParameterError(f"physical.{k}", f"as scales only {', '.join(sorted(allowed))} are used")
    return {k: float(v) for k, v in scales.items()}


@_finite
def antagonistic_from_flat(physical: dict, convention: str = "exact") -> dict:
    """Groups of a physical antagonistic joint given by flat names (CGS, ``tau`` [s]): kappa_j,
    beta_j, m, l, J, g and the muscles' kappa_max, beta_max, L0, lmin_ratio (both muscles, or
    one with a ``_fl``/``_ext`` suffix); unset names take :class:`AntagonisticPhysical`'s defaults."""
    tau = _tau_of(physical)
    mtu_names = {f.name for f in dataclasses.fields(MTUParams)}
    _known(physical, {"tau", "kappa_j", "beta_j", *_LINK, *mtu_names,
                      *(n + s for n in mtu_names for s in ("_fl", "_ext"))})
    link = {k: float(physical[k]) for k in _LINK if k in physical}
    d = AntagonisticPhysical()
    q = AntagonisticPhysical(flexor=_muscle(physical, d.flexor, "_fl"),
                             extensor=_muscle(physical, d.extensor, "_ext"),
                             **{k: float(physical[k]) for k in ("kappa_j", "beta_j") if k in physical}, **link)
    return antagonistic_groups(q, tau, convention)


@_finite
def single_mtu_from_flat(physical: dict, convention: str = "exact") -> dict:
    """Groups of a physical single-MTU joint given by flat names (CGS, ``tau`` [s]): m, l, J, g
    and the muscle's kappa_max, beta_max, kappa_p, beta_p, L0, lmin_ratio; unset names take
    :class:`SingleMTUPhysical`'s defaults."""
    tau = _tau_of(physical)
    _known(physical, {"tau", *_LINK, *(f.name for f in dataclasses.fields(MTUParams))})
    link = {k: float(physical[k]) for k in _LINK if k in physical}
    d = SingleMTUPhysical()
    return single_mtu_groups(SingleMTUPhysical(muscle=_muscle(physical, d.muscle), **link), tau, convention)


@_finite
def antagonistic_from_groups(groups: dict, scales: dict) -> dict:
    """A physical antagonistic joint (flat names, CGS) whose groups are ``groups`` (unset ones:
    the defaults), given the scales L0 [cm], beta_max [dyn s/cm], tau [s], l [cm], g [cm/s^2]."""
    from sim.params import check_batch
    s = _scales(scales)
    check_batch(AntagonisticParams, groups)
    p = AntagonisticParams(**{k: float(v) for k, v in groups.items()})
    q = antagonistic_physical(p, L0_fl=s.get("L0", EXTENSOR_L0_CM), L0_ext=s.get("L0", EXTENSOR_L0_CM),
                              beta_max_fl=s.get("beta_max", EXTENSOR_BETA_MAX), tau=s.get("tau", TAU_S),
                              l=s.get("l", TIBIA_LENGTH_CM), g=s.get("g", G_CGS))
    out = {"kappa_j": q.kappa_j, "beta_j": q.beta_j}
    out.update({f"{k}_fl": getattr(q.flexor, k) for k in ("kappa_max", "beta_max", "L0")})
    out.update({f"{k}_ext": getattr(q.extensor, k) for k in ("kappa_max", "beta_max", "L0")})
    out.update({"m": q.m, "l": q.l, "J": q.J, "g": q.g, "tau": s.get("tau", TAU_S)})
    return out


@_finite
def single_mtu_from_groups(groups: dict, scales: dict) -> dict:
    """A physical single-MTU joint (flat names, CGS) whose groups are ``groups`` (unset ones:
    the defaults), given the scales as :func:`antagonistic_from_groups`."""
    from sim.params import check_batch
    s = _scales(scales)
    check_batch(SingleMTUParams, groups)
    p = SingleMTUParams(**{k: float(v) for k, v in groups.items()})
    q = single_mtu_physical(p, L0=s.get("L0", EXTENSOR_L0_CM), beta_max=s.get("beta_max", EXTENSOR_BETA_MAX),
                            tau=s.get("tau", TAU_S), l=s.get("l", TIBIA_LENGTH_CM), g=s.get("g", G_CGS))
    out = {k: getattr(q.muscle, k) for k in ("kappa_max", "beta_max", "kappa_p", "beta_p", "L0")}
    out.update({"m": q.m, "l": q.l, "J": q.J, "g": q.g, "tau": s.get("tau", TAU_S)})
    return out


@dataclasses.dataclass(frozen=True, kw_only=True)
class TimeScale(Validated):
    """The time scale the groups are taken at (Table 4.1: tau = beta_max / kappa_max by default)."""

    tau: float = param(1.0, symbol="τ", unit="s", lo=0.0, lo_open=True, doc="time scale of the groups")


def antagonistic_inputs() -> dict[str, ParamInfo]:
    """The physical antagonistic joint a user places on its maps ("place my joint"), by flat
    name with its declaration and the physical model's default: the joint's kappa_j, beta_j,
    the link's m and l, both muscles' L0 and beta_max, and tau."""
    q = AntagonisticPhysical()
    joint = {k: i for k, i in infos(AntagonisticPhysical).items() if k in ("kappa_j", "beta_j")}
    muscle = renamed({k: i for k, i in infos(MTUParams).items() if k in ("L0", "beta_max")},
                     defaults=q.flexor.as_dict())
    return {**joint, **_link_inputs(), **muscle, **infos(TimeScale)}


def single_mtu_inputs() -> dict[str, ParamInfo]:
    """As :func:`antagonistic_inputs` for the single-MTU joint: the link's m and l, the muscle's
    kappa_max, beta_max, kappa_p, beta_p, L0, and tau."""
    q = SingleMTUPhysical()
    muscle = renamed({k: i for k, i in infos(MTUParams).items()
                      if k in ("kappa_max", "beta_max", "kappa_p", "beta_p", "L0")}, defaults=q.muscle.as_dict())
    return {**_link_inputs(), **muscle, **infos(TimeScale)}


def _link_inputs() -> dict[str, ParamInfo]:
    return {k: i for k, i in infos(DistalLink).items() if k in ("m", "l")}


#: Each engine model's scale (sim.contract.Scale), by its engine name (sim.joints.engine).
SCALES = {"antagonistic": Scale(inputs=antagonistic_inputs(), to_groups=antagonistic_from_flat,
                                from_groups=antagonistic_from_groups),
          "single_mtu": Scale(inputs=single_mtu_inputs(), to_groups=single_mtu_from_flat,
                              from_groups=single_mtu_from_groups)}


def _scale(model: str) -> Scale:
    if model not in SCALES:
        raise ParameterError("model", f"must be {' or '.join(sorted(SCALES))}")
    return SCALES[model]


def groups_from_flat(model: str, physical: dict, convention: str = "exact") -> dict:
    """Groups of a physical joint of engine model ``model`` given by flat names (its
    :data:`SCALES` entry's ``to_groups``)."""
    return _scale(model).to_groups(physical, convention)


def physical_from_groups(model: str, groups: dict, scales: dict) -> dict:
    """A physical joint of engine model ``model`` whose groups are ``groups`` (its
    :data:`SCALES` entry's ``from_groups``)."""
    return _scale(model).from_groups(groups, scales)


def scale_inputs(model: str) -> dict[str, ParamInfo]:
    """The physical inputs of engine model ``model`` (its :data:`SCALES` entry's ``inputs``)."""
    return _scale(model).inputs
