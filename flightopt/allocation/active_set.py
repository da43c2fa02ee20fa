"""Primal active-set iterations shared by the l2 allocators (thesis §8.3-8.4).

Two sub-problems occur, both over the box ``umin <= u <= umax`` with a working set W
(+1 upper bound, -1 lower bound, 0 free):

* :func:`bounded_least_squares` -- min ||A u - b|| (Alg. 8.3 for WLS, phase 1 of Alg. 8.2 for
  SLS). The step for the free variables is the *minimum-norm* least-squares step (SVD), so
  underdetermined and rank-deficient free sets (coplanar B) are handled (§8.4.1).
* :func:`equality_least_squares` -- min ||A u - b|| subject to ``C u = C u0`` (phase 2 of
  Alg. 8.2), by the null-space method of eq. (8.8). When the working set is linearly dependent
  (the free columns of C do not span range(C), as for coplanar B), bounds implied by the others
  are left out of the multiplier test so that the multipliers are unique. The null-space
  step, that test and the multipliers all decide ranks at one absolute tolerance
  (:func:`rank_tolerance`): a step that saw rank k while the multipliers saw rank k - 1 freed a
  bound with a spurious negative multiplier, which blocked the next step at length 0 (a cycle).

Each iteration either stops (optimal), frees one bound with a negative multiplier, or adds one
blocking bound: the iteration count is QCAT's (working-set changes + 1). Every iterate stays in
the box; a component that reaches a bound is set to it exactly.
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .._validate import as_vector, as_working_set

__all__ = ["initial_point", "bounded_least_squares", "equality_least_squares", "ActiveSetRun"]

_FEAS_TOL = 1e-12
_LAM_TOL = 1e-10
_RANK_TOL = 1e-10
_TIE_TOL = 1e-12
_NOISE = 32 * np.finfo(float).eps  # rounding of a multiplier, relative to its magnitude


@dataclass
class ActiveSetRun:
    """Mutable state of an active-set run (internal)."""

    u: np.ndarray
    W: np.ndarray
    iterations: int = 0
    converged: bool = False
    multipliers: np.ndarray | None = None


def initial_point(umin, umax, u0=None, W0=None):
    """Starting point and working set of §8.3.1.

    Cold start (``u0`` None): the box midpoint with ``W = 0``. Warm start: components named by
    ``W0`` are snapped to that bound, the others projected into the box. Actuators with
    ``umin == umax`` always start in the working set.

    Returns
    -------
    u : ndarray, shape (m,)
    W : ndarray of int8, shape (m,)
    """
    m = umin.size
    if W0 is None:
        W = np.zeros(m, dtype=np.int8)
    else:
        W = as_working_set(W0, "W0", m).astype(np.int8)
    if u0 is None:
        u = 0.5 * (umin + umax)
    else:
        u = np.clip(as_vector(u0, "u0", m), umin, umax)
    u = np.where(W > 0, umax, np.where(W < 0, umin, u))
    fixed = umin == umax
    W[fixed & (W == 0)] = 1
    return u, W


def _blocking_step(u, p, free, umin, umax, W):
    """Step ``u + p`` if it stays in the box; else go to the first bound hit and add it to W.

    Returns True when the full step was taken.
    """
    target = u + p
    tol = _FEAS_TOL * (np.abs(umin) + np.abs(umax))  # relative to the box (its units)
    lo_viol = free & (target < umin - tol)
    hi_viol = free & (target > umax + tol)
    if not (lo_viol.any() or hi_viol.any()):
        u[free] = np.clip(target[free], umin[free], umax[free])
        return True
    alpha = np.full(u.size, np.inf)
    alpha[hi_viol] = (umax[hi_viol] - u[hi_viol]) / p[hi_viol]
    alpha[lo_viol] = (umin[lo_viol] - u[lo_viol]) / p[lo_viol]
    i = _first_within(alpha, alpha.min(), _TIE_TOL)
    a = min(max(alpha[i], 0.0), 1.0)
    u[free] = np.clip(u[free] + a * p[free], umin[free], umax[free])
    if hi_viol[i]:
        u[i], W[i] = umax[i], 1
    else:
        u[i], W[i] = umin[i], -1
    return False


def _first_within(values, best, tol):
    """Lowest index whose value is within ``tol`` of ``best``.

    Ties that are exact up to rounding (symmetric surface pairs) are then broken by index, not
    by the last bits of the arithmetic, so compiled kernels can follow the same path.
    """
    return int(np.flatnonzero(values <= best + tol)[0])


def _release(W, lam, fixed, scale):
    """Free the bound with the most negative multiplier; False when all are >= -tol."""
    cand = (W != 0) & ~fixed
    if not cand.any():
        return False
    masked = np.where(cand, lam, np.inf)
    best = masked.min()
    if best >= -_LAM_TOL * scale:
        return False
    i = _first_within(masked, best, _TIE_TOL * scale)
    W[i] = 0
    return True


def _release_sl(W, lam, fixed, tau, held, scale):
    """The release rule of SLS and MLS: free the bound with the most negative multiplier among
    the candidates -- not ``held``, multiplier below ``-tau`` (per bound) -- the lowest index
    among them within TIE * scale of it (:func:`_release` for a uniform ``tau`` = _LAM_TOL *
    scale and nothing held); (its index, the side it left), or (-1, 0) when none."""
    masked = np.where((W != 0) & ~fixed & (held == 0) & (lam < -tau), lam, np.inf)
    best = masked.min(initial=np.inf)
    if best == np.inf:
        return -1, 0
    i = _first_within(masked, best, _TIE_TOL * scale)
    side = int(W[i])
    W[i] = 0
    return i, side


def release_levels(fine, scale, noise):
    """The release levels tau of :func:`_release_sl`: _LAM_TOL * scale (the rule of WLS, which
    keeps the iterates on the thesis's and QCAT's data), or -- ``fine``, the second run that
    SLS and MLS make when the scale-free check rejects the first one's answer -- the per-bound
    rounding levels ``noise`` (:func:`noise_level`): genuine multipliers of a near-singular B
    (cond 1e6 ... 1e8) are far below 1e-10 ||A||^2 s_u but above their rounding, and a column
    with a tiny weight (MLS) no longer sets the level of the others."""
    return noise if fine else np.full(noise.size, _LAM_TOL * scale)


def _hold(W, held, last, mark=1):
    """Anti-cycling after a blocked step: a bound released by the previous multiplier test
    (``last`` = (index, side) from :func:`_release_sl`) and re-added at once at the same side
    (a zero-length step: the step of the larger free set points out of the box, so the
    objective, not the rounding of its multiplier, decides that bound; without this the
    iteration repeats itself to the cap) is held -- not released again: ``held`` = ``mark``.
    A step that ends at another bound makes the bounds held with mark 1 *stale* (2): still
    held, re-tested once when the run would otherwise stop (:func:`_retest`); the holds after
    that re-test (mark 3) last to the end of the run. (Freeing them at once after every step
    to another bound had each released and re-added again, two iterations each: on
    near-singular B with m ~ 40, half of all iterations of the runs that reached imax = 100.)"""
    if last[0] >= 0 and W[last[0]] == last[1]:
        held[last[0]] = mark
    else:
        held[held == 1] = 2


def _retest(held):
    """Free the stale held bounds (:func:`_hold`) when a run would stop; whether there were
    any (the multiplier test is then repeated, and later holds take mark 3)."""
    stale = held == 2
    held[stale] = 0
    return bool(stale.any())


def noise_level(A, u, b, extra=None):
    """Rounding level of the multipliers A^T (A u - b): _NOISE (|A|^T (|A| |u| + |b|))_i, plus
    ``extra`` (the part of C^T nu), per bound; homogeneous in the units of A, u and b."""
    aA = np.abs(A)
    t = aA.T @ (aA @ np.abs(u) + np.abs(b))
    return _NOISE * (t if extra is None else t + extra)


def _min_norm_lstsq(M, d):
    if M.shape[1] == 0:
        return np.zeros(0)
    return scipy.linalg.lstsq(M, d, cond=_RANK_TOL, lapack_driver="gelsd")[0]


def rank_tolerance(C):
    """The rank tolerance of the equality matrix C, relative to ||C||_F (no absolute floor:
    C in other units gives the same ranks): every rank decision on columns of C (null-space
    steps, :func:`_independent_free_set`, the multipliers nu) uses it."""
    return _RANK_TOL * np.linalg.norm(C)


def multiplier_scale(A, umin, umax, b):
    """The scale of the multipliers A^T (A u - b) over the box: ||A|| (||A|| s_u + |b|_inf),
    s_u = max(|umin|, |umax|)_inf, homogeneous in the units of A, u and b (no absolute floor),
    so that the release threshold -_LAM_TOL * scale means the same in any units."""
    nA = np.linalg.norm(A)
    su = np.maximum(np.abs(umin), np.abs(umax)).max(initial=0.0)
    return nA * (nA * su + np.abs(b).max(initial=0.0))


def _truncated_svd(M, tol):
    """SVD of M with the numerical rank at ``tol`` (``matrix_rank``'s rule s > tol)."""
    U, s, Vt = np.linalg.svd(M)
    return U, s, Vt, int(np.count_nonzero(s > tol))


def _null_basis(M, tol):
    """Orthonormal basis of the null space of M at the rank tolerance ``tol``."""
    _, _, Vt, rank = _truncated_svd(M, tol)
    return Vt[rank:].T


def _truncated_lstsq(M, d, tol):
    """Minimum-norm least-squares solution of M x = d, singular values <= ``tol`` dropped."""
    U, s, Vt, rank = _truncated_svd(M, tol)
    return Vt[:rank].T @ ((U[:, :rank].T @ d) / s[:rank])


def bounded_least_squares(A, b, umin, umax, u, W, imax, trace=None, two_stage=False,
                          fine=False):
    """Active-set solution of min ||A u - b|| over the box (Alg. 8.3, phase 1 of Alg. 8.2).

    Parameters
    ----------
    A : ndarray, shape (n, m)
    b : ndarray, shape (n,)
    umin, umax : ndarray, shape (m,)
    u, W : ndarray, shape (m,)
        Feasible start and its working set, as from :func:`initial_point` (modified copies are
        returned).
    imax : int
        Iteration cap.
    trace : list or None
        When a list, each new iterate is appended to it.
    two_stage, fine : bool
        Phase 1 of SLS: the release rule :func:`_release_sl` with held bounds (:func:`_hold`)
        and the levels of :func:`release_levels` in place of WLS's :func:`_release`.

    Returns
    -------
    ActiveSetRun
        ``multipliers`` holds lambda_i = -W_i (A^T (A u - b))_i on the working set (eq. (8.3)).
    """
    run = ActiveSetRun(u.copy(), W.copy())
    fixed = umin == umax
    scale = multiplier_scale(A, umin, umax, b)
    held, last, mark = np.zeros(u.size, dtype=np.int8), (-1, 0), 1
    for it in range(1, imax + 1):
        run.iterations = it
        free = run.W == 0
        p = np.zeros(run.u.size)
        p[free] = _min_norm_lstsq(A[:, free], b - A @ run.u)
        full = _blocking_step(run.u, p, free, umin, umax, run.W)
        if trace is not None:
            trace.append(run.u.copy())
        if not full and two_stage:
            _hold(run.W, held, last, mark)
            last = (-1, 0)
        if full:
            lam = -run.W * (A.T @ (A @ run.u - b))
            if two_stage:
                tau = release_levels(fine, scale, noise_level(A, run.u, b))
                last = _release_sl(run.W, lam, fixed, tau, held, scale)
                if last[0] < 0 and _retest(held):
                    last, mark = _release_sl(run.W, lam, fixed, tau, held, scale), 3
                stop = last[0] < 0
            else:
                stop = not _release(run.W, lam, fixed, scale)
            if stop:
                run.converged = True
                run.multipliers = np.where(run.W != 0, lam, 0.0)
                return run
    run.multipliers = np.where(run.W != 0, -run.W * (A.T @ (A @ run.u - b)), 0.0)
    return run


def _independent_free_set(C, free, candidates, tol=None):
    """Add to ``free`` the working-set members (from ``candidates``) whose columns of C are not
    in the span of the free columns, until the free columns span range(C).

    Their bounds are implied by the rest of the working set: null-space steps never move them,
    and leaving them out of the multiplier test makes the multipliers unique.
    """
    free = free.copy()
    tol = rank_tolerance(C) if tol is None else tol
    target = np.linalg.matrix_rank(C, tol=tol)
    cols = C[:, free]
    rank = np.linalg.matrix_rank(cols, tol=tol) if cols.size else 0
    for j in np.flatnonzero(candidates):
        if rank >= target:
            break
        trial = np.column_stack([cols, C[:, j]])
        r = np.linalg.matrix_rank(trial, tol=tol)
        if r > rank:
            free[j], cols, rank = True, trial, r
    return free


def _dual_multipliers(C, g, W, candidates):
    """lambda = -W (g + C^T nu), zero on the set E of :func:`_independent_free_set` (the free
    set and the ``candidates`` it adds), nu the minimum-norm solution of C_E^T nu = -g_E at
    :func:`rank_tolerance`, which is unique however near C_E is to a lower rank."""
    lam, _ = _dual_multipliers_nu(C, g, W, candidates)
    return lam


def _dual_multipliers_nu(C, g, W, candidates, tol=None):
    """(:func:`_dual_multipliers`, nu), ranks decided at ``tol`` (default
    :func:`rank_tolerance`)."""
    tol = rank_tolerance(C) if tol is None else tol
    ext = _independent_free_set(C, W == 0, candidates, tol)
    nu = (_truncated_lstsq(C[:, ext].T, -g[ext], tol) if ext.any()
          else np.zeros(C.shape[0]))
    return np.where(ext, 0.0, -W * (g + C.T @ nu)), nu


def equality_least_squares(A, b, C, umin, umax, u, W, imax, trace=None, fine=False):
    """Active-set solution of min ||A u - b|| s.t. C u = C u_start over the box (eq. (8.8)).

    The start ``u`` must satisfy the equality (it is kept throughout). Multipliers are those of
    eq. (8.7): lambda_i = -W_i (A^T(Au - b) + C^T nu)_i with nu from the free variables. The
    release rule is :func:`_release_sl` with held bounds, levels by :func:`release_levels`.

    Returns
    -------
    ActiveSetRun
    """
    run = ActiveSetRun(u.copy(), W.copy())
    fixed = umin == umax
    scale = multiplier_scale(A, umin, umax, b)
    tol = rank_tolerance(C)
    held, last, mark = np.zeros(u.size, dtype=np.int8), (-1, 0), 1
    for it in range(1, imax + 1):
        run.iterations = it
        free = run.W == 0
        p = np.zeros(run.u.size)
        if free.any():
            Z = _null_basis(C[:, free], tol)
            if Z.shape[1]:
                p[free] = Z @ _min_norm_lstsq(A[:, free] @ Z, b - A @ run.u)
        full = _blocking_step(run.u, p, free, umin, umax, run.W)
        if trace is not None:
            trace.append(run.u.copy())
        if not full:
            _hold(run.W, held, last, mark)
            last = (-1, 0)
        if full:
            lam, noise = _equality_multipliers(A, b, C, run.u, run.W, fixed)
            tau = release_levels(fine, scale, noise)
            last = _release_sl(run.W, lam, fixed, tau, held, scale)
            if last[0] < 0 and _retest(held):
                last, mark = _release_sl(run.W, lam, fixed, tau, held, scale), 3
            if last[0] < 0:
                run.converged = True
                run.multipliers = lam
                return run
    run.multipliers = _equality_multipliers(A, b, C, run.u, run.W, fixed)[0]
    return run


def _equality_multipliers(A, b, C, u, W, fixed):
    """(lambda of eq. (8.7), their rounding levels :func:`noise_level`)."""
    g = A.T @ (A @ u - b)
    if not C.size:
        return np.where(W != 0, -W * g, 0.0), noise_level(A, u, b)
    lam, nu = _dual_multipliers_nu(C, g, W, (W != 0) & ~fixed)
    return lam, noise_level(A, u, b, np.abs(C).T @ np.abs(nu))
