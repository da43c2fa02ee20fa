"""Python entry points of the compiled allocators.

Three levels, all giving the iterates of the readable implementation:

* :func:`wls_alloc`, :func:`sls_alloc`, :func:`mls_alloc` -- the signatures and
  :class:`~flightopt.allocation.AllocationResult` of the reference functions, same validation.
* :class:`WlsSolver`, :class:`SlsSolver`, :class:`MlsSolver` -- B and the weights fixed once, a
  :meth:`Solver.solve` (or :meth:`Solver.solve_next`, hot-started from the previous solution)
  call per sample with little Python between the caller and the kernel.
* :func:`wls_alloc_batch` (and SLS/MLS twins) -- many independent problems in one call.
"""

import os
import queue
import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..._validate import as_array, as_matrix, as_vector, check_bounds, positive_float, positive_int
from ...exceptions import DimensionError, InvalidValueError
from .. import kkt
from ..active_set import initial_point
from ..problem import AllocationProblem, problem_gamma
from ..result import make_result
from . import _kernels
from ._active_set import new_work
from ._linalg import RANK_TOL

__all__ = ["wls_alloc", "sls_alloc", "mls_alloc", "Solver", "WlsSolver", "SlsSolver",
           "MlsSolver", "Solution", "BatchResult", "wls_alloc_batch", "sls_alloc_batch",
           "mls_alloc_batch", "make_pack"]

_CODES = {"wls": _kernels.WLS, "sls": _kernels.SLS, "mls": _kernels.MLS}
_DIAG_MARGIN = 1e-5  # structured WLS steps only when sigma_min(A_F)/sigma_max(A_F) >> 1e-10


def _rank_data(C):
    tol = RANK_TOL * np.linalg.norm(C)  # = active_set.rank_tolerance
    return tol, int(np.linalg.matrix_rank(C, tol=tol))


def make_pack(method, B, Wv, Wu, ud, gamma=None, imax=100):
    """The packed problem ``(F, I)`` for the kernels (see :mod:`._kernels`), with fresh work
    buffers.

    Parameters
    ----------
    method : {"wls", "sls", "mls"}
    B : ndarray, shape (k, m)
    Wv : ndarray, shape (k, k)
    Wu : ndarray, shape (m, m)
    ud : ndarray, shape (m,)
    gamma : float
        WLS weight (required for ``"wls"``).
    imax : int
        Iteration cap stored in the header.

    Returns
    -------
    F : ndarray of float64
    I : ndarray of int64
    """
    k, m = B.shape
    dw = np.diag(Wu).copy()
    diagonal = bool(np.array_equal(Wu, np.diag(dw)))
    ipar = np.zeros(4, np.int64)
    fpar = np.zeros(_kernels.NPAR)
    fpar[_kernels.COND] = kkt.condition(Wv @ B)  # for the check of ._kkt
    fpar[_kernels.MU] = kkt.weight_floor(Wu)
    ipar[0] = _CODES[method]
    if method == "wls":
        sWv = np.sqrt(gamma) * Wv
        A1 = sWv @ B
        M1 = np.vstack([A1, Wu])
        fpar[0] = np.linalg.norm(M1)
        if diagonal and np.abs(dw).min() > _DIAG_MARGIN * fpar[0]:
            ipar[1] = k
            M2 = A1 / dw
        else:
            M2 = np.zeros((1, m))
        M3, c1, c2 = sWv, Wu @ ud, dw
    elif method == "sls":
        M1 = Wv @ B
        M2, M3, c1, c2 = Wu, Wv, Wu @ ud, dw
        fpar[0], fpar[1] = np.linalg.norm(M1), np.linalg.norm(Wu)
        fpar[2], ipar[3] = _rank_data(M1)
        ipar[2] = diagonal
    else:
        if not diagonal:
            raise InvalidValueError("mls_alloc requires a diagonal Wu (Lötstedt's change of variables)")
        w = np.abs(dw)
        M1 = Wv @ B / w
        M2, M3, c1, c2 = np.zeros((1, 1)), Wv, Wv @ (B @ ud), w
        fpar[0] = np.linalg.norm(M1)
        fpar[2], ipar[3] = _rank_data(M1)
    fw, iw = new_work(max(M1.shape[0], m), m, k)
    offsets = _kernels.layout(M1.shape[0], m, M2.shape[0], M2.shape[1], k, c1.size, fw.size)
    F = np.empty(offsets[-1])
    for a, lo, hi in zip((M1, M2, M3, c1, c2, ud, fpar, np.zeros(m), np.zeros(m), fw), offsets,
                         offsets[1:]):
        F[lo:hi] = np.ravel(a)
    I = np.zeros(_kernels.HEADER + iw.size, np.int64)
    I[:4] = ipar
    I[4:10] = k, m, M1.shape[0], M2.shape[0], M2.shape[1], c1.size
    I[_kernels.IMAX] = imax
    I[_kernels.HEADER:] = iw
    return F, I


