"""The L_min/L_0 scans of docs/model.md 7b for the locust joint (against Table 5.5) and the
antagonistic joint (against Fig. 6.4B's I -> II boundary), over the whole range [0, 1].

The thesis never gives L_min ("the minimum spring length during full activation", sec. 4.2).
docs/model.md 7b picks it per model by a one-parameter scan against what the thesis reports
of that model. Each scan's grid, quantities, distance and tie rule are the named constants
below, written before the scans first ran; :func:`choose` applies the rule and the models'
defaults are what it picks (a test reruns both scans).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from sim.analysis import presets, sweeps
from sim.analysis.report.chapter6 import SCAN_ETA_A, regime_I_to_II
from sim.data import thesis

#: The grid of both scans: L_min/L_0 = 0, 0.05, ..., 1, both ends included. At 0 the tension
#: length L_t = L_0 (1 - sigma(A_m)) falls to zero at full activation; at 1 it stays L_0, so
#: activation only stiffens the muscle about its rest length (docs/model.md 7b).
GRID = tuple(round(0.05 * i, 2) for i in range(21))

# --- the locust joint (Table 5.5) ---

#: The protocols of Table 5.5, each run for LOCUST_DURATION_S [s] from rest, as Table 5.5's rows.
LOCUST_PROTOCOLS = ("single_spike", "spikes_5_at_20hz")
LOCUST_DURATION_S = 2.0
#: Distances [deg] within this of the least are tied (the thesis prints the peaks to 0.01 deg);
#: the largest L_min/L_0 among the tied wins.
LOCUST_TIE_DEG = 0.01

# --- the antagonistic joint (Fig. 6.4B) ---

#: The I -> II boundary (half criterion, sim.analysis.report.chapter6.regime_I_to_II) at these
#: eta_a, each from an ANTAGONISTIC_CELLS-cell log scan of eta_j over 0.01-10^4.
ANTAGONISTIC_ETA_A = SCAN_ETA_A
ANTAGONISTIC_CELLS = 33
#: The level the thesis states for the boundary ("approximately constant ... eta_j ~ 10").
ANTAGONISTIC_TARGET_ETA_J = thesis.I_II_BOUNDARY_ETA_J
#: Distances [decades] within this of the least are tied; the largest L_min/L_0 among them wins.
ANTAGONISTIC_TIE_DECADES = 0.01
#: Shown beside the distance, not part of the rule: flagged cells of these maps and Fig. 7.3B's
#: largest theta_p2p, on MAP_CELLS^2 grids.
FLAGGED_MAPS = ("fig6_4C", "fig6_4D", "fig6_6A_gamma1")
MAP_CELLS = 12


def choose(distances: dict[float, float], tie: float) -> float:
    """The value of least distance; values within ``tie`` of the least are tied and the largest
    of them wins. A NaN distance counts as infinite; if every distance is infinite, NaN."""
    d = {v: (x if np.isfinite(x) else math.inf) for v, x in distances.items()}
    best = min(d.values())
    if not np.isfinite(best):
        return float("nan")
    return max(v for v, x in d.items() if x <= best + tie)


def locust_distance(metrics: dict[str, dict]) -> float:
    """The locust rule's distance [deg]: the larger of the two |theta_peak - Table 5.5's
    simulated theta_peak| over LOCUST_PROTOCOLS; infinite if a peak is not a number."""
    d = [abs(metrics[name]["theta_peak"] - thesis.TABLE_5_5[name].theta_peak) for name in LOCUST_PROTOCOLS]
    return max(d) if all(np.isfinite(d)) else math.inf


def antagonistic_distance(boundary) -> float:
    """The antagonistic rule's distance [decades]: the largest |log10(eta_j boundary / 10)| over
    ANTAGONISTIC_ETA_A; infinite if the boundary is not found at one of them (NaN)."""
    b = np.asarray(boundary, dtype=float)
    if not (np.isfinite(b).all() and (b > 0).all()):
        return math.inf
    return float(np.max(np.abs(np.log10(b / ANTAGONISTIC_TARGET_ETA_J))))


@dataclass(frozen=True, kw_only=True)
class LocustRow:
    """One L_min/L_0 of the locust scan: Table 5.5's metrics per protocol and the distance [deg]."""

    value: float
    metrics: dict
    distance: float


