"""The structured SLS kernel: Alg. 8.2 for a diagonal Wu, both phases in one compiled function.

``sls.sls_alloc`` runs ``active_set.bounded_least_squares`` on (C, b) = (Wv B, Wv v) (phase 1,
the first stage of eq. (8.6)) and then ``active_set.equality_least_squares`` on
(A, b) = (Wu, Wu ud) with the equality C u = C u1 (phase 2, the null-space steps of eq. (8.8)
and the multipliers of eq. (8.7)). Here both run as one loop, with the blocking step, the
release rule and the factor cache of :mod:`._active_set`: a hot-started solve of the F-18
problem is a few hundred flops spread over a handful of iterations, so the number of compiled
functions it passes through and their arguments matter more than the arithmetic.

Each iteration looks up one QR factor of the free columns (:func:`._active_set.column_factor`,
the cache shared with the generic kernels), and uses it for

* the minimum-norm step of phase 1,
* the null-space step of phase 2 -- with D = diag(Wu), q = D_F p is the projection of
  (b - A u)_F onto null(C_F D_F^-1); for a uniform D (a multiple of I) that is null(C_F), so
  the factor of C_F serves, else the step has its own factor of C_F D_F^-1,
* the multipliers of phase 2 when the free columns certainly span range(C) (the rank test of
  ``active_set._independent_free_set`` decided by the pivots of that factor): the set of
  ``_independent_free_set`` is then the free set itself. Otherwise -- rank-deficient free sets
  as for coplanar B, or an uncertain rank -- the general :func:`._active_set.equality_multipliers`
  runs, and uncertain steps take the reference's SVD computations, as in the generic kernels.

With many actuators (m >= ``UPDATE_MIN``) and more free columns than rows, the QR factor is
replaced by Cholesky factors of Gram matrices that are updated as bounds enter and leave the
working set (:func:`._active_set.gram_slot`): R^T R = C_F C_F^T in slot 0 for the step of
phase 1, the multipliers and -- D uniform -- the null step; for a non-uniform D a second one,
of C_F D_F^-1, in slot 1 for the null step. They are used when their condition bound allows
and that of C_F certifies full row rank; the solves are the corrected seminormal equations.
"""

import numpy as np
from numba import njit

from ._active_set import (
    NOISE,
    UNKNOWN,
    add_nu_noise,
    carve,
    carve_held,
    column_factor,
    equality_multipliers,
    factored_multipliers,
    free_columns,
    full_row_rank,
    gram_slot,
    hold,
    inline_blocking_step,
    ls_gradient,
    ls_scale,
    noise_level,
    null_step_svd,
    record,
    release_sl,
    reserve,
    retest,
    slot,
)
from ._linalg import (
    NO,
    ONE,
    UPDATE_MIN,
    YES,
    ZERO,
    factored_min_norm,
    factored_rank,
    full_rank_at,
    gram_min_norm,
    gram_multipliers,
    kept_q1,
    q1_project,
)


@njit(cache=True, inline="always", _nrt=False)
def _null_step(T, tau, key, k, beq, dw, u, cols, nf, p, y, z):
    """The step of eq. (8.8) for A = D = diag(dw): p_F = D_F^-1 q, q the projection of
    (beq - D u)_F onto null(C_F D_F^-1), from the QR (nf x k, nf > k) of (C_F D_F^-1)^T in
    ``T``, ``tau`` -- or of C_F^T when D is uniform (the same null space) -- by its kept Q_1
    (:func:`._linalg.kept_q1`); ``z`` (k) is work."""
    for t in range(nf):
        i = np.uint64(cols[t])  # (unsigned: no wrap-around code for negative indices)
        y[t] = beq[i] - dw[i] * u[i]
    kept_q1(T, nf, k, tau, key)
    q1_project(T, nf, k, y, z)
    for t in range(nf):
        i = np.uint64(cols[t])
        p[i] = y[t] if dw[i] == 1.0 else y[t] / dw[i]  # (Wu = I: no division)