def _packed_view(F, I, item):
    """The view of F holding item 7 (the multipliers) or 8 (the solution of a Solver)."""
    k, m, n1, r2, c2, lc1 = I[4:10]
    offsets = _kernels.layout(n1, m, r2, c2, k, lc1, 0)
    return F[offsets[item]:offsets[item + 1]]


def _gamma(prob, gamma, gamma0):
    return problem_gamma(prob, gamma, gamma0)


_PACKS = OrderedDict()  # prepared problems of the drop-in functions, least recently used first
_PACKS_MAX = 16
_PACKS_LOCK = threading.Lock()  # one kernel call and the read of its multipliers at a time


def _prepared(method, prob, imax, gamma=None, gamma0=None, pristine=False):
    """``(gamma, F, I)`` for (method, B, Wv, Wu, ud, gamma, imax): packed once and kept for
    later calls with the same data (compared by content), so that a loop over samples does
    not redo eq. (8.5) and the packing every time. The caller holds ``_PACKS_LOCK``.
    ``pristine``: a pack kept apart that no kernel runs on (the batches copy it, so that their
    answers do not depend on earlier calls)."""
    if method == "wls":
        gamma = None if gamma is None else positive_float(gamma, "gamma")
        gamma0 = positive_float(gamma0, "gamma0") if gamma is None else None
    key = (method, prob.B.shape, prob.B.tobytes(), prob.Wv.tobytes(), prob.Wu.tobytes(),
           prob.ud.tobytes(), gamma, gamma0, imax, pristine)
    hit = _PACKS.get(key)
    if hit is None:
        g = _gamma(prob, gamma, gamma0) if method == "wls" else None
        hit = (g, *make_pack(method, prob.B, prob.Wv, prob.Wu, prob.ud, g, imax))
        _PACKS[key] = hit
        if len(_PACKS) > _PACKS_MAX:
            _PACKS.popitem(last=False)
    else:
        _PACKS.move_to_end(key)
    return hit


def _run(method, prob, u0, W0, imax, trace, gamma=None, gamma0=None):
    imax = positive_int(imax, "imax")
    if prob.k == 0:  # nothing to allocate: the reference's projection of ud onto the box
        return _projection(method, prob, u0, W0, imax, trace, gamma, gamma0)
    u0, W0 = initial_point(prob.umin, prob.umax, u0, W0)
    m = prob.m
    buf = np.empty((imax + 1 if trace else 0, m))
    u, W = np.empty(m), np.empty(m, np.int8)
    with _PACKS_LOCK:
        g, F, I = _prepared(method, prob, imax, gamma, gamma0)
        it, conv, it1 = _kernels.run(F, I, prob.v, prob.umin, prob.umax, u0, W0, 3, u, W, buf)
        lam = _packed_view(F, I, 7).copy()
        fpar = _packed_view(F, I, 6)
        status, info = kkt.verdict(conv != _kernels.CAP, fpar[_kernels.KKT], fpar[_kernels.COND])
    iterates = [row.copy() for row in buf[:it + 1]] if trace else None
    return u, W, it, it1, status, lam, iterates, g, info


