"""Benchmark: time per allocation of flightopt's active-set solvers (readable NumPy and compiled)
against Python-callable QP solvers, on the thesis's F-18 cases, the ADMIRE trajectory and a
scaling sweep in the number of actuators.

``run(quick)`` returns a Markdown section for ``flightopt bench``. Every solver gets the same
per-sample problem (the rate-limited box the reference trajectory visits), C-contiguous arrays
and explicitly set tolerances; its answer is compared with the readable reference
(``flightopt.allocation.wls_alloc``). Ratios are to the fastest non-flightopt solver measured in
the same run and to ``daqp.solve`` called directly.
"""

import contextlib
import gc
import os
import time
import warnings
from functools import partial

import numpy as np

from flightopt.allocation import compiled, mls_alloc, simulate_allocation, sls_alloc, wls_alloc
from flightopt.allocation.problem import default_gamma
from flightopt.data import load_admire, load_f18

# the readable NumPy engine (the public functions default to the compiled one)
np_wls, np_sls, np_mls = (partial(f, engine="numpy") for f in (wls_alloc, sls_alloc, mls_alloc))

TOLERANCES = {
    "daqp": "DAQP defaults (exact active set)", "quadprog": "exact (Goldfarb-Idnani)",
    "proxqp": "eps_abs 1e-9, eps_rel 0", "osqp": "eps_abs = eps_rel = 1e-9, polish",
    "clarabel": "tol_gap_abs/rel, tol_feas 1e-10", "highs": "primal/dual feasibility 1e-10",
    "bvls": "tol 1e-12, max_iter 1000, status checked", "cvxpy": "CLARABEL, tol 1e-10",
    "casadi": "plugin defaults",
}


class Case:
    """One trajectory: B, weights, gamma, per-sample boxes and the reference solution."""

    def __init__(self, name, B, V, plim, rlim, T, Wu, samples):
        self.name, self.B, self.Wu = name, np.ascontiguousarray(B), np.ascontiguousarray(Wu)
        k, m = B.shape
        self.k, self.m = k, m
        self.Wv, self.ud = np.eye(k), np.zeros(m)
        self.V = np.ascontiguousarray(V[:, :samples])
        self.gamma = default_gamma(self.B, self.Wv, self.Wu)
        self.H = np.ascontiguousarray(2 * (Wu.T @ Wu + self.gamma * B.T @ B))
        tr = simulate_allocation(B, self.V, plim, rlim, T, method="wls", Wu=Wu,
                                 engine="numpy")
        # per-sample inputs are made once, as lists of contiguous vectors, so that no solver's
        # timed call includes the indexing of a 2-D array
        self.Lo, self.Hi = np.ascontiguousarray(tr.umin.T), np.ascontiguousarray(tr.umax.T)
        self.lo, self.hi = list(self.Lo), list(self.Hi)
        self.u_ref, self.W_ref = np.ascontiguousarray(tr.u.T), np.ascontiguousarray(tr.W.T)
        self.u_init, self.W_init = tr.u_init, tr.W_init
        self.plim, self.rlim, self.T = plim, rlim, T
        self.f = [np.ascontiguousarray(-2 * self.gamma * B.T @ self.V[:, n])
                  for n in range(self.V.shape[1])]
        self.v = [np.ascontiguousarray(self.V[:, n]) for n in range(self.V.shape[1])]

    @property
    def N(self):
        return self.V.shape[1]

    def start(self, n):
        return (self.u_init, self.W_init) if n == 0 else (self.u_ref[n - 1], self.W_ref[n - 1])


