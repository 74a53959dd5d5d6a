"""The edge of a loopback service that browsers on other sites can reach (ASGI middleware).

Every response carries a strict Content-Security-Policy (scripts, styles' files, fetches and
images from the page's own origin only; frames only from the 3D viewer's origin; the page
itself never framed), ``X-Content-Type-Options: nosniff`` and ``X-Frame-Options: DENY``.

Requests are refused before any route runs when:

* their ``Host`` is not an allowed host (settings ``allowed_hosts``; by default the bound
  address, ``localhost``, ``127.0.0.1`` and ``[::1]``): 400. A DNS-rebinding page on another
  site reaches the service under its own host name, so it is turned away here;
* they change state (POST, PUT, PATCH, DELETE) and send an ``Origin`` that is neither the
  service's own (``scheme://Host``) nor one of settings ``cors_origins``: 403;
* they send a body (POST, PUT, PATCH) whose ``Content-Type`` is not ``application/json``
  (``text/csv`` on trace uploads): 415. Browsers send the content types a cross-site form can
  (``text/plain``, form encodings) without asking first; JSON and CSV need a CORS preflight,
  which this service does not grant to other sites.
"""

from __future__ import annotations

import ipaddress
import json
import re
from urllib.parse import urlsplit

STATE_CHANGING = {b"POST", b"PUT", b"PATCH", b"DELETE"}
WITH_BODY = {b"POST", b"PUT", b"PATCH"}
#: Content types a request body may have, by path prefix ("" is every other path).
BODY_TYPES = (("/api/traces", ("text/csv", "application/json")), ("", ("application/json",)))


def default_hosts(bound: str) -> list[str]:
    """The hosts a loopback service answers to: its bound address and the loopback names."""
    hosts = ["localhost", "127.0.0.1", "::1"]
    if bound and bound not in ("0.0.0.0", "::", "") and bound not in hosts:
        hosts.insert(0, bound)
    return hosts


_NAME = re.compile(r"([a-z0-9_](?:[a-z0-9_.-]*[a-z0-9_])?|\*)(?::([0-9]{1,5}))?")
_BRACKETED = re.compile(r"\[([0-9a-f:.]+)\](?::([0-9]{1,5}))?")


def host_name(host: str) -> str | None:
    """The name of a Host header without its port ("[::1]:8000" -> "::1"), or None when it is
    not one: a name (letters, digits, ".", "-", "_") or a bracketed IPv6 address, then at most
    ":" and a port of digits. ``[::1]evil.com`` and ``localhost:evil`` are None, so no allowed
    name is read out of a header that is not that name. A bare IPv6 address (as settings
    ``allowed_hosts`` write "::1") is itself."""
    host = host.strip().lower()
    m = _BRACKETED.fullmatch(host) or _NAME.fullmatch(host)
    if m:
        name = m.group(1)
        if m.re is _BRACKETED:
            try:
                return str(ipaddress.IPv6Address(name))
            except ValueError:
                return None
        return name
    try:
        return str(ipaddress.IPv6Address(host)) if ":" in host else None
    except ValueError:
        return None


def host_names(hosts) -> set[str]:
    """The names of settings ``allowed_hosts`` ("*" stays "*"; an entry that is no name is left out)."""
    return {n for n in (host_name(h) for h in hosts) if n is not None}


#: FastAPI's interactive API pages: their HTML starts Swagger UI and ReDoc with an inline
#: script (and FastAPI's default loads them from jsDelivr), so they get a policy of their own
#: that allows those. They show no request data: the page's own policy stays strict.
DOCS_PATHS = ("/docs", "/docs/oauth2-redirect", "/redoc")
DOCS_POLICY = "; ".join([
    "default-src 'self'", "script-src 'self' 'unsafe-inline' https://cdn.jsdelivr.net",
    "style-src 'self' 'unsafe-inline' https://cdn.jsdelivr.net", "img-src 'self' data: https:",
    "connect-src 'self'", "font-src 'self' https://fonts.gstatic.com https://cdn.jsdelivr.net",
    "worker-src 'self' blob:", "object-src 'none'", "base-uri 'none'", "frame-ancestors 'none'",
])


def content_security_policy(frame_origin: str | None) -> str:
    frames = frame_origin or "'none'"
    return "; ".join([
        "default-src 'self'", "script-src 'self'", "style-src 'self' 'unsafe-inline'",
        "img-src 'self' data: blob:", "connect-src 'self'", "font-src 'self'", "object-src 'none'",
        "base-uri 'none'", "form-action 'self'", f"frame-src {frames}", "frame-ancestors 'none'",
    ])


