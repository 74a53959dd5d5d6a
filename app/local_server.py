"""A server of this checkout in a subprocess: ``python -m app`` on free loopback ports with its
own data directory. Used by the load script and by the HTTP and browser tests.

It ships with the app, not under ``tests/``, because ``python -m app.loadtest`` (an operator's
tool: it measures a running deployment given ``--url``) starts its own server with it when no
URL is given; the tests import it from here."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import httpx

from app.polling import wait_for

REPO_ROOT = Path(__file__).resolve().parents[1]
START_TIMEOUT_S = 90.0  # imports and the viewer start on two slow cores


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass(frozen=True, kw_only=True)
class LiveServer:
    url: str  # "http://127.0.0.1:PORT/"
    viewer_port: int
    data_dir: Path
    log_path: Path
    proc: subprocess.Popen

    def children(self) -> list[int]:
        """Process ids of the server's children (its workers)."""
        out = subprocess.run(["pgrep", "-P", str(self.proc.pid)], capture_output=True, text=True).stdout
        return [int(p) for p in out.split()]

    def api(self) -> httpx.Client:
        """An HTTP client on this server's base URL (close it, or use it in a with block)."""
        return httpx.Client(base_url=self.url, timeout=30.0)

    def log(self) -> str:
        return self.log_path.read_text(errors="replace")


@contextlib.contextmanager
def running_server(data_dir: Path, *, env: dict | None = None, start_timeout_s: float = START_TIMEOUT_S,
                   host: str | None = None, token: str | None = None):
    """Start the app on free ports with ``data_dir``; yield a :class:`LiveServer` once its
    /api/health answers; terminate it afterwards (unless it was killed meanwhile). ``host``:
    the address it binds (default loopback; its URL stays 127.0.0.1); ``token``: the token it
    was given (IJL_TOKEN in ``env``) to ask its health with; bound beyond loopback without one,
    a 401 (a token was generated) counts as up."""
    data_dir = Path(data_dir)
    data_dir.mkdir(parents=True, exist_ok=True)
    port, viewer_port = free_port(), free_port()
    log_path = data_dir / "server.log"
    # A file rather than a pipe, so server logging can never block on a full buffer.
    log = log_path.open("ab")
    proc = subprocess.Popen(
        [sys.executable, "-m", "app", "--port", str(port), "--viewer-port", str(viewer_port),
         "--data-dir", str(data_dir), *(["--host", host] if host else [])],
        cwd=REPO_ROOT, stdout=log, stderr=subprocess.STDOUT, env={**os.environ, **(env or {})})
    server = LiveServer(url=f"http://127.0.0.1:{port}/", viewer_port=viewer_port, data_dir=data_dir,
                        log_path=log_path, proc=proc)

    def healthy() -> bool:
        if proc.poll() is not None:
            raise RuntimeError(f"server exited early ({proc.returncode}):\n{server.log()}")
        try:
            headers = {"authorization": f"Bearer {token}"} if token else {}
            up = (200,) if token or not host else (200, 401)
            return httpx.get(server.url + "api/health", timeout=2, headers=headers).status_code in up
        except httpx.TransportError:
            return False

    try:
        try:
            wait_for(healthy, start_timeout_s, 0.2, f"{server.url}api/health to answer 200")
        except TimeoutError as exc:
            raise RuntimeError(f"server not healthy: {exc}\n{server.log()}") from None
        yield server
    finally:
        if proc.poll() is None:
            proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()