def thesis_cases(samples=None):
    f18, adm = load_f18(), load_admire()
    N = samples or f18.v.shape[1]
    wu2 = np.diag([10.0, 10, 1, 1, 1, 1, 1, 1])
    return [
        Case("F-18 case 1 (T1 = 0.25 s, Wu = I)", f18.B, f18.v, f18.plim, f18.rlim, f18.T["T1"],
             np.eye(8), N),
        Case("F-18 case 2 (T1, Wu = diag(10,10,1,...))", f18.B, f18.v, f18.plim, f18.rlim,
             f18.T["T1"], wu2, N),
        Case("F-18 case 3 (T2 = 0.04 s, rate-limited)", f18.B, f18.v, f18.plim, f18.rlim,
             f18.T["T2"], np.eye(8), N),
        Case("ADMIRE trajectory (T = 0.02 s)", adm.B, adm.v, adm.plim, adm.rlim, adm.T["T"],
             np.eye(4), samples * 4 if samples else adm.v.shape[1]),
    ]


# --- solvers: make(case) returns solve(n) -> u -------------------------------------------------

def _flightopt_numpy(case):
    def solve(n):
        u0, W0 = case.start(n)
        return np_wls(case.B, case.v[n], case.lo[n], case.hi[n], Wu=case.Wu, u0=u0, W0=W0).u
    return solve


def _flightopt_compiled_api(case):
    def solve(n):
        u0, W0 = case.start(n)
        return compiled.wls_alloc(case.B, case.v[n], case.lo[n], case.hi[n], Wu=case.Wu, u0=u0,
                                  W0=W0).u
    return solve


def _solver_calls(solver, v, lo, hi, starts):
    """solve(n): ``solver.solve`` of sample n from the start ``starts[n]`` (all lists)."""
    def solve(n):
        u0, W0 = starts[n]
        return solver.solve(v[n], lo[n], hi[n], u0, W0).u
    return solve


def _solver_next_calls(solver, v, lo, hi, start):
    """solve(n): ``solver.solve_next`` of sample n, hot-started from the solver's own previous
    answer (sample 0 from ``start``)."""
    u0, W0 = start

    def solve(n):
        if n == 0:
            return solver.solve(v[0], lo[0], hi[0], u0, W0).u
        return solver.solve_next(v[n], lo[n], hi[n]).u
    return solve


def _flightopt_compiled_solver(case):
    return _solver_calls(compiled.WlsSolver(case.B, Wu=case.Wu), case.v, case.lo, case.hi,
                         [case.start(n) for n in range(case.N)])


def _flightopt_compiled_next(case):
    return _solver_next_calls(compiled.WlsSolver(case.B, Wu=case.Wu), case.v, case.lo, case.hi,
                              case.start(0))


def _daqp(case):
    import daqp
    A = np.zeros((0, case.m))
    sense = np.zeros(case.m, dtype=np.int32)

    def solve(n):
        x, _, flag, _ = daqp.solve(case.H, case.f[n], A, case.hi[n], case.lo[n], sense)
        if flag != 1:
            raise RuntimeError(f"daqp exitflag {flag}")
        return x
    return solve


def _qpsolvers(name, **settings):
    def make(case):
        import qpsolvers
        import scipy.sparse as sp
        P = sp.csc_matrix(case.H) if name in ("clarabel", "highs", "osqp") else case.H

        def solve(n):
            x = qpsolvers.solve_qp(P, case.f[n], lb=case.lo[n], ub=case.hi[n], solver=name,
                                   **settings)
            if x is None:
                raise RuntimeError(f"qpsolvers/{name} found no solution")
            return x
        return solve
    return make


def _quadprog(case):
    import quadprog
    C = np.ascontiguousarray(np.hstack([np.eye(case.m), -np.eye(case.m)]))
    b = [np.ascontiguousarray(np.concatenate([case.lo[n], -case.hi[n]])) for n in range(case.N)]
    a = [-f for f in case.f]

    def solve(n):
        return quadprog.solve_qp(case.H, a[n], C, b[n])[0]
    return solve


def _proxqp(case):
    import proxsuite
    qp = proxsuite.proxqp.dense.QP(case.m, 0, 0, True)
    qp.settings.eps_abs, qp.settings.eps_rel = 1e-9, 0.0
    qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
    qp.init(case.H, case.f[0], None, None, None, None, None, case.lo[0], case.hi[0])
    qp.solve()  # a solve before the first update (ProxSuite 0.8 crashes otherwise)

    def solve(n):
        qp.update(g=case.f[n], l_box=case.lo[n], u_box=case.hi[n])
        qp.solve()
        return qp.results.x.copy()
    return solve


