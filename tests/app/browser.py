"""A real browser for tests: Debian's Chromium driven by Playwright (never a downloaded one).

Flags that work as root with no display: headless, no sandbox, software WebGL (SwiftShader),
no background traffic; each launch gets a fresh profile directory.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Callable

from app.polling import wait_for

DEFAULT_CHROMIUM = "/usr/bin/chromium"
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run")


def chromium_path() -> str:
    """The Chromium binary: $IJL_CHROMIUM, else /usr/bin/chromium. Raises RuntimeError when
    neither exists (browser tests never skip)."""
    for candidate in (os.environ.get("IJL_CHROMIUM"), DEFAULT_CHROMIUM):
        if candidate and Path(candidate).is_file():
            return candidate
    raise RuntimeError("no Chromium found: install Debian's chromium (apt-get install -y chromium) "
                       "or point IJL_CHROMIUM at a Chromium binary")


def launch_browser(playwright, *, bypass_csp: bool = True):
    """A persistent Chromium context on a fresh temporary profile (removed when the context
    closes): use ``context.new_page()``; close with ``context.close()``.

    Playwright's ``wait_for_function`` evaluates its expression with ``eval``, which the page's
    Content-Security-Policy forbids, so by default the context bypasses the policy; the tests of
    the policy itself (tests/app/test_dashboard_security.py) launch with ``bypass_csp=False``
    and poll with ``page.evaluate``."""
    profile = tempfile.mkdtemp(prefix="ijl-chromium-")
    context = playwright.chromium.launch_persistent_context(
        profile, executable_path=chromium_path(), headless=True, args=list(FLAGS),
        viewport={"width": 1024, "height": 720}, bypass_csp=bypass_csp)
    context.on("close", lambda _: shutil.rmtree(profile, ignore_errors=True))
    return context


def stable_screenshot(shoot: Callable[[], bytes], timeout: float = 30.0, interval: float = 0.25,
                      what: str = "the 3D view to settle") -> bytes:
    """``shoot()`` (a screenshot) once two in a row agree: the 3D view has finished drawing.
    Raises TimeoutError when it still changes after ``timeout`` seconds."""
    shots = [shoot()]

    def settled() -> bool:
        shots[:] = [shots[-1], shoot()]
        return shots[0] == shots[1]

    wait_for(settled, timeout, interval, what)
    return shots[-1]
