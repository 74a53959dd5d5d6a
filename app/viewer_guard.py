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

Every HTTP answer of the port (viser's page and files, and these 403s) carries a
Content-Security-Policy whose ``frame-ancestors`` names the dashboard's origins only (the
dashboard frames the viewer from its own port; any other site may not, so it cannot trick
clicks into it), with ``object-src 'none'`` and ``base-uri 'none'``, and ``X-Frame-Options:
SAMEORIGIN`` for browsers that know no ``frame-ancestors`` (browsers that do follow the
policy and ignore this header, so the dashboard's frame still loads), ``X-Content-Type-Options:
nosniff`` and ``Referrer-Policy: same-origin``. viser's page runs its own scripts, so the
policy restricts framing, plugins and the base URL, not scripts.

The subclass changes nothing else; ``tests/app/test_viewer_guard.py`` fails if a viser or
websockets upgrade stops calling it.
"""

from __future__ import annotations

import http
import threading

from app.api.security import host_name, host_names, token_of, token_problem

_lock = threading.Lock()
_allowed: set[str] = {"localhost", "127.0.0.1", "::1"}
_ancestors: list[str] = []  # origins that may frame the viewer (the dashboard's)
_token: list[str | None] = [None]  # the server's token beyond loopback (app.api.security.TokenGuard)


def frame_ancestors(allowed_hosts, dashboard_port: int) -> list[str]:
    """The dashboard's origins under every allowed host name ("http://127.0.0.1:8000",
    "http://[::1]:8000"); any host on that port where "*" is allowed."""
    names = sorted(host_names(allowed_hosts))
    port = f":{dashboard_port}" if dashboard_port else ":*"
    return [f"http://{'*' if n == '*' else f'[{n}]' if ':' in n else n}{port}" for n in names]


def headers() -> list[tuple[str, str]]:
    with _lock:
        ancestors = " ".join(_ancestors) or "'none'"
    return [("Content-Security-Policy", f"frame-ancestors {ancestors}; object-src 'none'; base-uri 'none'"),
            ("X-Frame-Options", "SAMEORIGIN"), ("X-Content-Type-Options", "nosniff"),
            ("Referrer-Policy", "same-origin")]


def _with_headers(response):
    if response is not None and hasattr(response, "headers"):
        for k, v in headers():
            if k not in response.headers:
                response.headers[k] = v
    return response


def check(connection, request):
    """The check in front of viser's ``process_request``: a 403 response, or None to go on."""
    with _lock:
        allowed = set(_allowed)
    host = request.headers.get("Host", "")
    if "*" not in allowed and host_name(host) not in allowed:
        return connection.respond(http.HTTPStatus.FORBIDDEN, f"host {host!r} is not served here\n")
    with _lock:
        expected = _token[0]
    if expected is not None:  # beyond loopback: the page and the socket give the token (its cookie)
        headers = {k.lower().encode(): v.encode("latin-1", "replace") for k, v in request.headers.raw_items()}
        problem = token_problem(expected, token_of(headers, request.path.partition("?")[2]))
        if problem is not None:
            return connection.respond(http.HTTPStatus(problem[0]), problem[1] + "\n")
    origin = request.headers.get("Origin")
    if origin is not None and request.headers.get("Upgrade", "").lower() == "websocket":
        # The viewer's own page (served here, under this Host) is the one origin it talks to.
        if origin.rstrip("/").lower() != f"http://{host.strip().lower()}":
            return connection.respond(http.HTTPStatus.FORBIDDEN, f"cross-origin WebSocket from {origin!r} refused\n")
    return None


def install(allowed_hosts, dashboard_port: int = 0, token: str | None = None) -> None:
    """Check every later ``websockets.asyncio.server.serve`` (viser's) against ``allowed_hosts``
    (names, as settings ``allowed_hosts``; "*" turns the host check off, not the Origin one);
    the dashboard on ``dashboard_port`` (0: any port of an allowed host) may frame it."""
    import websockets.asyncio.server as server

    names = host_names(allowed_hosts)
    with _lock:
        _allowed.clear()
        _allowed.update(names)
        _ancestors[:] = frame_ancestors(allowed_hosts, dashboard_port)
        _token[0] = token
    if getattr(server.serve, "_ijl_guarded", False):
        return
    original = server.serve

    class guarded_serve(original):  # noqa: N801  (the name websockets gives it)
        _ijl_guarded = True

        def __init__(self, *args, process_request=None, **kwargs):
            def process(connection, request):
                refused = check(connection, request)
                if refused is not None:
                    return _with_headers(refused)
                answer = process_request(connection, request) if process_request is not None else None
                return _with_headers(answer)
            super().__init__(*args, process_request=process, **kwargs)

    server.serve = guarded_serve
