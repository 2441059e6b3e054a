"""Recycled result arrays (simulation/buffers.py): reused only when nothing views them any more."""
import gc

import numpy as np
import pytest

from seatdyn.simulation import buffers

# just above the recycling threshold: 5 rows of 2**20 float64 = 40 MiB
SHAPE = (5, 2**20)


@pytest.fixture(autouse=True)
def _empty_pool():
    buffers.release()
    yield
    buffers.release()


def _address(a):
    return a.__array_interface__["data"][0]


def test_small_arrays_are_plain_numpy_arrays():
    a = buffers.empty((3, 4))
    assert a.shape == (3, 4) and a.dtype == np.float64 and a.flags.owndata and a.flags.c_contiguous


def test_memory_of_a_dropped_array_is_reused_for_the_same_size():
    a = buffers.empty(SHAPE)
    assert a.shape == SHAPE and a.flags.c_contiguous and a.flags.writeable
    addr = _address(a)
    del a
    gc.collect()
    assert buffers.idle_bytes() == 5 * 2**20 * 8
    b = buffers.empty(SHAPE)
    assert _address(b) == addr and buffers.idle_bytes() == 0
    b.fill(3.0)
    assert b.sum() == 3.0 * b.size


def test_a_live_view_keeps_its_memory_out_of_reach():
    a = buffers.empty(SHAPE)
    a.fill(1.0)
    row = a[2]  # the caller keeps only a row of the result
    piece = a[4, 10:20]
    del a
    gc.collect()
    assert buffers.idle_bytes() == 0
    b = buffers.empty(SHAPE)
    b.fill(2.0)
    assert np.all(row == 1.0) and np.all(piece == 1.0)
    lo, hi = _address(b), _address(b) + b.nbytes
    assert not lo <= _address(row) < hi
    del row
    gc.collect()
    assert buffers.idle_bytes() == 0  # piece still views the first array
    del piece
    gc.collect()
    assert buffers.idle_bytes() == b.nbytes


def test_the_kept_memory_stays_within_its_budget():
    arrays = [buffers.empty(SHAPE) for _ in range(buffers.IDLE_BYTES // (5 * 2**20 * 8) + 3)]
    del arrays
    gc.collect()
    assert 0 < buffers.idle_bytes() <= buffers.IDLE_BYTES
    buffers.release()
    assert buffers.idle_bytes() == 0


def test_a_simulation_after_a_dropped_one_reuses_its_output_memory_with_the_same_result():
    """The 64 s all-channel run's outputs (34.6 MB) land in the dropped run's memory, same bits."""
    from seatdyn.model.params import load_preset
    from seatdyn.signals.excitation import band_limited_random
    from seatdyn.simulation.simulate import simulate

    p = load_preset("mannequin-headless-adjusted")
    headless_adjusted_rail = band_limited_random(64.0, 2048.0, 0.006 * 9.80665, rng=np.random.default_rng(0),
                                                 band=(1.0, 50.0))
    r1 = simulate(p, headless_adjusted_rail, 2048.0)
    assert r1.outputs.nbytes >= buffers.MIN_BYTES
    first = r1.outputs.copy()
    addr = _address(r1.outputs)
    del r1
    gc.collect()
    r2 = simulate(p, headless_adjusted_rail, 2048.0)
    assert _address(r2.outputs) == addr
    assert np.array_equal(r2.outputs, first)
    assert not r2.outputs.flags.writeable and not r2.q.flags.writeable


def test_tracemalloc_counts_the_arrays_in_use():
    """Memory measurements (tracemalloc, as benchmarks/scaling.py uses) see recycled arrays like NumPy's."""
    import tracemalloc

    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        a = buffers.empty(SHAPE)
        assert tracemalloc.get_traced_memory()[0] - before >= a.nbytes
        del a
        gc.collect()
        assert tracemalloc.get_traced_memory()[0] - before < 2**20
    finally:
        tracemalloc.stop()
