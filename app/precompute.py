"""The cheap thesis maps computed at start-up, in the background, so that a first visit finds
them drawn: every preset of a nondimensional model (seconds each) that the store lacks, one
at a time, each waiting until no other job is queued or running, its tasks queued behind any
other task (``background``). ``IJL_PRECOMPUTE=false`` turns it off (the tests do)."""

from __future__ import annotations

import logging
import threading

from app.store import ACTIVE
from sim import models
from sim.analysis import presets, thesis_claims

log = logging.getLogger(__name__)
IDLE_POLL_S = 0.5


def cheap_presets() -> list[str]:
    """The presets whose model is not costly (seconds per map, not minutes), the reference map
    a first visit shows first."""
    names = [n for n, s in presets.PRESETS.items() if not models.MODELS[s.model].costly]
    return sorted(names, key=lambda n: n != thesis_claims.REFERENCE)


class Precompute:
    """A daemon thread over ``jobs`` (an app.jobs.JobManager); ``close()`` stops it between maps."""

    def __init__(self, jobs, names: list[str] | None = None):
        self.jobs = jobs
        self.names = cheap_presets() if names is None else names
        self.submitted: list[str] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="precompute", daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def _wait_idle(self) -> bool:
        while not self._stop.is_set():
            if self.jobs.store.count_active() == 0:
                return True
            self._stop.wait(IDLE_POLL_S)
        return False

    def _run(self) -> None:
        for name in self.names:
            spec = presets.PRESETS[name]
            if self.jobs.find_sweep(spec) is not None:
                continue  # in the store already, or being computed
            if not self._wait_idle():
                return
            try:
                job, cached = self.jobs.submit_sweep(spec, background=True)
            except Exception as e:  # a full queue or a refused spec: the next start-up tries again
                log.warning("precompute %s: %s", name, e)
                continue
            if not cached:
                self.submitted.append(name)
            # One map at a time: wait until this one ends.
            while not self._stop.is_set():
                j = self.jobs.job(job["id"])
                if j is None or j["status"] not in ACTIVE:
                    break
                self._stop.wait(IDLE_POLL_S)
