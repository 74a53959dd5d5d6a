"""What a user runs: the command line (``python -m sim``, :mod:`~sim.tools.cli`), the
reproduction report of chapters 5 to 7 (:mod:`~sim.tools.reproduce`) and the benchmarks
(``python -m sim.tools.bench``, :mod:`~sim.tools.bench`). Nothing else imports these."""

__all__ = ["cli", "reproduce", "bench", "fit_profile"]
