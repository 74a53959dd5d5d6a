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
