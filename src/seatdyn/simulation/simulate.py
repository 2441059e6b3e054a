"""Time simulation under a prescribed rail acceleration: nonlinear (RK4, adaptive) and linear.

Nonlinear model
    The equations of motion of the derivation (Eq. 3 with the full geometry and the tanh
    joint friction of Eq. 4), ``M(q) q'' = f(q, q') + P(q) z''``, as generated in
    :mod:`seatdyn._generated` (``accel``: the mass-matrix solve that M's structure allows, with
    the parameter-only subexpressions computed once per run by ``constants``).  The integrator
    loops run compiled with numba (:mod:`seatdyn.simulation.kernels`).

Rail acceleration between samples
    The rail is given as samples ``z''_k`` at ``t_k = k / fs``.  Between samples it is
    **linearly interpolated** (a first-order hold): RK4 integrates at the sample rate (or
    ``substeps`` times finer) and takes its half-step values on that line; the adaptive solver
    and the linear reference see the same piecewise-linear signal.  All three methods thus
    solve the same initial-value problem, and their differences are integration error and,
    for ``"linear"``, the nonlinearity.

Methods
-------
    ``"rk4"``       classical fixed-step Runge-Kutta (the paper's scheme, Sec. 2.1), step
                    ``1 / (fs * substeps)``; error O(h^4).
    ``"adaptive"``  :func:`scipy.integrate.solve_ivp` (DOP853) on the compiled right-hand side,
                    ``rtol``/``atol`` on the perturbation state, dense output at the samples.
    ``"linear"``    the linearized model ``M x'' + C x' + K x = P z''`` (Eq. 9) discretized
                    exactly for the piecewise-linear input (:func:`simulate_linear`); fast
                    for long records, and the reference the nonlinear runs are compared with.

Outputs
-------
    Response channels use the names and meanings of :mod:`seatdyn.model.linear` (and so of
    :func:`seatdyn.frf`): coordinate accelerations ``xi``, ``zeta``, ``theta1`` ... ``theta_s`` relative to the
    rail, and body-point accelerations ``<point>_x``, ``<point>_z`` (relative to the rail) and
    ``<point>_z_abs`` (absolute vertical, + z'').  In the nonlinear runs a point acceleration
    is ``J(q) q'' + (dJ/dt) q'`` from the generated ``point_accels`` (computed only for the points
    an asked-for channel needs); its small-motion limit is ``LinearModel.outputs``.

RK4 step and stiffness
    RK4 is explicit: a step is refused (``ParameterError`` naming the ``substeps`` needed) when
    |R(s h)| > 1 for a pole s of the linearized model.  The adjusted presets have a fast real
    pole near -4000 rad/s (hip friction T2 = 4043 N m s/rad), so one step per sample needs
    fs above about 1450 Hz; at the paper's 2048 Hz, s h = -1.96 is stable but not yet in the
    asymptotic O(h^4) range, which ``substeps`` reaches.

Modules
    This module holds :func:`simulate` (RK4 and adaptive) and :func:`mechanical_energy`; the
    exact linear recursion is :mod:`seatdyn.simulation.lti`, the checked inputs (posture, rail,
    initial states, budget) :mod:`seatdyn.simulation.inputs`, the range of validity
    :mod:`seatdyn.simulation.validity` — all re-exported here.

Why numba
    The generated code is plain scalar Python (``math`` functions, array stores), which numba
    compiles unchanged: the one generated file serves NumPy users and the kernel, nothing is
    built at install time and no C compiler is needed (generated C or Cython would add a build
    step per regeneration and a toolchain on every user's machine for the same machine code).
    Measured (``benchmarks/bench_simulate.py``): about 0.75 us per RK4 step with its four
    right-hand sides on this machine; the first call in a fresh environment compiles the kernels
    of the model in use (a few seconds), later processes load them from numba's on-disk cache.
"""
from __future__ import annotations


