"""The compiled RK4 path (structured mass-matrix solve, hoisted constants, outputs on demand) against
the generic path it replaced, evaluated independently in plain Python."""
import math

import numpy as np
import pytest

from seatdyn.model.linear import generated_module
from seatdyn.model.params import load_preset, to_vector
from seatdyn.signals.excitation import band_limited_random
from seatdyn.simulation.simulate import nominal_coordinates, simulate

FS = 2048.0
#: the new solve reorders the arithmetic of the old one, it does not change it: after 2048 RK4 steps
#: the two trajectories agree to rounding
RTOL_REORDERED = 1e-12


def _generic_accel(mod, q, qd, p, a):
    """q'' of M q'' = f + P a with the generated dense M and a generic Cholesky (the former kernel)."""
    n = q.size
    M = np.empty((n, n))
    f = np.empty(n)
    P = np.empty(n)
    mod.eom_terms(q, qd, p, M, f, P)
    L = np.zeros((n, n))
    for j in range(n):
        s = M[j, j] - sum(L[j, k] ** 2 for k in range(j))
        L[j, j] = math.sqrt(s)
        for i in range(j + 1, n):
            L[i, j] = (M[i, j] - sum(L[i, k] * L[j, k] for k in range(j))) / L[j, j]
    rhs = f + P * a
    y = np.empty(n)
    for i in range(n):
        y[i] = (rhs[i] - sum(L[i, k] * y[k] for k in range(i))) / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        x[i] = (y[i] - sum(L[k, i] * x[k] for k in range(i + 1, n))) / L[i, i]
    return x


def _reference_rk4(params, rail, q0):
    """Classical RK4 at h = 1/fs, the rail linear between samples; states (n, N)."""
    mod = generated_module(params.head)
    p = to_vector(params)
    n = mod.N_DOF
    h = 1.0 / FS
    q, v = q0.copy(), np.zeros(n)
    Q = np.empty((n, rail.size))
    for k in range(rail.size):
        Q[:, k] = q
        if k == rail.size - 1:
            break
        a0, a1 = rail[k], rail[k + 1]
        am = 0.5 * (a0 + a1)
        d1 = _generic_accel(mod, q, v, p, a0)
        q2, v2 = q + 0.5 * h * v, v + 0.5 * h * d1
        d2 = _generic_accel(mod, q2, v2, p, am)
        q3, v3 = q + 0.5 * h * v2, v + 0.5 * h * d2
        d3 = _generic_accel(mod, q3, v3, p, am)
        q4, v4 = q + h * v3, v + h * d3
        d4 = _generic_accel(mod, q4, v4, p, a1)
        q = q + h / 6.0 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + h / 6.0 * (d1 + 2 * d2 + 2 * d3 + d4)
    return Q


@pytest.mark.parametrize("name", ["mannequin", "mannequin-headless-adjusted"])
def test_structured_solve_agrees_with_generic_rk4(name):
    params = load_preset(name)
    rail = band_limited_random(1.0, FS, 0.5, rng=np.random.default_rng(7))
    qnom = nominal_coordinates(params)
    q0 = qnom + 0.01 * np.linspace(-1, 1, qnom.size)
    ref = _reference_rk4(params, rail, q0)
    r = simulate(params, rail, FS, q0=q0, outputs=[])
    scale = np.max(np.abs(ref - qnom[:, None]))
    err = np.max(np.abs(r.q - ref)) / scale
    assert err < RTOL_REORDERED, err


def test_rk4_counts_its_right_hand_side_evaluations():
    """Four stages per step; the first stage of each step is the evaluation the sample's outputs use."""
    params = load_preset("mannequin-headless-adjusted")
    rail = np.zeros(100)
    for substeps in (1, 3):
        r = simulate(params, rail, 4096.0, substeps=substeps, outputs=["hip_z_abs"])
        assert r.nfev == 4 * substeps * (rail.size - 1) + 1


def test_outputs_only_for_the_channels_asked():
    """A run asking for a subset of channels gives those channels bit for bit as in a full run."""
    params = load_preset("mannequin")
    rail = band_limited_random(0.25, FS, 2.0, rng=np.random.default_rng(8))
    full = simulate(params, rail, FS)
    some = ["knee_z_abs", "theta2", "head_x"]
    part = simulate(params, rail, FS, outputs=some)
    for i, nm in enumerate(some):
        assert np.array_equal(part.outputs[i], full.outputs[full.output_names.index(nm)])


@pytest.mark.parametrize("name", ["mannequin", "mannequin-headless-adjusted"])
def test_block_outputs_equal_the_per_sample_point_accelerations(name):
    """RK4 evaluates the body-point accelerations of a block of samples at once
    (``point_accels_block``); from the stored states, the per-sample ``point_accels`` (the
    adaptive method's output pass) gives every channel of the same run bit for bit."""
    from seatdyn.simulation import kernels
    from seatdyn.simulation.simulate import _output_spec

    params = load_preset(name)
    rail = band_limited_random(0.5, FS, 2.0, rng=np.random.default_rng(9))
    r = simulate(params, rail, FS)  # 1024 samples: 16 full blocks and a partial one
    ks = kernels.model_kernels(7 if params.head else 6)
    c = ks.module.constants(to_vector(params))
    names, spec = _output_spec(params.head, None)
    assert names == r.output_names
    out = np.empty_like(r.outputs)
    assert ks.outputs_pass(c, r.q, r.qd, rail, *spec, out) < 0
    assert np.array_equal(out, r.outputs)
