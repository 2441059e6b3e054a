"""Compiled kernels of the time simulation (numba, ``cache=True``).

The kernels are written once, below, as plain functions that call the model's generated
functions by the global names ``accel``, ``point_accels``, ``point_accels_block`` and ``energy``.
:func:`model_kernels` makes one copy of each per model — its own name (``_rk4_chunk_m6`` ...)
and globals bound to :mod:`seatdyn._generated.model6` or ``model7`` — and jits it.  So a run
compiles only the model in use, the generated calls are direct (and inlined), and each
model's kernels have their own entries in numba's on-disk cache, which later processes load.
(Passing the generated functions as arguments instead would also compile per model, but
numba keys such a cache entry on the argument's in-process identity and misses it in every
new process.)

Cache validity across processes
    Numba invalidates a cached kernel only when *this* file changes, not when the generated
    module it inlined was regenerated.  The copies are therefore also named after the
    generated module's ``GENERATED_STAMP`` (a checksum of its code): a regenerated model gets
    new cache entries, and a stale kernel can never be loaded.

Work per RK4 step: four ``accel`` calls (the first shared with the output sample), with
the parameter-only subexpressions ``c = constants(p)`` computed once per run.  The outputs
are not computed inside the integration loop: each sample's q, q', q'', the sines and cosines
``accel`` left and the rail acceleration go to a small buffer, and every ``BLOCK`` samples
``_flush`` evaluates the body-point accelerations of the whole block (only of the points an
output channel asks for: ``point_accels_block``, which reads the samples in place) and writes each
channel's row in one contiguous run.  (A loop per point over the samples, which the compiler
vectorizes, was measured too: as fast here, and 1 s more of first-ever compile.)  The loop
then keeps its state in registers whatever the number of channels (a call per sample that
takes the state arrays costs as much as the outputs themselves).
"""
from __future__ import annotations

import math
import types
from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["ModelKernels", "model_kernels", "lti_chunk"]


@dataclass(frozen=True, eq=False)
class ModelKernels:
    """The compiled kernels of one model, and its generated module.

    Attributes
    ----------
    module : module
        :mod:`seatdyn._generated.model6` or ``model7``.
    rk4_chunk, rhs, outputs_pass, energy_pass : numba dispatcher
        The model's copies of the templates ``_rk4_chunk`` ... below.
    """

    module: object
    rk4_chunk: object
    rhs: object
    outputs_pass: object
    energy_pass: object


_KERNELS: dict = {}
# The names the kernel templates call; bound per model in each copy's globals by model_kernels.
accel = point_accels = point_accels_block = energy = None
N_TRIG = 0
#: samples per output block of rk4_chunk
BLOCK = 64


def _specialize(fn, suffix: str, g: dict):
    """A copy of the plain function fn named ``<name><suffix>`` with globals g, jitted with caching."""
    name = fn.__name__ + suffix
    code = fn.__code__.replace(co_name=name, co_qualname=name)
    f = types.FunctionType(code, g, name, fn.__defaults__)
    f.__qualname__ = name
    f.__module__ = fn.__module__
    f.__doc__ = fn.__doc__
    return njit(cache=True)(f)


def model_kernels(n_dof: int) -> ModelKernels:
    """The compiled kernels of the 6- or 7-DOF model.

    Created once per process; compiled on first use, or loaded from numba's cache.

    Parameters
    ----------
    n_dof : int
        7 (the model with head) or 6 (headless).

    Returns
    -------
    ModelKernels
        The model's generated module and its jitted ``rk4_chunk``, ``rhs``, ``outputs_pass`` and
        ``energy_pass``.
    """
    ks = _KERNELS.get(n_dof)
    if ks is None:
        from seatdyn.simulation import defaults

        if defaults.before_kernels is not None:
            defaults.before_kernels()
        if n_dof == 7:
            from seatdyn._generated import model7 as mod
        else:
            from seatdyn._generated import model6 as mod
        g = dict(globals())
        g.update(accel=njit(cache=True)(mod.accel), point_accels=njit(cache=True, inline='always')(mod.point_accels),
                 point_accels_block=njit(cache=True)(mod.point_accels_block),
                 energy=njit(cache=True)(mod.energy), N_TRIG=mod.N_TRIG)
        sfx = f"_m{n_dof}_{mod.GENERATED_STAMP:08x}"
        g["_write_outputs"] = _specialize(_write_outputs, sfx, g)
        g["_flush"] = _specialize(_flush, sfx, g)
        ks = ModelKernels(module=mod, rk4_chunk=_specialize(_rk4_chunk, sfx, g), rhs=_specialize(_rhs, sfx, g),
                          outputs_pass=_specialize(_outputs_pass, sfx, g),
                          energy_pass=_specialize(_energy_pass, sfx, g))
        _KERNELS[n_dof] = ks
    return ks


