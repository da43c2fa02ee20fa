"""A fuzz campaign for the l2 allocators against independent reference solvers (issue 14).

Random problems from eleven families (:data:`FAMILIES`) are solved by WLS, SLS and MLS in
both engines, through the drop-in functions, the compiled :class:`~.compiled.Solver`, the
compiled batch and the trajectory kernel of ``simulate_allocation`` (the case as a hot-started
sample with rate limits), and compared with reference solutions (BVLS, DAQP and, as the
tie-breaker, ProxSuite through :mod:`flightopt.allocation.reference`; see :func:`run_campaign`)
computed on the problem *normalised* to unit scale
(u divided by the box scale s_u, the first stage by ||Wv B||_F s_u + ||Wv v||, Wu by its norm,
gamma transformed accordingly), so that the references see well-scaled data whatever the
family's units.

How wrong a result is (scale-free):

* WLS: (J - J_ref) / (J_ref + ||sqrt(gamma) Wv v||^2 + ||Wu ud||^2), J the cost of eq. (8.4);
* SLS, MLS, lexicographically: stage 1 (||Wv (B u - v)|| - ||Wv (B u_ref - v)||) /
  (||Wv B||_F s_u + ||Wv v||); among stage-1 ties, stage 2
  (||Wu (u - ud)|| - ||Wu (u_ref - ud)||) / ||Wu (u_ref - ud)||. Stage-1 ties are values
  equal up to rounding (:func:`stage_one_tie`, 2 (m + 2) sqrt(m) eps); a result whose stage 1
  is better than the reference's beyond that is judged by stage 1 alone: the reference then
  does not minimise stage 1 and its stage 2 is that of another set (on the near-singular and
  tight problems of the 10^5 campaign the references' stage 1 was short by 8e-12 to 1.4e-9,
  and their stage 2 up to 58 % smaller). Such results, reported optimal with a stage 2 larger
  by more than the threshold, are counted apart (``stage1_better``), not hidden.

Each denominator also holds the cost of a relative error 1e-8 in u (``kkt.U_FLOOR``), so that
problems whose optimal cost and data vanish together (v = 0, ud = 0) stay measurable.
A result is *wrong* when its gap exceeds max(1e-9, 10 cond eps), cond = cond(Wv B) over its
singular values above 1e-12 times the largest; when two references differ by more than that
from each other, the problem is counted apart (``refs_disagree``) and not judged. Every
problem is generated from ``numpy.random.default_rng([seed, index])``: a case is reproduced
by :func:`repro` from its family, seed and index. Needs the ``[crossval]`` extra.
"""

import importlib.util
import resource
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from functools import cached_property
from multiprocessing import get_context

import numpy as np

from ..exceptions import InvalidValueError, MissingDependencyError
from .kkt import U_FLOOR, condition
from .problem import AllocationProblem, iteration_cap, normalised, rate_limited_bounds
from .result import Status

__all__ = ["FAMILIES", "METHODS", "ENGINES", "Case", "make_case", "run_campaign", "repro",
           "wrong_threshold", "stage_one_tie", "stages", "CampaignResult"]

METHODS = ("wls", "sls", "mls")
OTHER_METHODS = ("cgi", "daisy", "dir", "fxp", "ip", "l1", "mls-lotstedt", "pinv", "qp",
                 "sls-alg8.2")
"""The other registered methods: judged for exceptions, the box and NaN (issue 14: on valid
input they raise nothing and never leave the box), through ``allocate`` with their defaults
(``engine`` the compiled one where they have it); those of :data:`SEQUENTIAL_OTHERS` also
against the references."""
SEQUENTIAL_OTHERS = ("mls-lotstedt", "qp")
"""The other methods that solve the sequential problem (8.1) exactly (and check their answer,
:func:`flightopt.allocation.kkt.sequential_verdict`): judged against the references as SLS and
MLS are, rows with engine ``default`` and entry ``function`` (``sls-alg8.2`` is not: it stops
after phase 1 at an infeasible demand, which is not (8.1)'s answer)."""
ALL_METHODS = METHODS + OTHER_METHODS
ENGINES = ("numpy", "compiled")
ENTRIES = {"numpy": ("function",), "compiled": ("function", "solver", "batch", "trajectory")}
COUNTS = ("problems", "wrong_optimal", "bound_violations", "nan", "unreported_caps",
          "exceptions", "refs_disagree", "stage1_better", "optimal", "inaccurate",
          "iteration_limit")
