"""The report's section on the further claims of chapters 5 and 6, rendered from
:mod:`sim.analysis.report.claims56`: one table of checks, the thesis's words of each, and what
the verdicts say."""

from __future__ import annotations

from sim.analysis.report import claims56 as c56
from sim.tools.report_format import _row


def claims56_section(r: c56.Claims56) -> list[str]:
    """Markdown lines of the section."""
    L = ["## Further claims of chapters 5 and 6", "",
         "Each criterion was written before its number was computed; the readings it needs (the plateau band, "
         "\"slightly\", the level of \"comparable excursions\", the tie margin) are docs/model.md 7r. The locust "
         "rows run the Table 5.3 MuJoCo joint (adaptive activation, L_min/L_0 = 0.5); the chapter 6 rows run the "
         f"presets at the chapter 6 reference point, maps on {r.m}² cells, η_a scans on {r.n} cells.", "",
         _row(["claim", "section", "thesis", "ours", "criterion", "verdict"]), _row(["---"] * 6)]
    L += [_row([c.claim, c.section, c.thesis, c.ours
                + "".join(f"; {k}: {v}" for k, v in c.details), c.criterion, c.verdict]) for c in r.checks]
    L += ["", "The thesis's words:", ""]
    seen = []
    for c in r.checks:
        if c.quote not in seen:
            seen.append(c.quote)
            L.append(f"- {c.section}: \"{c.quote}\"")
    L += ["", "**What the verdicts say.** The 20 Hz run holds its peak below full extension "
          "(L_min/L_0 = 0.5 bounds the extensor near 120°, docs/model.md 7b). The green and red crosses differ "
          "little in either phase: the relaxation follows the activation's decay (C_a = 210 ms) more than the "
          "joint's κ_pass and β_pass. The passive maps are symmetric because gravity is read as vanishing at "
          "rest (θ_g = 90°, docs/model.md 7i); under the printed −γ sin θ they are not. In the μ_c shift the η_a of "
          "a comparable excursion falls less than in proportion to μ_c, because the MTUs' own damping grows with "
          "μ_c too; no cell of our Fig. 6.5 maps is unbounded or aperiodic, since each muscle can pull the joint "
          "only to its own length-equilibrium (60° to 120°), so Fig. 6.5's blank regions do not appear. The "
          "regime II and III traces come out one regime higher, as the I → II boundary of sec. 6.2 moves with η_a "
          "in our model (Regime boundaries, above). Under asymmetry with η_a^eff = 1000 the weaker muscle still "
          "reaches its length-equilibrium, so the symmetric joint is not ahead at every frequency.", ""]
    return L
