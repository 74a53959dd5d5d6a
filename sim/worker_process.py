"""What a worker process of ours does first: ask the kernel to end it when its parent dies, so
a killed sweep or server leaves no orphan computing on (seen when a benchmark was killed).

Kept apart from everything heavy: a spawned worker imports this module before it runs its
initializer, and a parent killed while its workers were still importing the models would
otherwise leave them behind."""

import signal
import sys


def die_with_parent(sig: int = signal.SIGTERM) -> None:
    """On Linux, PR_SET_PDEATHSIG: this process gets ``sig`` when its parent dies."""
    if sys.platform.startswith("linux"):
        import ctypes
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, sig)  # PR_SET_PDEATHSIG
        except OSError:
            pass