def _projection(method, prob, u0, W0, imax, trace, gamma, gamma0):
    """k = 0 through the reference (the projection of ud onto the box in the Wu-norm)."""
    from .. import mls_alloc as mls_ref
    from .. import sls_alloc as sls_ref
    from .. import wls_alloc as wls_ref

    args = (prob.B, prob.v, prob.umin, prob.umax, None, prob.Wu, prob.ud)  # (Wv is 0 x 0)
    if method == "wls":
        r = wls_ref(*args, gamma, u0, W0, imax, gamma0=gamma0, trace=trace)
    else:
        r = (sls_ref if method == "sls" else mls_ref)(*args, u0, W0, imax, trace=trace)
    info = {k: v for k, v in r.info.items() if k not in ("gamma", "phase_iterations")}
    it1 = r.info.get("phase_iterations", (r.iterations, 0))[0]
    return (r.u, r.W, r.iterations, it1, r.status, r.multipliers,
            None if r.trace is None else list(r.trace), r.info.get("gamma"), info)


def wls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, gamma=None, u0=None, W0=None,
              imax=100, *, gamma0=100.0, trace=False):
    """Compiled :func:`flightopt.allocation.wls_alloc` (thesis Alg. 8.3): same arguments, same
    result. With diagonal Wu each iteration costs O(k^2 m) (a QR with k or |F| columns)."""
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    u, W, it, _, status, lam, iterates, g, info = _run("wls", prob, u0, W0, imax, trace, gamma,
                                                       gamma0)
    return make_result(prob, u, W, it, status, lam, "wls", iterates, gamma=g, **info)


def sls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=100, *,
              trace=False):
    """Compiled :func:`flightopt.allocation.sls_alloc` (thesis Alg. 8.2): same arguments, same
    result (``info["phase_iterations"]`` included)."""
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    u, W, it, it1, status, lam, iterates, _, info = _run("sls", prob, u0, W0, imax, trace)
    return make_result(prob, u, W, it, status, lam, "sls", iterates,
                       phase_iterations=(it1, it - it1), **info)


def mls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=100, *,
              trace=False):
    """Compiled :func:`flightopt.allocation.mls_alloc` (Lötstedt's method, diagonal Wu)."""
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    if not np.array_equal(prob.Wu, np.diag(np.diag(prob.Wu))):
        raise InvalidValueError("mls_alloc requires a diagonal Wu (Lötstedt's change of variables)")
    u, W, it, _, status, lam, iterates, _, info = _run("mls", prob, u0, W0, imax, trace)
    return make_result(prob, u, W, it, status, lam, "mls", iterates, **info)


class Solution(NamedTuple):
    """Result of :meth:`Solver.solve` (no residual or multipliers, for speed).

    ``u`` and ``W`` are views of the solver's buffers, overwritten by its next solve: copy them
    to keep them. Passing them back as ``u0``/``W0`` is fine."""

    u: np.ndarray
    """Actuator positions, shape (m,), inside the box."""
    W: np.ndarray
    """Working set (int8, shape (m,)), the hot start of the next sample."""
    iterations: int
    optimal: bool


_solver_run, _solver_next = _kernels.solver_run, _kernels.solver_next


