"""The torque budget of a MuJoCo joint (the thesis's first research question, how active and
passive torques combine, asked of any run) and the self-contacts of a beetle.

At a state, MuJoCo's forward dynamics splits each joint's generalised force exactly:

    M q̈ = qfrc_actuator + qfrc_spring + qfrc_damper − qfrc_bias + J^T f

(no applied forces, no gravity compensation or fluid forces in these models). The budget
names each part, per joint [dyn cm], positive in the joint's positive direction (:data:`PARTS`):

* ``mtu``: the MTU pair's torque of eq. 4.18, S_m (T̂(ω=0) − c ω): the motor's ``ctrl``
  (S_m T̂(ω=0)) plus the MTU's viscous part −S_m c q̇, which the engines hand to MuJoCo as
  joint damping (what the runs' ``mtu_torque`` already records);
* ``mtu_implicit``: −S_m h k q̇, the damping the beetle engines add for their implicit
  treatment of the MTU stiffness k over the step h (a numerical term, not the thesis's; zero
  for the locust joint, whose MTU has no such term);
* ``spring``: the passive joint spring (Table 7.1, Table 5.3), ``qfrc_spring``;
* ``damper``: the passive joint damping −β q̇ (Table 7.1, Table 5.3): ``qfrc_damper`` less the
  MTU's shares above;
* ``limit``: J^T f of the joint-limit constraints;
* ``contact``: J^T f of the contacts (ground and self-contacts together);
* ``bias``: −``qfrc_bias``: gravity and the velocity-product (Coriolis, centrifugal) terms;
* ``inertia``: M q̈ with MuJoCo's forward acceleration ``qacc``, the sum the others make.

``qacc`` is the forward dynamics' acceleration at the state, with every damping term
explicit; the Euler step then integrates with (M + h D)^-1 (implicit damping), so the state's
next velocity differs from q̇ + h q̈ by O(h D q̈). The budget is the forward dynamics'.
"""

from __future__ import annotations

import copy
import functools

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)
import numpy as np

#: The budget's parts, in order (see the module).
PARTS = ("mtu", "mtu_implicit", "spring", "damper", "limit", "contact", "bias", "inertia")
#: Each part in words, as the dashboard's legend writes it (the last, "inertia", is their sum).
PART_WORDS = {"mtu": "MTU pair", "mtu_implicit": "MTU implicit h·k", "spring": "passive spring",
              "damper": "passive damper", "limit": "joint limit", "contact": "contacts",
              "bias": "gravity + velocity terms", "inertia": "M q̈ (sum)"}
#: The parts whose RMS shares a run summary gives (every part but their sum).
SHARE_PARTS = PARTS[:-1]

@functools.cache
def _constraint_kinds() -> tuple[int, int]:
    """(MuJoCo's joint-limit constraint type, its first contact type): read from MuJoCo when a
    budget is first split, not when this module is imported (sim.lazy)."""
    contact = sorted(int(c) for c in (mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS,
                                      mujoco.mjtConstraint.mjCNSTR_CONTACT_PYRAMIDAL,
                                      mujoco.mjtConstraint.mjCNSTR_CONTACT_ELLIPTIC))
    assert contact == list(range(contact[0], contact[0] + 3))  # the contact types are the last three
    return int(mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT), contact[0]


def check_model(m: mujoco.MjModel) -> None:
    """Refuse a model whose forces the budget would not name: equality constraints, tendons,
    dof friction loss, gravity compensation or fluid forces."""
    if m.neq or m.ntendon or np.any(m.dof_frictionloss > 0) or np.any(m.body_gravcomp != 0) \
            or m.opt.density > 0 or m.opt.viscosity > 0:
        raise NotImplementedError("the torque budget names no equality, tendon, friction-loss, gravity-"
                                  "compensation or fluid forces")


def split(m: mujoco.MjModel, d: mujoco.MjData, dofs: np.ndarray, qd: np.ndarray, mtu: np.ndarray,
          ctrl: np.ndarray, beta0: np.ndarray, out: np.ndarray) -> None:
    """The budget of the joints at dofs ``dofs`` after a forward pass of ``d`` (mj_forward, or
    mj_step, whose forward pass describes the state before its step), into ``out``
    (len(PARTS), len(dofs)) [dyn cm]. ``qd`` is the joints' velocity at that state [rad/s]
    (after mj_step, ``d.qvel`` is the next state's), ``mtu`` each joint's MTU-pair torque
    (eq. 4.18) and ``ctrl`` its motor's control at that state [dyn cm], ``beta0`` its passive
    damping [dyn cm s/rad] (the joint damping before the MTU's share was added)."""
    # ctrl = S T_hat(omega = 0); mtu - ctrl is the MTU's viscous part, applied as damping.
    viscous = mtu - ctrl
    damper = -beta0 * qd
    fa = d.qfrc_actuator[dofs]
    out[0] = fa + viscous  # = mtu where the motor passes ctrl unchanged (gear 1, no clamp)
    out[1] = d.qfrc_damper[dofs] - damper - viscous
    out[2] = d.qfrc_spring[dofs]
    out[3] = damper
    nefc = d.nefc
    res = np.zeros(m.nv)
    kind, force = d.efc_type[:nefc], d.efc_force[:nefc]
    limit, contact = _constraint_kinds()
    for row, mask in ((4, kind == limit), (5, kind >= contact)):
        if mask.any():
            mujoco.mj_mulJacTVec(m, d, res, np.where(mask, force, 0.0))
            out[row] = res[dofs]
        else:
            out[row] = 0.0
    out[6] = -d.qfrc_bias[dofs]
    mujoco.mj_mulM(m, d, res, d.qacc)
    out[7] = res[dofs]


