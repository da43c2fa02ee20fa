"""Compiled heuristics: the pass loop of the cascaded generalized inverse
(:mod:`flightopt.allocation.cgi`) and the fixed-point iteration (:mod:`flightopt.allocation.fxp`)
in numba, same arguments and :class:`~flightopt.allocation.AllocationResult` (status HEURISTIC).
"""

import numpy as np
from numba import njit

from ..._validate import positive_int
from .._box import bound_set
from ..fxp import fxp_map
from ..problem import AllocationProblem
from ..result import Status, make_result
from ._linalg import svd_lstsq

__all__ = ["cgi_alloc", "fxp_alloc"]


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


def cgi_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, imax=100):
    """Compiled :func:`flightopt.allocation.cgi_alloc` (thesis §7.4.3): same arguments and
    result."""
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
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
    arguments, iterates and result (O(m^2) per step, no allocation in the loop)."""
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    imax = positive_int(imax, "imax")
    G, f, xmin, xmax, x, g = fxp_map(prob, gamma, u0, gamma0)
    _fxp_loop(np.ascontiguousarray(G), f, xmin, xmax, x, imax, np.empty(prob.m))
    u = x + prob.ud
    return make_result(prob, u, bound_set(u, prob.umin, prob.umax), imax, Status.HEURISTIC,
                       method="fxp", gamma=g)
