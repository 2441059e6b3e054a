"""The SEAT process of the explorer (explorer/seat_worker.py): the same numbers as in the server, errors
with their one-line messages, a thread when no process can be started."""
import dataclasses

import numpy as np
import pytest

from seatdyn.errors import ParameterError
from seatdyn.explorer import comfort as C
from seatdyn.explorer import seat_worker as W
from seatdyn.explorer import settled as S
from seatdyn.model.changes import apply_overrides
from seatdyn.model.params import load_preset
from seatdyn.signals.excitation import PSDTable

BASE = "mannequin-headless-baseline"
FLOOR = PSDTable(freq=np.array([0.5, 2.0, 8.0, 20.0, 80.0]), psd=np.array([0.01, 0.02, 0.02, 0.01, 0.002]))


@pytest.fixture
def worker():
    W.start()
    yield W
    W.shutdown()


def _same(a, b):
    sv1, mp1 = a
    sv2, mp2 = b
    assert sv1 == sv2
    assert mp1.keys() == mp2.keys()
    for k in mp1:
        if isinstance(mp1[k], np.ndarray):
            np.testing.assert_array_equal(mp1[k], mp2[k])
        else:
            assert mp1[k] == mp2[k]


@pytest.mark.slow
def test_the_process_gives_the_server_s_numbers_nominal_and_settled(worker):
    p = load_preset(BASE)
    st, _ = S.base_gravity(BASE)
    stiff = apply_overrides(p, scales=[("k3", 3.0), ("k4", 3.0)])  # every model of its map settles
    for model, grav in ((p, None), (stiff, dataclasses.replace(st, on=True))):
        fut = worker.submit(model, FLOOR, "Wk", "hip_z_abs", BASE, grav)
        _same(fut.result(timeout=120), W.compute(model, FLOOR, "Wk", "hip_z_abs", BASE, grav))
    sv, mp = fut.result()
    assert sv["seat_value"] == mp["seat"][2, 2] and mp["n_missing"] == 0  # the value is the map's centre


def test_an_error_in_the_process_comes_back_with_its_message(worker):
    """A weighting the library does not know: its ParameterError, the text intact."""
    p = load_preset(BASE)
    fut = worker.submit(p, FLOOR, "Wz", "hip_z_abs", BASE, None)
    with pytest.raises(ParameterError) as got:
        fut.result(timeout=120)
    with pytest.raises(ParameterError) as want:
        W.compute(p, FLOOR, "Wz", "hip_z_abs", BASE, None)
    assert str(got.value) == str(want.value) and "Wz" in str(got.value) and "\n" not in str(got.value)


def test_without_a_process_the_computation_runs_in_a_thread(monkeypatch):
    W.shutdown()

    def refuse(*_):
        raise OSError("no processes here")
    monkeypatch.setattr(W.multiprocessing, "get_context", refuse)
    monkeypatch.setattr(W, "_broken", False)
    p = load_preset(BASE)
    fut = W.submit(p, FLOOR, "Wk", "hip_z_abs", BASE, None)
    assert W._pool is None and W._broken
    _same(fut.result(timeout=60), (C.seat(p, FLOOR, "Wk", "hip_z_abs"), C.seat_map_small(p, FLOOR, "Wk", "hip_z_abs")))


@pytest.mark.slow
def test_the_worker_process_ends_with_the_server_even_when_the_server_is_killed(tmp_path):
    """A server killed outright (SIGKILL: no clean-up runs) leaves no SEAT process behind."""
    import os
    import signal
    import subprocess
    import sys
    import time

    code = ("import sys, time\n"
            "from seatdyn.explorer import seat_worker as W\n"
            "W.start()\n"
            "W._pool.submit(W._warm).result(timeout=120)\n"
            "print(*[p.pid for p in W._pool._processes.values()], flush=True)\n"
            "time.sleep(600)\n")
    srv = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        pids = [int(x) for x in srv.stdout.readline().split()]
        assert pids
        for pid in pids:
            os.kill(pid, 0)  # alive while the server lives
        srv.send_signal(signal.SIGKILL)
        srv.wait(timeout=30)
        deadline = time.monotonic() + 30
        alive = pids
        while alive and time.monotonic() < deadline:
            time.sleep(0.1)
            alive = [pid for pid in pids if _alive(pid)]
        assert not alive, f"SEAT worker processes {alive} outlived the server"
    finally:
        if srv.poll() is None:
            srv.kill()


def _alive(pid):
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (exited, not yet reaped by init) counts as gone
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False
