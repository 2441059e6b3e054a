"""The performance targets of issue 13, each beside a named baseline measured in the same run.

Rows (medians; ``thread CPU`` is ``time.thread_time`` of the measuring thread, robust to other
load on the machine, ``wall`` is ``time.perf_counter``):

1. the paper's nonlinear run (``mannequin-headless-adjusted``, 64 s at 2048 Hz, 131,072 samples,
   0.006 g rms 1-50 Hz, seed 0), RK4, one output channel ``hip_z_abs``, in-process; peers on the
   same compiled (numba) right-hand side: ``scipy.integrate.odeint`` (LSODA) and ``solve_ivp``
   (RK45, DOP853), rtol 1e-8, atol 1e-10.  The peers run on the first ``--peer-seconds`` (8 s) of
   the rail and are scaled to 64 s (cost per simulated second is stationary for this input;
   ``--full`` runs them over all 64 s).  Each method's error is the largest coordinate deviation
   from a fine-step reference (RK4 with 16 substeps, h = 1/32768 s) on the same rail, relative to
   the largest excursion.  Right-hand-side evaluations as counted by each solver (RK4: 4 per step,
   the first shared with the sample's outputs);
2. the same with all default output channels, against one channel;
3. the linear path on the same 64 s record: ``simulate(method="linear")`` (exact first-order-hold
   recursion) against python-control ``forced_response`` and ``scipy.signal.lsim`` on the same
   state-space model (their deviation from ours relative to the largest excursion);
4. modes + damped modes + a 2000-point ``hip_z_abs`` FRF (modal form) in-process, on a free core
   and with the other core busy (a spinning process), against the same analysis with the direct
   per-frequency solve (``frf``) and a per-frequency Python loop;
5. Monte Carlo 10^4 samples x (modes + 500-point FRF) on 2 threads (``benchmarks/bench_study.py``'s
   case) against its single-model loop (200 samples, scaled);
6. ``seatdyn modes PRESET`` as a whole process against ``python -c "import numpy"``;
7. ``seatdyn --help`` and ``seatdyn modes --help`` against ``python -c pass``, each run by the real
   interpreter (``sys.executable``, not a pyenv shim) as ``-m seatdyn`` and as the console script;
8. the first-ever simulate (numba cold compile, empty cache) against a later process (cache);
9. ``seatdyn reproduce`` cold (empty numba cache) and warm (``--no-reproduce`` skips it);
10. with ``--dask``: the 10^6-sample Monte Carlo on a 2-worker ``LocalCluster`` against one process
    (``benchmarks/scaling.py``'s case), with the workers' peak memory.

Rows 1 and 2 are measured call by call interleaved.  Row 2 also shows the all-channel run with
its output memory not recycled: at 34.6 MB the output array is above glibc's largest mmap
threshold, so without ``seatdyn.simulation.buffers`` every run would map it anew and the kernel
would zero-fill it (the one-channel run's smaller arrays come back from malloc's free lists).

Run:  python benchmarks/bench_targets.py [--full] [--no-reproduce] [--dask] [--repeats N]
"""
from __future__ import annotations

import argparse
import compileall
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.join(os.path.dirname(HERE), "src")
if SRC not in sys.path:  # benchmark this checkout, not an installed copy
    sys.path.insert(0, SRC)
PRESET = "mannequin-headless-adjusted"
DURATION, FS, RMS, BAND, SEED = 64.0, 2048.0, 0.006 * 9.80665, (1.0, 50.0), 0  # Sec. 5
RTOL, ATOL = 1e-8, 1e-10  # peers' tolerances [-], [m, rad]