import numpy as np
from seatdyn.errors import FitError, ParameterError, check_choice, check_range
from seatdyn.model.linear import COORD_RESPONSE, generated_module, linearize, response_names
from seatdyn.model.numeric import nominal_coordinates
from seatdyn.model.params import Params, to_vector
from seatdyn.simulation import buffers
from seatdyn.simulation import kernels as _k
from seatdyn.simulation.inputs import CHUNK_SAMPLES, check_initial, check_rail, check_simulation_budget
from seatdyn.simulation.lti import foh_discretization, simulate_linear
from seatdyn.simulation.response import TimeResponse, response_unit
from seatdyn.simulation.validity import VALID_ROTATION_DEG, VALID_TRANSLATION_M, validity_warnings

__all__ = ["METHODS", "TimeResponse", "simulate", "simulate_linear", "nominal_coordinates",
           "mechanical_energy", "response_unit", "foh_discretization", "check_simulation_budget",
           "validity_warnings", "VALID_TRANSLATION_M", "VALID_ROTATION_DEG"]

#: integration methods of :func:`simulate`
METHODS = ("rk4", "adaptive", "linear")


# ---- helpers ------------------------------------------------------------------------------------
def _output_spec(head: bool, names):
    """Validated names and the kernel's description of each channel."""
    mod = generated_module(head)
    valid = response_names(head)
    names = valid if names is None else tuple([names] if isinstance(names, str) else names)
    bad = [nm for nm in names if nm not in valid]
    if bad:
        raise ParameterError(f"unknown output {bad[0]!r}; valid outputs: {', '.join(valid)}")
    coord_of = {COORD_RESPONSE[c]: i for i, c in enumerate(mod.COORDS)}
    from seatdyn.model.linear import POINT_RESPONSE

    point_of = {pre: mod.POINTS.index(pt) for pt, pre in POINT_RESPONSE.items()}
    kind, idx, comp, feed = [], [], [], []
    for nm in names:
        if nm in coord_of:
            kind.append(0), idx.append(coord_of[nm]), comp.append(0), feed.append(0.0)
            continue
        for suffix, c, d in (("_z_abs", 1, 1.0), ("_x", 0, 0.0), ("_z", 1, 0.0)):
            if nm.endswith(suffix):
                kind.append(1), idx.append(point_of[nm[: -len(suffix)]]), comp.append(c), feed.append(d)
                break
    # the kernel's channel j is Y[src[j]] + feed[j] z'' with Y = (q'' (n), point accelerations (n_pts, 2))
    n = len(mod.COORDS)
    need = np.zeros(len(mod.POINTS), dtype=np.int64)  # body points whose accelerations are computed
    src = []
    for kd, ip, c in zip(kind, idx, comp):
        if kd == 1:
            need[ip] = 1
        src.append(ip if kd == 0 else n + 2 * ip + c)
    spec = (np.array(src, dtype=np.int64), np.array(feed, dtype=float), need, bool(need.any()))
    return names, spec


def _labels(head: bool):
    return tuple(COORD_RESPONSE[c] for c in generated_module(head).COORDS)


def _rk4_growth(z):
    """|R(z)| of classical RK4, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24."""
    return np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)


def _check_rk4_step(params: Params, h: float, fs: float, substeps: int) -> None:
    """ParameterError if RK4 with step h is unstable for a pole of the linearized model.

    The adjusted presets have a fast real pole (about -4000 rad/s, hip friction T2 with the
    torso inertia), which bounds the step: |R(s h)| <= 1 needs h < 2.785 / 4000 s, i.e. fs
    above about 1450 Hz with one step per sample.
    """
    from seatdyn.analysis.modal import state_matrices

    A, _ = state_matrices(linearize(params))
    s = np.linalg.eigvals(A)
    s = s[(s.real < 0) & (np.abs(s) * h > 1e-6)]
    if s.size == 0 or np.all(_rk4_growth(s * h) <= 1.0):
        return
    need = substeps
    while np.any(_rk4_growth(s * h * substeps / need) > 1.0) and need < 1 << 20:
        need *= 2
    fastest = float(np.max(np.abs(s)))
    raise ParameterError(
        f"substeps = {substeps} [-] is not allowed at fs = {fs:.6g} Hz: the RK4 step {h:.4g} s is unstable for "
        f"the linearized pole of {fastest:.4g} rad/s; use substeps >= {need} (or a higher fs, or method "
        "'adaptive')")


