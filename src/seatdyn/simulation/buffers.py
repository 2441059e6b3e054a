"""Large result arrays of the time simulation, recycled within a process.

An array larger than glibc's largest mmap threshold (32 MiB on 64-bit Linux) is mapped fresh from
the kernel on every allocation and unmapped when it is freed, and the kernel zero-fills each of
its pages on first write.  For the all-channel output of the paper's 64 s run (33 channels x
131,072 samples, 34.6 MB) that is 4-7 ms of a ~75 ms simulation, paid again on every run, while
the smaller arrays of a one-channel run come back from malloc's free lists already mapped.

:func:`empty` gives large arrays the same treatment: it maps private anonymous memory (with
transparent huge pages where the system offers them), and once the last array that views it is
gone (the array, any slice, row or view of it) the mapping is kept for the next :func:`empty` of
the same size, up to :data:`IDLE_BYTES` in all.  Memory that a live array still uses is never
handed out again: the mapping is given back only by a finalizer of the array at the root of all
its views, which runs after the last of them is gone.  :func:`release` drops the kept mappings.
While an array uses a mapping, :mod:`tracemalloc` counts it (as it counts NumPy's own arrays), so
memory measurements see these arrays too.

Like :func:`numpy.empty`, the arrays are not initialised: the simulation writes every element.
"""
from __future__ import annotations

import ctypes
import math
import mmap
import threading
import weakref

import numpy as np

__all__ = ["MIN_BYTES", "IDLE_BYTES", "TRACE_DOMAIN", "empty", "idle_bytes", "release"]

#: arrays of at least this many bytes are recycled (glibc's largest mmap threshold); smaller ones
#: are plain ``numpy.empty`` (malloc recycles them)
MIN_BYTES = 32 * 2**20
#: at most this many bytes of mappings are kept for reuse; a larger array is never kept
IDLE_BYTES = 256 * 2**20

#: tracemalloc domain of the mappings in use
TRACE_DOMAIN = 0x5EA7D
_lock = threading.RLock()  # reentrant: a finalizer may run (garbage collection) while it is held
_idle: dict[int, list] = {}
_idle_total = 0


def _new_mapping(nbytes: int):
    if hasattr(mmap, "MAP_PRIVATE"):  # POSIX: private, so a forked process never shares it
        mm = mmap.mmap(-1, nbytes, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
        if hasattr(mmap, "MADV_HUGEPAGE"):
            try:
                mm.madvise(mmap.MADV_HUGEPAGE)
            except OSError:  # not offered here: ordinary pages
                pass
        return mm
    return mmap.mmap(-1, nbytes)


def _tracer(name: str):
    try:
        fn = getattr(ctypes.pythonapi, name)
    except AttributeError:  # not CPython
        return None
    fn.argtypes = [ctypes.c_uint, ctypes.c_size_t] + ([ctypes.c_size_t] if name.endswith("_Track") else [])
    fn.restype = ctypes.c_int
    return fn


_TRACK = _tracer("PyTraceMalloc_Track")
_UNTRACK = _tracer("PyTraceMalloc_Untrack")


def _give_back(mm, address: int) -> None:
    """Finalizer of a root array: keep its mapping for reuse if the budget allows, else let it go."""
    global _idle_total
    if _UNTRACK is not None:
        _UNTRACK(TRACE_DOMAIN, address)
    with _lock:
        if _idle_total + len(mm) <= IDLE_BYTES:
            _idle.setdefault(len(mm), []).append(mm)
            _idle_total += len(mm)
    # not kept: the mapping is unmapped when its last reference (the root array's buffer) goes


def empty(shape, dtype=np.float64) -> np.ndarray:
    """An uninitialised C-contiguous array, from recycled memory when it is large.

    Parameters
    ----------
    shape : int or tuple of int
        Shape of the array.
    dtype : numpy dtype, optional
        Element type (default float64).

    Returns
    -------
    numpy.ndarray
        Writable, C-contiguous, not initialised.  Below :data:`MIN_BYTES` (or above
        :data:`IDLE_BYTES`) exactly ``numpy.empty(shape, dtype)``.
    """
    global _idle_total
    shape = (int(shape),) if np.isscalar(shape) else tuple(int(s) for s in shape)
    dtype = np.dtype(dtype)
    count = math.prod(shape)
    nbytes = count * dtype.itemsize
    if nbytes < MIN_BYTES or nbytes > IDLE_BYTES:
        return np.empty(shape, dtype)
    mm = None
    with _lock:
        kept = _idle.get(nbytes)
        if kept:
            mm = kept.pop()
            _idle_total -= nbytes
    if mm is None:
        mm = _new_mapping(nbytes)
    root = np.frombuffer(mm, dtype=dtype, count=count)
    address = root.__array_interface__["data"][0]
    if _TRACK is not None:
        _TRACK(TRACE_DOMAIN, address, nbytes)  # -2 (ignored) when tracemalloc is not tracing
    weakref.finalize(root, _give_back, mm, address).atexit = False
    return root.reshape(shape)


def idle_bytes() -> int:
    """Bytes of mappings kept for reuse now.

    Returns
    -------
    int
        At most :data:`IDLE_BYTES`.
    """
    with _lock:
        return _idle_total


def release() -> None:
    """Drop the mappings kept for reuse (they are unmapped; live arrays are not affected)."""
    global _idle_total
    with _lock:
        _idle.clear()
        _idle_total = 0