def _osqp(case):
    import osqp
    import scipy.sparse as sp
    solver = osqp.OSQP()
    solver.setup(sp.csc_matrix(np.triu(case.H)), case.f[0], sp.identity(case.m, format="csc"),
                 case.lo[0], case.hi[0], eps_abs=1e-9, eps_rel=1e-9, polishing=True,
                 max_iter=100000, verbose=False)

    def solve(n):
        solver.update(q=case.f[n], l=case.lo[n], u=case.hi[n])
        return solver.solve().x.copy()
    return solve


def _bvls(case):
    from scipy.optimize import lsq_linear
    sg = np.sqrt(case.gamma)
    A = np.vstack([sg * case.B, case.Wu])
    b = [np.concatenate([sg * v, np.zeros(case.m)]) for v in case.v]

    def solve(n):
        r = lsq_linear(A, b[n], bounds=(case.lo[n], case.hi[n]), method="bvls", tol=1e-12,
                       max_iter=1000)
        if r.status <= 0:
            raise RuntimeError(f"BVLS stopped with status {r.status}")
        return r.x
    return solve


def _cvxpy(case):
    import cvxpy as cp
    u = cp.Variable(case.m)
    v, lo, hi = cp.Parameter(case.k), cp.Parameter(case.m), cp.Parameter(case.m)
    cost = cp.sum_squares(case.Wu @ u) + case.gamma * cp.sum_squares(case.B @ u - v)
    prob = cp.Problem(cp.Minimize(cost), [u >= lo, u <= hi])

    def solve(n):
        v.value, lo.value, hi.value = case.v[n], case.lo[n], case.hi[n]
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10)
        return u.value
    return solve


def _casadi(plugin, opts):
    def make(case):
        import casadi as ca
        S = ca.conic("S", plugin, {"h": ca.Sparsity.dense(case.m, case.m),
                                   "a": ca.Sparsity(0, case.m)}, opts)
        H, A = ca.DM(case.H), ca.DM(0, case.m)

        def solve(n):
            return np.asarray(S(h=H, g=case.f[n], a=A, lbx=case.lo[n], ubx=case.hi[n])["x"]).ravel()
        return solve
    return make


PEERS = {
    "daqp": _daqp,
    "qpsolvers/daqp": _qpsolvers("daqp"),
    "quadprog": _quadprog,
    "proxqp": _proxqp,
    "osqp": _osqp,
    "qpsolvers/clarabel": _qpsolvers("clarabel", tol_gap_abs=1e-10, tol_gap_rel=1e-10,
                                     tol_feas=1e-10),
    "qpsolvers/highs": _qpsolvers("highs", primal_feasibility_tolerance=1e-10,
                                  dual_feasibility_tolerance=1e-10),
    "scipy bvls": _bvls,
    "cvxpy (Parameter)": _cvxpy,
    "casadi conic daqp": _casadi("daqp", {}),
    "casadi conic qpoases": _casadi("qpoases", {"printLevel": "none"}),
}
FLIGHTOPT = {
    "flightopt numpy wls_alloc": _flightopt_numpy,
    "flightopt compiled wls_alloc": _flightopt_compiled_api,
    "flightopt compiled WlsSolver": _flightopt_compiled_solver,
    "flightopt compiled WlsSolver.solve_next": _flightopt_compiled_next,
}


@contextlib.contextmanager
def _quiet():
    """Silence C-level output (OSQP's polishing notes, qpOASES and HiGHS banners)."""
    saved = [os.dup(1), os.dup(2)]
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in (1, 2):
            os.dup2(null, fd)
        yield
    finally:
        for fd, keep in zip((1, 2), saved):
            os.dup2(keep, fd)
            os.close(keep)
        os.close(null)