class Solver:
    """A compiled allocator with B and the weights fixed, for repeated calls.

    Parameters
    ----------
    method : {"wls", "sls", "mls"}
    B : array_like, shape (k, m)
    Wv, Wu, ud :
        As for :func:`flightopt.allocation.wls_alloc` (validated once here).
    gamma : float, optional
        WLS weight; ``None`` uses eq. (8.5) with ``gamma0``. Ignored by SLS and MLS.
    gamma0 : float
    imax : int
        Iteration cap of every solve.
    """

    def __init__(self, method, B, Wv=None, Wu=None, ud=None, gamma=None, *, gamma0=100.0,
                 imax=100):
        if method not in _CODES:
            raise InvalidValueError(f"method must be one of {sorted(_CODES)}, got {method!r}")
        B = as_matrix(B, "B")
        k, m = B.shape
        prob = AllocationProblem(B, np.zeros(k), -np.ones(m), np.ones(m), Wv, Wu, ud)
        self.method, self.k, self.m = method, k, m
        self.imax = positive_int(imax, "imax")
        self.gamma = _gamma(prob, gamma, gamma0) if method == "wls" else None
        F, I = make_pack(method, prob.B, prob.Wv, prob.Wu, prob.ud, self.gamma, self.imax)
        self._Z, self._F, self._I, self._W = _kernels.solver_buffer(F, I, m)
        self._none = np.zeros(m)
        self._none_W = np.zeros(m, np.int8)
        self._u = _packed_view(self._F, self._I, 8)  # written by the kernels
        # one Solution per kernel code 2 * iterations + converged: a call only picks one
        self._solutions = [Solution(self._u, self._W, c >> 1, (c & 1) == 1)
                           for c in range(2 * self.imax + 2)]
        for kernel in (_solver_run, _solver_next):
            if not kernel.signatures:  # compile (or load) the one signature, then freeze
                if kernel is _solver_run:
                    self.solve(np.zeros(k), -np.ones(m), np.ones(m), np.zeros(m), self._none_W)
                else:
                    self.solve_next(np.zeros(k), -np.ones(m), np.ones(m))
                kernel.disable_compile()
        self._Z[2] = 0.0  # the next solve_next starts cold

    def solve(self, v, umin, umax, u0=None, W0=None):
        """Allocate ``v`` (shape (k,)) in the box ``[umin, umax]`` (shape (m,)), optionally
        hot-started from ``u0``/``W0`` (§8.3.1); returns a :class:`Solution` whose arrays are
        overwritten by the next call.

        C-contiguous float64 arrays (int8 for ``W0``, as in a previous :class:`Solution`) go
        straight to the kernel; anything else is converted and checked first."""
        start = 0
        if u0 is None:
            u0 = self._none
        else:
            start = 1
        if W0 is None:
            W0 = self._none_W
        else:
            start += 2
        try:
            c = _solver_run(self._Z, v, umin, umax, u0, W0, start)
        except TypeError:  # not the kernel's types: convert, check and retry
            c = _kernels.SHAPE
        if c < 0:
            v, umin, umax, u0, W0 = self._checked(v, umin, umax, u0 if start & 1 else None,
                                                  W0 if start & 2 else None)
            c = _solver_run(self._Z, v, umin, umax, u0, W0, start)
            if c < 0:  # the checks above reject whatever the kernel does
                raise InvalidValueError(f"invalid input (kernel code {c})")
        return self._solutions[c]

    def solve_next(self, v, umin, umax):
        """:meth:`solve` hot-started from the previous solution of this solver (cold the first
        time): the real-time loop of §8.3.1 with the fewest arguments."""
        try:
            c = _solver_next(self._Z, v, umin, umax)
        except TypeError:
            c = _kernels.SHAPE
        if c < 0:
            v, umin, umax, _, _ = self._checked(v, umin, umax, None, None)
            c = _solver_next(self._Z, v, umin, umax)
            if c < 0:
                raise InvalidValueError(f"invalid input (kernel code {c})")
        return self._solutions[c]

    def _checked(self, v, umin, umax, u0, W0):
        """Validated copies of the arguments; raises the error naming the argument at fault."""
        m = self.m
        v = as_vector(v, "v", self.k)
        umin, umax = check_bounds(umin, umax, m)
        u0 = self._none if u0 is None else as_vector(u0, "u0", m)
        if W0 is None:
            W0 = self._none_W
        else:
            W0 = as_vector(W0, "W0", m)
            if not np.all(np.isin(W0, (-1, 0, 1))):
                raise InvalidValueError("W0 entries must be -1, 0 or +1")
            W0 = W0.astype(np.int8)
        return v, umin, umax, u0, W0


class WlsSolver(Solver):
    """:class:`Solver` for WLS (Alg. 8.3): ``WlsSolver(B, Wv, Wu, gamma).solve(v, umin, umax,
    u0, W0)``."""

    def __init__(self, B, Wv=None, Wu=None, gamma=None, ud=None, *, gamma0=100.0, imax=100):
        super().__init__("wls", B, Wv, Wu, ud, gamma, gamma0=gamma0, imax=imax)


