"""Weighted least-squares allocation, Alg. 8.3."""

import numpy as np

from . import kkt
from ._engine import compiled_alloc
from .active_set import bounded_least_squares, initial_point
from .problem import AllocationProblem, iteration_cap, problem_gamma
from .result import make_result

__all__ = ["wls_alloc"]


def wls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, gamma=None, u0=None, W0=None,
              imax=None, *, gamma0=100.0, trace=False, engine="compiled"):
    """Weighted least-squares control allocation (thesis Alg. 8.3).

    Solves eq. (8.4),

        min ||Wu (u - ud)||^2 + gamma ||Wv (B u - v)||^2   s.t. umin <= u <= umax,

    as the bounded least-squares problem min ||A u - b|| with the stacked
    A = [sqrt(gamma) Wv B; Wu], b = [sqrt(gamma) Wv v; Wu ud] (constraint rows first).

    Parameters
    ----------
    B : array_like, shape (k, m)
        Control effectiveness.
    v : array_like, shape (k,)
        Virtual control demand.
    umin, umax : array_like, shape (m,)
        Actuator bounds.
    Wv : array_like, shape (k, k), optional
        Allocation error weight (default I).
    Wu : array_like, shape (m, m), optional
        Control weight (default I).
    ud : array_like, shape (m,), optional
        Desired control (default 0).
    gamma : float, optional
        Weight of the allocation error. ``None`` uses eq. (8.5):
        gamma = gamma0 * sigma_max(Wu)^2 / sigma_min(Wv B)^2.
    u0 : array_like, shape (m,), optional
        Starting point (default: box midpoint). Projected into the box.
    W0 : array_like of {-1, 0, 1}, shape (m,), optional
        Initial working set; components of ``u0`` it names are snapped to that bound.
    imax : int, optional
        Maximum number of iterations; ``None`` (default) gives max(100, 8 m)
        (:func:`~flightopt.allocation.problem.iteration_cap`; QCAT's fixed default is 100).
    gamma0 : float
        Effective weight in eq. (8.5) (the thesis uses 100; QCAT's fixed default is gamma = 1e6).
    trace : bool
        Record the iterates u^0, u^1, ... in ``result.trace``.
    engine : {"compiled", "numpy"}
        ``"compiled"`` (default) runs the numba kernel (:mod:`flightopt.allocation.compiled`,
        compiled once per installation); ``"numpy"`` the readable iteration below, the
        specification the kernel follows iterate for iterate.

    Returns
    -------
    AllocationResult
        ``info`` holds ``gamma``.
    """
    fast = compiled_alloc(engine)
    if fast is not None:
        return fast("wls", B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, trace, gamma, gamma0)
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    imax = iteration_cap(imax, prob.m)
    g = problem_gamma(prob, gamma, gamma0)
    u, W = initial_point(prob.umin, prob.umax, u0, W0)
    sg = np.sqrt(g)
    A = np.vstack([sg * prob.Wv @ prob.B, prob.Wu])
    b = np.concatenate([sg * prob.Wv @ prob.v, prob.Wu @ prob.ud])
    iterates = [u.copy()] if trace else None
    run = bounded_least_squares(A, b, prob.umin, prob.umax, u, W, imax, iterates)
    res = kkt.wls_residual(A, b, run.u, prob.umin, prob.umax, kkt.weight_floor(prob.Wu)) \
        if run.converged else np.nan
    status, info = kkt.verdict(run.converged, res, kkt.condition(prob.Wv @ prob.B))
    return make_result(prob, run.u, run.W, run.iterations, status, run.multipliers, "wls",
                       iterates, gamma=g, **info)