def _time(solve, u_ref, passes):
    """Median and p99 µs of ``solve(n)`` over the samples, max |u - u_ref[n]|, count."""
    solve(0)  # warm-up: imports, caches, JIT
    times, dev = [], 0.0
    gc.disable()  # as timeit does, for every solver alike
    try:
        for _ in range(passes):
            for n in range(len(u_ref)):
                t0 = time.perf_counter()
                u = solve(n)
                times.append(time.perf_counter() - t0)
                dev = max(dev, float(np.abs(np.asarray(u) - u_ref[n]).max()))
    finally:
        gc.enable()
    t = np.array(times) * 1e6
    return float(np.median(t)), float(np.percentile(t, 99)), dev, t.size


def _trajectory_rows(case, passes):
    """Whole-trajectory and batch engines: time per sample."""
    rows = []
    kw = dict(method="wls", Wu=case.Wu)
    simulate_allocation(case.B, case.V, case.plim, case.rlim, case.T, engine="compiled", **kw)
    per_sample, wall, dev = [], [], 0.0
    for _ in range(passes):
        t0 = time.perf_counter()
        tr = simulate_allocation(case.B, case.V, case.plim, case.rlim, case.T, engine="compiled",
                                 **kw)
        wall.append((time.perf_counter() - t0) / case.N * 1e6)
        per_sample.append(tr.time * 1e6)
        dev = max(dev, float(np.abs(tr.u.T - case.u_ref).max()))
    t = np.concatenate(per_sample)
    rows.append(("flightopt simulate_allocation(engine='compiled') [kernel time/sample]",
                 float(np.median(t)), float(np.percentile(t, 99)), dev, t.size))
    rows.append(("flightopt simulate_allocation(engine='compiled') [kernel time/sample, mean]",
                 float(np.mean(t)), float(np.percentile(t, 99)), dev, t.size))
    rows.append(("flightopt simulate_allocation(engine='compiled') [wall/sample, incl. setup]",
                 float(np.median(wall)), float(np.max(wall)), dev, len(wall)))
    U0, W0 = np.vstack([case.start(n)[0] for n in range(case.N)]).T, \
        np.vstack([case.start(n)[1] for n in range(case.N)]).T
    compiled.wls_alloc_batch(case.B, case.V, case.Lo.T, case.Hi.T, Wu=case.Wu, u0=U0, W0=W0)
    wall = []
    for _ in range(passes):
        t0 = time.perf_counter()
        res = compiled.wls_alloc_batch(case.B, case.V, case.Lo.T, case.Hi.T, Wu=case.Wu, u0=U0,
                                       W0=W0)
        wall.append((time.perf_counter() - t0) / case.N * 1e6)
    dev = float(np.abs(res.u.T - case.u_ref).max())
    rows.append(("flightopt wls_alloc_batch (hot starts given) [wall/sample]",
                 float(np.median(wall)), float(np.max(wall)), dev, len(wall)))
    reps = 50  # the same samples 50 times: per-sample cost without the fixed per-call setup
    tile = lambda a: np.ascontiguousarray(np.tile(a, (1, reps)))
    V, lo, hi, U0, W0 = tile(case.V), tile(case.Lo.T), tile(case.Hi.T), tile(U0), tile(W0)
    for workers in sorted({1, compiled.solvers.default_workers(V.shape[1])}):
        wall = []
        for rep in range(passes + 5):  # five warm-up calls, then the timed ones
            t0 = time.perf_counter()
            res = compiled.wls_alloc_batch(case.B, V, lo, hi, Wu=case.Wu, u0=U0, W0=W0,
                                           workers=workers)
            if rep >= 5:
                wall.append((time.perf_counter() - t0) / V.shape[1] * 1e6)
        dev = float(np.abs(res.u.T - np.tile(case.u_ref, (reps, 1))).max())
        rows.append((f"flightopt wls_alloc_batch, {reps} x the samples, {workers} thread(s) "
                     "[wall/sample]", float(np.median(wall)), float(np.max(wall)), dev, len(wall)))
    return rows


