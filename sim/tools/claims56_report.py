"""The report's section on the further claims of chapters 5 and 6, rendered from
:mod:`sim.analysis.report.claims56`: one table of checks, the thesis's words of each, and what
the verdicts say."""

from __future__ import annotations

from sim.analysis.report import claims56 as c56
from sim.bodies.locust import PhysicsJointOptions
from sim.data import thesis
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
    L += ["", "**What the verdicts say.** The 20 Hz run holds its peak below full extension (L_min/L_0 = 0.5 "
          "bounds the extensor near 120°, docs/model.md 7b). The green and red crosses differ little in either "
          f"phase: the relaxation follows the activation's decay (C_a = {thesis.TABLE_5_3.C_a:g} ms) more than "
          "the joint's κ_pass and β_pass. The passive maps are symmetric because gravity is read as vanishing at "
          "rest (θ_g = 90°, docs/model.md 7i); under the printed −γ sin θ they are not. In the μ_c shift the "
          "η_a of a comparable excursion falls less than in proportion to μ_c: once the MTUs outweigh the "
          "joint's passive terms, their stiffness μ_c η_a and their damping μ_c σ sin²θ both scale with μ_c, "
          "which then cancels and leaves η_a against f̂ to set the excursion. Each muscle pulls the joint only "
          "to its own length-equilibrium (60° and 120° at L_min/L_0 = 0.5), which bounds θ_p2p near 60°: "
          "that is why Fig. 6.5's blank regions (unbounded excursions) do not appear on our maps, why the "
          "regime II trace still moves the full range (the I → II boundary moves with η_a in our model, "
          "Regime boundaries above), and why under asymmetry with η_a^eff = "
          f"{thesis.FIG6_6_ETA_A_EFF:g} the weaker muscle still reaches its equilibrium, so the symmetric joint "
          "is not ahead at every frequency.", ""]
    return L
