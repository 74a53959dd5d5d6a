"""The load script end to end, briefly: it starts its own server, loads it and reports."""

import pytest

from app import loadtest


@pytest.mark.slow
def test_loadtest_runs_against_its_own_server(capsys):
    assert loadtest.main(["--clients", "4", "--seconds", "2"]) == 0
    out = capsys.readouterr().out
    for kind in loadtest.MIX:
        line = next(line for line in out.splitlines() if line.startswith(kind))
        assert int(line.split()[1]) > 0 and int(line.split()[2]) == 0, line  # requests made, no errors
    assert "cached results p99" in out


def test_percentile_is_nearest_rank():
    assert loadtest.percentile([5, 1, 3, 2, 4], 50) == 3
    assert loadtest.percentile(list(range(1, 101)), 99) == 99
    assert loadtest.percentile([7], 99) == 7


def test_the_beetle_scenario_waits_for_the_tasks_that_hold_the_coarse_level():
    from sim.analysis import presets
    spec = presets.get("fig7_6_cfe_rmse_deg").to_dict()
    assert loadtest.coarse_cells_needed(spec) == 64  # 36 coarse cells, in the first two batches of 32
    text = loadtest.beetle_report({"preset": "p", "count": None, "map_cells": 400, "coarse_cells_needed": 64,
                                   "latencies_s": {"run": [0.1, 0.3], "click": [0.2]}, "failed": 0,
                                   "map_done_after_interactive": 0, "coarse_picture_s": 12.5, "map_status": "cancelled"})
    assert "all        3    0.20    0.30" in text and "12.5 s" in text