@dataclass(frozen=True, kw_only=True)
class LocustLminScan:
    """The locust scan; ``chosen`` the value the rule picks, ``default`` the model's L_min/L_0."""

    rows: tuple[LocustRow, ...]
    chosen: float
    default: float

    def row(self, value: float) -> LocustRow:
        return next(r for r in self.rows if math.isclose(r.value, value))


def locust_metrics(name: str, lmin_ratio: float) -> dict:
    """Table 5.5's metrics of the Table 5.3 MuJoCo joint (adaptive activation, default options)
    under protocol ``name`` at ``lmin_ratio``: theta_peak [deg], tau_relax [s], peak_velocity [deg/s]."""
    from sim.bodies import locust, locust_model
    o = dataclasses.replace(locust.PhysicsJointOptions(), lmin_ratio=lmin_ratio)
    run = locust.simulate(locust.LocustFeTi.table_5_3(), locust.protocol(name), LOCUST_DURATION_S, o)
    return locust_model.run_metrics(run, o)


def locust_lmin_scan(grid=GRID) -> LocustLminScan:
    """docs/model.md 7b's rule for the locust joint over ``grid``."""
    from sim.bodies import locust
    rows = []
    for v in grid:
        m = {name: locust_metrics(name, v) for name in LOCUST_PROTOCOLS}
        rows.append(LocustRow(value=v, metrics=m, distance=locust_distance(m)))
    chosen = choose({r.value: r.distance for r in rows}, LOCUST_TIE_DEG)
    return LocustLminScan(rows=tuple(rows), chosen=chosen, default=locust.PhysicsJointOptions().lmin_ratio)


@dataclass(frozen=True, kw_only=True)
class AntagonisticRow:
    """One L_min/L_0 of the antagonistic scan: the boundary eta_j at each ANTAGONISTIC_ETA_A, the
    distance [decades]; for information, flagged cells of FLAGGED_MAPS and Fig. 7.3B's largest
    theta_p2p [deg] (None when the scan ran without maps)."""

    value: float
    boundary: tuple[float, ...]
    distance: float
    flagged: tuple[int, ...] | None = None
    top: float | None = None

    @property
    def spread(self) -> float:
        """Decades between the largest and the smallest boundary (NaN if one is not found)."""
        b = np.asarray(self.boundary, dtype=float)
        return float(np.log10(b.max() / b.min())) if np.isfinite(b).all() else float("nan")


@dataclass(frozen=True, kw_only=True)
class AntagonisticLminScan:
    rows: tuple[AntagonisticRow, ...]
    chosen: float
    default: float
    cells: int
    map_cells: int | None

    def row(self, value: float) -> AntagonisticRow:
        return next(r for r in self.rows if math.isclose(r.value, value))

    @property
    def reach(self) -> list[float]:
        """The values whose Fig. 7.3B reaches the thesis's 17 deg contour (with maps)."""
        return [r.value for r in self.rows if r.top is not None and r.top >= thesis.FETI_P2P_CONTOUR_DEG]


def _map_at(name: str, value: float, cells: int):
    base = presets.get(name).with_count(cells)
    return sweeps.run_sweep(dataclasses.replace(base, fixed={**base.fixed, "lmin_ratio": value}))


def antagonistic_lmin_scan(grid=GRID, cells: int = ANTAGONISTIC_CELLS, map_cells: int | None = MAP_CELLS
                           ) -> AntagonisticLminScan:
    """docs/model.md 7b's rule for the antagonistic joint over ``grid`` (``cells`` per eta_j scan);
    with ``map_cells``, the flagged cells and Fig. 7.3B's top on maps of that size beside it."""
    from sim.joints.antagonistic import AntagonisticParams
    rows = []
    for v in grid:
        b = tuple(regime_I_to_II(cells, eta_a, fixed={"lmin_ratio": v}) for eta_a in ANTAGONISTIC_ETA_A)
        flagged = top = None
        if map_cells:
            flagged = tuple(int(np.sum(_map_at(name, v, map_cells).flags != 0)) for name in FLAGGED_MAPS)
            top = float(np.nanmax(_map_at("fig7_3B", v, map_cells).values))
        rows.append(AntagonisticRow(value=v, boundary=b, distance=antagonistic_distance(b), flagged=flagged, top=top))
    chosen = choose({r.value: r.distance for r in rows}, ANTAGONISTIC_TIE_DECADES)
    return AntagonisticLminScan(rows=tuple(rows), chosen=chosen, default=AntagonisticParams().lmin_ratio,
                                cells=cells, map_cells=map_cells)