_EPS = np.finfo(float).eps


@dataclass
class Case:
    """One fuzz problem: the data of eq. (8.1)/(8.4), an explicit gamma or None, a start and
    the iteration cap."""

    family: str
    seed: int
    index: int
    B: np.ndarray
    v: np.ndarray
    umin: np.ndarray
    umax: np.ndarray
    Wv: np.ndarray
    Wu: np.ndarray
    ud: np.ndarray
    gamma: float | None = None
    u0: np.ndarray | None = None
    W0: np.ndarray | None = None
    imax: int | None = None
    """The cap passed to the solvers; None, their default (``problem.iteration_cap``)."""

    @property
    def cap(self):
        """The iteration cap the solvers apply."""
        return iteration_cap(self.imax, self.B.shape[1])

    @cached_property
    def problem(self):
        return AllocationProblem(self.B, self.v, self.umin, self.umax, self.Wv, self.Wu, self.ud)

    @cached_property
    def cond(self):
        return condition(self.Wv @ self.B)

    @cached_property
    def normalised(self):
        """The case normalised for the references (:func:`_normalised`)."""
        return _normalised(self)

    @cached_property
    def stage_one(self):
        """BVLS's stage 1 of eq. (8.1) on the normalised case, shared by the stage-2
        references."""
        from .reference import sls_stage_one

        return sls_stage_one(self.normalised[0])

    @cached_property
    def scales(self):
        """(s_u, ||Wv B||_F, ||Wv v||, ||Wu||_F, ||Wu ud||): the magnitudes of the gap."""
        p = self.problem
        su = float(np.max(np.maximum(np.abs(p.umin), np.abs(p.umax)), initial=0.0))
        return (su, np.linalg.norm(p.Wv @ p.B), np.linalg.norm(p.Wv @ p.v), np.linalg.norm(p.Wu),
                np.linalg.norm(p.Wu @ p.ud))


def _box(rng, m):
    lo = -rng.uniform(0.1, 1.0, m)
    hi = rng.uniform(0.1, 1.0, m)
    return lo, hi


def _base(rng, B, attain=None):
    """Weights, box, ud and a demand (attainable or not) around an effectiveness matrix."""
    k, m = B.shape
    lo, hi = _box(rng, m)
    Wv = np.diag(rng.uniform(0.5, 2.0, k))
    Wu = np.diag(rng.uniform(0.5, 2.0, m))
    ud = np.where(rng.random(m) < 0.5, 0.0, rng.uniform(lo, hi) * 0.5)
    attain = rng.random() < 0.6 if attain is None else attain
    ut = rng.uniform(lo, hi) * (1.0 if attain else rng.uniform(2.0, 10.0))
    return dict(B=B, v=B @ ut, umin=lo, umax=hi, Wv=Wv, Wu=Wu, ud=ud)


def _size(rng):
    k = int(rng.integers(1, 7))
    return k, int(rng.integers(max(k, 2), 41))


def _well(rng):
    k, m = _size(rng)
    return _base(rng, rng.standard_normal((k, m)))


def _rank_deficient(rng):
    k, m = _size(rng)
    k = max(k, 2)
    m = max(m, k)
    r = int(rng.integers(1, k))
    return _base(rng, rng.standard_normal((k, r)) @ rng.standard_normal((r, m)))


def _coplanar(rng):
    k, m = _size(rng)
    k, m = max(k, 2), max(m, k + 1)
    B = rng.standard_normal((k, m))
    plane = rng.standard_normal((k, k - 1))
    some = rng.random(m) < 0.6
    B[:, some] = plane @ rng.standard_normal((k - 1, int(some.sum())))
    return _base(rng, B)


def _near_singular(rng):
    k, m = _size(rng)
    k, m = max(k, 2), max(m, k)
    U = np.linalg.qr(rng.standard_normal((k, k)))[0]
    V = np.linalg.qr(rng.standard_normal((m, k)))[0]
    s = np.logspace(0, -rng.uniform(4, 8), k)
    return _base(rng, U @ np.diag(s) @ V.T)