# ---- public API ---------------------------------------------------------------------------------
def simulate(params: Params, rail, fs: float, *, method: str = "rk4", q0=None, qd0=None, outputs=None,
             substeps: int = 1, rtol: float = 1e-8, atol: float = 1e-12, progress=None) -> TimeResponse:
    """Simulate the model under the rail acceleration ``rail`` sampled at ``fs``.

    Parameters
    ----------
    params : Params
        Model (7-DOF with head or 6-DOF headless, by ``params.head``).
    rail : array_like (n_samples,)
        Rail acceleration z'' [m/s^2] at t_k = k / fs; linearly interpolated in between.
    fs : float
        Sample rate [Hz].
    method : {"rk4", "adaptive", "linear"}
        See the module docstring.
    q0, qd0 : array_like (n_dof,), optional
        Initial coordinates [m, rad] (absolute, as ``TimeResponse.q``) and rates [m/s, rad/s];
        default the nominal posture at rest.
    outputs : sequence of str, optional
        Response channels to compute (default: all, see :func:`seatdyn.model.linear.response_names`).
    substeps : int
        RK4 steps per sample interval (``rk4`` only; >= 1).
    rtol, atol : float
        Tolerances of the adaptive solver on the perturbation state (q - q_nominal [m, rad], q'
        [m/s, rad/s]); ``adaptive`` only.
    progress : callable(done, total), optional
        Called with the number of samples done, between chunks of ``CHUNK_SAMPLES``.

    Returns
    -------
    TimeResponse

    Raises
    ------
    ParameterError  bad arguments (unknown output names, bad shapes ...)
    FitError        the solution stopped being finite, or M(q) lost positive definiteness
    """
    check_choice("method", method, METHODS)
    if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
        raise ParameterError(f"substeps = {substeps!r} [-] is not allowed: an integer >= 1")
    substeps = int(substeps)
    if method != "rk4" and substeps != 1:
        raise ParameterError(f"substeps = {substeps} [-] is only allowed with method 'rk4'")
    rail, fs = check_rail(rail, fs)
    if method == "linear":
        model = linearize(params)
        qnom = nominal_coordinates(params)
        n = qnom.size
        x0 = check_initial("q0", q0, qnom, n, "m, rad") - qnom
        xd0 = check_initial("qd0", qd0, np.zeros(n), n, "m/s, rad/s")
        return simulate_linear(model, rail, fs, x0=x0, xd0=xd0, outputs=outputs, progress=progress)
    rtol = check_range("rtol", rtol, "-", 0.0, None, lo_open=True)
    atol = check_range("atol", atol, "m, rad", 0.0, None, lo_open=True)
    ks = _k.model_kernels(7 if params.head else 6)
    c = ks.module.constants(to_vector(params))
    qnom = nominal_coordinates(params)
    n = qnom.size
    e = np.concatenate([check_initial("q0", q0, qnom, n, "m, rad") - qnom,
                        check_initial("qd0", qd0, np.zeros(n), n, "m/s, rad/s")])
    names, ospec = _output_spec(params.head, outputs)
    N = rail.size
    check_simulation_budget(N, len(names), n, method=method, substeps=substeps)
    h = 1.0 / fs
    if method == "rk4":
        _check_rk4_step(params, h / substeps, fs, substeps)
    # large arrays from recycled memory (buffers.py: no kernel zero-fill on every run)
    Q = buffers.empty((n, N))
    QD = buffers.empty((n, N))
    OUT = buffers.empty((len(names), N))
    if method == "rk4":
        for k0 in range(0, N, CHUNK_SAMPLES):
            k1 = min(N, k0 + CHUNK_SAMPLES)
            bad = ks.rk4_chunk(c, qnom, e, rail, h, substeps, k0, k1, *ospec, Q, QD, OUT)
            if bad >= 0:
                raise FitError(f"simulation failed at t = {bad / fs:.6g} s: the solution is not finite or M(q) "
                               "is not positive definite (excitation too large for the step? try more substeps)")
            if progress is not None:
                progress(k1, N)
        # one evaluation per sample (the output's, shared with the first stage of its step), then three
        # more stages in the first substep and four in each further one
        nfev = N + (N - 1) * (4 * substeps - 1)
    else:
        nfev = _adaptive(ks, c, qnom, e, rail, fs, rtol, atol, Q, QD, progress)
        bad = ks.outputs_pass(c, Q, QD, rail, *ospec, OUT)
        if bad >= 0:
            raise FitError(f"simulation failed at t = {bad / fs:.6g} s: M(q) is not positive definite")
    t = np.arange(N) / fs
    for a in (Q, QD, OUT):  # ours alone: read-only in place (a recycled array is a view, not copied)
        a.setflags(write=False)
    return TimeResponse(t=t, rail=rail.copy(), q=Q, qd=QD, outputs=OUT, output_names=names,
                        dof_labels=_labels(params.head), q_nominal=qnom, fs=fs, method=method,
                        substeps=substeps, nfev=int(nfev))


