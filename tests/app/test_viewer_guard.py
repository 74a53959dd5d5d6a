"""The viser port answers only loopback pages of its own (app.viewer_guard): a foreign Host is
refused on HTTP and WebSocket, and a WebSocket from another site's page (its Origin) is
refused, while the viewer's own page (and a client without Origin) connects. Real sockets
against a real Viewer."""

from __future__ import annotations

import socket

import httpx
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.viewer import Viewer

pytestmark = pytest.mark.slow  # viser starts its server (a second or two)


@pytest.fixture(scope="module")
def viewer():
    v = Viewer(host="127.0.0.1", port=0)
    yield v
    v.close()


def port_of(viewer) -> int:
    return int(viewer.url.rstrip("/").rsplit(":", 1)[1])


def ws(viewer, host: str = "127.0.0.1", **kw):
    """A WebSocket handshake with the viewer under ``host`` (the Host header; the socket goes to
    127.0.0.1 whatever the name)."""
    sock = socket.create_connection(("127.0.0.1", port_of(viewer)), timeout=20)
    return connect(f"ws://{host}:{port_of(viewer)}/", sock=sock, open_timeout=20, **kw)


@pytest.mark.parametrize("origin", ["http://evil.example", "null", "http://127.0.0.1.evil.example",
                                    "http://127.0.0.1:1"])
def test_a_websocket_from_another_origin_is_refused(viewer, origin):
    with pytest.raises(InvalidStatus) as exc:
        ws(viewer, origin=origin).close()
    assert exc.value.response.status_code == 403


def test_the_viewers_own_page_and_a_client_without_origin_connect(viewer):
    own = viewer.url.rstrip("/")
    ws(viewer, origin=own).close()
    ws(viewer).close()
    ws(viewer, host="localhost", origin=f"http://localhost:{port_of(viewer)}").close()


def test_a_foreign_host_is_refused_on_the_viewer_port(viewer):
    assert httpx.get(viewer.url, timeout=20).status_code == 200
    r = httpx.get(viewer.url, headers={"host": "evil.example"}, timeout=20)
    assert r.status_code == 403
    with pytest.raises(InvalidStatus) as exc:
        ws(viewer, host="evil.example").close()
    with pytest.raises(InvalidStatus):  # a rebinding page: its own Origin, a foreign Host
        ws(viewer, host="evil.example", origin=f"http://evil.example:{port_of(viewer)}").close()
    assert exc.value.response.status_code == 403
