"""Generate ``seatdyn/_generated/model{7,6}.py`` from the symbolic derivation.

Run ``python -m seatdyn.symbolic`` to regenerate (needs SymPy; the numeric path never
imports SymPy).  Each generated module holds two flavours of every function:

* scalar functions (``eom_terms``, ``energy``, ``point_kinematics``) that take 1-D arrays,
  use only ``math`` and write into caller-provided arrays, so that Numba can compile them
  for the time integrator;
* batched NumPy functions (``linear_matrices``, ``point_positions``, ``point_jacobians0``,
  ``elongations``) whose inputs may carry leading batch axes (``p`` of shape
  ``(..., n_params)``), used by the linear analyses and the parameter studies;
* the time integrator's fast path (:func:`_fast_path`): ``constants(p)`` evaluates every
  parameter-only subexpression once per run (natural spring lengths, sin/cos of the nominal
  angles, mass sums ...), ``accel(q, qd, a, c, qdd)`` returns q'' with the mass-matrix solve that
  the structure of M allows (found here with SymPy and asserted: the (xi, zeta) block is the
  total mass times the identity, theta_s is decoupled with a constant inertia, and the Schur
  complement of the angle block is a constant diagonal plus constant x cos(th_i - th_j)
  couplings, so only a 3x3 (4x4 with head) LDL^T remains), and ``point_accels`` computes the
  accelerations of the requested body points only (``point_accels_block``: the same code over a block
  of samples read in place, for the integrator's block-wise outputs).
"""
from __future__ import annotations

import datetime
import hashlib
import os
import textwrap
import zlib

import sympy as sp
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.pycode import PythonCodePrinter

from seatdyn.symbolic.model import ELEMENT_NAMES, PARAM_NAMES, POINT_NAMES, derive

HEADER = '''"""GENERATED — DO NOT EDIT.  Regenerate with:  python -m seatdyn.symbolic

{title}
Coordinates q (and rates qd), in order: {coords}.
Parameter vector p, in order: {params}.
Body points: {points}.
Elements: {elements}.
Derived by Lagrange's equations (Eq. 2) in seatdyn/symbolic/model.py; source hash {digest}.
"""
# ruff: noqa
import math

import numpy as np

COORDS = {coords_t}
PARAM_NAMES = {params_t}
POINTS = {points_t}
ELEMENTS = {elements_t}
N_DOF = {n}
N_PARAMS = {np_}
'''


class _Scalar(PythonCodePrinter):
    def _print_Symbol(self, s):
        return str(s)


class _Batched(NumPyPrinter):
    def __init__(self):
        super().__init__({"fully_qualified_modules": False, "allow_unknown_functions": False})
        self._module = "np"

    def _module_format(self, fqn, register=True):
        name = fqn.split(".")[-1]
        return "np." + name if fqn.startswith(("numpy", "math")) else fqn

    def _print_Symbol(self, s):
        return str(s)


def _emit(exprs, printer, indent="    "):
    """CSE a list of expressions; return (lines, printed outputs)."""
    repl, red = sp.cse(exprs, symbols=sp.numbered_symbols("x_"), optimizations="basic")
    lines = [f"{indent}{s} = {printer.doprint(e)}" for s, e in repl]
    return lines, [printer.doprint(e) for e in red]


def _unpack(names, src, batched):
    if batched:
        return [f"    {n} = {src}[..., {i}]" for i, n in enumerate(names)]
    return [f"    {n} = {src}[{i}]" for i, n in enumerate(names)]