def _degenerate(rng):
    d = _well(rng)
    m = d["B"].shape[1]
    fix = rng.random(m) < rng.uniform(0.1, 0.5)
    val = rng.uniform(d["umin"], d["umax"])
    val = np.where(rng.random(m) < 0.3, d["umin"], val)
    d["umin"] = np.where(fix, val, d["umin"])
    d["umax"] = np.where(fix, val, d["umax"])
    return d


def _tight(rng):
    d = _well(rng)
    m = d["B"].shape[1]
    c = rng.uniform(d["umin"], d["umax"])
    w = 10.0 ** rng.uniform(-8, -3, m)
    d["umin"], d["umax"] = c - w, c + w
    return d


def _unattainable(rng):
    k, m = _size(rng)
    return _base(rng, rng.standard_normal((k, m)), attain=False)


def _extreme(rng):
    d = _well(rng)
    sv = 10.0 ** rng.uniform(-20, 20)  # B and v in other units
    su = 10.0 ** rng.uniform(-6, 6)  # actuators in other units, Wu rescaled
    d["B"], d["v"] = d["B"] * sv / su, d["v"] * sv
    for key in ("umin", "umax", "ud"):
        d[key] = d[key] * su
    d["Wu"] = d["Wu"] / su
    return d


def _warm(rng):
    d = _well(rng)
    m = d["B"].shape[1]
    d["u0"] = rng.uniform(d["umin"], d["umax"]) * rng.uniform(0.5, 2.0)
    d["W0"] = rng.integers(-1, 2, m).astype(float)
    return d


def _small_cap(rng):
    d = _well(rng)
    d["imax"] = int(rng.integers(1, 6))
    return d


def _fcs(rng):
    """Shaped like the flight control system's problem: a 3 x 7 ADMIRE-like B (canard, elevons
    with roll/pitch, rudder, ...), W = sqrt(W1^2 + W2^2), ud by Lemma 9.1, boxes from eq.
    (7.7), one actuator fixed (a fault)."""
    B = np.array([[0.0, -4.2, 4.2, -3.1, 3.1, 0.0, 1.6],
                  [1.9, -2.7, -2.7, -3.4, -3.4, 0.0, 0.0],
                  [-0.3, -0.6, 0.6, -0.4, 0.4, -2.8, 0.0]])
    B = B * rng.uniform(0.5, 1.5, B.shape)
    m = 7
    pmin, pmax = -np.radians(rng.uniform(20, 30, m)), np.radians(rng.uniform(20, 30, m))
    rmax = np.radians(rng.uniform(50, 150, m))
    u_prev = rng.uniform(pmin, pmax) * 0.8
    lo, hi = rate_limited_bounds(pmin, pmax, u_prev, -rmax, rmax, 0.02)
    f = int(rng.integers(m))
    lo[f] = hi[f] = np.clip(u_prev[f], lo[f], hi[f])
    W1, W2 = rng.uniform(0.5, 2.0, m), rng.uniform(0.5, 5.0, m)
    Wsq = W1 ** 2 + W2 ** 2
    us = np.zeros(m)
    ud = (W1 ** 2 * us + W2 ** 2 * u_prev) / Wsq  # Lemma 9.1
    v = B @ rng.uniform(pmin, pmax) * rng.uniform(0.2, 1.5)
    return dict(B=B, v=v, umin=lo, umax=hi, Wv=np.eye(3), Wu=np.diag(np.sqrt(Wsq)), ud=ud)


FAMILIES = {
    "well-conditioned": _well, "rank-deficient": _rank_deficient, "coplanar": _coplanar,
    "near-singular": _near_singular, "degenerate": _degenerate, "tight": _tight,
    "unattainable": _unattainable, "extreme-scale": _extreme, "warm-start": _warm,
    "small-cap": _small_cap, "fcs": _fcs,
}
"""Family name -> generator (a numpy Generator -> the fields of a :class:`Case`)."""


def make_case(family, seed, index):
    """The problem ``index`` of ``family`` for ``seed`` (deterministic); about one in five
    WLS problems has an explicit gamma (10^0 ... 10^8 relative to eq. (8.5)'s scale)."""
    if family not in FAMILIES:
        raise InvalidValueError(f"unknown fuzz family {family!r}; known: {', '.join(FAMILIES)}")
    rng = np.random.default_rng([seed, index, list(FAMILIES).index(family)])
    d = FAMILIES[family](rng)
    if rng.random() < 0.2:
        nB = np.linalg.norm(d["Wv"] @ d["B"])
        d["gamma"] = 10.0 ** rng.uniform(0, 8) * (np.linalg.norm(d["Wu"]) / nB) ** 2
    return Case(family, seed, index, **d)


