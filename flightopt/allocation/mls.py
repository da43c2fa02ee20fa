"""Minimal least-squares allocation (Lötstedt's algorithm), thesis §8.3."""

import numpy as np

from ..exceptions import InvalidValueError
from . import kkt
from ._engine import compiled_alloc
from .active_set import (
    _NOISE,
    _blocking_step,
    _dual_multipliers_nu,
    _hold,
    _release_sl,
    _retest,
    _truncated_lstsq,
    initial_point,
    multiplier_scale,
    noise_level,
    rank_tolerance,
    release_levels,
)
from .problem import AllocationProblem, iteration_cap
from .result import make_result

__all__ = ["mls_alloc"]

# A first-stage multiplier counts as zero (the bound is then decided by the second stage) up to
# this times the scale -- their rounding error is a few eps times the scale, at most 5e-16
# measured on the F-18 and random problems -- plus what singular values of A below the rank
# tolerance contribute, at most tol ||A z - b|| (_mls_multipliers). Genuine ones shrink with
# the conditioning of A (6e-11 on the F-18 with sigma3/sigma1 = 7e-6, 1e-14 relative on
# cond(B) = 1e6). One taken for zero is freed by its second-stage multiplier and the next step
# pushes it straight out: such a bound is then held (active_set._hold), which ends the cycle.
# A run whose answer the check rejects continues with per-bound levels instead
# (active_set.noise_level: a column with a tiny weight, huge in z, no longer sets the level
# of the others).
_LAM1_TOL = 1e-12


def mls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=None, *,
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
    fast = compiled_alloc(engine)
    if fast is not None:
        return fast("mls", B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, trace)
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    imax = iteration_cap(imax, prob.m)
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
    cond = kkt.condition(prob.Wv @ prob.B)
    units = (np.linalg.norm(prob.Wv @ prob.B) * kkt.box_scale(prob.umin, prob.umax),
             np.linalg.norm(w) * kkt.box_scale(prob.umin, prob.umax))  # (in u, not z)
    it, converged, lam, noise, held = _iterate(A, b, z, W, lo, hi, fixed, scale, tol, imax,
                                               False, iterates, w, prob)
    res = kkt.two_stage_residual(A, b, np.eye(prob.m), np.zeros(prob.m), z, lo, hi, 1.0, tol,
                                 units) if converged else np.nan
    if converged and not _accepted(res, cond, lam, noise, W, held):
        # the scale-free check (or a multiplier below its rounding) rejects the answer: again
        # from there with the per-bound levels (active_set.release_levels), if it can
        converged, tol = False, graded_tolerance(A, tol)
        if imax - it >= 1:
            it2, converged, lam, noise, held = _iterate(A, b, z, W, lo, hi, fixed, scale, tol,
                                                        imax - it, True, iterates, w, prob)
            it += it2
        res = kkt.two_stage_residual(A, b, np.eye(prob.m), np.zeros(prob.m), z, lo, hi, 1.0,
                                     tol, units) if converged else np.nan
    if converged:  # negative multipliers left are within their rounding, or of held bounds
        lam = np.where(lam < 0.0, 0.0, lam)
    u = _original(z, W, w, prob)
    status, info = kkt.verdict(converged, res, cond)
    return make_result(prob, u, W, it, status, lam * w, "mls", iterates, **info)


def graded_tolerance(A, tol):
    """The rank tolerance of the second run: ``tol`` (1e-10 ||A||_F) times the ratio of the
    smallest to the largest nonzero column norm of A = Wv B Wu^-1. A tiny weight makes one
    column huge; its norm had set the tolerance of all singular values of A, which then saw
    rank 1 where Wv B has rank 2 (Wu = diag(1, 1e-11, 1, 1))."""
    norms = np.linalg.norm(A, axis=0)
    norms = norms[norms > 0.0]
    return tol * (norms.min() / norms.max()) if norms.size else tol


def _accepted(res, cond, lam, noise, W, held):
    """The check passes and no multiplier of an unheld bound is below its rounding level."""
    return res <= kkt.kkt_tolerance(cond) and not np.any((W != 0) & (held == 0) & (lam < -noise))


def _iterate(A, b, z, W, lo, hi, fixed, scale, tol, imax, fine, iterates, w, prob):
    """Lötstedt's iteration on z, W (in place), up to ``imax`` iterations, with the release
    levels of ``fine`` (active_set.release_levels) and held bounds (active_set._hold).
    Returns (iterations, converged, multipliers, their rounding levels, held)."""
    m = z.size
    lam, noise = np.zeros(m), np.zeros(m)
    held, last, mark = np.zeros(m, dtype=np.int8), (-1, 0), 1
    for it in range(1, imax + 1):  # noqa: B007 (the count is returned after the loop)
        free = W == 0
        p = np.zeros(m)
        if free.any():
            rhs = b - A[:, ~free] @ z[~free]
            x = _truncated_lstsq(A[:, free], rhs, tol)
            if fine:  # one step of refinement: graded columns (a tiny weight) leave the
                x += _truncated_lstsq(A[:, free], rhs - A[:, free] @ x, tol)  # residual inexact
            p[free] = x - z[free]
        full = _blocking_step(z, p, free, lo, hi, W)
        if iterates is not None:
            iterates.append(_original(z, W, w, prob))
        if not full:
            _hold(W, held, last, mark)
            last = (-1, 0)
            # a first-stage multiplier taken for zero decided: the rest of the run compares
            # them with their rounding (instead of a hold, two iterations, for each such bound)
            fine = fine or held.any()
        if full:
            lam, noise = _mls_multipliers(A, b, z, W, fixed, held, scale, tol, fine)
            tau = release_levels(fine, scale, noise)
            last = _release_sl(W, lam, fixed, tau, held, scale)
            if last[0] < 0 and _retest(held):  # stale held bounds: their multipliers again
                lam, noise = _mls_multipliers(A, b, z, W, fixed, held, scale, tol, fine)
                last = _release_sl(W, lam, fixed, release_levels(fine, scale, noise), held,
                                   scale)
                mark = 3
            if last[0] < 0:
                return it, True, lam, noise, held
    lam, noise = _mls_multipliers(A, b, z, W, fixed, held, scale, tol, fine)
    return it, False, lam, noise, held


def _original(z, W, w, prob):
    """Back to u = ud + Wu^-1 u~, with bounds in the working set taken exactly."""
    u = np.clip(prob.ud + z / w, prob.umin, prob.umax)
    return np.where(W > 0, prob.umax, np.where(W < 0, prob.umin, u))


def _mls_multipliers(A, b, z, W, fixed, held, scale, tol, fine):
    """(deciding multipliers, their rounding levels): the first-stage ones -W A^T (A z - b)
    where they are nonzero beyond _LAM1_TOL * scale (``fine``: beyond their rounding,
    active_set.noise_level) or the bound is held, else the second-stage ones of the
    minimum-norm problem."""
    r = A @ z - b
    lam1 = -W * (A.T @ r)
    tau1 = noise_level(A, z, b) + tol * np.linalg.norm(r)
    zero = tau1 if fine else _LAM1_TOL * scale + tol * np.linalg.norm(r)
    undecided = (W != 0) & ~fixed & (held == 0) & (np.abs(lam1) <= zero)
    lam2, nu = _dual_multipliers_nu(A, z, W, undecided, tol)
    tau2 = _NOISE * (np.abs(z) + np.abs(A).T @ np.abs(nu))
    lam = np.where(undecided, lam2, lam1)
    return np.where(W != 0, lam, 0.0), np.where(undecided, tau2, tau1)
