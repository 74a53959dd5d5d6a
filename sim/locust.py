"""The locust femur-tibia joint of chapter 5: physical data and the neuromechanical preset.

Section 4.6.1 gives the tibia (22.8 mm, 14.9 mg), the extensor's resting length
(20.52 mm) and maximal damping (20 dyn s/cm) and the time scale tau = 1 s; Table 5.3 gives
the fitted passive joint and activation parameters, Table 5.4 the dimensionless groups.
CGS throughout, except that Table 5.3's stiffness and damping are in mN mm/rad and
mN mm s/rad (docs/model.md, "Units of Table 5.3"), converted here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sim.activation import ActivationParams
from sim.groups import MN_MM_IN_DYN_CM, physics_joint_groups
from sim.params import Validated, param


@dataclass(frozen=True, kw_only=True)
class LocustFeTi(Validated):
    """The neuromechanical locust FeTi joint (Tables 5.3 and 5.4, section 4.6.1)."""

    eta_a: float = param(66.0, symbol="η_a^ext", unit="1", lo=0.0,
                         doc="extensor active stiffness-to-damping ratio (Table 5.1/5.3)")
    kappa_pass: float = param(0.001, symbol="κ_pass", unit="mN mm/rad", lo=0.0,
                              doc="passive joint stiffness (Table 5.3)")
    beta_pass: float = param(0.29, symbol="β_pass", unit="mN mm s/rad", lo=0.0, lo_open=True,
                             doc="passive joint damping (Table 5.3)")
    tibia_length: float = param(2.28, symbol="l_tibia", unit="cm", lo=0.0, lo_open=True,
                                doc="tibia length (sec. 4.6.1)")
    tibia_mass: float = param(0.0149, symbol="m_tibia", unit="g", lo=0.0, lo_open=True,
                              doc="tibia mass (sec. 4.6.1)")
    L0: float = param(2.052, symbol="L_0^ext", unit="cm", lo=0.0, lo_open=True,
                      doc="extensor resting length (sec. 4.6.1)")
    beta_max: float = param(20.0, symbol="β_max^ext", unit="dyn s/cm", lo=0.0, lo_open=True,
                            doc="extensor maximal damping (sec. 4.6.1)")
    tau: float = param(1.0, symbol="τ", unit="s", lo=0.0, lo_open=True, doc="characteristic time")
    range_of_motion_deg: float = param(150.0, symbol="ROM", unit="deg", lo=0.0, hi=360.0,
                                       doc="FeTi range of motion (sec. 4.6.1)")
    activation: ActivationParams = field(default_factory=lambda: ActivationParams.table_5_3(adaptive=True))

    @classmethod
    def table_5_3(cls) -> "LocustFeTi":
        """Table 5.3: the neuromechanical joint fitted to the single-spike trace."""
        return cls()

    @property
    def kappa_pass_cgs(self) -> float:
        """Passive stiffness [dyn cm/rad]."""
        return self.kappa_pass * MN_MM_IN_DYN_CM

    @property
    def beta_pass_cgs(self) -> float:
        """Passive damping [dyn cm s/rad]."""
        return self.beta_pass * MN_MM_IN_DYN_CM

    @property
    def torque_scale(self) -> float:
        """(L_0^ext)^2 beta_max^ext / tau [dyn cm], eq. 4.17's conversion of T_in_hat."""
        return self.L0 ** 2 * self.beta_max / self.tau

    def groups(self) -> dict:
        """Table 5.4's dimensionless groups (eta_pass, mu_j, gamma, J_hat)."""
        return physics_joint_groups(self.kappa_pass, self.beta_pass, unit="mN mm", m=self.tibia_mass,
                                    l=self.tibia_length, L0=self.L0, beta_max=self.beta_max, tau=self.tau)