def self_contact_pairs(m: mujoco.MjModel, d: mujoco.MjData, names: list[str] | None = None) -> set[str]:
    """The geom pairs ``"<geom1>|<geom2>"`` (names sorted) of ``d``'s contacts that touch no
    geom of the world body (the ground and its boxes): leg-leg and leg-body contacts.
    ``names``: the model's geom names, if the caller has them."""
    n = d.ncon
    if not n:
        return set()
    g = d.contact.geom[:n]
    body = m.geom_bodyid[g]
    keep = (body[:, 0] != 0) & (body[:, 1] != 0)
    if not keep.any():
        return set()
    names = names or [m.geom(i).name for i in range(m.ngeom)]
    return {"|".join(sorted((names[a], names[b]))) for a, b in g[keep].tolist()}


class Probe:
    """The torque budget and self-contacts of a batch's cells at its records: each cell's own
    model (as its run compiled it) and an MjData, into which the engine's state and the joint
    damping it set are loaded for a forward pass. Shared by both beetle engines, so the budget
    is C MuJoCo's forward dynamics (float64) of the engine's state, whichever engine stepped it.

    ``budget`` (N, T, len(PARTS), n_joints) [dyn cm]; ``contacts`` per cell a dict of pair ->
    list of record indices at which the pair touches."""

    def __init__(self, models: list[mujoco.MjModel], dofs: np.ndarray, beta0: np.ndarray, nrec: int):
        for mm in models:
            check_model(mm)
        self.models = [copy.copy(mm) for mm in models]  # their dof_damping is written per record
        self.data = [mujoco.MjData(mm) for mm in self.models]
        self.dofs, self.beta0 = np.asarray(dofs, dtype=np.int64), np.asarray(beta0, dtype=float)
        self.budget = np.zeros((len(models), nrec, len(PARTS), len(dofs)))
        self.contacts: list[dict[str, list[int]]] = [{} for _ in models]
        # each joint's motor (one joint-transmission motor per joint, as the models build them)
        m = models[0]
        motor_of = {int(m.actuator_trnid[a, 0]): a for a in range(m.nu)}
        self.aids = np.array([motor_of[int(j)] for j in m.dof_jntid[self.dofs]], dtype=np.int64)
        self.names = [m.geom(i).name for i in range(m.ngeom)]

    def record(self, k: int, qpos, qvel, ctrl, damping, mtu, time, warmstart=None) -> None:
        """Record ``k``: per cell b, the state (qpos, qvel, ctrl, time [s]; the solver's warm
        start if given), the joint damping the engine set for the coming step [dyn cm s/rad]
        (nv,) and the MTU torques (n_joints,) [dyn cm]."""
        for b, (mm, d) in enumerate(zip(self.models, self.data)):
            d.time = float(time[b])
            d.qpos[:], d.qvel[:], d.ctrl[:] = qpos[b], qvel[b], ctrl[b]
            if warmstart is not None:
                d.qacc_warmstart[:] = warmstart[b]
            mm.dof_damping[:] = damping[b]
            mujoco.mj_forward(mm, d)
            split(mm, d, self.dofs, d.qvel[self.dofs], mtu[b], d.ctrl[self.aids], self.beta0[b],
                  self.budget[b, k])
            for pair in self_contact_pairs(mm, d, self.names):
                self.contacts[b].setdefault(pair, []).append(k)

    def of_cell(self, b: int, shape: tuple) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Cell b's budget, each part reshaped to ``shape`` (records first), and its
        self-contacts as pair -> (T,) booleans."""
        nrec = self.budget.shape[1]
        budget = {p: self.budget[b, :, i].reshape(shape) for i, p in enumerate(PARTS)}
        touch = {}
        for pair, ks in sorted(self.contacts[b].items()):
            x = np.zeros(nrec, dtype=bool)
            x[ks] = True
            touch[pair] = x
        return budget, touch


def shares(budget: dict[str, np.ndarray], mask: np.ndarray) -> np.ndarray:
    """Each part's share of the joint's torque over the records ``mask``: RMS(part_p) over the
    sum of RMS(part_q) over :data:`SHARE_PARTS`, so the shares of a joint sum to 1; (len(SHARE_PARTS),
    *joint shape). NaN where no record is selected or every part is zero."""
    x = np.stack([np.asarray(budget[p])[mask] for p in SHARE_PARTS])
    if x.shape[1] == 0:
        return np.full((len(SHARE_PARTS),) + x.shape[2:], np.nan)
    rms = np.sqrt(np.mean(x ** 2, axis=1))
    total = rms.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, rms / np.where(total > 0, total, 1.0), np.nan)
