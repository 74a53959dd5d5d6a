"""What a user runs: the command line (``python -m sim``, :mod:`~sim.tools.cli`), the
reproduction report of chapters 5 to 7 written out as Markdown and JSON (:mod:`~sim.tools.reproduce`,
from :mod:`sim.analysis.report`'s checks) and the benchmarks
(``python -m sim.tools.bench``, :mod:`~sim.tools.bench`). Nothing else imports these."""

__all__ = ["cli", "reproduce", "bench", "fit_profile"]
