"""Cross-validation of the l2 allocators against independent reference solvers.

For every case (thesis toy problems, every sample of the QCAT trajectories with its rate box,
and random problems) each of ``wls``, ``sls`` and ``mls`` is compared with the reference
formulations of :mod:`flightopt.allocation.reference` on every installed backend. The KKT
residuals are computed here, from the problem data, for flightopt's and the backend's answer
alike, so no solver's own status is trusted.
"""

import os
import platform
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import lsq_linear

from ..data import load_admire, load_f18
from ..exceptions import FlightoptError
from ._engine import compiled_engine
from .methods import get_method
from .problem import AllocationProblem, default_gamma
from .reference import available_backends, reference_sls, reference_wls
from .simulate import simulate_allocation

__all__ = ["CrossvalCase", "CrossvalRow", "CrossvalReport", "crossval_cases", "run_crossval",
           "wls_kkt_residual", "sls_kkt_residual", "TOLERANCES"]

#: max |u - u_ref| allowed per backend (exact solvers tight, first-order/IP solvers looser).
TOLERANCES = {"daqp": 1e-7, "quadprog": 1e-6, "bvls": 1e-7, "proxqp": 1e-6, "clarabel": 1e-5,
              "cvxpy": 1e-5, "highs": 1e-4, "osqp": 1e-3}
#: KKT residual (relative) that flightopt's own answers must meet.
KKT_TOL = 1e-8


@dataclass(frozen=True)
class CrossvalCase:
    """One allocation problem with a group label (``toy``, ``f18-case1`` ..., ``random-coplanar``)."""

    name: str
    group: str
    problem: AllocationProblem


@dataclass(frozen=True)
class CrossvalRow:
    """Agreement of one flightopt method with one backend over all cases."""

    method: str
    backend: str
    cases: int
    max_du: float
    max_cost_gap: float
    max_kkt_ours: float
    max_kkt_ref: float
    tolerance: float
    failures: tuple
    note: str = ""

    @property
    def passed(self):
        return not self.failures


@dataclass(frozen=True)
class CrossvalReport:
    """All rows plus the run's settings, versions and machine."""

    rows: tuple
    groups: dict
    settings: dict
    versions: dict
    machine: dict
    skipped: tuple = field(default=())
    seconds: float = 0.0

    @property
    def passed(self):
        return all(r.passed for r in self.rows)

    def to_markdown(self):
        """The report as Markdown."""
        out = ["# flightopt cross-validation report", ""]
        out.append("Settings: " + ", ".join(f"{k} = {v}" for k, v in self.settings.items()))
        out.append("")
        out.append("Cases: " + ", ".join(f"{g}: {n}" for g, n in self.groups.items()))
        out += ["", "| method | backend | cases | max abs(u - u_ref) | max cost gap | max KKT (ours) "
                "| max KKT (ref) | tolerance | result |", "|---|---|---|---|---|---|---|---|---|"]
        for r in self.rows:
            res = "pass" if r.passed else f"FAIL ({len(r.failures)}: {', '.join(r.failures[:3])})"
            res += f" ({r.note})" if r.note else ""
            out.append(f"| {r.method} | {r.backend} | {r.cases} | {r.max_du:.2e} | {r.max_cost_gap:.2e}"
                       f" | {r.max_kkt_ours:.2e} | {r.max_kkt_ref:.2e} | {r.tolerance:.0e} | {res} |")
        if self.skipped:
            out += ["", "Skipped: " + "; ".join(self.skipped)]
        out += ["", "Cost gap: flightopt's cost minus the reference's, relative (negative: ours is "
                "lower). KKT: projected-gradient residual (WLS) or the least-squares KKT residual of "
                "both stages (SLS/MLS), relative, computed from the problem data.", ""]
        out.append("Versions: " + ", ".join(f"{k} {v}" for k, v in self.versions.items()))
        out.append("")
        out.append("Machine: " + ", ".join(f"{k}: {v}" for k, v in self.machine.items()))
        out.append(f"\nTotal time: {self.seconds:.1f} s")
        return "\n".join(out) + "\n"


