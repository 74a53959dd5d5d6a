"""Waiting for something to become true by polling it: the server start of :mod:`app.local_server`
and every "until the job, server or viewer is ready" loop of the tests."""

from __future__ import annotations

import time
from typing import Callable, TypeVar

T = TypeVar("T")

_REPR_CHARS = 500  # of the last value in a timeout message (a job body can hold a whole result)


def wait_for(probe: Callable[[], T], timeout: float, interval: float = 0.05, what: str = "the condition", *,
             until: Callable[[T], object] = bool) -> T:
    """Call ``probe`` every ``interval`` seconds until ``until(value)`` is truthy (by default: until
    the value itself is); return that value.

    Raises :class:`TimeoutError` naming ``what`` and the last value seen once ``timeout`` seconds
    have passed (the probe is called at least once, and a last time at the deadline). An
    exception raised by ``probe`` or ``until`` propagates at once: a probe can refuse a state
    that can no longer turn into the awaited one.
    """
    deadline = time.monotonic() + timeout
    while True:
        value = probe()
        if until(value):
            return value
        left = deadline - time.monotonic()
        if left <= 0:
            seen = repr(value)
            if len(seen) > _REPR_CHARS:
                seen = seen[:_REPR_CHARS] + "..."
            raise TimeoutError(f"timed out after {timeout:g} s waiting for {what}; last value: {seen}")
        time.sleep(min(interval, left))
