"""The report's section on the further claims of chapters 5 and 6, rendered from
:mod:`sim.analysis.report.claims56`: one table of checks, the thesis's words of each, and what
the verdicts say."""

from __future__ import annotations

import math

from sim.analysis.report import claims56 as c56
from sim.bodies.locust import PhysicsJointOptions
from sim.data import thesis
from sim.joints.antagonistic import AntagonisticParams
from sim.tools.report_format import _row


def claims56_section(r: c56.Claims56) -> list[str]:
    """Markdown lines of the section."""
    L = ["## Further claims of chapters 5 and 6", "",
         "The readings each criterion needs (the plateau band, \"slightly\", the level of \"comparable "
         "excursions\", the tie margin) are docs/model.md 7s, written before this run; it says where a first "
         "coarse run came before a value was fixed. The locust rows run the Table 5.3 MuJoCo joint (adaptive "
         f"activation, L_min/L_0 = {PhysicsJointOptions().lmin_ratio:g}); the chapter 6 rows run the "
         f"presets at the chapter 6 reference point, maps on {r.m}² cells, η_a scans on {r.n} cells.", "",
         _row(["claim", "section", "thesis", "ours", "criterion", "verdict"]), _row(["---"] * 6)]
    for c in r.checks:
        ours = c.ours + "".join(f"; {k}: {v}" for k, v in c.details)
        L.append(_row([c.claim, c.section, c.thesis, ours, c.criterion, c.verdict]))
    L += ["", "The thesis's words:", ""]
    seen = []
    for c in r.checks:
        if c.quote not in seen:
            seen.append(c.quote)
            L.append(f"- {c.section}: \"{c.quote}\"")
    lam = AntagonisticParams().lmin_ratio
    fl, ext = (math.degrees(math.acos(x)) for x in (1.0 - lam, lam - 1.0))
    o = PhysicsJointOptions()
    L += ["", "**What the verdicts say.** The locust rows run at the L_min/L_0 that docs/model.md 7b's scan "
          f"picks, {o.lmin_ratio:g}: a fully active extensor pulls toward θ = "
          f"{math.degrees(math.acos(o.lmin_ratio - 1.0)):.0f}°, beyond the joint's {o.theta_max_deg:g}° stop. "
          "The green and red crosses differ little in either "
          f"phase: the relaxation follows the activation's decay (C_a = {thesis.TABLE_5_3.C_a:g} ms) more than "
          "the joint's κ_pass and β_pass. The passive maps are symmetric because gravity is read as vanishing at "
          "rest (θ_g = 90°, docs/model.md 7i); under the printed −γ sin θ they are not. In the μ_c shift the "
          "η_a of a comparable excursion falls less than in proportion to μ_c: once the MTUs outweigh the "
          "joint's passive terms, their stiffness μ_c η_a and their damping μ_c σ sin²θ both scale with μ_c, "
          "which then cancels and leaves η_a against f̂ to set the excursion. Each muscle pulls the joint only "
          f"to its own length-equilibrium ({fl:.0f}° and {ext:.0f}° at the antagonistic joint's L_min/L_0 = "
          f"{lam:g}, docs/model.md 7b), which bounds θ_p2p near {ext - fl:.0f}° apart from inertial overshoot, "
          "so Fig. 6.5's blank regions for μ_c > 1 need not appear (our flagged cells per μ_c are in the "
          "table); and under asymmetry with η_a^eff = "
          f"{thesis.FIG6_6_ETA_A_EFF:g} the weaker muscle still reaches its equilibrium, so the symmetric joint "
          "need not be ahead at every frequency.", ""]
    return L
