"""The one polling helper of the tests and the local server (app.polling.wait_for)."""

import pytest

from app.polling import wait_for


def test_returns_the_first_truthy_value():
    values = iter([0, None, "", 3, 4])
    assert wait_for(lambda: next(values), 5.0, 0.001, "a value") == 3


def test_until_decides_and_the_value_is_returned():
    bodies = iter([{"status": "queued"}, {"status": "running"}, {"status": "done", "n": 1}])
    got = wait_for(lambda: next(bodies), 5.0, 0.001, "the job", until=lambda b: b["status"] == "done")
    assert got == {"status": "done", "n": 1}


def test_timeout_names_what_and_the_last_value():
    calls = []
    with pytest.raises(TimeoutError, match=r"waiting for the job to finish; last value: \{'status': 'running'\}"):
        wait_for(lambda: calls.append(1) or {"status": "running"}, 0.05, 0.01, "the job to finish",
                 until=lambda b: b["status"] == "done")
    assert len(calls) >= 2  # polled, then once more at the deadline


def test_zero_timeout_still_probes_once():
    assert wait_for(lambda: "ready", 0.0, 1.0, "readiness") == "ready"


def test_a_long_last_value_is_cut():
    with pytest.raises(TimeoutError) as err:
        wait_for(lambda: "x" * 10_000, 0.0, 0.01, "nothing", until=lambda v: False)
    assert len(str(err.value)) < 1000 and str(err.value).endswith("...")


def test_an_exception_of_the_probe_ends_the_wait_at_once():
    def probe():
        raise AssertionError("job failed")
    with pytest.raises(AssertionError, match="job failed"):
        wait_for(probe, 60.0, 0.01, "the job")