def wrong_threshold(cond):
    """max(1e-9, 10 cond eps): the gap above which a result is wrong."""
    return max(1e-9, 10.0 * cond * _EPS)


# ---------------------------------------------------------------------------------------------
# references on the normalised problem


def _normalised(case):
    """(problem, gamma factor, s_u) of :func:`~flightopt.allocation.problem.normalised`."""
    return normalised(case.problem)


def reference_tolerance(cond):
    """ProxQP's relative tolerance: 1e-12, or a thousandth of the wrong-threshold when
    cond(Wv B) eps makes 1e-12 unattainable."""
    return max(1e-12, 1e-3 * wrong_threshold(cond))


#: The references computed for every problem; ProxQP is the tie-breaker (:func:`run_campaign`)
CHEAP_REFERENCES = {"wls": ("bvls", "daqp"), "two-stage": ("daqp",)}


def references(case, method, gamma, backends=None):
    """Reference solutions (u in the case's units) by ``backends`` (default: BVLS, DAQP and
    ProxQP for WLS, DAQP and ProxQP for SLS/MLS, which solve the same eq. (8.1)), as a dict;
    a backend that fails is left out."""
    from .reference import reference_sls, reference_wls

    q, gf, su = case.normalised
    tol = reference_tolerance(case.cond)
    if backends is None:
        backends = ("bvls", "daqp", "proxqp") if method == "wls" else ("daqp", "proxqp")
    out = {}
    for backend in backends:
        try:
            if method == "wls":
                u = reference_wls(q, gamma * gf, backend, tol=tol).u
            else:
                u = reference_sls(q, backend, tol=tol, stage_one=case.stage_one).u
        except Exception:  # noqa: BLE001 (a failing reference is left out, not fatal)
            continue
        out[backend] = np.clip(u * su, case.umin, case.umax)
    return out


def stage_one_tie(case):
    """2 (m + 2) sqrt(m) eps: the rounding level of the stage-1 gap -- a bound on the rounding
    of the two residuals ||Wv (B u - v)|| (sums of m products and the demand, |Wv B| |u| <=
    ||Wv B||_F sqrt(m) s_u), of u itself and of the norm, relative to the gap's denominator
    ||Wv B||_F s_u + ||Wv v||. Stage-1 values closer than this are ties; beyond it, the
    smaller is better lexicographically (eq. (8.1))."""
    m = case.B.shape[1]
    return 2.0 * (m + 2) * np.sqrt(m) * _EPS


def _norms(case, u, uref):
    """(||Wv (B u - v)||, the same of ``uref``, ||Wu (u - ud)||, the same of ``uref``)."""
    p = case.problem
    return (np.linalg.norm(p.Wv @ (p.B @ u - p.v)), np.linalg.norm(p.Wv @ (p.B @ uref - p.v)),
            np.linalg.norm(p.Wu @ (u - p.ud)), np.linalg.norm(p.Wu @ (uref - p.ud)))


def stages(case, u, uref):
    """(stage-1 gap, stage-2 gap) of ``u`` against ``uref`` (SLS/MLS, module doc), each
    negative where ``u`` is better."""
    r, rr, e, er = _norms(case, u, uref)
    su, nB, nv, nWu, _ = case.scales
    return (float((r - rr) / ((nB * su + nv) or 1.0)),
            float((e - er) / max(er, U_FLOOR * nWu * su)))


def gap(case, method, u, uref, gamma):
    """The scale-free gap of ``u`` against ``uref`` (module doc); negative when ``u`` is
    better."""
    if method == "wls":
        r, rr, e, er = _norms(case, u, uref)
        su, nB, nv, nWu, nud = case.scales
        den = gamma * rr ** 2 + er ** 2 + gamma * nv ** 2 + nud ** 2 + \
            (U_FLOOR * su) ** 2 * (gamma * nB ** 2 + nWu ** 2)
        return float((gamma * r ** 2 + e ** 2 - gamma * rr ** 2 - er ** 2) / (den or 1.0))
    s1, s2 = stages(case, u, uref)
    if s1 > wrong_threshold(case.cond) or s1 < -stage_one_tie(case):
        # a stage 1 better than the reference's beyond rounding wins (the reference is then
        # not a stage-1 minimiser, and its stage 2 is that of another set)
        return s1
    return max(s1, s2)