def _other_methods(case, passes, slow_passes):
    """SLS and MLS: flightopt only (no QP peer solves the two-stage problem in one call)."""
    rows = []
    for name, alloc in (("sls", np_sls), ("mls", np_mls)):
        ref = simulate_allocation(case.B, case.V, case.plim, case.rlim, case.T, method=name,
                                  Wu=case.Wu, engine="numpy")
        U = ref.u.T.copy()
        sub = _Trajectory(case, ref.umin.T.copy(), ref.umax.T.copy(),
                          [(ref.u_init, ref.W_init)] + [(U[n - 1], ref.W[:, n - 1].copy())
                                                        for n in range(1, case.N)])
        rows.append((f"flightopt numpy {name}_alloc", *_time(sub.numpy(alloc), U, slow_passes)))
        rows.append((f"flightopt compiled {name.capitalize()}Solver",
                     *_time(sub.compiled(name), U, passes)))
        rows.append((f"flightopt compiled {name.capitalize()}Solver.solve_next",
                     *_time(sub.compiled_next(name), U, passes)))
    return rows


class _Trajectory:
    """Per-sample boxes and hot starts of one method's reference trajectory."""

    def __init__(self, case, lo, hi, starts):
        self.case, self.lo, self.hi, self.starts = case, list(lo), list(hi), starts

    def numpy(self, alloc):
        c = self.case
        return lambda n: alloc(c.B, c.v[n], self.lo[n], self.hi[n], Wu=c.Wu, u0=self.starts[n][0],
                               W0=self.starts[n][1]).u

    def compiled(self, method):
        solver = compiled.Solver(method, self.case.B, Wu=self.case.Wu)
        return _solver_calls(solver, self.case.v, self.lo, self.hi, self.starts)

    def compiled_next(self, method):
        solver = compiled.Solver(method, self.case.B, Wu=self.case.Wu)
        return _solver_next_calls(solver, self.case.v, self.lo, self.hi, self.starts[0])


def _table(rows, peers_best, daqp_median):
    out = ["| solver | median µs | p99 µs | max dev from reference | solves | ratio to fastest "
           "peer | ratio to daqp |", "|---|---:|---:|---:|---:|---:|---:|"]
    for name, med, p99, dev, count in rows:
        r1 = f"{med / peers_best:.2f}" if peers_best else "-"
        r2 = f"{med / daqp_median:.2f}" if daqp_median else "-"
        dv = "failed" if dev is None else f"{dev:.1e}"
        out.append(f"| {name} | {med:.2f} | {p99:.2f} | {dv} | {count} | {r1} | {r2} |")
    return out


def _case_section(case, passes, slow_passes):
    rows, failures = [], []
    for name, make in {**FLIGHTOPT, **PEERS}.items():
        quick_solver = name.startswith("flightopt compiled W") or name in ("daqp", "quadprog",
                                                                             "proxqp")
        try:
            with warnings.catch_warnings(), _quiet():
                warnings.simplefilter("ignore")
                rows.append((name, *_time(make(case), case.u_ref,
                                          passes if quick_solver else slow_passes)))
        except Exception as exc:  # a peer that crashes or refuses is reported, not fatal
            failures.append(f"{name}: {type(exc).__name__}: {exc}"[:200])
    rows += _trajectory_rows(case, passes)
    rows += _other_methods(case, passes, slow_passes)
    peers = [r for r in rows if r[0] in PEERS]
    best = min((r[1] for r in peers), default=None)
    daqp = next((r[1] for r in rows if r[0] == "daqp"), None)
    lines = [f"### {case.name}", "",
             f"k = {case.k}, m = {case.m}, {case.N} samples, gamma = {case.gamma:.3g} "
             "(eq. (8.5), gamma0 = 100), hot start from the previous reference sample.", ""]
    lines += _table(rows, best, daqp)
    if failures:
        lines += ["", "Failed: " + "; ".join(failures)]
    return lines, rows


def _exponent(sizes):
    """Least-squares slope of log(time) against log(m) over m >= 32 (the fixed per-call
    overhead dominates smaller problems)."""
    big = np.array(sizes) >= 32
    return lambda t: np.polyfit(np.log(np.array(sizes)[big]), np.log(np.array(t)[big]), 1)[0]


