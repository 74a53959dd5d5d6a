"""The report's section on the further chapter 5-6 claims shows each check as a row that starts
with its claim and ends with its verdict, and quotes each of the thesis's sentences once."""

from sim.analysis.report import claims56 as c56
from sim.tools.claims56_report import claims56_section


def test_each_check_is_a_row_with_its_verdict_and_each_quote_appears_once():
    checks = (*c56.plateau_20hz(), *c56.fig5_9_crosses(), *c56.symmetry_outperforms())
    lines = claims56_section(c56.Claims56(n=5, m=3, checks=checks))
    text = "\n".join(lines)
    assert lines[0] == "## Further claims of chapters 5 and 6" and "3² cells" in text and "5 cells" in text
    for c in checks:
        row = next(line for line in lines if line.startswith(f"| {c.claim} | "))
        assert row.endswith(f" | {c.verdict} |") and c.ours in row and c.criterion in row
    quotes = {c.quote for c in checks}
    assert len(quotes) == 3 and all(text.count(f"\"{q}\"") == 1 for q in quotes)
