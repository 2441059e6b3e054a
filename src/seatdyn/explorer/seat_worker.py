"""The explorer's SEAT value and map, computed in a second process while the other views are made.

SEAT and its small map take 7 ms about the nominal posture and about 20 ms about the static
equilibrium (25 models settled), nearly all of it small NumPy operations that hold the GIL: in a
thread beside the views' worker they slow both.  One worker process (``spawn``: the server runs
threads, so no ``fork``; a direct child of the server, which exits as soon as the server is gone,
however it ended) is started when the first floor PSD is loaded and warmed up with a small
computation (imports, compiled kernels); each slider release then
sends it the model, the floor PSD and the page's options, and it answers with plain values while
the server computes and sends the FRF, mode and ODS views.  A request not yet started when a
newer one comes is cancelled.  If the process cannot be started (or dies), the computation runs
in a thread of the server as before.
"""
from __future__ import annotations

import atexit
import multiprocessing
import os
import threading
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool

__all__ = ["compute", "submit", "start", "broken", "shutdown"]

_lock = threading.Lock()
_pool: ProcessPoolExecutor | None = None
_broken = False
#: fallback when no process can be used (one thread: one SEAT computation at a time)
_THREAD = ThreadPoolExecutor(max_workers=1, thread_name_prefix="seatdyn-explore-seat")


def compute(p, floor, weighting: str, response: str, base_name: str, grav) -> tuple:
    """SEAT value and map of ``p`` (in whichever process runs it).

    Parameters
    ----------
    p : Params
        The page's model.
    floor : PSDTable
        Floor (rail) acceleration PSD [(m/s^2)^2/Hz].
    weighting : str
        ISO 2631-1 weighting (``Wk`` ...).
    response : str
        Response name (``hip_z_abs`` ...).
    base_name : str
        The starting preset (name or TOML path): the gravity settings build on its tables.
    grav : GravityState or None
        The page's gravity options (None: about the nominal posture, as ``seatdyn comfort``).

    Returns
    -------
    (dict, dict)
        The SEAT value and the map (:func:`seatdyn.explorer.comfort.seat` and
        :func:`~seatdyn.explorer.comfort.seat_map_small`, or :func:`~seatdyn.explorer.comfort.seat_settled`).

    Raises
    ------
    ParameterError, FitError, DataError
        The library's one-line errors.
    """
    from seatdyn.explorer import comfort as C

    if grav is None:
        return C.seat(p, floor, weighting, response), C.seat_map_small(p, floor, weighting, response)
    from seatdyn.explorer import settled as S

    return C.seat_settled(p, floor, weighting, response, S.settings(base_name, grav))


def _watch_server() -> None:
    """In the worker: exit as soon as the server process is gone (however it ended, even killed)."""
    parent = multiprocessing.parent_process()
    if parent is None:
        return

    def watch():
        from multiprocessing.connection import wait

        wait([parent.sentinel])
        os._exit(0)

    threading.Thread(target=watch, name="seatdyn-seat-watch", daemon=True).start()


def _warm() -> bool:
    """Imports and compiled kernels of a SEAT computation, in the worker process."""
    import numpy as np

    from seatdyn.analysis.batch import linear_batch
    from seatdyn.explorer import comfort  # noqa: F401
    from seatdyn.model.presets import load_preset

    linear_batch(load_preset("mannequin-headless-baseline")).frf_modal(np.array([1.0, 2.0]), ["hip_z_abs"])
    return True


def start() -> None:
    """Start (once) and warm up the worker process; without one, SEAT runs in a server thread."""
    global _pool, _broken
    with _lock:
        if _pool is not None or _broken:
            return
        try:
            ctx = multiprocessing.get_context("spawn")
            _pool = ProcessPoolExecutor(max_workers=1, mp_context=ctx, initializer=_watch_server)
            _pool.submit(_warm)
        except (OSError, RuntimeError, ValueError):
            _pool, _broken = None, True


def submit(p, floor, weighting: str, response: str, base_name: str, grav) -> Future:
    """Queue :func:`compute` in the worker process (or the fallback thread).

    Parameters
    ----------
    p, floor, weighting, response, base_name, grav
        As :func:`compute`.

    Returns
    -------
    concurrent.futures.Future
        Of ``compute``'s result (cancel it while pending to drop the request).
    """
    global _broken
    start()
    pool = _pool
    if pool is not None and not _broken:
        try:
            return pool.submit(compute, p, floor, weighting, response, base_name, grav)
        except (BrokenProcessPool, RuntimeError):
            _broken = True
    return _THREAD.submit(compute, p, floor, weighting, response, base_name, grav)


def broken(fut: Future) -> bool:
    """Whether ``fut`` failed because the worker process died (the caller may run it again).

    Parameters
    ----------
    fut : concurrent.futures.Future
        A done future of :func:`submit`.

    Returns
    -------
    bool
    """
    global _broken
    if fut.cancelled() or not isinstance(fut.exception(), BrokenProcessPool):
        return False
    _broken = True
    return True


def shutdown() -> None:
    """Stop the worker process (pending requests are cancelled; nothing waits for a running one)."""
    global _pool
    with _lock:
        pool, _pool = _pool, None
    if pool is not None:
        pool.shutdown(wait=False, cancel_futures=True)


atexit.register(shutdown)
