"""Serving the explorer: address checks with one-line errors, the URL, a clean stop on SIGINT/SIGTERM."""
from __future__ import annotations

import errno
import ipaddress
import signal
import socket
import sys

from seatdyn.errors import ParameterError

__all__ = ["check_address", "serve", "is_loopback", "set_nodelay"]


def is_loopback(host: str) -> bool:
    """Whether ``host`` names a loopback address (127.0.0.0/8, ::1, localhost).

    Parameters
    ----------
    host : str

    Returns
    -------
    bool
    """
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_address(host: str, port: int) -> int:
    """Check that ``host:port`` can be served.

    Parameters
    ----------
    host : str
        Address to serve on.
    port : int
        TCP port (0: any free one).

    Returns
    -------
    int
        The port (a free one for ``port`` 0).

    Raises
    ------
    ParameterError
        A bad host, a port outside 0-65535 or a port in use (one line).
    """
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ParameterError(f"--port {port!r} is not allowed: an integer 0-65535 (0: any free port)")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise ParameterError(f"--host {host!r}: not an address of this machine ({exc})") from None
    fam, _, _, _, addr = infos[0]
    s = socket.socket(fam, socket.SOCK_STREAM)
    try:
        s.bind(addr)
        return s.getsockname()[1]
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise ParameterError(f"--port {port}: port {port} on {host} is in use; choose another "
                                 "(or --port 0 for any free one)") from None
        if exc.errno in (errno.EACCES, errno.EPERM):
            raise ParameterError(f"--port {port}: not permitted on {host} ({exc.strerror})") from None
        raise ParameterError(f"--host {host!r}: cannot serve on {host}:{port} ({exc.strerror or exc})") from None
    finally:
        s.close()


def set_nodelay(doc) -> int:
    """Send the session's websocket frames at once (``TCP_NODELAY``) on every connection of ``doc``.

    Tornado leaves Nagle's algorithm on for websockets: a frame written while an earlier one is not
    yet acknowledged waits for the browser's delayed ACK.  A Bokeh message is several frames
    (header, metadata, content), so every update of the views waited ~20 ms on the loopback
    interface here.  Panel reaches the connections the same way (``session._subscribed_connections``);
    a connection without a Tornado socket is left as it is.

    Parameters
    ----------
    doc : bokeh.document.Document or None
        The session's document.

    Returns
    -------
    int
        Number of connections set now (0 when all were set before or there are none).
    """
    session = getattr(getattr(doc, "session_context", None), "session", None)
    done = 0
    for conn in list(getattr(session, "_subscribed_connections", ()) or ()):
        sock = getattr(conn, "_socket", None)
        if sock is None or getattr(sock, "_sd_nodelay", False) or getattr(sock, "ws_connection", None) is None:
            continue
        try:
            sock.set_nodelay(True)
        except Exception:  # noqa: BLE001  (closing, or not a Tornado socket: nothing to tune)
            continue
        sock._sd_nodelay = True
        done += 1
    return done


def serve(preset: str, host: str = "127.0.0.1", port: int = 5006, open_browser: bool = False,
          stream=None) -> int:
    """Serve the explorer for ``preset`` until SIGINT/SIGTERM; print the URL first.

    Parameters
    ----------
    preset : str
        Built-in preset name or TOML path.
    host : str
        Address (default the loopback one).
    port : int
        TCP port (0: any free one).
    open_browser : bool
        Open the page in the default browser.
    stream : file, optional
        Where the URL is printed (default stdout).

    Returns
    -------
    int
        0 (the exit code).

    Raises
    ------
    ParameterError
        A bad preset, host or port (one line, before anything is served).
    """
    stream = stream or sys.stdout
    from seatdyn.explorer import model as M

    M.load_base(preset)  # a bad preset is a one-line error before anything is served
    port = check_address(host, port)
    import panel as pn

    from seatdyn.explorer.app import create_app

    shown = f"[{host}]" if ":" in host else host
    origins = [f"{shown}:{port}"] + ([f"localhost:{port}", f"127.0.0.1:{port}"] if is_loopback(host) else [])
    try:
        server = pn.serve({"/": lambda: create_app(preset)}, port=port, address=host, websocket_origin=origins,
                          show=False, start=False, title="seatdyn explore", verbose=False)
    except OSError as exc:  # lost a race for the port
        raise ParameterError(f"--port {port}: cannot serve on {host}:{port} ({exc.strerror or exc})") from None
    url = f"http://{shown}:{server.port}/"
    print(f"seatdyn explore: serving {preset} at {url}" + ("" if is_loopback(host) else
          "  (not a loopback address: reachable from the network)"), file=stream, flush=True)
    print("press Ctrl-C to stop", file=stream, flush=True)
    loop = server.io_loop

    def stop(*_):
        loop.add_callback_from_signal(loop.stop)

    old = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        server.start()
        if open_browser:
            import webbrowser

            loop.add_callback(lambda: webbrowser.open(url))
        loop.start()
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)
        server.stop()
        from seatdyn.explorer import seat_worker

        seat_worker.shutdown()
    print("seatdyn explore: stopped", file=stream, flush=True)
    return 0
