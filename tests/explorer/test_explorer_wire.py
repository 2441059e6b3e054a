"""What an update of the explorer's views sends to the browser, and the session's socket option.

* the FRF curves of an update go as float64 arrays (Bokeh sends them as binary buffers; lists were
  encoded float by float, ~9 ms per update) holding exactly the analysis' |H| and phase; the short
  shape columns go as lists; the unchanged frequency grid is not sent again;
* :func:`seatdyn.explorer.server.set_nodelay` sets ``TCP_NODELAY`` on every connection of the
  session once (a Bokeh message is several websocket frames: with Nagle's algorithm on, each
  update waited for the browser's delayed ACK).
"""
from __future__ import annotations

import socket
from types import SimpleNamespace

import numpy as np

from seatdyn.explorer import model as M
from seatdyn.explorer import viewdata as V
from seatdyn.explorer.server import set_nodelay
from seatdyn.explorer.views import BINARY_MIN, Views

BASE = "mannequin-headless-baseline"


def test_frf_curves_go_as_float_arrays_with_the_analysis_values():
    p = M.load_base(BASE)
    base_an = M.analyse(p, ["hip_z_abs"])
    an = M.analyse(M.build(p, {"k3": 1.5 * p.k3}), ["hip_z_abs"])
    views = Views(None, lambda f: None)
    views.render(V.prepare(base_an, base_an, ["hip_z_abs"], None, None, "", ""))
    xs = views.src_cur.data["xs"]
    views.render(V.prepare(an, base_an, ["hip_z_abs"], None, None, "", ""))
    d = views.src_cur.data
    assert d["xs"] is xs  # the grid is not sent again
    (ys,), (ph,) = d["ys"], d["ph"]
    for col, want in ((ys, np.abs(an.frf["hip_z_abs"])), (ph, np.degrees(np.angle(an.frf["hip_z_abs"])))):
        assert isinstance(col, np.ndarray) and col.dtype == np.float64 and col.size == M.FRF_GRID[2]
        assert np.array_equal(col, want)
    assert not np.array_equal(ys, np.abs(base_an.frf["hip_z_abs"]))
    dx = views.src_mode.data["dx"]
    assert isinstance(dx, list) and len(dx) < BINARY_MIN  # short columns: inside the JSON message


class _Handler:
    """A Tornado websocket handler's ``set_nodelay`` on a real TCP socket."""

    def __init__(self, sock):
        self.sock, self.ws_connection = sock, object()

    def set_nodelay(self, value):
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, int(value))


def test_set_nodelay_sets_tcp_nodelay_once_on_every_connection():
    from tornado.websocket import WebSocketHandler

    assert callable(WebSocketHandler.set_nodelay)  # the Tornado call used
    socks = [socket.socket(socket.AF_INET, socket.SOCK_STREAM) for _ in range(2)]
    try:
        for s in socks:
            assert s.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY) == 0
        conns = [SimpleNamespace(_socket=_Handler(s)) for s in socks]  # a set in Bokeh
        doc = SimpleNamespace(session_context=SimpleNamespace(session=SimpleNamespace(_subscribed_connections=conns)))
        assert set_nodelay(doc) == 2
        for s in socks:
            assert s.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY) != 0
        assert set_nodelay(doc) == 0  # once per connection
        assert set_nodelay(None) == 0 and set_nodelay(SimpleNamespace(session_context=None)) == 0
    finally:
        for s in socks:
            s.close()
