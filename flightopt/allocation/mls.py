"""Minimal least-squares allocation (Lötstedt's algorithm), thesis §8.3."""

import numpy as np

from .._validate import positive_int
from ..exceptions import InvalidValueError
from . import kkt
from ._engine import compiled_engine
from .active_set import (
    _blocking_step,
    _dual_multipliers,
    _release,
    _truncated_lstsq,
    initial_point,
    multiplier_scale,
    rank_tolerance,
)
from .problem import AllocationProblem
from .result import make_result

__all__ = ["mls_alloc"]

# A first-stage multiplier counts as zero (the bound is then decided by the second stage) up to
# this times the scale -- their rounding error is a few eps times the scale, at most 5e-16
# measured on the F-18 and random problems -- plus what singular values of A below the rank
# tolerance contribute, at most tol ||A z - b|| (_mls_multipliers). Genuine ones shrink with
# the conditioning of A (6e-11 on the F-18 with sigma3/sigma1 = 7e-6); a threshold of 1e-9 took
# those for zero: the bound was freed, the next step pushed it straight out, MLS cycled to imax.
_LAM1_TOL = 1e-12


def mls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=100, *,
              trace=False, engine="compiled"):
    """Minimal least-squares control allocation (Lötstedt's method) for diagonal Wu.

    Solves the same two-stage problem (8.1) as :func:`sls_alloc` in a single active-set
    iteration. With the change of variables u~ = Wu (u - ud) the problem is to find the
    minimum-norm u~ among the minimisers of ||A u~ - b|| over the transformed box, where
    A = Wv B Wu^-1 and b = Wv (v - B ud). Each step moves the free variables towards the
    minimum-norm least-squares point (SVD, so rank-deficient free sets are handled). At a
    stationary point the first-stage multipliers -W (A^T (A u~ - b)) decide; where they vanish,
    the second-stage multipliers -W (u~ + A^T nu) of the minimum-norm problem do, with nu made
    unique by leaving implied bounds out (as for coplanar B).

    Parameters
    ----------
    B, v, umin, umax, Wv, ud, u0, W0, imax, trace, engine
        As for :func:`flightopt.allocation.sls_alloc`.
    Wu : array_like, shape (m, m) or (m,), optional
        Must be diagonal (default I); a non-diagonal Wu raises ``ValueError``.

    Returns
    -------
    AllocationResult
        ``multipliers`` hold the deciding multiplier of each bound (first stage where it is
        nonzero, second stage otherwise), in the original variables.
    """
    fast = compiled_engine(engine)
    if fast is not None:
        return fast.mls_alloc(B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, trace=trace)
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    imax = positive_int(imax, "imax")
    w = np.diag(prob.Wu)
    if not np.array_equal(prob.Wu, np.diag(w)):
        raise InvalidValueError("mls_alloc requires a diagonal Wu (Lötstedt's change of variables)")
    w = np.abs(w)
    lo, hi = w * (prob.umin - prob.ud), w * (prob.umax - prob.ud)
    A = prob.Wv @ prob.B / w
    b = prob.Wv @ (prob.v - prob.B @ prob.ud)
    u, W = initial_point(prob.umin, prob.umax, u0, W0)
    iterates = [u.copy()] if trace else None
    z = w * (u - prob.ud)
    fixed = lo == hi
    scale = multiplier_scale(A, lo, hi, b)
    tol = rank_tolerance(A)
    converged = False
    lam = np.zeros(prob.m)
    for it in range(1, imax + 1):  # noqa: B007 (the count is reported after the loop)
        free = W == 0
        p = np.zeros(prob.m)
        if free.any():
            rhs = b - A[:, ~free] @ z[~free]
            p[free] = _truncated_lstsq(A[:, free], rhs, tol) - z[free]
        full = _blocking_step(z, p, free, lo, hi, W)
        if iterates is not None:
            iterates.append(_original(z, W, w, prob))
        if full:
            lam = _mls_multipliers(A, b, z, W, fixed, scale, tol)
            if not _release(W, lam, fixed, scale):
                converged = True
                break
    else:
        lam = _mls_multipliers(A, b, z, W, fixed, scale, tol)
    u = _original(z, W, w, prob)
    units = (np.linalg.norm(prob.Wv @ prob.B) * kkt.box_scale(prob.umin, prob.umax),
             np.linalg.norm(w) * kkt.box_scale(prob.umin, prob.umax))  # (in u, not z)
    res = kkt.two_stage_residual(A, b, np.eye(prob.m), np.zeros(prob.m), z, lo, hi, 1.0, tol,
                                 units) if converged else np.nan
    status, info = kkt.verdict(converged, res, kkt.condition(prob.Wv @ prob.B))
    return make_result(prob, u, W, it, status, lam * w, "mls", iterates, **info)


def _original(z, W, w, prob):
    """Back to u = ud + Wu^-1 u~, with bounds in the working set taken exactly."""
    u = np.clip(prob.ud + z / w, prob.umin, prob.umax)
    return np.where(W > 0, prob.umax, np.where(W < 0, prob.umin, u))


def _mls_multipliers(A, b, z, W, fixed, scale, tol):
    r = A @ z - b
    lam1 = -W * (A.T @ r)
    zero = _LAM1_TOL * scale + tol * np.linalg.norm(r)
    undecided = (W != 0) & ~fixed & (np.abs(lam1) <= zero)
    lam2 = _dual_multipliers(A, z, W, undecided)
    lam = np.where(undecided, lam2, lam1)
    return np.where(W != 0, lam, 0.0)