def _env(extra=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.update(extra or {})
    return env


def _worker(kind, *args, env=None, timeout=900):
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", kind, *map(str, args)]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_env(env), timeout=timeout)
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    tail = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else f"exit code {proc.returncode}"
    return {"skipped": tail}


def _timed(fn, repeats):
    """(median wall, median thread CPU) of repeats calls after one warm-up; the last result."""
    return _timed_together([fn], repeats)[0]


def _timed_together(fns, repeats):
    """[(median wall, median thread CPU, last result)] of each fn, the calls interleaved round by round."""
    last = [fn() for fn in fns]
    walls, cpus = [[] for _ in fns], [[] for _ in fns]
    for _ in range(repeats):
        for i, fn in enumerate(fns):
            w0, c0 = time.perf_counter(), time.thread_time()
            last[i] = fn()
            cpus[i].append(time.thread_time() - c0)
            walls[i].append(time.perf_counter() - w0)
    return [(statistics.median(w), statistics.median(c), r) for w, c, r in zip(walls, cpus, last)]


def _rail(seconds):
    import numpy as np

    from seatdyn.signals.excitation import band_limited_random

    x = band_limited_random(DURATION, FS, RMS, rng=np.random.default_rng(SEED), band=BAND)
    return x[: int(round(seconds * FS))]


# ---- workers --------------------------------------------------------------------------------------
def w_nonlinear(peer_seconds, repeats):
    import numpy as np
    from scipy.integrate import odeint, solve_ivp

    from seatdyn.model.linear import response_names
    from seatdyn.model.params import load_preset, to_vector
    from seatdyn.simulation import kernels
    from seatdyn.simulation.simulate import nominal_coordinates, simulate

    p = load_preset(PRESET)
    rail = _rail(DURATION)
    out = {}
    # one channel, all channels, and all channels with the output memory not recycled, interleaved
    # call by call (so that a drift in the host's speed moves all three alike)
    from seatdyn.simulation import buffers

    def fresh():
        buffers.release()  # the kept mappings are dropped: this run maps and zero-fills anew
        return simulate(p, rail, FS)
    (wall, cpu, r), (awall, acpu, _), (fwall, fcpu, _) = _timed_together(
        [lambda: simulate(p, rail, FS, outputs=["hip_z_abs"]), lambda: simulate(p, rail, FS), fresh], repeats)
    out["rk4_one"] = {"wall_s": wall, "cpu_s": cpu, "nfev": r.nfev, "steps": rail.size - 1}
    n_out = len(response_names(p.head))
    out["rk4_all"] = {"wall_s": awall, "cpu_s": acpu, "n_outputs": n_out, "fresh_output_wall_s": fwall,
                      "fresh_output_cpu_s": fcpu, "output_mb": 8e-6 * n_out * rail.size}
    wall, cpu, r = _timed(lambda: simulate(p, rail, FS, method="linear", outputs=["hip_z_abs"]), repeats)
    out["linear_ours"] = {"wall_s": wall, "cpu_s": cpu}

    # peers on the first peer_seconds, the compiled right-hand side of the kernels
    short = rail[: int(round(peer_seconds * FS))]
    t = np.arange(short.size) / FS
    ks = kernels.model_kernels(6)
    c = ks.module.constants(to_vector(p))
    qnom = nominal_coordinates(p)
    n = qnom.size
    ref = simulate(p, short, FS, substeps=16, outputs=[])
    scale = float(np.max(np.abs(ref.displacement)))

    def err(q):
        return float(np.max(np.abs(q - ref.q)) / scale)

    mine = simulate(p, short, FS, outputs=["hip_z_abs"])
    out["rk4_error"] = err(mine.q)
    count = [0]

    def f_ivp(tt, y):
        count[0] += 1
        o = np.empty(2 * n)
        ks.rhs(tt, y, c, qnom, short, FS, o)
        return o

    y0 = np.zeros(2 * n)
    f_ivp(0.0, y0)
    peers = {}
    c0, w0 = time.thread_time(), time.perf_counter()
    y, info = odeint(lambda y, tt: f_ivp(tt, y), y0, t, rtol=RTOL, atol=ATOL, full_output=True, mxstep=10**7)
    peers["odeint_lsoda"] = {"cpu_s": time.thread_time() - c0, "wall_s": time.perf_counter() - w0,
                             "nfev": int(info["nfe"][-1]), "error": err(qnom[:, None] + y[:, :n].T)}
    for method in ("RK45", "DOP853"):
        count[0] = 0
        c0, w0 = time.thread_time(), time.perf_counter()
        sol = solve_ivp(f_ivp, (0.0, t[-1]), y0, method=method, t_eval=t, rtol=RTOL, atol=ATOL)
        peers[f"solve_ivp_{method.lower()}"] = {"cpu_s": time.thread_time() - c0, "wall_s": time.perf_counter() - w0,
                                                "nfev": int(sol.nfev), "error": err(qnom[:, None] + sol.y[:n])}
    for v in peers.values():
        v["simulated_s"] = float(peer_seconds)
        v["cpu_64s"] = v["cpu_s"] * DURATION / peer_seconds
        v["wall_64s"] = v["wall_s"] * DURATION / peer_seconds
    out["peers"] = peers
    ops = dict(ks.module.ACCEL_OPS)
    arith = sum(v for k, v in ops.items() if k in ("ADD", "SUB", "MUL", "DIV", "NEG", "POW"))
    out["accel_ops"] = ops
    out["accel_flops"] = arith
    out["accel_functions"] = sum(v for k, v in ops.items() if k not in ("ADD", "SUB", "MUL", "DIV", "NEG", "POW"))
    # per step: 4 accel calls + the RK4 combinations (3 stage states of 2n entries at 3 flops,
    # the 2n-entry update at about 4 flops per stage term): about 40 n flops
    out["step_flops"] = 4 * arith + 40 * n

    # the linear path against python-control and scipy.signal on the same state-space model
    from scipy import signal

    from seatdyn.analysis.modal import state_matrices
    from seatdyn.model.linear import linearize

    lm = linearize(p)
    A, B = state_matrices(lm)
    lin = simulate(p, rail, FS, method="linear", outputs=[])
    X = np.vstack([lin.displacement, lin.qd])
    tt = np.arange(rail.size) / FS
    xs = float(np.max(np.abs(X[:n])))
    C = np.eye(2 * n)
    D = np.zeros((2 * n, 1))
    sys_ss = signal.lti(A, B[:, None], C, D)
    c0, w0 = time.thread_time(), time.perf_counter()
    _, _, xl = signal.lsim(sys_ss, rail, tt, interp=True)
    out["lsim"] = {"cpu_s": time.thread_time() - c0, "wall_s": time.perf_counter() - w0,
                   "deviation": float(np.max(np.abs(xl.T[:n] - X[:n])) / xs)}
    try:
        import control
    except ImportError as exc:
        out["control"] = {"skipped": f"python-control does not import ({exc}); pip install '.[bench]'"}
    else:
        css = control.ss(A, B[:, None], C, D)
        c0, w0 = time.thread_time(), time.perf_counter()
        res = control.forced_response(css, tt, rail)
        out["control"] = {"cpu_s": time.thread_time() - c0, "wall_s": time.perf_counter() - w0,
                          "deviation": float(np.max(np.abs(np.asarray(res.states)[:n] - X[:n])) / xs)}
    return out


def w_linear(repeats, busy):
    import numpy as np

    from seatdyn.analysis.frf import frf, frf_modal
    from seatdyn.analysis.modal import damped_modes, undamped_modes
    from seatdyn.model.linear import linearize
    from seatdyn.model.params import load_preset

    params = load_preset("mannequin-headless-baseline")
    freq = np.linspace(0.1, 25.0, 2000)

    def modal():
        lm = linearize(params)
        undamped_modes(lm)
        damped_modes(lm)
        return frf_modal(lm, freq, ["hip_z_abs"])

    def direct():
        lm = linearize(params)
        undamped_modes(lm)
        damped_modes(lm)
        return frf(lm, freq, ["hip_z_abs"])

    def loop():
        lm = linearize(params)
        np.linalg.eig(np.linalg.solve(lm.M, lm.K))
        c, d = lm.output("hip_z_abs")
        out = np.empty(freq.size, complex)
        for i, f in enumerate(freq):
            w = 2 * np.pi * f
            x = np.linalg.solve(lm.K - w * w * lm.M + 1j * w * lm.C, lm.P)
            out[i] = -w * w * (c @ x) + d
        return out

    spinner = None
    if busy:
        spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
        time.sleep(0.3)
    try:
        res = {"modal": _timed(modal, repeats)[:2], "direct": _timed(direct, max(20, repeats // 5))[:2],
               "loop": _timed(loop, 10)[:2]}
    finally:
        if spinner is not None:
            spinner.kill()
            spinner.wait()
    h1, h2 = modal().response("hip_z_abs"), loop()
    res["agreement"] = float(np.max(np.abs(h1 - h2)) / np.max(np.abs(h2)))
    return res


def w_study(repeats):
    import importlib.util

    import numpy as np

    from seatdyn.model.params import load_preset

    spec = importlib.util.spec_from_file_location("bench_study", os.path.join(HERE, "bench_study.py"))
    bs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bs)
    base = load_preset("mannequin-headless-baseline")
    bs._batched(base, 1)
    walls, cpus = [], []
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        res = bs._batched(base, 1)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    wall, cpu = statistics.median(walls), statistics.median(cpus)
    k = 200
    w0 = time.perf_counter()
    bs._loop(base, res.factors[:k])
    t_loop = (time.perf_counter() - w0) * bs.N_SAMPLES / k
    return {"wall_s": wall, "cpu_s": cpu, "loop_scaled_s": t_loop, "n": bs.N_SAMPLES, "workers": bs.WORKERS,
            "n_freq": int(np.size(bs.FREQ))}


def w_dask(chunk):
    """The 10^6-sample Monte Carlo on a 2-worker LocalCluster against one process (benchmarks/scaling.py)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("scaling", os.path.join(HERE, "scaling.py"))
    sc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sc)
    return sc.s_dask(int(chunk))


def w_first_simulate():
    w0 = time.perf_counter()
    import numpy as np

    from seatdyn.model.params import load_preset
    from seatdyn.simulation.simulate import simulate

    p = load_preset(PRESET)
    w1, c1 = time.perf_counter(), time.process_time()
    simulate(p, np.zeros(16), FS, outputs=["hip_z_abs"])
    return {"import_s": w1 - w0, "first_call_s": time.perf_counter() - w1, "first_call_cpu_s": time.process_time() - c1}


WORKERS = {"nonlinear": w_nonlinear, "linear": w_linear, "study": w_study, "first": w_first_simulate, "dask": w_dask}


# ---- process timings --------------------------------------------------------------------------------
def _process_median(cmd, n, env=None):
    """(median wall, median CPU = user + sys) of n runs of a process [s]."""
    walls, cpus = [], []
    for _ in range(n):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        w0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env=_env(env))
        walls.append(time.perf_counter() - w0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def _load():
    try:
        return os.getloadavg()[0]
    except OSError:  # pragma: no cover
        return float("nan")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="run the slow peers over the whole 64 s")
    ap.add_argument("--peer-seconds", type=float, default=8.0, help="record length of the slow peers [s]")
    ap.add_argument("--repeats", type=int, default=5, help="repeats of the in-process measurements")
    ap.add_argument("--no-reproduce", action="store_true", help="skip the seatdyn reproduce rows")
    ap.add_argument("--dask", action="store_true", help="also the 10^6-sample Dask Monte Carlo (a few minutes)")
    ap.add_argument("--worker", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.worker:
        kind, *args = a.worker
        conv = [float(x) if "." in x else int(x) for x in args]
        print("RESULT " + json.dumps(WORKERS[kind](*conv)))
        return {}
    compileall.compile_dir(os.path.join(SRC, "seatdyn"), quiet=1)  # as installed: byte-code present
    load0 = _load()
    peer_s = DURATION if a.full else a.peer_seconds
    R = {"load_before": load0, "cores": os.cpu_count()}
    py = sys.executable
    R["nonlinear"] = _worker("nonlinear", float(peer_s), a.repeats)
    R["linear_free"] = _worker("linear", max(50, 40 * a.repeats), 0)
    R["linear_busy"] = _worker("linear", max(50, 40 * a.repeats), 1)
    R["study"] = _worker("study", max(3, a.repeats // 2 + 1))
    R["modes_process"] = _process_median([py, "-m", "seatdyn", "modes", "mannequin-headless-baseline", "--json"], 7)
    R["numpy_floor"] = _process_median([py, "-c", "import numpy"], 7)
    # the real interpreter (sys.executable; a pyenv shim in front of `python` costs extra), and the
    # console script run by that interpreter directly when it is installed beside it
    R["interpreter"] = py
    R["help"] = _process_median([py, "-m", "seatdyn", "--help"], 11)
    R["cmd_help"] = _process_median([py, "-m", "seatdyn", "modes", "--help"], 11)
    script = os.path.join(os.path.dirname(py), "seatdyn")
    if os.path.isfile(script):
        R["script_help"] = _process_median([py, script, "--help"], 11)
        R["script_cmd_help"] = _process_median([py, script, "modes", "--help"], 11)
    R["python_floor"] = _process_median([py, "-c", "pass"], 11)
    with tempfile.TemporaryDirectory() as cache:
        R["first_cold"] = _worker("first", env={"NUMBA_CACHE_DIR": cache})
        R["first_cached"] = _worker("first", env={"NUMBA_CACHE_DIR": cache})
        if not a.no_reproduce:
            with tempfile.TemporaryDirectory() as rep:
                cmd = [py, "-m", "seatdyn", "reproduce", "--out", os.path.join(rep, "r"), "--force"]
                R["reproduce_cold"] = _process_median(cmd, 1, env={"NUMBA_CACHE_DIR": os.path.join(cache, "rep")})
                R["reproduce_warm"] = _process_median(cmd, 1, env={"NUMBA_CACHE_DIR": os.path.join(cache, "rep")})
    if a.dask:
        R["dask"] = _worker("dask", 20000, timeout=3600)
    R["load_after"] = _load()
    _print(R, peer_s, a.full)
    return R


def _print(R, peer_s, full):
    # (what, wall, cpu, unit, baseline name, baseline wall, baseline cpu, target, limit on wall [unit])
    rows = []
    nan = float("nan")
    nl = R["nonlinear"]
    if "skipped" not in nl:
        one, allc, pe = nl["rk4_one"], nl["rk4_all"], nl["peers"]["odeint_lsoda"]
        rows.append(("64 s RK4 run, 1 channel", one["wall_s"], one["cpu_s"], "s", "odeint LSODA, numba RHS",
                     pe["wall_64s"], pe["cpu_64s"], "<= 0.10 s; >= 40x", 0.10))
        rows.append((f"same, all {allc['n_outputs']} default channels", allc["wall_s"], allc["cpu_s"], "s",
                     "1 channel", one["wall_s"], one["cpu_s"], "<= 1.10 x 1 channel",
                     (1.10 * one["wall_s"], 1.10 * one["cpu_s"])))
        if "fresh_output_cpu_s" in allc:
            rows.append(("  same, output memory not recycled", allc["fresh_output_wall_s"], allc["fresh_output_cpu_s"],
                         "s", f"(its {allc['output_mb']:.1f} MB mapped anew)", nan, nan, "", None))
    lf, lb = R["linear_free"], R["linear_busy"]
    if "skipped" not in lf:
        rows.append(("modes+damped+2000-pt FRF (modal form)", lf["modal"][0] * 1e3, lf["modal"][1] * 1e3, "ms",
                     "same, direct-solve frf", lf["direct"][0] * 1e3, lf["direct"][1] * 1e3, "<= 1 ms", 1.0))
        rows.append(("  per-frequency Python loop", lf["loop"][0] * 1e3, lf["loop"][1] * 1e3, "ms", "", nan, nan,
                     "", None))
    if "skipped" not in lb and "skipped" not in lf:
        rows.append(("  same, other core busy", lb["modal"][0] * 1e3, lb["modal"][1] * 1e3, "ms", "free core",
                     lf["modal"][0] * 1e3, lf["modal"][1] * 1e3, "<= 1.2 ms", 1.2))
    st = R["study"]
    if "skipped" not in st:
        rows.append((f"Monte Carlo {st['n']} x (modes+{st['n_freq']}-pt FRF)", st["wall_s"], st["cpu_s"], "s",
                     "single-model loop (scaled)", st["loop_scaled_s"], nan,
                     f"<= 0.25 s, {st['workers']} threads", 0.25))
    rows.append(("seatdyn modes PRESET (process)", *R["modes_process"], "s", "python -c 'import numpy'",
                 *R["numpy_floor"], "<= 0.15 s", 0.15))
    rows.append(("python -m seatdyn --help (process)", *R["help"], "s", "python -c pass", *R["python_floor"],
                 "<= 0.05 s", 0.05))
    rows.append(("python -m seatdyn modes --help", *R["cmd_help"], "s", "python -c pass", *R["python_floor"],
                 "<= 0.05 s", 0.05))
    if "script_help" in R:
        rows.append(("seatdyn --help (console script)", *R["script_help"], "s", "python -c pass",
                     *R["python_floor"], "<= 0.05 s", 0.05))
        rows.append(("seatdyn modes --help (console script)", *R["script_cmd_help"], "s", "python -c pass",
                     *R["python_floor"], "<= 0.05 s", 0.05))
    fc, fw = R["first_cold"], R["first_cached"]
    if "skipped" not in fc and "skipped" not in fw:
        rows.append(("first-ever simulate (cold compile)", fc["first_call_s"], fc["first_call_cpu_s"], "s",
                     "cached (next process)", fw["first_call_s"], fw["first_call_cpu_s"], "<= 4 s", 4.0))
    dk = R.get("dask")
    if dk and "skipped" not in dk and "failed" not in dk:
        rows.append((f"Dask MC {dk['samples']:.0e}, 2 workers", dk["dask_s"], nan, "s", "one process, 1 thread",
                     dk["one_process_s"], nan, "a speed-up; < 2 GB/worker", None))
    if "reproduce_cold" in R:
        rows.append(("seatdyn reproduce, warm", *R["reproduce_warm"], "s", "cold (empty numba cache)",
                     *R["reproduce_cold"], "<= 6 s (cold <= 15 s)", 6.0))
    print(f"issue 13 targets — {R['cores']} cores, load average {R['load_before']:.1f} before, "
          f"{R['load_after']:.1f} after.  Medians; wall = elapsed, CPU = CPU time of the measured thread or "
          "process (less sensitive to other load); ratio = baseline / measured (CPU where measured)")
    hdr = (f"{'what':<38} {'wall':>9} {'CPU':>9}    {'baseline':<27} {'wall':>9} {'CPU':>9} {'ratio':>7}  "
           f"{'target':<22} met (wall/CPU)")
    print(hdr)
    print("-" * len(hdr))

    def f(x):
        return f"{'':>9}" if x != x else f"{x:9.3f}"

    for what, w, c, u, bname, bw, bc, target, lim in rows:
        ratio = (bc / c) if (bc == bc and c == c and c > 0) else (bw / w if bw == bw else nan)
        rs = "" if ratio != ratio else f"{ratio:6.2f}x"
        lw, lc = lim if isinstance(lim, tuple) else (lim, lim)
        met = "" if lim is None else f"{'yes' if w <= lw else 'no'}/{'yes' if c == c and c <= lc else 'no'}"
        print(f"{what:<38} {f(w)} {f(c)} {u:<2} {bname:<27} {f(bw)} {f(bc)} {rs:>7}  {target:<22} {met}")
    if "reproduce_cold" in R:
        print(f"seatdyn reproduce cold: {R['reproduce_cold'][0]:.1f} s wall (target <= 15 s)")
    print(f"process rows run the interpreter {R['interpreter']} directly (no pyenv shim); the console script "
          "rows run its `seatdyn` script with it")
    if dk and "dask_s" in dk:
        print(f"Dask: {dk['samples']:,} samples in chunks of {dk['chunk']:,}: {dk['dask_s']:.1f} s vs one process "
              f"{dk['one_process_s']:.1f} s (speed-up {dk['speedup']:.2f}x); worker peak RSS "
              f"{', '.join(f'{m:.0f}' for m in dk['worker_peak_rss_mb'])} MB")
    if "skipped" not in nl:
        print(f"\nRK4 and its peers on {peer_s:g} s of the same rail (peers scaled to 64 s"
              f"{'' if full else '; --full runs them in full'}), error = largest coordinate deviation from RK4 "
              "with 16 substeps / largest excursion:")
        one = nl["rk4_one"]
        print(f"  {'method':<26} {'CPU 64 s':>9} {'ratio':>7} {'nfev (64 s)':>12} {'error':>9}")
        print(f"  {'seatdyn RK4, h = 1/fs':<26} {one['cpu_s']:9.3f} {1.0:6.1f}x {one['nfev']:>12,} "
              f"{nl['rk4_error']:9.1e}")
        for k, v in nl["peers"].items():
            print(f"  {k + ' (numba RHS)':<26} {v['cpu_64s']:9.2f} {v['cpu_64s'] / one['cpu_s']:6.0f}x "
                  f"{int(v['nfev'] * DURATION / v['simulated_s']):>12,} {v['error']:9.1e}")
        gflops = one["steps"] * nl["step_flops"] / one["cpu_s"] / 1e9
        print(f"  one right-hand side (generated accel): {nl['accel_flops']} arithmetic operations + "
              f"{nl['accel_functions']} function calls {nl['accel_ops']}; an RK4 step ~{nl['step_flops']} flops "
              f"-> {gflops:.2f} GFLOP/s (functions not counted)")
        print("linear path, 64 s: seatdyn exact FOH {:.3f} s CPU".format(nl["linear_ours"]["cpu_s"]), end="")
        for k in ("control", "lsim"):
            v = nl[k]
            if "skipped" in v:
                print(f"; {k}: skipped ({v['skipped']})", end="")
            else:
                name = "python-control forced_response" if k == "control" else "scipy.signal.lsim"
                print(f"; {name} {v['cpu_s']:.3f} s ({v['cpu_s'] / nl['linear_ours']['cpu_s']:.0f}x), "
                      f"deviation {v['deviation']:.1e}", end="")
        print()
    if "skipped" not in lf:
        print(f"linear analysis: modal and loop FRF agree to {lf['agreement']:.1e} (relative)")
    for k, v in R.items():
        if isinstance(v, dict) and "skipped" in v:
            print(f"{k}: skipped — {v['skipped']}")


if __name__ == "__main__":
    main()
