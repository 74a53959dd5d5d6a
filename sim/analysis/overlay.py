"""What the thesis says on a map: for a sweep that draws one of its figures (the spec's
``preset``), the claims its axes and metrics can show and our regime labels where the thesis
names regimes (:mod:`sim.analysis.regimes`). The service serves it as it is."""

from __future__ import annotations

from sim.analysis import regimes, thesis_claims
from sim.analysis.sweeps import SweepResult
from sim.flags import OK


def thesis_overlay(result: SweepResult, finished: bool) -> dict:
    """``{"preset", "figure", "caption", "claims", "regimes", "summary"}`` of a (partial) map;
    regime labels only on a finished two-axis map; ``summary``: the metrics the figure's text
    reads each cell by, among those the map's cells record."""
    spec = result.spec
    name = spec.preset or None
    fig = thesis_claims.figure_of(name, spec.title) if name else None
    axes = [a.name for a in spec.axes]
    claims = thesis_claims.claims_on(name, axes, {spec.metric, *result.extra}) if name else []
    labels = []
    if fig is not None and fig.regimes and len(axes) == 2 and finished:
        ax = [(a.name, result.axes[a.name], a.scale) for a in spec.axes]
        labels = [lab.public() for lab in regimes.labels(ax, result.values, result.flags == OK,
                                                            tuple(r.name for r in fig.regimes))]
    return {"preset": name, "figure": fig.figure if fig else None, "caption": fig.caption if fig else None,
            "claims": [c.public() for c in claims],
            "summary": [m for m in (fig.summary if fig else ()) if m == spec.metric or m in result.extra],
            "regimes": {"criterion": regimes.CRITERION, "names": [r.__dict__ for r in fig.regimes] if fig else [],
                        "labels": labels}}
