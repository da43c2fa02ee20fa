"""Sequential least-squares allocation, Alg. 8.2."""

import numpy as np

from . import kkt
from ._engine import compiled_alloc
from .active_set import bounded_least_squares, equality_least_squares, initial_point
from .problem import AllocationProblem, iteration_cap
from .result import Status, make_result

__all__ = ["sls_alloc"]


def sls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=None, *,
              trace=False, engine="compiled"):
    """Sequential least-squares control allocation (thesis Alg. 8.2).

    Solves the two-stage problem (8.1):

        Omega = argmin_{umin <= u <= umax} ||Wv (B u - v)||,
        u = argmin_{u in Omega} ||Wu (u - ud)||.

    Phase 1 is a bounded least-squares active-set method whose free-variable step is the
    minimum-norm solution (§8.4.1). Phase 2 keeps ``B u`` at its phase-1 value and minimises
    ||Wu (u - ud)|| by the null-space method of eq. (8.8). Neither phase assumes that the
    k x k submatrices of B are nonsingular, so coplanar B (the ADMIRE data) is solved exactly.

    Parameters
    ----------
    B, v, umin, umax, Wv, Wu, ud, u0, W0
        As for :func:`flightopt.allocation.wls_alloc`.
    imax : int, optional
        Iteration cap shared by both phases; ``None`` (default) gives max(100, 8 m)
        (:func:`~flightopt.allocation.problem.iteration_cap`).
    trace : bool
        Record the iterates (both phases) in ``result.trace``.
    engine : {"compiled", "numpy"}
        As for :func:`flightopt.allocation.wls_alloc`.

    Returns
    -------
    AllocationResult
        ``iterations`` is the sum over both phases; ``info["phase_iterations"]`` gives each.
        ``multipliers`` are those of phase 2, eq. (8.7).
    """
    fast = compiled_alloc(engine)
    if fast is not None:
        return fast("sls", B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, trace)
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    imax = iteration_cap(imax, prob.m)
    u, W = initial_point(prob.umin, prob.umax, u0, W0)
    iterates = [u.copy()] if trace else None
    A1 = prob.Wv @ prob.B
    cond = kkt.condition(A1)
    run1 = bounded_least_squares(A1, prob.Wv @ prob.v, prob.umin, prob.umax, u, W, imax,
                                 iterates, two_stage=True)
    if not run1.converged or imax - run1.iterations < 1:
        _, info = kkt.verdict(False, np.nan, cond)
        return make_result(prob, run1.u, run1.W, run1.iterations, Status.ITERATION_LIMIT,
                           run1.multipliers, "sls", iterates, phase_iterations=(run1.iterations, 0),
                           **info)
    left = imax - run1.iterations
    beq = prob.Wu @ prob.ud
    run2 = equality_least_squares(prob.Wu, beq, A1, prob.umin, prob.umax, run1.u, run1.W, left,
                                  iterates)
    its = [run1.iterations, run2.iterations]
    res = _residual(prob, run2)
    left -= run2.iterations
    if run2.converged and res > kkt.kkt_tolerance(cond) and left >= 2:
        # the scale-free check rejects the answer: both phases again from there with the
        # per-bound release levels (active_set.release_levels)
        run1 = bounded_least_squares(A1, prob.Wv @ prob.v, prob.umin, prob.umax, run2.u,
                                     run2.W, left, iterates, two_stage=True, fine=True)
        its[0] += run1.iterations
        run2, converged = run1, False
        if run1.converged and left - run1.iterations >= 1:
            run2 = equality_least_squares(prob.Wu, beq, A1, prob.umin, prob.umax, run1.u,
                                          run1.W, left - run1.iterations, iterates, fine=True)
            its[1] += run2.iterations
            converged = run2.converged
        res = _residual(prob, run2) if converged else np.nan
    else:
        converged = run2.converged
    status, info = kkt.verdict(converged, res, cond)
    return make_result(prob, run2.u, run2.W, sum(its), status, run2.multipliers, "sls",
                       iterates, phase_iterations=tuple(its), **info)


def _residual(prob, run):
    """The two-stage gap of a converged run (kkt.sequential_residual), NaN if it did not."""
    return kkt.sequential_residual(prob, run.u) if run.converged else np.nan