class SlsSolver(Solver):
    """:class:`Solver` for SLS (Alg. 8.2)."""

    def __init__(self, B, Wv=None, Wu=None, ud=None, *, imax=100):
        super().__init__("sls", B, Wv, Wu, ud, imax=imax)


class MlsSolver(Solver):
    """:class:`Solver` for MLS (Lötstedt, diagonal Wu)."""

    def __init__(self, B, Wv=None, Wu=None, ud=None, *, imax=100):
        super().__init__("mls", B, Wv, Wu, ud, imax=imax)


@dataclass(frozen=True)
class BatchResult:
    """Outcome of a batch of independent allocations (one column per problem).

    Attributes
    ----------
    u : ndarray, shape (m, N)
    W : ndarray of int8, shape (m, N)
    iterations : ndarray of int, shape (N,)
    optimal : ndarray of bool, shape (N,)
    residual : ndarray, shape (k, N)
        ``B u - v`` per column.
    method : str
    """

    u: np.ndarray
    W: np.ndarray
    iterations: np.ndarray
    optimal: np.ndarray
    residual: np.ndarray
    method: str


def _columns(x, name, m, N):
    """A (m,) vector shared by N problems as an (m, 1) float array, or an (m, N) one. Values
    are checked by the batch kernel, which reports the first bad column."""
    if np.ndim(x) <= 1:
        return as_vector(x, name, m, finite=False)[:, None]
    return as_matrix(x, name, m, N, finite=False)


def _bad_column(code, n, V, lo, hi, U0, W0, m):
    """Raise the error that names the argument at fault in column n (kernel ``code``)."""
    col = lambda a: a[:, min(n, a.shape[1] - 1)]
    if code == _kernels.BAD_W0:
        raise InvalidValueError(f"W0[:, {n}] entries must be -1, 0 or +1, got {col(W0)}")
    as_vector(col(V), f"V[:, {n}]")
    as_vector(col(U0), f"u0[:, {n}]")
    check_bounds(col(lo), col(hi), m, (f"umin[:, {n}]", f"umax[:, {n}]"))
    raise InvalidValueError(f"invalid input in problem {n} (kernel code {code})")


MIN_CHUNK = 256  # problems per thread below which a batch is not worth splitting
CHUNKS = 4  # column ranges per thread