# ---------------------------------------------------------------------------------------------
# running the solvers


def _gamma_of(case, method):
    from .problem import problem_gamma

    return problem_gamma(case.problem, case.gamma, 100.0) if method == "wls" else None


def solve(case, method, engine, entry="function"):
    """(u, status, iterations) of one method/engine/entry point on the case."""
    from . import mls_alloc, sls_alloc, wls_alloc
    funcs = {"wls": wls_alloc, "sls": sls_alloc, "mls": mls_alloc}
    args = (case.B, case.v, case.umin, case.umax, case.Wv, case.Wu, case.ud)
    kw = dict(u0=case.u0, W0=case.W0, imax=case.imax, engine=engine)
    if entry == "function":
        if method == "wls":
            kw["gamma"] = case.gamma
        r = funcs[method](*args, **kw)
        return r.u, r.status, r.iterations
    from . import compiled
    if entry == "trajectory":
        return _trajectory_sample(case, method)
    if entry == "solver":
        extra = {"gamma": case.gamma} if method == "wls" else {}
        s = compiled.Solver(method, case.B, case.Wv, case.Wu, case.ud, imax=case.imax, **extra)
        sol = s.solve(case.v, case.umin, case.umax, case.u0, case.W0)
        return np.array(sol.u), _status(sol.optimal, sol.iterations, case.cap), sol.iterations
    batch = {"wls": compiled.wls_alloc_batch, "sls": compiled.sls_alloc_batch,
             "mls": compiled.mls_alloc_batch}[method]
    kw = dict(u0=case.u0, W0=case.W0, imax=case.imax, workers=1)
    if method == "wls":
        kw["gamma"] = case.gamma
    res = batch(case.B, case.v[:, None], case.umin, case.umax, case.Wv, case.Wu, case.ud, **kw)
    return (res.u[:, 0], _status(bool(res.optimal[0]), int(res.iterations[0]), case.cap),
            int(res.iterations[0]))


def _trajectory_sample(case, method):
    """The case as one sample of ``simulate_allocation`` (compiled trajectory kernel), started
    from the case's u0/W0, with rate limits just wide enough to leave the position box as it
    is (the rate-limited box of eq. (7.7) is computed, and equals the case's)."""
    from .simulate import simulate_allocation

    T = 0.02
    width = (case.umax - case.umin) * (1.01 / T)
    kw = {"gamma": case.gamma} if method == "wls" and case.gamma is not None else {}
    tr = simulate_allocation(case.B, case.v[:, None], np.column_stack([case.umin, case.umax]),
                             np.column_stack([-width, width]), T, method=method, Wv=case.Wv,
                             Wu=case.Wu, ud=case.ud, imax=case.imax, u_init=case.u0,
                             W_init=case.W0, **kw)
    it = int(tr.iterations[0])
    return tr.u[:, 0].copy(), _status(bool(tr.optimal[0]), it, case.cap), it


def _status(optimal, iterations, imax):
    """The status the boolean entry points report: OPTIMAL, or not optimal (a cap when the
    count reached imax, else an inaccurate result)."""
    if optimal:
        return Status.OPTIMAL
    return Status.ITERATION_LIMIT if iterations >= imax else Status.INACCURATE