def _scaling(quick):
    """Cold-start WLS, SLS and MLS solves of random problems, m = 8..256, k = 3, 6; fitted
    exponents."""
    import daqp
    rng = np.random.default_rng(1)
    sizes = (8, 16, 32, 64, 128, 256)
    reps = 20 if quick else 100
    lines = ["### Scaling with the number of actuators", "",
             "Random well-conditioned B (k x m, N(0, 1/m) entries), box [-1, 1], v = B B^T y with "
             "|y| = 0.6 sqrt(m), so that the unconstrained minimum-norm solution B^T y has "
             "N(0, 0.36) entries and about the same fraction of the actuators saturates at every "
             "m; imax = 10 m; gamma from eq. (8.5); cold start (box midpoint); median of "
             f"{reps} problems per size. Wu = I, and for the rows marked Wu = D a diagonal Wu "
             "with entries uniform in [0.5, 2] (drawn per size). flightopt compiled Solver "
             "classes; max dev: WLS against daqp.solve on every problem, SLS and MLS against "
             "the readable sls_alloc / mls_alloc on the first problem.", "",
             "| k | m | method | saturated | iterations | µs/solve | µs/iteration | daqp µs | "
             "max dev |", "|---:|---:|---|---:|---:|---:|---:|---:|---:|"]
    fits = []
    methods = (("WLS", compiled.WlsSolver, False), ("SLS", compiled.SlsSolver, False),
               ("SLS, Wu = D", compiled.SlsSolver, True), ("MLS", compiled.MlsSolver, False),
               ("MLS, Wu = D", compiled.MlsSolver, True))
    for k in (3, 6):
        per_solve = {name: [] for name, _, _ in methods}
        per_iter = {name: [] for name, _, _ in methods}
        for m in sizes:
            B = rng.normal(size=(k, m)) / np.sqrt(m)
            lo, hi = -np.ones(m), np.ones(m)
            ys = rng.normal(size=(reps, k))
            ys *= 0.6 * np.sqrt(m) / np.linalg.norm(ys, axis=1, keepdims=True)
            vs = [np.ascontiguousarray(B @ (B.T @ y)) for y in ys]
            D = np.diag(rng.uniform(0.5, 2.0, m))
            for name, cls, weighted in methods:
                Wu = D if weighted else None
                solver = cls(B, Wu=Wu, imax=10 * m)
                solver.solve(vs[0], lo, hi)
                if name == "WLS":  # the same QP for daqp
                    H = np.ascontiguousarray(2 * (np.eye(m) + solver.gamma * B.T @ B))
                    A, sense = np.zeros((0, m)), np.zeros(m, dtype=np.int32)
                t_f, t_d, its, sat, dev = [], [], [], [], 0.0
                for v in vs:
                    t0 = time.perf_counter()
                    s = solver.solve(v, lo, hi)
                    t_f.append(time.perf_counter() - t0)
                    if not s.optimal:
                        raise RuntimeError(f"scaling sweep: {name}, m = {m} hit imax")
                    its.append(s.iterations)
                    sat.append(np.mean(s.W != 0))
                    if name == "WLS":
                        f = np.ascontiguousarray(-2 * solver.gamma * B.T @ v)
                        t0 = time.perf_counter()
                        x = daqp.solve(H, f, A, hi, lo, sense)[0]
                        t_d.append(time.perf_counter() - t0)
                        dev = max(dev, float(np.abs(x - s.u).max()))
                if name != "WLS":
                    ref = (np_sls if cls is compiled.SlsSolver else np_mls)(B, vs[0], lo, hi,
                                                                              Wu=Wu, imax=10 * m)
                    dev = float(np.abs(solver.solve(vs[0], lo, hi).u - ref.u).max())
                tf, it = np.median(t_f) * 1e6, np.mean(its)
                td = f"{np.median(t_d) * 1e6:.1f}" if t_d else "-"
                per_solve[name].append(tf)
                per_iter[name].append(tf / it)
                lines.append(f"| {k} | {m} | {name} | {np.mean(sat):.0%} | {it:.1f} | {tf:.1f} | "
                             f"{tf / it:.2f} | {td} | {dev:.1e} |")
        slope = _exponent(sizes)
        fits.append(f"k = {k}: " + ", ".join(
            f"{name} m^{slope(per_solve[name]):.2f} (per iteration m^{slope(per_iter[name]):.2f})"
            for name, _, _ in methods))
    lines += ["", "Fitted exponents of the time per solve (m = 32..256): " + "; ".join(fits)
              + ". The per-iteration cost bound of updating factorisations is O(m k^2), i.e. "
              "exponent 1 in m; the iteration count itself grows with the number of saturating "
              "actuators.", ""]
    return lines