def default_workers(N):
    """Threads for a batch of N problems: one per usable CPU, at most one per MIN_CHUNK."""
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(cpus or 1, N // MIN_CHUNK))


def _batch(method, B, V, umin, umax, Wv, Wu, ud, gamma, u0, W0, imax, gamma0, workers):
    Bs = as_array(B, "B")
    many = Bs.ndim == 3
    B0 = as_matrix(Bs[0] if many else Bs, "B")
    k, m = B0.shape
    V = as_matrix(V, "V", k, None, finite=False)
    N = V.shape[1]
    if N == 0:
        raise DimensionError("V must have at least one column (one problem per column)")
    if many and Bs.shape != (N, k, m):
        raise DimensionError(f"B must have shape ({k}, {m}) or (N, {k}, {m}) with N = {N}, got {Bs.shape}")
    lo, hi = _columns(umin, "umin", m, N), _columns(umax, "umax", m, N)
    U0 = _columns(u0, "u0", m, N) if u0 is not None else np.zeros((m, 1))
    W0c = _columns(W0, "W0", m, N) if W0 is not None else np.zeros((m, 1))
    start = (u0 is not None) + 2 * (W0 is not None)
    imax = positive_int(imax, "imax")
    workers = default_workers(N) if workers is None else positive_int(workers, "workers")
    U, Ws = np.empty((m, N)), np.empty((m, N), np.int8)
    iters, conv = np.empty(N, np.int64), np.empty(N, np.bool_)

    def pack(n):
        prob = AllocationProblem(Bs[n] if many else B0, np.zeros(k), -np.ones(m), np.ones(m),
                                 Wv, Wu, ud)  # B and the weights; the kernel checks the rest
        if many:
            g = _gamma(prob, gamma, gamma0) if method == "wls" else None
            return make_pack(method, prob.B, prob.Wv, prob.Wu, prob.ud, g, imax)
        with _PACKS_LOCK:  # one B for all: prepared once for repeated batches
            _, F, I = _prepared(method, prob, imax, gamma, gamma0, pristine=True)
        return F.copy(), I.copy()

    def solve(F, I, n0, n1):  # own pack and scratch: the kernel runs without the GIL
        return _kernels.batch(F, I, V, lo, hi, U0, W0c, start, n0, n1, U, Ws, iters, conv,
                              np.empty(k + 5 * m), np.empty(m, np.int8))

    if many:  # one pack per problem
        outcomes = [solve(*pack(n), n, n + 1) for n in range(N)]
    else:
        F, I = pack(0)
        if workers == 1:
            outcomes = [solve(F, I, 0, N)]
        else:  # several ranges per thread, so that a thread on a busy core takes fewer
            packs = queue.SimpleQueue()
            for _ in range(workers):
                packs.put((F.copy(), I.copy()))

            def task(a, b):
                own = packs.get()
                try:
                    return solve(*own, a, b)
                finally:
                    packs.put(own)
            edges = np.linspace(0, N, min(CHUNKS * workers, N) + 1).astype(int)
            with ThreadPoolExecutor(workers) as pool:
                outcomes = list(pool.map(task, edges[:-1], edges[1:]))
    bad = [(n, code) for code, n in outcomes if code != 0]
    if bad:
        n, code = min(bad)
        _bad_column(code, n, V, lo, hi, U0, W0c, m)
    res = np.einsum("nkm,mn->kn", Bs, U) if many else B0 @ U
    return BatchResult(U, Ws, iters, conv, res - V, method)


def wls_alloc_batch(B, V, umin, umax, Wv=None, Wu=None, ud=None, gamma=None, u0=None, W0=None,
                    imax=100, *, gamma0=100.0, workers=None):
    """WLS allocation (Alg. 8.3) of many independent problems in one compiled loop.

    Parameters
    ----------
    B : array_like, shape (k, m) or (N, k, m)
        One effectiveness matrix for all problems, or one per problem (then each problem is
        prepared separately, eq. (8.5) per B when ``gamma`` is None). A single B and its
        weights are prepared once and kept (compared by content) for later batches, each of
        which starts from a fresh copy.
    V : array_like, shape (k, N)
        One virtual control demand per column.
    umin, umax : array_like, shape (m,) or (m, N)
        Bounds, shared or per problem.
    u0, W0 : array_like, shape (m,) or (m, N), optional
        Starting points (default: cold start, the box midpoint).
    Wv, Wu, ud, gamma, imax, gamma0
        As for :func:`flightopt.allocation.wls_alloc`.
    workers : int, optional
        Threads solving contiguous column ranges at the same time (the kernel releases the GIL;
        each thread has its own copy of the solver's work buffers). Default: one per usable
        CPU, at most one per 256 problems. With a single B the answers do not depend on it,
        except in the last bits for m >= 24 actuators, whose updated factorisations carry the
        history of the solves before.

    Returns
    -------
    BatchResult
    """
    return _batch("wls", B, V, umin, umax, Wv, Wu, ud, gamma, u0, W0, imax, gamma0, workers)


def sls_alloc_batch(B, V, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=100, *,
                    workers=None):
    """SLS allocation (Alg. 8.2) of many problems; arguments as :func:`wls_alloc_batch`."""
    return _batch("sls", B, V, umin, umax, Wv, Wu, ud, None, u0, W0, imax, None, workers)


def mls_alloc_batch(B, V, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=100, *,
                    workers=None):
    """MLS allocation (diagonal Wu) of many problems; arguments as :func:`wls_alloc_batch`."""
    return _batch("mls", B, V, umin, umax, Wv, Wu, ud, None, u0, W0, imax, None, workers)