@dataclass
class CampaignResult:
    """Counts per (family, method, engine, entry), the worst cases, the runtime and the number
    of worker processes."""

    n: int
    seed: int
    counts: dict = field(default_factory=dict)
    worst: list = field(default_factory=list)
    seconds: float = 0.0
    jobs: int = 1
    cpu_seconds: float = 0.0

    @property
    def failures(self):
        """Wrong optima, bound violations, NaN, unreported caps and exceptions, summed."""
        keys = ("wrong_optimal", "bound_violations", "nan", "unreported_caps", "exceptions")
        return sum(c[k] for c in self.counts.values() for k in keys)

    @property
    def ms_per_problem(self):
        """Wall time per problem (all methods, engines, entry points and references)."""
        return 1e3 * self.seconds / self.n

    @property
    def cpu_ms_per_problem(self):
        """CPU time per problem, summed over the processes: n times it over the number of
        free cores is the wall time to expect."""
        return 1e3 * self.cpu_seconds / self.n

    def to_json(self):
        return {"schema": 1, "command": "fuzz", "n": self.n, "seed": self.seed,
                "seconds": round(self.seconds, 2), "cpu_seconds": round(self.cpu_seconds, 2),
                "jobs": self.jobs,
                "failures": self.failures, "passed": self.failures == 0,
                "table": [dict(zip(("family", "method", "engine", "entry"), key), **c)
                          for key, c in sorted(self.counts.items())],
                "worst": self.worst}

    def markdown(self):
        head = ("family", "method", "engine", "entry") + COUNTS
        lines = [f"Fuzz campaign: {self.n} problems, seed {self.seed}, {self.seconds:.1f} s on "
                 f"{self.jobs} process{'es' if self.jobs > 1 else ''} "
                 f"({self.ms_per_problem:.1f} ms per problem, {self.cpu_ms_per_problem:.1f} ms "
                 "of CPU).", "",
                 "| " + " | ".join(h.replace("_", " ") for h in head) + " |",
                 "|" + "---|" * len(head)]
        for key, c in sorted(self.counts.items()):
            lines.append("| " + " | ".join(map(str, key + tuple(c[h] for h in COUNTS))) + " |")
        if self.worst:
            lines += ["", "Worst cases (gap, status, one-line repro):", ""]
            lines += [f"- {w['gap']:.3g} {w['status']} `{w['repro']}`" for w in self.worst]
        return "\n".join(lines) + "\n"


def require_crossval():
    """Raise the error naming the ``[crossval]`` extra when a reference backend is missing."""
    for mod in ("daqp", "proxsuite", "qpsolvers"):
        if importlib.util.find_spec(mod) is None:
            raise MissingDependencyError(f"the fuzz campaign needs {mod!r} (reference solver): "
                                         "pip install 'flightopt[crossval]'")