def run(quick: bool = True) -> str:
    """Markdown section with the allocation timing tables (see the module docstring)."""
    t_start = time.perf_counter()
    passes, slow_passes = (20, 3) if quick else (100, 10)
    cases = thesis_cases(samples=None)
    lines = ["## Control allocation: flightopt vs. QP solvers", "",
             f"Repetitions: {passes} passes over each trajectory for the fast exact solvers "
             f"(flightopt compiled incl. SLS/MLS, daqp, quadprog, ProxSuite), {slow_passes} for "
             "the others; "
             f"{'quick' if quick else 'full'} mode; garbage collection off while timing. "
             "BLAS threads: "
             f"{os.environ.get('OMP_NUM_THREADS', 'default')}. Max dev = max |u - u_ref| over "
             "samples (reference: flightopt.allocation.wls_alloc). Tolerances: "
             + "; ".join(f"{k}: {v}" for k, v in TOLERANCES.items()) + ".", ""]
    headline = []
    for case in cases:
        sec, rows = _case_section(case, passes, slow_passes)
        lines += sec + [""]
        get = {r[0]: r[1] for r in rows}
        if "daqp" in get:
            traj = "flightopt simulate_allocation(engine='compiled') [kernel time/sample"
            batches = [v for k, v in get.items() if k.startswith("flightopt wls_alloc_batch, 50")]
            headline.append((case.name, get["daqp"],
                             *(get.get(f"flightopt compiled {s}") for s in (
                                 "WlsSolver", "WlsSolver.solve_next", "SlsSolver",
                                 "SlsSolver.solve_next")),
                             get.get(traj + "]"), get.get(traj + ", mean]"),
                             ", ".join(f"{b:.2f}" for b in batches) or "-"))
    summary = ["### Headline (median µs per solve; ratio = daqp.solve time / flightopt time)", "",
               "| case | daqp.solve (WLS QP) | WlsSolver.solve | WlsSolver.solve_next | "
               "SlsSolver.solve | SlsSolver.solve_next | trajectory engine, kernel µs/sample: "
               "median, mean | wls_alloc_batch µs/sample (wall): 1 thread, default threads |",
               "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for name, d, *vals in headline:
        cells = [f"{x:.2f} ({d / x:.2f}x)" if x else "-" for x in vals[:4]]
        tr, trm = (f"{x:.2f}" if x else "-" for x in vals[4:6])
        summary.append(f"| {name} | {d:.2f} | " + " | ".join(cells) + f" | {tr}, {trm} | "
                       f"{vals[6]} |")
    summary += ["", "SlsSolver solves the two-stage problem (8.6) exactly; no QP solver does that "
                "in one call, so its ratio is to daqp on the WLS QP of the same sample. Batch: "
                "the trajectory's problems 50 times over, hot starts given, wall time per "
                "problem including the Python-side checks (median over the calls after five "
                "untimed ones), on one thread and on the default number (one per CPU, at most "
                "one per 256 problems; one value when they agree)."]
    lines = lines[:4] + summary + [""] + lines[4:]
    lines += _scaling(quick)
    lines += [f"Benchmark wall time: {time.perf_counter() - t_start:.0f} s.", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    print(run(quick=True))