@njit(cache=True, error_model="numpy", _nrt=False)
def structured_sls(C, b, Aeq, beq, dw, target, tolC, lo, hi, fixed, normC, normA, u, W, imax,
                   lam, trace, tpos, fw, iw, fine):
    """Alg. 8.2 on ``u``, ``W`` in place for a diagonal Wu: ``sls.sls_alloc`` after its start
    point.

    Parameters
    ----------
    C : (k, m) array
        Wv B, the matrix of phase 1 and of the equality of phase 2.
    b : (k,) array
        Wv v.
    Aeq : (m, m) array
        Wu = diag(dw) (read only by the SVD fallback of the null-space step).
    beq : (m,) array
        Wu ud.
    dw : (m,) array
        diag(Wu), all entries nonzero.
    target : int
        rank(C), and ``tolC`` the tolerance of ``active_set._independent_free_set``.
    tolC : float
    lo, hi : (m,) arrays
        The box.
    fixed : (m,) array of bool
        lo == hi (never released).
    normC, normA : float
        ||C||_F and ||Wu||_F, for the multiplier scales of the two phases.
    u, W : (m,) arrays
        Feasible start and working set (updated).
    imax : int
        Iteration cap shared by both phases.
    lam : (m,) array
        Receives the multipliers: those of phase 2 (eq. (8.7)), or of phase 1 (eq. (8.3)) when
        phase 2 was not reached.
    trace : (rows, m) array
        Iterates of both phases are recorded from row ``tpos`` when it has rows.
    fw, iw : arrays
        The work buffers of the pack.
    fine : bool
        The release levels of ``active_set.release_levels`` (rule :func:`release_sl`, with
        held bounds).

    Returns
    -------
    (iterations, converged, phase-1 iterations, tpos)
        ``converged`` only when phase 2 converged.
    """
    k, m = C.shape
    y, r, x, nu, p, g, _, cols, ext, cand = carve(fw, iw, m, k)
    noise, held = carve_held(fw, iw, m, k)
    held[:] = 0
    last, side, mark = -1, 0, 1
    uniform = True
    for i in range(m):
        uniform = uniform and dw[i] == dw[0]
    scale = ls_scale(normC, lo, hi, b)
    # many actuators: slot 0 keeps the updated Gram factor of C_F, slot 1 (D not uniform) that
    # of C_F D_F^-1 for the null step; the cache of QR factors starts after them
    gram = m >= UPDATE_MIN
    reserve(iw, (1 if uniform else 2) if gram else 0)
    T, tau, perm, key = slot(fw, iw, 0)
    R, Rd = T, T
    e = T[k, :k]  # work (a row below the k x k factor)
    phase2, converged = False, False
    it, it1 = 0, 0
    full_rank = False
    kept = False  # T and full_rank are those of the free set (unchanged since the last pass)
    while True:
        # one pass: a step (while iterations are left), then the multipliers after a full step,
        # or the final ones of the phase when the cap was reached
        stepped = it < imax
        nf = free_columns(W, cols)
        shared = False  # T holds the factor of C[:, cols[:nf]]
        spans = False  # ... and certainly of rank min(nf, k) >= target at tolC (full_rank_at)
        fast = False  # R holds the Gram factor of C[:, cols[:nf]], certified of full row rank
        fastd = False  # Rd holds a well-conditioned Gram factor of the matrix of the step
        if stepped:
            it += 1
            for i in range(m):
                p[i] = 0.0
            if gram and nf > k:
                R, sig = gram_slot(C, dw, NO, ZERO, cols, nf, fw, iw)
                fast = full_row_rank(sig, nf, tolC)
                if fast and phase2 and not uniform:
                    Rd, sig = gram_slot(C, dw, YES, ONE, cols, nf, fw, iw)
                    fastd = sig > 0.0
                else:
                    Rd, fastd = R, fast
            if not phase2 and nf > 0:  # the minimum-norm step solves C_F p_F = r = b - C u
                for a in range(k):
                    s = b[a]
                    for j in range(m):
                        s -= C[a, j] * u[j]
                    r[a] = s
            if fastd:
                if not phase2:
                    gram_min_norm(C, dw, NO, cols, nf, R, r, x, nu, e)
                    for t in range(nf):
                        p[cols[t]] = x[t]
                else:  # eq. (8.8): y minus its minimum-norm part in range(M_F^T), M = C D^-1
                    for t in range(nf):
                        i = cols[t]
                        y[t] = beq[i] - dw[i] * u[i]
                    for a in range(k):
                        s = 0.0
                        for t in range(nf):
                            i = cols[t]
                            s += (C[a, i] if uniform else C[a, i] / dw[i]) * y[t]
                        r[a] = s
                    gram_min_norm(C, dw, not uniform, cols, nf, Rd, r, x, nu, e)
                    for t in range(nf):
                        i = cols[t]
                        p[i] = (y[t] - x[t]) / dw[i]
            elif nf > 0:
                shared = not phase2 or uniform
                if not kept:
                    T, tau, perm, key = column_factor(C, dw, ZERO, cols, nf, fw, iw)
                    full_rank = full_rank_at(T, key, nf, k, tolC)  # of C_F, for the null step
                spans = shared and full_rank and min(nf, k) >= target
                if not shared:  # the null step's own factor, of C_F D_F^-1
                    T, tau, perm, key = column_factor(C, dw, ONE, cols, nf, fw, iw)
                if not phase2:
                    factored_min_norm(C, cols, nf, NO, r, x, T, tau, perm, y, key)
                    for t in range(nf):
                        p[np.uint64(cols[t])] = x[t]
                elif key[1] == 0 or not full_rank:  # the reference's SVD null space
                    null_step_svd(Aeq, beq, C, u, cols, nf, tolC, p)
                elif nf > k:  # (else C_F has independent columns: no null space, no step)
                    _null_step(T, tau, key, k, beq, dw, u, cols, nf, p, y, r)
            kept = False
            full = inline_blocking_step(u, p, W, lo, hi, cols, nf)
            tpos = record(trace, tpos, u)
            if not full:
                hold(W, held, last, side, mark)
                last = -1
                continue
        if not phase2:  # eq. (8.3) with A = C
            ls_gradient(C, b, u, g, r)
            for i in range(m):
                lam[i] = -W[i] * g[i] if W[i] != 0 else 0.0
            if fine:
                noise_level(C, u, b, noise, r)
        else:  # eq. (8.7), the gradient of ||D u - beq||^2 / 2 being D (D u - beq)
            for i in range(m):
                g[i] = dw[i] * (dw[i] * u[i] - beq[i])
            if not stepped and gram and nf > k:
                R, sig = gram_slot(C, dw, NO, ZERO, cols, nf, fw, iw)
                fast = full_row_rank(sig, nf, tolC)
            if fast:  # C_F has full row rank: the free columns span range(C)
                gram_multipliers(C, R, g, W, cols, nf, lam, nu, x, e)
            elif spans:  # the same, decided by the step's factor (factored_rank: min(nf, k))
                factored_multipliers(C, g, W, cols, nf, tolC, lam, nu, x, y, T, tau, perm, key,
                                     ONE)
            else:
                if nf > 0 and not shared:
                    T, tau, perm, key = column_factor(C, dw, ZERO, cols, nf, fw, iw)
                rank = factored_rank(T, nf, k, tolC) if nf > 0 else 0
                if rank >= target:  # the free columns span range(C): no bound is implied
                    factored_multipliers(C, g, W, cols, nf, tolC, lam, nu, x, y, T, tau, perm,
                                         key, UNKNOWN)
                else:
                    equality_multipliers(C, g, target, tolC, fixed, W, lam, nu, x, y, cols,
                                         ext, cand, fw, iw)
            if fine:  # (|D|^T (|D| |u| + |beq|) for the diagonal D, and |C|^T |nu|)
                for i in range(m):
                    noise[i] = NOISE * abs(dw[i]) * (abs(dw[i] * u[i]) + abs(beq[i]))
                add_nu_noise(C, nu, noise)
            for i in range(m):
                lam[i] = lam[i] if W[i] != 0 else 0.0
        if not stepped:
            break
        last, side = release_sl(W, lam, fixed, noise, fine, held, scale)
        if last < 0 and retest(held):
            last, side = release_sl(W, lam, fixed, noise, fine, held, scale)
            mark = 3
        if last >= 0:
            continue
        if phase2:
            converged = True
            break
        it1 = it  # phase 1 converged; phase 2 starts if an iteration is left
        if it == imax:
            break
        phase2 = True
        held[:] = 0
        mark = 1
        # the same free set: its factor (tag 0, in T unless the step was a Gram one) and rank
        # decision serve phase 2's first step (no factor lookups since)
        kept = stepped and not fastd and nf > 0
        scale = ls_scale(normA, lo, hi, beq)
    if not phase2:
        it1 = it
    return it, converged, it1, tpos