def generate_module(head: bool) -> str:
    """Source text of the generated numeric module (``model7`` with the head, else ``model6``).

    Parameters
    ----------
    head : bool
        Derive the 7-DOF model with the head (True) or the 6-DOF headless model.

    Returns
    -------
    str
        Python source: the equations of motion, energy, point kinematics, linear matrices, point Jacobians.
    """
    d = derive(head)
    n = len(d.coords)
    q_names = [str(s) for s in d.q]
    qd_names = [str(s) for s in d.qd]
    sc, bt = _Scalar(), _Batched()
    out = []

    # -- eom_terms (scalar): M, f, P ------------------------------------------------------------
    exprs = list(d.M) + list(d.f) + list(d.P)
    lines, res = _emit(exprs, sc)
    body = _unpack(q_names, "q", False) + _unpack(qd_names, "qd", False) + _unpack(PARAM_NAMES, "p", False)
    body += lines
    for i in range(n):
        for j in range(n):
            body.append(f"    M[{i}, {j}] = {res[i * n + j]}")
    for i in range(n):
        body.append(f"    f[{i}] = {res[n * n + i]}")
    for i in range(n):
        body.append(f"    P[{i}] = {res[n * n + n + i]}")
    out.append(textwrap.dedent('''
    def eom_terms(q, qd, p, M, f, P):
        """Fill M (n, n), f (n,) and P (n,) of  M(q) q'' = f(q, q') + P(q) z''  (SI units)."""
    ''').strip("\n"))
    out += body + ["", ""]

    # -- energy (scalar) -----------------------------------------------------------------------
    lines, res = _emit([d.energy], sc)
    out.append('def energy(q, qd, p):\n    """Kinetic (rail at rest) plus potential energy [J]."""')
    out += _unpack(q_names, "q", False) + _unpack(qd_names, "qd", False) + _unpack(PARAM_NAMES, "p", False)
    out += lines + [f"    return {res[0]}", "", ""]

    # -- point_kinematics (scalar): positions, Jacobians, bias accelerations ---------------------
    exprs = []
    for name in POINT_NAMES:
        r = d.points[name]
        J = r.jacobian(d.q)
        bias = (J * d.qd).jacobian(d.q) * d.qd
        exprs += list(r) + list(J) + list(bias)
    lines, res = _emit(exprs, sc)
    out.append(textwrap.dedent('''
    def point_kinematics(q, qd, p, R, J, B):
        """Body points: positions R (n_pts, 2) [m] relative to the pivot (vertical without the rail),
        Jacobians J (n_pts, 2, n) = dR/dq and bias accelerations B (n_pts, 2) = (dJ/dt) qd, so that
        the acceleration relative to the rail is J qdd + B."""
    ''').strip("\n"))
    out += _unpack(q_names, "q", False) + _unpack(qd_names, "qd", False) + _unpack(PARAM_NAMES, "p", False)
    out += lines
    k = 0
    for ip, _name in enumerate(POINT_NAMES):
        for a in range(2):
            out.append(f"    R[{ip}, {a}] = {res[k]}")
            k += 1
        for a in range(2):
            for j in range(n):
                out.append(f"    J[{ip}, {a}, {j}] = {res[k]}")
                k += 1
        for a in range(2):
            out.append(f"    B[{ip}, {a}] = {res[k]}")
            k += 1
    out += ["", ""]

    # -- batched: linear matrices at the nominal posture ------------------------------------------
    at0 = {d.q[i]: d.q0[c] for i, c in enumerate(d.coords)}
    zero_rates = {s: 0 for s in d.qd}
    f0 = d.f.subs(zero_rates)
    K = -f0.jacobian(d.q)
    C = -d.f.jacobian(d.qd).subs(zero_rates)
    K0, C0 = K.subs(at0), C.subs(at0)
    M0, P0 = d.M.subs(at0), d.P.subs(at0)
    exprs = list(M0) + list(C0) + list(K0) + list(P0)
    lines, res = _emit(exprs, bt)
    out.append(textwrap.dedent('''
    def linear_matrices(p):
        """M, C, K (..., n, n) and P (..., n) of the linearization  M x'' + C x' + K x = P z''  (Eq. 9)
        about the nominal posture, for parameter vectors p (..., n_params)."""
        p = np.asarray(p, dtype=float)
        shape = p.shape[:-1]
        M = np.zeros(shape + (N_DOF, N_DOF))
        C = np.zeros(shape + (N_DOF, N_DOF))
        K = np.zeros(shape + (N_DOF, N_DOF))
        P = np.zeros(shape + (N_DOF,))
    ''').strip("\n"))
    out += _unpack(PARAM_NAMES, "p", True) + lines
    for m_i, Mname in enumerate(("M", "C", "K")):
        for i in range(n):
            for j in range(n):
                e = res[m_i * n * n + i * n + j]
                if e != "0":
                    out.append(f"    {Mname}[..., {i}, {j}] = {e}")
    for i in range(n):
        e = res[3 * n * n + i]
        if e != "0":
            out.append(f"    P[..., {i}] = {e}")
    out += ["    return M, C, K, P", "", ""]

    # -- batched: point positions and their Jacobians at the nominal posture ----------------------
    exprs = []
    for name in POINT_NAMES:
        exprs += list(d.points[name])
    lines, res = _emit(exprs, bt)
    out.append(textwrap.dedent('''
    def point_positions(q, p):
        """Positions (..., n_pts, 2) [m] of the body points for coordinates q (..., n)."""
        q = np.asarray(q, dtype=float)
        p = np.asarray(p, dtype=float)
        shape = np.broadcast_shapes(q.shape[:-1], p.shape[:-1])
        R = np.zeros(shape + (len(POINTS), 2))
    ''').strip("\n"))
    out += _unpack(q_names, "q", True) + _unpack(PARAM_NAMES, "p", True) + lines
    for k, e in enumerate(res):
        out.append(f"    R[..., {k // 2}, {k % 2}] = {e}")
    out += ["    return R", "", ""]

    exprs = []
    for name in POINT_NAMES:
        exprs += list(d.points[name].jacobian(d.q).subs(at0))
    lines, res = _emit(exprs, bt)
    out.append(textwrap.dedent('''
    def point_jacobians0(p):
        """Jacobians (..., n_pts, 2, n) of the body points at the nominal posture."""
        p = np.asarray(p, dtype=float)
        J = np.zeros(p.shape[:-1] + (len(POINTS), 2, N_DOF))
    ''').strip("\n"))
    out += _unpack(PARAM_NAMES, "p", True) + lines
    for k, e in enumerate(res):
        ip, rem = divmod(k, 2 * n)
        a, j = divmod(rem, n)
        if e != "0":
            out.append(f"    J[..., {ip}, {a}, {j}] = {e}")
    out += ["    return J", "", ""]

    exprs = [d.elongations[e] for e in ELEMENT_NAMES]
    lines, res = _emit(exprs, bt)
    out.append(textwrap.dedent('''
    def elongations(q, p):
        """Element elongations (..., n_elements) [m] (zero at the nominal posture)."""
        q = np.asarray(q, dtype=float)
        p = np.asarray(p, dtype=float)
        shape = np.broadcast_shapes(q.shape[:-1], p.shape[:-1])
        out = np.zeros(shape + (len(ELEMENTS),))
    ''').strip("\n"))
    out += _unpack(q_names, "q", True) + _unpack(PARAM_NAMES, "p", True) + lines
    for k, e in enumerate(res):
        out.append(f"    out[..., {k}] = {e}")
    out += ["    return out", "", ""]

    out += _fast_path(d)
    body = "\n".join(out)
    stamp = zlib.crc32(body.encode())
    out += ["", "#: checksum of this module's generated code (names the compiled kernels in numba's cache)",
            f"GENERATED_STAMP = {stamp}", ""]

    src_path = os.path.join(os.path.dirname(__file__), "model.py")
    with open(src_path, "rb") as fh:
        digest = hashlib.sha256(fh.read()).hexdigest()[:16]
    title = ("7-DOF seat-mannequin model with head." if head
             else "6-DOF headless seat-mannequin model (Sec. 3.2).")
    header = HEADER.format(title=title, coords=", ".join(d.coords), params=", ".join(PARAM_NAMES),
                           points=", ".join(POINT_NAMES), elements=", ".join(ELEMENT_NAMES),
                           digest=digest, coords_t=repr(tuple(d.coords)), params_t=repr(PARAM_NAMES),
                           points_t=repr(POINT_NAMES), elements_t=repr(ELEMENT_NAMES), n=n,
                           np_=len(PARAM_NAMES))
    _ = datetime  # the header carries no date so that regeneration is reproducible
    return header + "\n\n" + "\n".join(out)


