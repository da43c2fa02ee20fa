"""Compiled heuristics: the pass loop of the cascaded generalized inverse
(:mod:`flightopt.allocation.cgi`) and the fixed-point iteration (:mod:`flightopt.allocation.fxp`)
in numba, same arguments and :class:`~flightopt.allocation.AllocationResult` (status HEURISTIC).
"""

import numpy as np
from numba import njit

from ..._validate import positive_int
from .._box import bound_set
from ..fxp import fxp_gain, fxp_start
from ..problem import SCALE_RANGE
from ..result import Status, make_result
from ._kernels import scaled_norm
from ._linalg import svd_lstsq
from .solvers import _PACKS_LOCK, _real_vector, cached, fixed_problem, problem_key

__all__ = ["cgi_alloc", "fxp_alloc"]

_RANGE_LO, _RANGE_HI = SCALE_RANGE


@njit(cache=True)
def _cgi_loop(B, Wv, Wu, ud, v, umin, umax, imax, u):
    """The pass loop of ``cgi._cgi`` into ``u``; returns the number of pseudoinverse solutions."""
    k, m = B.shape
    for i in range(m):
        u[i] = ud[i]
    free = np.ones(m, np.bool_)
    iterations = 0
    while iterations < imax:
        cols = np.flatnonzero(free)
        f = cols.size
        if f == 0:
            break
        iterations += 1
        Wff = np.empty((f, f))
        BF = np.empty((k, f))
        c = np.zeros(f)
        for a in range(f):
            for b in range(f):
                Wff[a, b] = Wu[cols[a], cols[b]]
            for j in range(m):
                c[a] += Wu[cols[a], j] * (u[j] - ud[j])
            for r in range(k):
                BF[r, a] = B[r, cols[a]]
        A = Wv @ np.linalg.solve(Wff.T.copy(), BF.T.copy()).T  # Wv B_F Wff^-1
        res = v - B @ u
        rtol = max(A.shape) * np.finfo(np.float64).eps  # scipy.linalg.pinv's default cut-off
        y = svd_lstsq(A, Wv @ res + A @ c, rtol, 0.0)
        step = np.linalg.solve(Wff, y - c)
        for a in range(f):
            u[cols[a]] += step[a]
        violated = False
        for j in range(m):
            if u[j] < umin[j] or u[j] > umax[j]:
                violated = True
                free[j] = False
                u[j] = min(max(u[j], umin[j]), umax[j])
        if not violated:
            break
    return iterations


@njit(cache=True, _nrt=False)
def _demand_code(B, Wv, v, umin, umax, y):
    """0 when v (k) and the box umin, umax (m) pass the checks of
    :class:`~flightopt.allocation.AllocationProblem` on them -- the sizes, finite values,
    umin <= umax, max(|umin|, |umax|) and ||Wv v|| zero or within ``SCALE_RANGE`` -- else -1
    (the caller then names the fault by those checks); ``y`` (k) is work."""
    k, m = B.shape
    if v.size != k or umin.size != m or umax.size != m:
        return -1
    su = 0.0
    for i in range(m):
        lo, hi = umin[i], umax[i]
        if not (np.isfinite(lo) and np.isfinite(hi)) or lo > hi:
            return -1
        su = max(su, abs(lo), abs(hi))
    for i in range(k):
        if not np.isfinite(v[i]):
            return -1
    for i in range(k):
        s = 0.0
        for j in range(k):
            s += Wv[i, j] * v[j]
        y[i] = s
    for size in (su, scaled_norm(y)):
        if size != 0.0 and not (_RANGE_LO <= size <= _RANGE_HI):
            return -1
    return 0


def _carray(x):
    """x as a C-contiguous, aligned, writeable vector (a copy unless it is one): the kernels'
    only compiled layout, so that a read-only or strided input does not compile another."""
    return x if x.flags.carray else np.array(x, order="C")


def _with_demand(fixed, v, umin, umax):
    """``fixed.with_demand(v, umin, umax)`` (see ``AllocationProblem.with_demand``), its checks
    in :func:`_demand_code` for vectors of real numbers (the readable ones name a fault)."""
    vv, lo, hi = (_carray(_real_vector(x, name))
                  for x, name in ((v, "v"), (umin, "umin"), (umax, "umax")))
    if _demand_code(fixed.B, fixed.Wv, vv, lo, hi, np.empty(fixed.k)) == 0:
        return fixed._replaced(v=vv, umin=lo, umax=hi)
    return fixed.with_demand(v, umin, umax)


def cgi_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, imax=100):
    """Compiled :func:`flightopt.allocation.cgi_alloc` (thesis §7.4.3): same arguments and
    result. B and the weights are validated once and kept (as for the compiled
    :func:`~.solvers.wls_alloc`); v and the box get the checks of
    :class:`~flightopt.allocation.AllocationProblem` at every call, in compiled code."""
    with _PACKS_LOCK:
        fixed = cached(problem_key("cgi", B, Wv, Wu, ud), lambda: fixed_problem(B, Wv, Wu, ud))
    prob = _with_demand(fixed, v, umin, umax)
    if not (imax.__class__ is int and imax > 0):
        imax = positive_int(imax, "imax")
    u = np.empty(prob.m)
    it = _cgi_loop(prob.B, prob.Wv, prob.Wu, prob.ud, prob.v, prob.umin, prob.umax, imax, u)
    return make_result(prob, u, bound_set(u, prob.umin, prob.umax), it, Status.HEURISTIC,
                       method="cgi")


@njit(cache=True)
def _fxp_loop(G, f, xmin, xmax, x, imax, y):
    """``imax`` steps x <- clip(G x + f, xmin, xmax) in place (``y`` is work)."""
    m = x.size
    for _ in range(imax):
        for i in range(m):
            s = 0.0
            for j in range(m):
                s += G[i, j] * x[j]
            y[i] = min(max(s + f[i], xmin[i]), xmax[i])
        for i in range(m):
            x[i] = y[i]


def fxp_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, gamma=None, u0=None, imax=100, *,
              gamma0=100.0):
    """Compiled :func:`flightopt.allocation.fxp_alloc` (Burken et al., thesis §7.4.3): same
    arguments, iterates and result (O(m^2) per step, no allocation in the loop). B, the
    weights and gamma are validated once and their part of the map kept (``fxp.fxp_gain``);
    v, the box and u0 are checked at every call."""
    with _PACKS_LOCK:
        fixed, G, M, g = cached(
            problem_key("fxp", B, Wv, Wu, ud, gamma.__class__, gamma, gamma0.__class__, gamma0),
            lambda: _fxp_fixed(B, Wv, Wu, ud, gamma, gamma0))
    prob = _with_demand(fixed, v, umin, umax)
    if not (imax.__class__ is int and imax > 0):
        imax = positive_int(imax, "imax")
    f, xmin, xmax, x = fxp_start(prob, M, u0)
    _fxp_loop(G, f, xmin, xmax, x, imax, np.empty(prob.m))
    u = x + prob.ud
    return make_result(prob, u, bound_set(u, prob.umin, prob.umax), imax, Status.HEURISTIC,
                       method="fxp", gamma=g)


def _fxp_fixed(B, Wv, Wu, ud, gamma, gamma0):
    """(problem, G, M, gamma) of :func:`fxp_alloc` for B, the weights and gamma."""
    prob = fixed_problem(B, Wv, Wu, ud)
    return (prob, *fxp_gain(prob, gamma, gamma0))