def _random_problem(rng, kind):
    k = int(rng.integers(1, 7))
    m = int(rng.integers(k, 21))
    B = rng.standard_normal((k, m))
    if kind == "coplanar" and m >= 3 and k >= 2:
        i, j, l = rng.choice(m, 3, replace=False)
        B[:, l] = rng.standard_normal() * B[:, i] + rng.standard_normal() * B[:, j]
        B[0, rng.choice(m, max(1, m // 3), replace=False)] = 0.0
    elif kind == "rank-deficient" and k >= 2:
        B = rng.standard_normal((k, k - 1)) @ rng.standard_normal((k - 1, m))
    umin = -rng.uniform(0.1, 1.0, m)
    umax = rng.uniform(0.1, 1.0, m)
    if kind == "degenerate-box":
        fix = rng.random(m) < 0.3
        umin[fix] = umax[fix] = rng.uniform(-0.5, 0.5, fix.sum())
    scale = 5.0 if kind == "unattainable" else 0.7
    v = B @ rng.uniform(umin, umax) * scale + (rng.standard_normal(k) * 0.1 if kind == "unattainable" else 0)
    Wv = np.diag(rng.uniform(0.5, 2.0, k)) if rng.random() < 0.5 else None
    Wu = np.diag(rng.uniform(0.5, 2.0, m)) if rng.random() < 0.5 else None
    ud = rng.uniform(umin, umax) * 0.3 if rng.random() < 0.3 else None
    return AllocationProblem(B, v, umin, umax, Wv, Wu, ud)


def crossval_cases(random=0, seed=0, data=True):
    """The cross-validation cases.

    Parameters
    ----------
    random : int
        Number of random problems (k <= 6, m <= 20), cycling through generic, coplanar,
        rank-deficient, degenerate-box and unattainable kinds.
    seed : int
    data : bool
        Include every sample of the QCAT trajectories (F-18 cases 1-3 and ADMIRE) with the
        rate-limited boxes met along an SLS hot-started run.
    """
    cases = []
    B2 = [[2.0, 1.0]]
    cases.append(CrossvalCase("ex8.1", "toy", AllocationProblem(B2, [3.5], [0, 1], [1, 2])))
    cases.append(CrossvalCase("ex7.5", "toy", AllocationProblem(B2, [3.5], [0, 0], [1, 2])))
    cases.append(CrossvalCase("ex7.2", "toy", AllocationProblem(B2, [1.0], [-1, -1], [1, 1])))
    if data:
        f18 = load_f18()
        m = f18.B.shape[1]
        for name, T, Wu in (("f18-case1", f18.T["T1"], np.eye(m)),
                            ("f18-case2", f18.T["T1"], np.diag([10, 10, 1, 1, 1, 1, 1, 1.0])),
                            ("f18-case3", f18.T["T2"], np.eye(m))):
            cases += _trajectory_cases(name, f18.B, f18.v, f18.plim, f18.rlim, T, Wu)
        ad = load_admire()
        cases += _trajectory_cases("admire", ad.B, ad.v, ad.plim, ad.rlim, ad.T["T"],
                                   np.eye(ad.B.shape[1]))
    rng = np.random.default_rng(seed)
    kinds = ("generic", "coplanar", "rank-deficient", "degenerate-box", "unattainable")
    for i in range(random):
        kind = kinds[i % len(kinds)]
        cases.append(CrossvalCase(f"random-{i}", f"random-{kind}", _random_problem(rng, kind)))
    return cases


def _trajectory_cases(name, B, V, plim, rlim, T, Wu):
    tr = simulate_allocation(B, V, plim, rlim, T, method="sls", Wu=Wu)
    return [CrossvalCase(f"{name}[{n}]", name,
                         AllocationProblem(B, V[:, n], tr.umin[:, n], tr.umax[:, n], None, Wu))
            for n in range(V.shape[1])]


def wls_kkt_residual(problem, gamma, u):
    """Projected-gradient residual of eq. (8.4) at ``u``, in units of u (relative to the box)."""
    sg = np.sqrt(gamma)
    A = np.vstack([sg * problem.Wv @ problem.B, problem.Wu])
    b = np.concatenate([sg * problem.Wv @ problem.v, problem.Wu @ problem.ud])
    g = A.T @ (A @ u - b) / np.linalg.norm(A, 2) ** 2
    return float(np.abs(u - np.clip(u - g, problem.umin, problem.umax)).max()
                 / (1.0 + np.abs(problem.umax - problem.umin).max()))


def _box_kkt(grad, C, u, lo, hi, tol):
    """min over nu, mu>=0 of ||grad + C' nu + mu_up - mu_lo||, relative to ||grad||."""
    scale = 1.0 + np.abs(grad).max()
    span = 1.0 + np.abs(hi - lo)
    up = u >= hi - tol * span
    low = u <= lo + tol * span  # a fixed actuator (lo == hi) gets both, i.e. a free sign
    cols = [C.T] if C is not None and C.size else []
    nneg = []
    if up.any():
        cols.append(np.eye(u.size)[:, up])
        nneg.append(up.sum())
    if low.any():
        cols.append(-np.eye(u.size)[:, low])
        nneg.append(low.sum())
    if not cols:
        return float(np.abs(grad).max() / scale)
    M = np.hstack(cols)
    nfree = 0 if C is None else C.shape[0]
    lb = np.concatenate([np.full(nfree, -np.inf), np.zeros(M.shape[1] - nfree)])
    r = lsq_linear(M, -grad, bounds=(lb, np.full(M.shape[1], np.inf)), method="bvls",
                   max_iter=1000, tol=1e-15)
    return float(np.abs(M @ r.x + grad).max() / scale)


def sls_kkt_residual(problem, u, tol=1e-9):
    """KKT residual of both stages of eq. (8.1) at ``u`` (relative), the larger of the two.

    Stage 1: the projected gradient of ||Wv(Bu - v)||^2. Stage 2: the least-squares residual of
    grad ||Wu(u - ud)||^2 + (Wv B)' nu + mu over nu and sign-constrained bound multipliers.
    """
    A1 = problem.Wv @ problem.B
    g1 = A1.T @ (A1 @ u - problem.Wv @ problem.v)
    L = max(np.linalg.norm(A1, 2) ** 2, 1e-300)
    r1 = np.abs(u - np.clip(u - g1 / L, problem.umin, problem.umax)).max() \
        / (1.0 + np.abs(problem.umax - problem.umin).max())
    g2 = problem.Wu.T @ problem.Wu @ (u - problem.ud)
    r2 = _box_kkt(g2, A1, u, problem.umin, problem.umax, tol)
    return float(max(r1, r2))


def _costs(problem, u, method, gamma):
    if method == "wls":
        return gamma * np.sum((problem.Wv @ (problem.B @ u - problem.v)) ** 2) + \
            np.sum((problem.Wu @ (u - problem.ud)) ** 2)
    # lexicographic: compare stage-2 cost (stage-1 agreement is in the KKT residual)
    return np.sum((problem.Wu @ (u - problem.ud)) ** 2)


def _versions():
    import importlib.metadata as md

    names = ["flightopt", "numpy", "scipy", "qpsolvers", "daqp", "quadprog", "proxsuite", "osqp",
             "clarabel", "highspy", "cvxpy"]
    out = {}
    for n in names:
        try:
            out[n] = md.version(n)
        except md.PackageNotFoundError:
            out[n] = "not installed"
    return out


def _machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "os": platform.platform()}


def _our_solver(meth, engine):
    """``solve(problem, **opts) -> result`` of our allocator ``meth`` on the given engine."""
    compiled_engine(engine)  # checks the name
    solve = get_method(meth).solve
    return lambda p, **opts: solve(p, engine=engine, **opts)


def run_crossval(random=0, seed=0, backends=None, methods=("wls", "sls", "mls"), data=True,
                 progress=None, engine="numpy"):
    """Run the cross-validation.

    Parameters
    ----------
    random, seed, data
        See :func:`crossval_cases`.
    backends : sequence of str, optional
        Backends to use (default: every installed one). Naming a missing one raises
        :class:`~flightopt.exceptions.MissingDependencyError`.
    methods : sequence of str
    progress : callable, optional
        Called as ``progress(done, total)`` after each case.
    engine : {"numpy", "compiled"}
        Our allocators: the readable implementation or the compiled kernels
        (:mod:`flightopt.allocation.compiled`).

    Returns
    -------
    CrossvalReport
    """
    t_start = time.perf_counter()
    ours_solve = {meth: _our_solver(meth, engine) for meth in methods}
    installed = available_backends()
    skipped = []
    if backends is None:
        use = installed
        skipped = [f"{b}: not installed (pip install 'flightopt[crossval]')"
                   for b in TOLERANCES if b not in installed]
    else:
        use = list(backends)
        for b in use:
            reference_wls(AllocationProblem([[1.0]], [0.0], [-1], [1]), 1.0, b)  # raises if missing
    cases = crossval_cases(random, seed, data)
    stats = {}
    for ci, case in enumerate(cases):
        p = case.problem
        gamma = default_gamma(p.B, p.Wv, p.Wu)
        diagonal = np.array_equal(p.Wu, np.diag(np.diag(p.Wu)))
        ours = {}
        for meth in methods:
            if meth == "mls" and not diagonal:
                continue
            opts = {"gamma": gamma} if meth == "wls" else {}
            r = ours_solve[meth](p, **opts)
            kkt = wls_kkt_residual(p, gamma, r.u) if meth == "wls" else sls_kkt_residual(p, r.u)
            ours[meth] = (r.u, kkt)
        refs = {}
        for b in use:
            for kind in ("wls", "sls"):
                if kind == "sls" and b == "bvls":
                    continue
                if not any(m == kind or (kind == "sls" and m == "mls") for m in ours):
                    continue
                try:
                    ref = reference_wls(p, gamma, b) if kind == "wls" else reference_sls(p, b)
                    refs[(kind, b)] = ref.u
                except FlightoptError as exc:
                    refs[(kind, b)] = exc
        for meth, (u, kkt) in ours.items():
            kind = "wls" if meth == "wls" else "sls"
            for b in use:
                if (kind, b) not in refs:
                    continue
                st = stats.setdefault((meth, b), {"n": 0, "du": 0.0, "gap": 0.0, "kkt": 0.0,
                                                  "kktref": 0.0, "fail": [], "errors": 0})
                st["n"] += 1
                st["kkt"] = max(st["kkt"], kkt)
                ref = refs[(kind, b)]
                if isinstance(ref, Exception):
                    # The backend gave no answer (quadprog on some degenerate stage-2 QPs):
                    # reported in the row's note, not counted as a disagreement.
                    st["errors"] += 1
                    continue
                du = float(np.abs(u - ref).max())
                c_ours, c_ref = _costs(p, u, meth, gamma), _costs(p, ref, meth, gamma)
                gap = float((c_ours - c_ref) / (1.0 + abs(c_ref)))
                kref = wls_kkt_residual(p, gamma, ref) if kind == "wls" else sls_kkt_residual(p, ref)
                st["du"], st["gap"] = max(st["du"], du), max(st["gap"], gap, key=abs)
                st["kktref"] = max(st["kktref"], kref)
                if kkt > KKT_TOL or du > TOLERANCES[b]:
                    st["fail"].append(case.name)
        if progress is not None:
            progress(ci + 1, len(cases))
    rows = []
    for (meth, b), st in sorted(stats.items()):
        note = f"{st['errors']} cases without a backend answer" if st["errors"] else ""
        rows.append(CrossvalRow(meth, b, st["n"], st["du"], st["gap"], st["kkt"], st["kktref"],
                                TOLERANCES[b], tuple(st["fail"]), note))
    groups = {}
    for c in cases:
        groups[c.group] = groups.get(c.group, 0) + 1
    return CrossvalReport(tuple(rows), groups,
                          {"random": random, "seed": seed, "gamma": "eq. (8.5), gamma0 = 100",
                           "kkt_tol": KKT_TOL, "engine": engine},
                          _versions(), _machine(), tuple(skipped), time.perf_counter() - t_start)