def source_digest() -> str:
    """Hash of the symbolic model source, recorded in the generated modules' headers."""
    src_path = os.path.join(os.path.dirname(__file__), "model.py")
    with open(src_path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()[:16]


def write_all(folder: str | None = None) -> list[str]:
    """Derive both models and write the generated modules.

    Parameters
    ----------
    folder : str, optional
        Output folder; default the package's ``_generated/``.

    Returns
    -------
    list of str
        The paths written.
    """
    folder = folder or os.path.join(os.path.dirname(os.path.dirname(__file__)), "_generated")
    os.makedirs(folder, exist_ok=True)
    written = []
    init = os.path.join(folder, "__init__.py")
    with open(init, "w") as fh:
        fh.write('"""GENERATED — DO NOT EDIT.  Regenerate with:  python -m seatdyn.symbolic"""\n')
    for head, name in ((True, "model7.py"), (False, "model6.py")):
        path = os.path.join(folder, name)
        with open(path, "w") as fh:
            fh.write(generate_module(head))
        written.append(path)
    return written


# ---- the time integrator's fast path ------------------------------------------------------------
class _Hoister:
    """Replace the parameter-only subexpressions of expressions by symbols ``c_k``.

    A subexpression free of the dynamic symbols (q, q', q'', the rail acceleration) becomes one
    symbol; in a sum or product the parameter-only terms or factors are grouped into one symbol
    (``m2*l3*cos(th2)`` -> ``c_5*cos(th2)``).  ``order`` lists (symbol, expression) in creation
    order: the body of the generated ``constants(p)``.
    """

    def __init__(self, dynamic):
        self.dyn = set(dynamic)
        self.table = {}
        self.order = []

    def _sym(self, e):
        s = self.table.get(e)
        if s is None:
            s = sp.Symbol(f"c_{len(self.order)}")
            self.table[e] = s
            self.order.append((s, e))
        return s

    def __call__(self, e):
        if e.is_Number:
            return e
        if not (e.free_symbols & self.dyn):
            return self._sym(e)
        if e.is_Atom:
            return e
        if isinstance(e, (sp.Add, sp.Mul)):
            static = [a for a in e.args if not (a.free_symbols & self.dyn)]
            dynamic = [self(a) for a in e.args if a.free_symbols & self.dyn]
            if static and not all(a.is_Number for a in static):
                static = [self._sym(e.func(*static))]
            return e.func(*static, *dynamic)
        return e.func(*[self(a) for a in e.args])


_ARITH = ("ADD", "SUB", "MUL", "DIV", "NEG", "POW")


def _count(exprs) -> dict:
    """Operation counts of expressions (sympy ``count_ops``), by kind."""
    tot = {}
    for e in exprs:
        for k, v in sp.count_ops(e, visual=True).as_coefficients_dict().items():
            if k != 1:
                tot[str(k)] = tot.get(str(k), 0) + int(v)
    return dict(sorted(tot.items()))


def _mass_structure(d):
    """Split the coordinates by the structure of M(q), asserting it.

    Returns (T, R, D, m, Mqq): T the translations (xi, zeta) whose block is m * identity with a
    parameter-only m and no coupling between them; D the coordinates decoupled from all others
    with a parameter-only inertia (theta_s); R the rest (the body angles); Mqq the entries of M
    simplified.
    """
    M = d.M
    n = M.shape[0]
    dyn = set(d.q)
    Ms = sp.Matrix(n, n, lambda i, j: sp.trigsimp(sp.simplify(M[i, j])))
    T = [d.coords.index("xi"), d.coords.index("zeta")]
    m = Ms[T[0], T[0]]
    assert not (m.free_symbols & dyn) and sp.simplify(Ms[T[1], T[1]] - m) == 0 and Ms[T[0], T[1]] == 0, \
        "the (xi, zeta) block of M is not a constant times the identity"
    D = [i for i in range(n) if i not in T and all(Ms[i, j] == 0 for j in range(n) if j != i)]
    for i in D:
        assert not (Ms[i, i].free_symbols & dyn), f"decoupled coordinate {d.coords[i]} has a varying inertia"
    R = [i for i in range(n) if i not in T and i not in D]
    return T, R, D, m, Ms


def _fast_path(d) -> list:
    """Source lines of ``constants``, ``accel`` and ``point_accels`` (see the module docstring)."""
    n = len(d.coords)
    sc = _Scalar()
    a_sym = sp.Symbol("a")
    # Element lengths L(q) are computed first, by one block of code that ``natural_lengths`` repeats
    # verbatim, and the natural lengths L0 = L(q0) in f are replaced by symbols that ``constants``
    # fills by running that block at q0: the elongations L - L0 then vanish exactly (bit for bit) in
    # the nominal posture, which is thus an exact equilibrium of the integrator, as before.
    Lsym = {e: sp.Symbol(f"L_{e}") for e in ELEMENT_NAMES}
    L0sym = {e: sp.Symbol(f"L0_{e}") for e in ELEMENT_NAMES}
    f = d.f
    for e in ELEMENT_NAMES:
        f = f.subs(d.lengths[e] - d.elongations[e], L0sym[e])
    for e in ELEMENT_NAMES:
        f = f.subs(d.lengths[e], Lsym[e])
    dyn = set(d.q) | set(d.qd)
    left = [w for w in f.atoms(sp.Pow) if w.exp.is_Rational and w.exp.q == 2 and (w.free_symbols & dyn)]
    assert not left, f"square roots left in f after substituting the element lengths: {left[:2]}"
    hoist = _Hoister(list(d.q) + list(d.qd) + list(d.qdd) + [a_sym] + list(Lsym.values()))
    T, R, D, m, Ms = _mass_structure(d)
    k = len(R)
    # sin/cos of the angles, computed once at the top of accel (and of natural_lengths)
    trig = {}
    for sq in d.q:
        if str(sq) not in ("xi", "zeta"):
            trig[sp.sin(sq)] = sp.Symbol(f"sin_{sq}")
            trig[sp.cos(sq)] = sp.Symbol(f"cos_{sq}")
    lrep, lred = sp.cse([hoist(d.lengths[e]).xreplace(trig) for e in ELEMENT_NAMES],
                        symbols=sp.numbered_symbols("w_"), optimizations="basic")
    len_stmts = list(lrep) + [(Lsym[e], x) for e, x in zip(ELEMENT_NAMES, lred)]

    # -- accel: q'' of M q'' = f + P a -----------------------------------------------------------
    inv_m = hoist(1 / m)
    inv_D = [hoist(1 / Ms[i, i]) for i in D]
    Bt = [[hoist(Ms[t, r]) for r in R] for t in T]  # coupling of the translations with the angles
    S = {}
    for ia in range(k):
        for ib in range(ia, k):
            ra, rb = R[ia], R[ib]
            e = Ms[ra, rb] - sum(Ms[ra, t] * Ms[t, rb] for t in T) / m
            S[ia, ib] = hoist(sp.expand_trig(sp.trigsimp(sp.together(e))))
    rhs = [hoist(f[i] + d.P[i] * a_sym) for i in range(n)]
    named = ([(sp.Symbol(f"r{i}"), rhs[i]) for i in range(n)]
             + [(sp.Symbol(f"B{it}_{ia}"), Bt[it][ia]) for it in range(len(T)) for ia in range(k)]
             + [(sp.Symbol(f"S{ia}_{ib}"), S[ia, ib]) for (ia, ib) in S])
    repl, red = sp.cse([e.xreplace(trig) for _, e in named], symbols=sp.numbered_symbols("x_"),
                       optimizations="basic")
    stmts = list(repl) + [(s, e) for (s, _), e in zip(named, red)]
    trig_lines = []
    for sq in d.q:
        if sp.sin(sq) in trig:
            trig_lines += [f"    sin_{sq} = math.sin({sq})", f"    cos_{sq} = math.cos({sq})"]
    ops = _count([sp.sin(sq) for sq in d.q if sp.sin(sq) in trig] + [sp.cos(sq) for sq in d.q if sp.cos(sq) in trig])
    # Schur complement of the translation block, LDL^T of it, back substitution
    r = [sp.Symbol(f"r{i}") for i in range(n)]
    B = [[sp.Symbol(f"B{it}_{ia}") for ia in range(k)] for it in range(len(T))]
    Ssym = {key: sp.Symbol(f"S{key[0]}_{key[1]}") for key in S}
    s_ = [sp.Symbol(f"s{ia}") for ia in range(k)]
    for ia in range(k):
        stmts.append((s_[ia], r[R[ia]] - inv_m * sum(B[it][ia] * r[T[it]] for it in range(len(T)))))
    solve = []  # (symbol, expr, check_positive)
    L, U, dd, ee = {}, {}, {}, {}
    for j in range(k):
        dd[j] = sp.Symbol(f"d{j}")
        ee[j] = sp.Symbol(f"e{j}")
        solve.append((dd[j], Ssym[j, j] - sum(U[j, l] * L[j, l] for l in range(j)), True))
        solve.append((ee[j], 1 / dd[j], False))
        for i in range(j + 1, k):
            U[i, j] = sp.Symbol(f"u{i}_{j}")
            L[i, j] = sp.Symbol(f"L{i}_{j}")
            solve.append((U[i, j], Ssym[j, i] - sum(U[i, l] * L[j, l] for l in range(j)), False))
            solve.append((L[i, j], U[i, j] * ee[j], False))
    y = [sp.Symbol(f"y{i}") for i in range(k)]
    for i in range(k):
        solve.append((y[i], s_[i] - sum(L[i, l] * y[l] for l in range(i)), False))
    x = [sp.Symbol(f"qdd{i}") for i in range(n)]
    for i in reversed(range(k)):
        solve.append((x[R[i]], y[i] * ee[i] - sum(L[l, i] * x[R[l]] for l in range(i + 1, k)), False))
    for it, t in enumerate(T):
        solve.append((x[t], inv_m * (r[t] - sum(B[it][ia] * x[R[ia]] for ia in range(k))), False))
    for i, dix in enumerate(D):
        solve.append((x[dix], inv_D[i] * r[dix], False))
    for kk, v in _count([e for _, e in len_stmts + stmts] + [e for _, e, _c in solve]).items():
        ops[kk] = ops.get(kk, 0) + v
    ops = dict(sorted(ops.items()))

    q_names = [str(s) for s in d.q]
    qd_names = [str(s) for s in d.qd]
    qdd_names = [str(s) for s in d.qdd]

    def used_c(exprs):
        used = set()
        for e in exprs:
            used |= {s for s in e.free_symbols if s.name.startswith("c_")}
        return sorted(used, key=lambda s: int(s.name[2:]))

    acc = [textwrap.dedent('''
    def accel(q, qd, a, c, qdd, tr):
        """q'' (into qdd (n,)) of  M(q) q'' = f(q, q') + P(q) a  for the rail acceleration a [m/s^2], with
        c = constants(p); the sines and cosines of the angles (ANGLES order) are left in tr (N_TRIG,)
        for ``point_accels``.  The solve uses the structure of M: the (xi, zeta) block is the total mass
        times the identity (eliminated by its Schur complement), theta_s is decoupled, and the Schur
        complement of the body angles is factored by an unrolled LDL^T.  Returns False (qdd undefined)
        if a pivot is not positive, i.e. M(q) is not positive definite."""
    ''').strip("\n")]
    acc += _unpack(q_names, "q", False) + _unpack(qd_names, "qd", False)
    acc += [f"    {s} = c[{s.name[2:]}]" for s in used_c([e for _, e in len_stmts + stmts] + [e for _, e, _c in solve])]
    len_lines = trig_lines + [f"    {s} = {sc.doprint(e)}" for s, e in len_stmts]
    acc += len_lines
    angles = [sq for sq in d.q if sp.sin(sq) in trig]
    for ia, sq in enumerate(angles):
        acc += [f"    tr[{2 * ia}] = sin_{sq}", f"    tr[{2 * ia + 1}] = cos_{sq}"]
    for s, e in stmts:
        acc.append(f"    {s} = {sc.doprint(e)}")
    for s, e, check in solve:
        target = f"qdd[{s.name[3:]}]" if s.name.startswith("qdd") else str(s)
        acc.append(f"    {target} = {sc.doprint(e).replace('qdd', 'QDD_')}")
        if check:
            acc += [f"    if not {s} > 0.0:", "        return False"]
    acc += ["    return True", "", ""]
    acc = [ln.replace("QDD_", "qdd_") for ln in acc]
    # the back substitution reads solved entries: keep them in locals, store at the end
    fixed = []
    for ln in acc:
        if ln.startswith("    qdd[") and "] = " in ln:
            idx = ln[8:ln.index("]")]
            fixed.append(f"    qdd_{idx} = {ln.split('] = ', 1)[1]}")
        else:
            fixed.append(ln)
    ret = fixed.index("    return True")
    fixed[ret:ret] = [f"    qdd[{i}] = qdd_{i}" for i in range(n)]
    acc = fixed

    # -- point_accels: J qdd + (dJ/dt) qd of the requested body points ------------------------------
    trig = {}
    for s in d.q:
        if str(s) in ("xi", "zeta"):
            continue
        trig[sp.sin(s)] = sp.Symbol(f"sin_{s}")
        trig[sp.cos(s)] = sp.Symbol(f"cos_{s}")
    blocks = []
    for name in POINT_NAMES:
        rpt = d.points[name]
        J = rpt.jacobian(d.q)
        bias = (J * d.qd).jacobian(d.q) * d.qd
        accs = [hoist(sp.expand((J * d.qdd + bias)[c_])).xreplace(trig) for c_ in range(2)]
        blocks.append(accs)
    pts = [textwrap.dedent('''
    def point_accels(q, qd, qdd, c, tr, need, A):
        """Accelerations relative to the rail A[ip] = J(q) q'' + (dJ/dt) q' (x, z) [m/s^2] of the body
        points with need[ip] != 0 (POINTS order; the other rows of A (n_pts, 2) are left as they are),
        with c = constants(p) and tr the sines and cosines that ``accel`` left at the same q."""
    ''').strip("\n")]
    pts += _unpack(q_names, "q", False) + _unpack(qd_names, "qd", False) + _unpack(qdd_names, "qdd", False)
    pts += [f"    {s} = c[{s.name[2:]}]" for s in used_c([e for b in blocks for e in b])]
    for ia, sq in enumerate(angles):
        pts += [f"    sin_{sq} = tr[{2 * ia}]", f"    cos_{sq} = tr[{2 * ia + 1}]"]
    for ip, b in enumerate(blocks):
        rp, rd = sp.cse(b, symbols=sp.numbered_symbols(f"y{ip}_"), optimizations="basic")
        pts.append(f"    if need[{ip}]:")
        pts += [f"        {s} = {sc.doprint(e)}" for s, e in rp]
        pts += [f"        A[{ip}, {c_}] = {sc.doprint(rd[c_])}" for c_ in range(2)]
    pts += ["", ""]
    # the same over a block of samples held in the rows of buf (one column per sample): read in place,
    # not copied per sample into q, q', q'' arrays; the same arithmetic, so the same results to the bit
    rows = {nm: i for i, nm in enumerate(q_names + qd_names + qdd_names)}
    for ia, sq in enumerate(angles):
        rows[f"sin_{sq}"] = 3 * n + 2 * ia
        rows[f"cos_{sq}"] = 3 * n + 2 * ia + 1
    blk = [textwrap.dedent('''
    def point_accels_block(buf, c, need, A, m):
        """``point_accels`` for the m samples in the columns of buf (rows: q (n), q' (n), q'' (n), then
        the sines and cosines of ``accel`` (N_TRIG)) into A[ip, :, :m] (n_pts, 2, m or more) [m/s^2],
        for the body points with need[ip] != 0."""
    ''').strip("\n")]
    blk += [f"    {s} = c[{s.name[2:]}]" for s in used_c([e for b in blocks for e in b])]
    blk += [f"    need{ip} = need[{ip}] != 0" for ip in range(len(blocks))]
    blk += ["    for b in range(m):"]
    blk += [f"        {nm} = buf[{i}, b]" for nm, i in rows.items()]
    for ip, b in enumerate(blocks):
        rp, rd = sp.cse(b, symbols=sp.numbered_symbols(f"y{ip}_"), optimizations="basic")
        blk.append(f"        if need{ip}:")
        blk += [f"            {s} = {sc.doprint(e)}" for s, e in rp]
        blk += [f"            A[{ip}, {c_}, b] = {sc.doprint(rd[c_])}" for c_ in range(2)]
    blk += ["", ""]
    pts += blk

    # -- natural_lengths(q, c) and constants(p) -------------------------------------------------------
    nat = [textwrap.dedent('''
    def natural_lengths(q, c):
        """Element lengths (ELEMENTS order) [m] at coordinates q, by the very code of ``accel``."""
    ''').strip("\n")]
    nat += _unpack(q_names, "q", False)
    nat += [f"    {s} = c[{s.name[2:]}]" for s in used_c([e for _, e in len_stmts])]
    nat += len_lines + ["    return " + ", ".join(str(Lsym[e]) for e in ELEMENT_NAMES), "", ""]
    nc = len(hoist.order)
    L0set = set(L0sym.values())
    first = [(i, e) for i, (_, e) in enumerate(hoist.order) if not (e.free_symbols & L0set)]
    second = [(i, e) for i, (_, e) in enumerate(hoist.order) if e.free_symbols & L0set]
    con = [f"N_CONST = {nc}",
           f"ANGLES = {tuple(str(sq) for sq in angles)!r}",
           f"N_TRIG = {2 * len(angles)}",
           "#: operation counts of one ``accel`` call (sympy count_ops: arithmetic ADD SUB MUL DIV NEG POW,",
           "#: and each function call)",
           f"ACCEL_OPS = {ops!r}", "", "",
           textwrap.dedent('''
    def constants(p):
        """The parameter-only subexpressions c (N_CONST,) of ``accel`` and ``point_accels`` for a parameter
        vector p (n_params,): computed once per run instead of in every evaluation."""
    ''').strip("\n")]
    con += _unpack(PARAM_NAMES, "p", False)
    con.append("    c = np.empty(N_CONST)")
    for part, prefix in ((first, "x_"), (second, "z_")):
        if not part:
            continue
        rp, rd = sp.cse([e for _, e in part], symbols=sp.numbered_symbols(prefix), optimizations="basic")
        con += [f"    {s} = {sc.doprint(e)}" for s, e in rp]
        con += [f"    c[{i}] = {sc.doprint(e)}" for (i, _), e in zip(part, rd)]
        if part is first:
            q0 = ", ".join(str(d.q0[cn]) for cn in d.coords)
            con.append(f"    {', '.join(str(L0sym[e]) for e in ELEMENT_NAMES)} = natural_lengths(np.array([{q0}]), c)")
    con += ["    return c", "", ""]
    return con + nat + acc + pts
