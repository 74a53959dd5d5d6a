"""Loopback only for loopback, on the viser port too.

viser (1.1) serves its page and its WebSocket on one port through ``websockets`` and offers no
hook to check a request's ``Host`` or ``Origin``: any web page the user visits could open
``ws://127.0.0.1:8080`` and drive the viewer, and a DNS-rebinding page could read it. viser
looks ``websockets.asyncio.server.serve`` up when it starts its server, so :func:`install`
puts a subclass there that puts a check in front of viser's own ``process_request``:

* a request whose ``Host`` is not an allowed host (the API's setting ``allowed_hosts``) is
  answered 403;
* a WebSocket upgrade whose ``Origin`` is not the viewer's own page (``http://`` and the
  request's ``Host``) is answered 403. A request without ``Origin`` (not a browser) passes.

The subclass changes nothing else; ``tests/app/test_viewer_guard.py`` fails if a viser or
websockets upgrade stops calling it.
"""

from __future__ import annotations

import http
import threading

from app.api.security import host_name

_lock = threading.Lock()
_allowed: set[str] = {"localhost", "127.0.0.1", "::1"}


def check(connection, request):
    """The check in front of viser's ``process_request``: a 403 response, or None to go on."""
    with _lock:
        allowed = set(_allowed)
    host = request.headers.get("Host", "")
    if "*" not in allowed and host_name(host) not in allowed:
        return connection.respond(http.HTTPStatus.FORBIDDEN, f"host {host!r} is not served here\n")
    origin = request.headers.get("Origin")
    if origin is not None and request.headers.get("Upgrade", "").lower() == "websocket":
        # The viewer's own page (served here, under this Host) is the one origin it talks to.
        if origin.rstrip("/").lower() != f"http://{host.strip().lower()}":
            return connection.respond(http.HTTPStatus.FORBIDDEN, f"cross-origin WebSocket from {origin!r} refused\n")
    return None


def install(allowed_hosts) -> None:
    """Check every later ``websockets.asyncio.server.serve`` (viser's) against ``allowed_hosts``
    (names, as settings ``allowed_hosts``; "*" turns the host check off, not the Origin one)."""
    import websockets.asyncio.server as server

    names = {h if h == "*" else host_name(h) for h in allowed_hosts}
    with _lock:
        _allowed.clear()
        _allowed.update(names)
    if getattr(server.serve, "_ijl_guarded", False):
        return
    original = server.serve

    class guarded_serve(original):  # noqa: N801  (the name websockets gives it)
        _ijl_guarded = True

        def __init__(self, *args, process_request=None, **kwargs):
            def process(connection, request):
                refused = check(connection, request)
                if refused is not None:
                    return refused
                return process_request(connection, request) if process_request is not None else None
            super().__init__(*args, process_request=process, **kwargs)

    server.serve = guarded_serve