def run_campaign(n, seed=0, families=None, methods=ALL_METHODS, engines=ENGINES, entries=None,
                 progress=None, worst=10, jobs=1, all_references=False):
    """Run ``n`` problems (cycling through ``families``) with every method, engine and entry
    point; returns a :class:`CampaignResult`. ``progress`` is called with the number done.

    References: BVLS and DAQP (WLS), DAQP (SLS/MLS) on every problem; ProxQP as the
    tie-breaker, on the problems where those disagree or fail, or where a result reported
    optimal is off the best of them by more than a tenth of the wrong-threshold; on every
    problem with ``all_references``. A result is then judged against all references computed.
    ``jobs`` > 1 runs chunks of consecutive problems in that many worker processes; every
    problem has its own seed (:func:`make_case`), so the result does not depend on ``jobs``
    (the runtime aside)."""
    require_crossval()
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InvalidValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    families = list(FAMILIES) if families is None else list(families)
    spec = (seed, tuple(families), tuple(methods), tuple(engines),
            None if entries is None else tuple(entries), worst, bool(all_references))
    out = CampaignResult(n, seed, jobs=jobs)
    t0, c0 = time.perf_counter(), _cpu()
    done = 0
    if jobs == 1:
        for i in range(n):
            _merge(out, _run_chunk(spec, i, i + 1), worst)
            done += 1
            if progress is not None:
                progress(done)
    else:
        size = max(1, min(100, n // (20 * jobs)))
        with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(_run_chunk, spec, a, min(n, a + size)): min(n, a + size) - a
                       for a in range(0, n, size)}
            for f in as_completed(futures):
                _merge(out, f.result(), worst)
                done += futures[f]
                if progress is not None:
                    progress(done)
    out.seconds = time.perf_counter() - t0
    out.cpu_seconds = _cpu() - c0
    return out


def _cpu():
    """CPU seconds of this process and its finished children (the workers)."""
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + ch.ru_utime + ch.ru_stime


def _merge(out, part, worst):
    """Add a chunk's (counts, worst cases) to ``out``; the worst cases in a total order (gap,
    then repro line), so that the merged list does not depend on the chunking."""
    counts, cases = part
    for key, c in counts.items():
        t = out.counts.setdefault(key, dict.fromkeys(COUNTS, 0))
        for k, x in c.items():
            t[k] = t.get(k, 0) + x
    out.worst = sorted(out.worst + cases, key=lambda w: (-w["gap"], w["repro"]))[:worst]


def _run_chunk(spec, start, stop):
    """(counts, worst cases) of the problems ``start ... stop - 1`` of a campaign."""
    seed, families, methods, engines, entries, worst, all_refs = spec
    counts, cases = {}, []
    for i in range(start, stop):
        case = make_case(families[i % len(families)], seed, i)
        if case.cond > 1e8:
            continue
        l2 = [m for m in methods if m in METHODS]
        runs = {m: [(engine, entry, _attempt(case, m, engine, entry)) for engine in engines
                    for entry in (ENTRIES[engine] if entries is None else
                                  [e for e in entries if e in ENTRIES[engine]])]
                for m in l2}
        for m in methods:
            if m in SEQUENTIAL_OTHERS and _other_options(case, m) is not None:
                runs[m] = [("default", "function", _attempt_other(case, m))]
        # SLS, MLS and the other methods of (8.1) solve the same problem: one set of
        # references for all of them
        for kind in ("wls", "two-stage"):
            ms = [m for m in runs if (m == "wls") == (kind == "wls")]
            if ms:
                _judge_kind(case, ms, runs, all_refs, counts, cases)
        for m in methods:
            if m not in METHODS and m not in SEQUENTIAL_OTHERS:
                _judge_other(case, m, counts, cases)
    cases.sort(key=lambda w: (-w["gap"], w["repro"]))
    return counts, cases[:worst]


def _attempt(case, method, engine, entry):
    """(u, status, iterations) of :func:`solve`, or the exception it raised."""
    try:
        return solve(case, method, engine, entry)
    except Exception as exc:  # noqa: BLE001 (counted, and the case kept for its repro)
        return exc


def _attempt_other(case, method):
    """(u, status, iterations) of :func:`solve_other`, or the exception it raised."""
    try:
        r = solve_other(case, method)
    except Exception as exc:  # noqa: BLE001 (counted, and the case kept for its repro)
        return exc
    return np.asarray(r.u), r.status, r.iterations


def _judge_kind(case, ms, runs, all_refs, counts, cases):
    """Compute the references for the methods ``ms`` (one kind of problem), with the
    tie-breaker when needed, and count every run of them."""
    method = ms[0]
    g = _gamma_of(case, method)
    thr = wrong_threshold(case.cond)
    kind = "wls" if method == "wls" else "two-stage"
    refs = references(case, method, g, None if all_refs else CHEAP_REFERENCES[kind])
    verdict = _verdict(case, method, g, thr, refs)
    if not all_refs and _needs_tiebreak(case, ms, runs, g, thr, refs, verdict):
        refs.update(references(case, method, g, ("proxqp",)))
        verdict = _verdict(case, method, g, thr, refs)
    for m in ms:
        for engine, entry, res in runs[m]:
            key = (case.family, m, engine, entry)
            c = counts.setdefault(key, dict.fromkeys(COUNTS, 0))
            c["problems"] += 1
            _judge(c, case, m, engine, entry, res, verdict, g, thr, cases)


def _verdict(case, method, g, thr, refs):
    """(best reference, whether the references disagree beyond ``thr``); (None, True) without
    any reference."""
    if not refs:
        return None, True
    names = list(refs)
    best = min(names, key=lambda b: gap(case, method, refs[b], refs[names[0]], g))
    uref = refs[best]
    return uref, any(gap(case, method, refs[b], uref, g) > thr for b in names)


def _needs_tiebreak(case, ms, runs, g, thr, refs, verdict):
    """Whether ProxQP must decide: the references computed disagree or failed, or some result
    reported optimal is off their best by more than a tenth of ``thr``."""
    uref, disagree = verdict
    if disagree or len(refs) < len(CHEAP_REFERENCES["wls" if ms[0] == "wls" else "two-stage"]):
        return True
    return any(not isinstance(res, Exception) and res[1] is Status.OPTIMAL
               and np.all(np.isfinite(res[0])) and gap(case, m, res[0], uref, g) > 0.1 * thr
               for m in ms for _, _, res in runs[m])


def _judge(c, case, method, engine, entry, res, verdict, g, thr, cases):
    if isinstance(res, Exception):
        c["exceptions"] += 1
        cases.append(dict(gap=np.inf, status=f"{type(res).__name__}: {res}"[:120],
                          repro=_repro_line(case, method, engine, entry)))
        return
    u, status, it = res
    c[status.value] = c.get(status.value, 0) + 1
    if not np.all(np.isfinite(u)):
        c["nan"] += 1
        return
    if np.any(u < case.umin) or np.any(u > case.umax):
        c["bound_violations"] += 1
    uref, disagree = verdict
    if disagree:
        c["refs_disagree"] += 1
        return
    d = gap(case, method, u, uref, g)
    if status is Status.OPTIMAL and d < -stage_one_tie(case) and method != "wls" and \
            stages(case, u, uref)[1] > thr:
        c["stage1_better"] += 1  # better lexicographically; counted apart, not wrong
    if status is Status.OPTIMAL and d > thr:
        c["wrong_optimal"] += 1
        if it >= case.cap:
            c["unreported_caps"] += 1
        cases.append(dict(gap=d, status=status.value,
                          repro=_repro_line(case, method, engine, entry)))


def _other_options(case, method):
    """The options ``method`` (one of :data:`OTHER_METHODS`) needs for ``case``, or None when
    the case is outside its domain: direct allocation needs 0 in the box (§7.3.2, refused
    there with a ValueError that says so); daisy-chain allocation gets two groups."""
    if method == "dir":
        return {} if np.all(case.umin <= 0.0) and np.all(case.umax >= 0.0) else None
    if method == "daisy":
        m = case.B.shape[1]
        return {"groups": [list(range(m // 2)), list(range(m // 2, m))]}
    return {}


def solve_other(case, method):
    """The result of ``allocate(case.problem, method)`` with :func:`_other_options`, or None
    when the case is outside the method's domain."""
    from .methods import allocate

    opts = _other_options(case, method)
    return None if opts is None else allocate(case.problem, method, **opts)


def _judge_other(case, method, counts, cases):
    """Count one run of a method of :data:`OTHER_METHODS`: its status, an exception, NaN, or
    a u outside the box (no reference: these methods solve other problems)."""
    if _other_options(case, method) is None:
        return
    c = counts.setdefault((case.family, method, "default", "function"), dict.fromkeys(COUNTS, 0))
    c["problems"] += 1
    try:
        r = solve_other(case, method)
    except Exception as exc:  # noqa: BLE001 (counted, and the case kept for its repro)
        c["exceptions"] += 1
        cases.append(dict(gap=np.inf, status=f"{type(exc).__name__}: {exc}"[:120],
                          repro=_repro_line(case, method, "default", "function")))
        return
    c[r.status.value] = c.get(r.status.value, 0) + 1
    u = np.asarray(r.u)
    if not np.all(np.isfinite(u)):
        c["nan"] += 1
    elif np.any(u < case.umin) or np.any(u > case.umax):
        c["bound_violations"] += 1
        cases.append(dict(gap=np.inf, status="outside the box",
                          repro=_repro_line(case, method, "default", "function")))


def _repro_line(case, method, engine, entry):
    return (f"python -c \"from flightopt.allocation.fuzz import repro; "
            f"print(repro('{case.family}', {case.seed}, {case.index}, '{method}', '{engine}', "
            f"'{entry}'))\"")


def repro(family, seed, index, method, engine, entry="function"):
    """Re-run one case: a dict with the gap against the best reference, the status, the
    threshold and the case itself."""
    case = make_case(family, seed, index)
    if method in OTHER_METHODS and method not in SEQUENTIAL_OTHERS:
        r = solve_other(case, method)
        return dict(status=None if r is None else r.status.value,
                    u=None if r is None else np.asarray(r.u), case=case)
    g = _gamma_of(case, method)
    refs = references(case, method, g)
    if method in SEQUENTIAL_OTHERS:
        r = solve_other(case, method)
        u, status, it = np.asarray(r.u), r.status, r.iterations
    else:
        u, status, it = solve(case, method, engine, entry)
    gaps = {b: gap(case, method, u, r, g) for b, r in refs.items()}
    return dict(status=status.value, iterations=it, gaps=gaps,
                threshold=wrong_threshold(case.cond), cond=case.cond, case=case)