def _refuse(status: int, detail: str):
    body = json.dumps({"detail": detail}).encode()
    return [{"type": "http.response.start", "status": status,
             "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]},
            {"type": "http.response.body", "body": body}]


class EdgeGuard:
    """The checks and headers of this module's docstring. ``frame_origin()`` gives the viewer's
    origin ("http://127.0.0.1:8080") or None; it is read per response (the viewer starts in
    the app's lifespan and may move to another port)."""

    def __init__(self, app, *, allowed_hosts, cors_origins=(), frame_origin=lambda: None):
        self.app = app
        self.any_host = "*" in allowed_hosts
        self.hosts = host_names(allowed_hosts)
        self.origins = {o.rstrip("/").lower() for o in cors_origins}
        self.frame_origin = frame_origin

    def _problem(self, scope, headers) -> tuple[int, str] | None:
        host = headers.get(b"host", b"").decode("latin-1")
        if not self.any_host and host_name(host) not in self.hosts:
            return 400, f"host {host!r} is not served here (allowed hosts: settings allowed_hosts)"
        method = scope.get("method", "").encode()
        if method in STATE_CHANGING and b"origin" in headers:
            origin = headers[b"origin"].decode("latin-1").rstrip("/").lower()
            own = f"{scope.get('scheme', 'http')}://{host}".lower()
            if origin != own and origin not in self.origins:
                return 403, f"cross-origin {method.decode()} from {origin!r} refused"
        if method in WITH_BODY and self._has_body(headers):
            ctype = headers.get(b"content-type", b"").decode("latin-1").split(";")[0].strip().lower()
            path = scope.get("path", "")
            allowed = next(types for prefix, types in BODY_TYPES if path.startswith(prefix))
            if ctype not in allowed:
                return 415, f"Content-Type {ctype or '(none)'!r} refused here; send {' or '.join(allowed)}"
        return None

    @staticmethod
    def _has_body(headers) -> bool:
        length = headers.get(b"content-length")
        return b"transfer-encoding" in headers or (length is not None and length.strip() not in (b"", b"0"))

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        policy = DOCS_POLICY if scope.get("path") in DOCS_PATHS else content_security_policy(self.frame_origin())
        extra = [(b"content-security-policy", policy.encode()),
                 (b"x-content-type-options", b"nosniff"), (b"x-frame-options", b"DENY"),
                 (b"referrer-policy", b"same-origin")]

        async def send_with_headers(message):
            if message["type"] == "http.response.start":
                names = {k.lower() for k, _ in message.get("headers", [])}
                message = {**message, "headers": [*message.get("headers", []),
                                                  *[(k, v) for k, v in extra if k not in names]]}
            await send(message)

        problem = self._problem(scope, dict(scope.get("headers") or []))
        if problem is not None:
            for message in _refuse(*problem):
                await send_with_headers(message)
            return
        await self.app(scope, receive, send_with_headers)


# ---------- a token beyond loopback ----------

#: The cookie the dashboard keeps the token in (set from ``/?token=``; sent to both ports: a
#: cookie is not bound to a port).
TOKEN_COOKIE = "ijl_token"


def is_loopback(host: str) -> bool:
    """Whether binding ``host`` serves this machine only (127.0.0.0/8, ::1, "localhost")."""
    if host.strip().lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def server_token(settings) -> str | None:
    """The token clients must give: None on loopback (today's behaviour); beyond it settings
    ``token`` (IJL_TOKEN), else a new random one."""
    if is_loopback(settings.host):
        return None
    import secrets
    return settings.token or secrets.token_urlsafe(24)


def token_of(headers: dict, query: str) -> str | None:
    """The token a request gives: ``Authorization: Bearer``, the cookie, or ``?token=``."""
    auth = headers.get(b"authorization", b"").decode("latin-1")
    if auth.lower().startswith("bearer "):
        return auth[7:].strip()
    from http.cookies import SimpleCookie
    cookie = SimpleCookie()
    try:
        cookie.load(headers.get(b"cookie", b"").decode("latin-1"))
    except Exception:  # noqa: BLE001  (a malformed cookie header gives no token)
        cookie = SimpleCookie()
    if TOKEN_COOKIE in cookie:
        return cookie[TOKEN_COOKIE].value
    from urllib.parse import parse_qs
    given = parse_qs(query).get("token")
    return given[0] if given else None


def token_problem(expected: str | None, given: str | None) -> tuple[int, str] | None:
    """None when the token is not needed or matches; else (401 none given | 403 wrong, why)."""
    import hmac
    if expected is None:
        return None
    if not given:
        return 401, "a token is required (this server listens beyond loopback): open /?token=TOKEN once, or send " \
                    "Authorization: Bearer TOKEN; the token is printed at start or set by IJL_TOKEN"
    if not hmac.compare_digest(given.encode(), expected.encode()):
        return 403, "wrong token"
    return None


class TokenGuard:
    """Beyond loopback every request gives the token (``token()``: None on loopback, nothing
    is checked). ``GET /?token=T`` with the right token stores it in an HttpOnly, SameSite
    Strict cookie and redirects to ``/`` without it, so the dashboard, its fetches, its event
    streams and the viewer's frame (another port of the same host) carry it from then on."""

    def __init__(self, app, *, token):
        self.app = app
        self.token = token

    async def __call__(self, scope, receive, send):
        expected = self.token()
        if scope["type"] != "http" or expected is None:
            return await self.app(scope, receive, send)
        headers = dict(scope.get("headers") or [])
        query = scope.get("query_string", b"").decode("latin-1")
        problem = token_problem(expected, token_of(headers, query))
        if problem is not None:
            for message in _refuse(*problem):
                await send(message)
            return
        from urllib.parse import parse_qs
        if scope.get("path") == "/" and parse_qs(query).get("token"):
            cookie = f"{TOKEN_COOKIE}={expected}; Path=/; HttpOnly; SameSite=Strict"
            await send({"type": "http.response.start", "status": 303,
                        "headers": [(b"location", b"/"), (b"set-cookie", cookie.encode()),
                                    (b"content-length", b"0")]})
            await send({"type": "http.response.body", "body": b""})
            return
        await self.app(scope, receive, send)


def viewer_origin(app) -> str | None:
    """The origin of the app's viser viewer (None when it is off or not started)."""
    viewer = getattr(app.state, "viewer", None)
    if viewer is None:
        return None
    try:
        u = urlsplit(viewer.url)
    except Exception:  # a viewer that is closing
        return None
    return f"{u.scheme}://{u.netloc}"