def _adaptive(ks, c, qnom, e, rail, fs, rtol, atol, Q, QD, progress) -> int:
    """DOP853 over chunks of samples with dense output at the samples; returns the evaluations."""
    from scipy.integrate import solve_ivp

    n = qnom.size
    N = rail.size

    def fun(t, y):
        out = np.empty(2 * n)
        ks.rhs(t, y, c, qnom, rail, fs, out)
        return out

    y = e.copy()
    nfev = 0
    Q[:, 0] = qnom + y[:n]
    QD[:, 0] = y[n:]
    for k0 in range(0, N - 1, CHUNK_SAMPLES):
        k1 = min(N - 1, k0 + CHUNK_SAMPLES)
        t_eval = np.arange(k0, k1 + 1) / fs
        sol = solve_ivp(fun, (t_eval[0], t_eval[-1]), y, method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol)
        nfev += sol.nfev
        if sol.status != 0 or not np.all(np.isfinite(sol.y)):
            raise FitError(f"adaptive solver failed between t = {t_eval[0]:.6g} and {t_eval[-1]:.6g} s: "
                           f"{sol.message}")
        Q[:, k0 + 1:k1 + 1] = qnom[:, None] + sol.y[:n, 1:]
        QD[:, k0 + 1:k1 + 1] = sol.y[n:, 1:]
        y = sol.y[:, -1].copy()
        if progress is not None:
            progress(k1 + 1, N)
    return nfev


def mechanical_energy(params: Params, q, qd):
    """Kinetic (rail at rest) plus potential energy [J] of states.

    States q, qd (n_dof, n_samples) give an array (n_samples,); one state (n_dof,) gives a float.

    From the same Lagrangian as the equations of motion (generated ``energy``).

    Parameters
    ----------
    params : Params
        The model.
    q : array_like, shape (n_dof,) or (n_dof, n_samples)
        Coordinates [m, rad] (absolute, as ``TimeResponse.q``).
    qd : array_like, same shape as q
        Rates [m/s, rad/s].

    Returns
    -------
    float or numpy.ndarray, shape (n_samples,)
        Energy [J].

    Raises
    ------
    ParameterError
        Shapes that do not fit the model.
    """
    Q = np.atleast_2d(np.asarray(q, dtype=float).T).T
    QD = np.atleast_2d(np.asarray(qd, dtype=float).T).T
    n = params.n_dof
    if Q.shape[0] != n or QD.shape != Q.shape:
        raise ParameterError(f"q, qd: shapes {np.shape(q)} and {np.shape(qd)} are not allowed: (n_dof={n}, ...)")
    Q = np.ascontiguousarray(Q)
    QD = np.ascontiguousarray(QD)
    out = np.empty(Q.shape[1])
    ks = _k.model_kernels(7 if params.head else 6)
    p = to_vector(params)
    ks.energy_pass(p, Q, QD, out)
    return out if np.ndim(q) > 1 else float(out[0])
