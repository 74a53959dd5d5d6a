"""The reproduction report as data: every experiment behind ``python -m sim reproduce`` and
every check it states, one module per chapter (:mod:`.chapter5`, :mod:`.chapter6`,
:mod:`.chapter7`; the joints' L_min/L_0 scans in :mod:`.lmin_scans`), each check a
:class:`~sim.analysis.report.rows.Check` (claim, section, the
thesis's words, its value, ours, the criterion, the verdict). :mod:`sim.tools.reproduce`
renders a :class:`Results` to Markdown and JSON; nothing here writes prose or files.
"""

from __future__ import annotations

from dataclasses import dataclass

from sim.analysis.report import (chapter5, chapter6, chapter7, claims56, exploration, fig7_3, fig7_6_map, fig7_8,
                                 lmin_scans, readings)
from sim.analysis.report.rows import VERDICTS, Check

__all__ = ["Check", "VERDICTS", "Results", "compute", "chapter5", "chapter6", "chapter7", "fig7_3", "fig7_6_map",
           "fig7_8", "claims56", "lmin_scans", "readings", "exploration"]

#: Cells per axis of the maps beside the antagonistic L_min/L_0 scan in a small report.
SMALL_MAP_CELLS = 6


def cells_per_axis(small: bool) -> int:
    """Cells along each scanned axis of chapters 5 and 6."""
    return 9 if small else 41


@dataclass(frozen=True, kw_only=True)
class Results:
    """Everything the report states, in its order. ``fig7_6_map`` is None unless a saved whole
    Fig. 7.6 map was given."""

    small: bool
    n: int
    table_5_2: chapter5.Table52
    readings_5_2: chapter5.Readings52
    table_5_4: tuple[Check, ...]
    adaptive_gain: tuple[Check, ...]
    boundaries: chapter6.Boundaries
    antagonistic_lmin: lmin_scans.AntagonisticLminScan
    table_5_5: tuple[Check, ...]
    locust_lmin: lmin_scans.LocustLminScan
    transitions: tuple[Check, ...]
    claims56: claims56.Claims56
    gain_after_5: float
    walking: tuple[chapter7.Walking, ...]  # per length reading, as every chapter 7 tuple here
    fig7_6_grid: tuple[chapter7.Fig76Grid, ...]
    fig7_6_map: fig7_6_map.Fig76Map | None
    fig7_6_more: tuple  # (title, Fig76Map) of further saved maps, e.g. under another reading
    fig7_8: tuple[fig7_8.Fig78, ...]
    fast_tracking: chapter7.FastTracking
    fig7_3: tuple[fig7_3.Fig73, ...]
    beetle_lmin: chapter7.BeetleLminScan
    readings: readings.Readings
    exploration: exploration.Exploration
    contacts: exploration.Contacts

    def checks(self) -> list[Check]:
        """Every check, in the report's order."""
        return [*self.table_5_2.checks, *self.table_5_4, *self.adaptive_gain, *self.boundaries.checks,
                *self.table_5_5, *self.transitions, *self.claims56.checks, *(c for w in self.walking for c in w.checks),
                *(c for g in self.fig7_6_grid for c in g.checks),
                *(self.fig7_6_map.checks if self.fig7_6_map is not None else ()),
                *(c for _, m in self.fig7_6_more for c in m.checks), *(c for x in self.fig7_8 for c in x.checks),
                *self.fast_tracking.checks, *(c for x in self.fig7_3 for c in x.checks),
                *readings.checks(self.readings)]


def compute(small: bool = False, fig7_6=None) -> Results:
    """Run every experiment of the report (coarse grids when ``small``); ``fig7_6``: a saved
    whole Fig. 7.6 map (the sweep result of a ``fig7_6_*`` preset) to analyse."""
    n = cells_per_axis(small)
    maps = list(fig7_6) if isinstance(fig7_6, (list, tuple)) else ([fig7_6] if fig7_6 is not None else [])
    return Results(
        small=small, n=n, table_5_2=chapter5.table_5_2(), readings_5_2=chapter5.table_5_2_readings(),
        table_5_4=chapter5.table_5_4(), adaptive_gain=chapter5.adaptive_gain(), boundaries=chapter6.boundaries(n),
        antagonistic_lmin=lmin_scans.antagonistic_lmin_scan(
            map_cells=SMALL_MAP_CELLS if small else lmin_scans.MAP_CELLS),
        table_5_5=chapter5.table_5_5(), locust_lmin=lmin_scans.locust_lmin_scan(),
        transitions=chapter5.stiffness_transitions(n),
        claims56=claims56.compute(small, n),
        gain_after_5=chapter5.gain_after(5), walking=chapter7.walking(small),
        fig7_6_grid=chapter7.fig7_6_grid(small),
        fig7_6_map=fig7_6_map.fig7_6_map(maps[0]) if maps else None,
        fig7_6_more=tuple((m.spec.title, fig7_6_map.fig7_6_map(m)) for m in maps[1:]),
        fig7_8=fig7_8.fig7_8(small, chapter7.LENGTHS), fast_tracking=chapter7.fast_tracking(small),
        fig7_3=fig7_3.fig7_3(small, chapter7.LENGTHS), beetle_lmin=chapter7.beetle_lmin_scan(small),
        readings=readings.compute(small), exploration=exploration.compute(small),
        contacts=exploration.contacts(small))