# ---- kernel templates (globals accel, point_accels(_block), energy, _write_outputs, _flush: see above)
def _write_outputs(q, v, qdd, c, tr, a, src, ofeed, need, any_point, Y, OUT, row0, k):
    """Write the response channels of one sample into ``OUT``.

    OUT[row0 + j, k] = Y[src[j]] + ofeed[j] a, where Y holds q'' (n) and then the (x, z)
    accelerations of the body points that ``need`` asks for.
    """
    n = qdd.size
    for i in range(n):
        Y[i] = qdd[i]
    if any_point:
        point_accels(q, v, qdd, c, tr, need, Y[n:].reshape((need.size, 2)))
    for j in range(src.size):
        OUT[row0 + j, k] = Y[src[j]] + ofeed[j] * a


def _flush(buf, n, c, src, ofeed, need, any_point, Y, Q, QD, OUT, k, m):
    """Copy the m buffered samples to columns k .. k+m-1 of Q, QD and compute their outputs into OUT.

    ``buf`` holds per sample (one column each) q (n), q' (n), q'' (n), the sines and cosines
    ``accel`` left (N_TRIG) and the rail acceleration; the response channels are evaluated
    here, block by block, outside the integration loop (so that loop keeps its state in
    registers, and a run with one channel or many does the same integration work).
    """
    for i in range(n):
        for b in range(m):
            Q[i, k + b] = buf[i, b]
        for b in range(m):
            QD[i, k + b] = buf[n + i, b]
    r = 3 * n + N_TRIG
    if not any_point:
        for j in range(src.size):
            s = src[j]
            f = ofeed[j]
            for b in range(m):
                OUT[j, k + b] = buf[2 * n + s, b] + f * buf[r, b]
        return
    point_accels_block(buf, c, need, Y, m)
    for j in range(src.size):
        s = src[j]
        f = ofeed[j]
        if s < n:
            for b in range(m):
                OUT[j, k + b] = buf[2 * n + s, b] + f * buf[r, b]
        else:
            ip = (s - n) // 2
            cp = (s - n) % 2
            for b in range(m):
                OUT[j, k + b] = Y[ip, cp, b] + f * buf[r, b]


def _rk4_chunk(c, qnom, e, rail, h_sample, substeps, k0, k1,
              src, ofeed, need, any_point, Q, QD, OUT):
    """Write samples k0 .. k1-1 and advance the perturbation state e = (q - qnom, q') accordingly.

    At each sample k the state and outputs are stored; then, unless k is the last sample,
    ``substeps`` RK4 steps of h = h_sample / substeps carry the state to sample k + 1 with the
    rail linearly interpolated between rail[k] and rail[k + 1].
    Returns -1 on success, or the sample at which the solution stopped being finite.
    """
    n = qnom.size
    N = rail.size
    Y = np.zeros((need.size, 2, BLOCK))
    tr = np.empty(N_TRIG)
    q = np.empty(n)
    v = np.empty(n)
    d1 = np.empty(n)
    d2 = np.empty(n)
    d3 = np.empty(n)
    d4 = np.empty(n)
    qs = np.empty(n)
    vs = np.empty(n)
    h = h_sample / substeps
    # samples are collected in a small buffer (BLOCK samples of every row, in L1 cache) and copied
    # out block by block, where their outputs are computed: rows of Q, QD and OUT are then written
    # in runs, not one strided store each
    buf = np.empty((3 * n + N_TRIG + 1, BLOCK))
    for k in range(k0, k1):
        kb = (k - k0) % BLOCK
        a0 = rail[k]
        for i in range(n):
            q[i] = qnom[i] + e[i]
            v[i] = e[n + i]
            buf[i, kb] = q[i]
            buf[n + i, kb] = v[i]
        if not accel(q, v, a0, c, d1, tr):
            return k
        for i in range(n):
            if not (math.isfinite(q[i]) and math.isfinite(v[i]) and math.isfinite(d1[i])):
                return k
        for i in range(n):
            buf[2 * n + i, kb] = d1[i]
        for i in range(N_TRIG):
            buf[3 * n + i, kb] = tr[i]
        buf[3 * n + N_TRIG, kb] = a0
        if kb == BLOCK - 1 or k == k1 - 1:
            _flush(buf, n, c, src, ofeed, need, any_point, Y, Q, QD, OUT, k - kb, kb + 1)
        if k == N - 1:
            continue
        da = rail[k + 1] - a0
        for s in range(substeps):
            aa = a0 + da * (s / substeps)
            am = a0 + da * ((s + 0.5) / substeps)
            ab = a0 + da * ((s + 1.0) / substeps)
            ok = True
            if s > 0:
                for i in range(n):
                    q[i] = qnom[i] + e[i]
                    v[i] = e[n + i]
                ok = accel(q, v, aa, c, d1, tr)
            # stage 2: state (q + h/2 v, v + h/2 d1); its velocity v2 is left in vs
            for i in range(n):
                qs[i] = q[i] + 0.5 * h * v[i]
                vs[i] = v[i] + 0.5 * h * d1[i]
            ok &= accel(qs, vs, am, c, d2, tr)
            for i in range(n):
                e[i] += h / 6.0 * (v[i] + 2.0 * vs[i])
            # stage 3: (q + h/2 v2, v + h/2 d2)
            for i in range(n):
                qs[i] = q[i] + 0.5 * h * vs[i]
                vs[i] = v[i] + 0.5 * h * d2[i]
            ok &= accel(qs, vs, am, c, d3, tr)
            for i in range(n):
                e[i] += h / 6.0 * (2.0 * vs[i])
            # stage 4: (q + h v3, v + h d3)
            for i in range(n):
                qs[i] = q[i] + h * vs[i]
                vs[i] = v[i] + h * d3[i]
            ok &= accel(qs, vs, ab, c, d4, tr)
            if not ok:
                return k
            for i in range(n):
                e[i] += h / 6.0 * vs[i]
                e[n + i] += h / 6.0 * (d1[i] + 2.0 * d2[i] + 2.0 * d3[i] + d4[i])
    return -1


def _rhs(t, e, c, qnom, rail, fs, out):
    """d/dt of the perturbation state e = (q - qnom, q') into out, with the rail linearly interpolated."""
    n = qnom.size
    N = rail.size
    x = t * fs
    k = int(math.floor(x))
    if k < 0:
        k = 0
    if k > N - 2:
        k = N - 2
    u = x - k
    a = rail[k] + (rail[k + 1] - rail[k]) * u
    q = np.empty(n)
    v = np.empty(n)
    for i in range(n):
        q[i] = qnom[i] + e[i]
        v[i] = e[n + i]
        out[i] = v[i]
    qdd = np.empty(n)
    ok = accel(q, v, a, c, qdd, np.empty(N_TRIG))
    for i in range(n):
        out[n + i] = qdd[i] if ok else np.nan
    return ok


def _outputs_pass(c, Q, QD, rail, src, ofeed, need, any_point,
                 OUT):
    """Response channels at every sample of given states Q, QD (n, N); -1 or the failing sample."""
    n = Q.shape[0]
    Y = np.zeros(n + 2 * need.size)
    tr = np.empty(N_TRIG)
    q = np.empty(n)
    v = np.empty(n)
    qdd = np.empty(n)
    for k in range(rail.size):
        for i in range(n):
            q[i] = Q[i, k]
            v[i] = QD[i, k]
        if not accel(q, v, rail[k], c, qdd, tr):
            return k
        _write_outputs(q, v, qdd, c, tr, rail[k], src, ofeed, need, any_point, Y, OUT, 0, k)
    return -1


def _energy_pass(p, Q, QD, out):
    """Mechanical energy [J] at every sample of states Q, QD (n, N) into out (N,)."""
    n = Q.shape[0]
    q = np.empty(n)
    v = np.empty(n)
    for k in range(Q.shape[1]):
        for i in range(n):
            q[i] = Q[i, k]
            v[i] = QD[i, k]
        out[k] = energy(q, v, p)


@njit(cache=True)
def lti_chunk(Phi, Ga, Gb, x, u, k0, k1, X):
    """x_{k+1} = Phi x_k + Ga u_k + Gb u_{k+1}; writes X[:, k] for k0 <= k < k1, advances x.

    Parameters
    ----------
    Phi : numpy.ndarray, shape (m, m)
        One-step transition matrix.
    Ga, Gb : numpy.ndarray, shape (m,)
        Input vectors of u_k and u_{k+1} (first-order hold).
    x : numpy.ndarray, shape (m,)
        State at sample k0 (advanced in place to sample k1).
    u : numpy.ndarray, shape (N,)
        Input samples [m/s^2].
    k0, k1 : int
        Samples written: k0 <= k < k1.
    X : numpy.ndarray, shape (m, N)
        States of the record (columns k0 .. k1-1 written).
    """
    m = x.size
    N = u.size
    y = np.empty(m)
    for k in range(k0, k1):
        for i in range(m):
            X[i, k] = x[i]
        if k == N - 1:
            continue
        uk = u[k]
        uk1 = u[k + 1]
        for i in range(m):
            s = Ga[i] * uk + Gb[i] * uk1
            for j in range(m):
                s += Phi[i, j] * x[j]
            y[i] = s
        for i in range(m):
            x[i] = y[i]
