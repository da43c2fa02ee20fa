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
"""

import numpy as np
from numba import njit

from ._active_set import (
    blocking_step,
    carve,
    column_factor,
    equality_multipliers,
    factored_multipliers,
    free_columns,
    ls_gradient,
    ls_scale,
    null_step_svd,
    record,
    release,
    reserve,
    slot,
)
from ._linalg import (
    UPDATE_MIN,
    apply_q,
    apply_qt,
    cholesky_solve,
    factored_min_norm,
    factored_rank,
    gram_factor,
)

GRAM_COND = 1e-2  # least 1 / cond(C_F) (bounded from the factor) for the updated Gram factor

GRAM_TAG = 2  # factor_slot tag of slot 0 holding the Gram factor (no lookup asks for it)


@njit(cache=True, inline="always", _nrt=False)
def _null_step(T, tau, k, beq, dw, u, cols, nf, p, y):
    """The step of eq. (8.8) for A = D = diag(dw): p_F = D_F^-1 q, q the projection of
    (beq - D u)_F onto null(C_F D_F^-1), from the QR (nf x k, nf > k) of (C_F D_F^-1)^T in
    ``T``, ``tau`` -- or of C_F^T when D is uniform (the same null space)."""
    for t in range(nf):
        i = cols[t]
        y[t] = beq[i] - dw[i] * u[i]
    apply_qt(T, nf, k, tau, y)
    for a in range(k):
        y[a] = 0.0
    apply_q(T, nf, k, tau, y)
    for t in range(nf):
        i = cols[t]
        p[i] = y[t] / dw[i]


@njit(cache=True, inline="always", _nrt=False)
def _gram(C, tolC, cols, nf, fw, iw):
    """Bring the Cholesky factor R, R^T R = C_F C_F^T, in slot 0 to the free set ``cols[:nf]``
    (nf > k) by :func:`._linalg.gram_factor`, and tell whether it may replace the QR of C_F^T:
    when 1 / (||R||_F ||R^-1||_F), a lower bound of 1 / cond(C_F), exceeds :data:`GRAM_COND`
    and the bound of sigma_min(C_F) clears the rank tolerance ``tolC`` by the margin of
    ``factored_rank``. C_F then certainly has full row rank k: the minimum-norm step of phase 1
    is unique, and the free columns span range(C) (the multipliers' set is the free set)."""
    k = C.shape[0]
    R, tau, _, key = slot(fw, iw, 0)
    S = iw[iw.size - 1]
    if key[S + 2] != GRAM_TAG:
        key[0] = -1
        key[S + 2] = GRAM_TAG
    if not gram_factor(C, k, cols, nf, R, key, tau, 0.0):
        return False
    nr, nx = 0.0, 0.0
    z = tau[k:2 * k]
    for j in range(k):  # column j of R^-1 (upper triangular), and the norms
        for i in range(j, -1, -1):
            s = 1.0 if i == j else 0.0
            for l in range(i + 1, j + 1):
                s -= R[i, l] * z[l]
            z[i] = s / R[i, i]
            nx += z[i] * z[i]
            nr += R[i, j] * R[i, j]
    lo = 1.0 / np.sqrt(nx)  # <= sigma_min(R) = sigma_min(C_F)
    return lo > GRAM_COND * np.sqrt(nr) and lo > 1e4 * nf * tolC


@njit(cache=True, inline="always", _nrt=False)
def _gram_min_norm(C, cols, nf, R, d, x, w, e):
    """x = C_F^T w, (C_F C_F^T) w = d: the minimum-norm solution of C_F x = d (full row rank)
    by the seminormal equations with the factor R, corrected once with the exact C_F."""
    k = C.shape[0]
    for a in range(k):
        w[a] = d[a]
    cholesky_solve(R, k, w)
    for rnd in range(2):
        for t in range(nf):
            s = 0.0
            for a in range(k):
                s += C[a, cols[t]] * w[a]
            x[t] = s
        if rnd == 1:
            break
        for a in range(k):
            s = d[a]
            for t in range(nf):
                s -= C[a, cols[t]] * x[t]
            e[a] = s
        cholesky_solve(R, k, e)
        for a in range(k):
            w[a] += e[a]


@njit(cache=True, inline="always", _nrt=False)
def _gram_multipliers(C, R, g, W, cols, nf, lam, nu, x, e):
    """lam = -W (g + C^T nu), nu = argmin ||C_F^T nu + g_F|| = -(C_F C_F^T)^-1 C_F g_F from the
    factor R in slot 0 (:func:`_gram`), corrected once: ``factored_multipliers`` over the free
    set when C_F has full row rank."""
    k, m = C.shape
    for a in range(k):
        nu[a] = 0.0
    for t in range(nf):
        x[t] = g[cols[t]]
    for rnd in range(2):
        for a in range(k):
            s = 0.0
            for t in range(nf):
                s -= C[a, cols[t]] * x[t]
            e[a] = s
        cholesky_solve(R, k, e)
        for a in range(k):
            nu[a] += e[a]
        if rnd == 1:
            break
        for t in range(nf):
            i = cols[t]
            s = g[i]
            for a in range(k):
                s += C[a, i] * nu[a]
            x[t] = s
    for j in range(m):
        s = g[j]
        for a in range(k):
            s += C[a, j] * nu[a]
        lam[j] = -W[j] * s


@njit(cache=True, error_model="numpy", _nrt=False)
def structured_sls(C, b, Aeq, beq, dw, target, tolC, lo, hi, fixed, normC, normA, u, W, imax,
                   lam, trace, tpos, fw, iw):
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

    Returns
    -------
    (iterations, converged, phase-1 iterations, tpos)
        ``converged`` only when phase 2 converged.
    """
    k, m = C.shape
    y, r, x, nu, p, g, _, cols, ext, cand = carve(fw, iw, m, k)
    uniform = True
    for i in range(m):
        uniform = uniform and dw[i] == dw[0]
    scale = ls_scale(normC, u, b)
    gram = m >= UPDATE_MIN and uniform  # slot 0: the updated Gram factor, the cache from 1
    reserve(iw, 1 if gram else 0)
    R, _, _, _ = slot(fw, iw, 0)
    e = R[k, :k]  # work (a row below the k x k factor)
    T, tau, perm, key = slot(fw, iw, 0)
    phase2, converged = False, False
    it, it1 = 0, 0
    while True:
        # one pass: a step (while iterations are left), then the multipliers after a full step,
        # or the final ones of the phase when the cap was reached
        stepped = it < imax
        nf = free_columns(W, cols)
        shared = False  # T holds the factor of C[:, cols[:nf]]
        fast = False  # R (slot 0) holds the certified Gram factor of C[:, cols[:nf]]
        if stepped:
            it += 1
            for i in range(m):
                p[i] = 0.0
            if gram and nf > k:
                fast = _gram(C, tolC, cols, nf, fw, iw)
            if fast:
                if not phase2:  # the minimum-norm step C_F p_F = b - C u
                    for a in range(k):
                        s = b[a]
                        for j in range(m):
                            s -= C[a, j] * u[j]
                        r[a] = s
                    _gram_min_norm(C, cols, nf, R, r, x, nu, e)
                    for t in range(nf):
                        p[cols[t]] = x[t]
                else:  # eq. (8.8), D uniform: y minus its minimum-norm part in range(C_F^T)
                    for t in range(nf):
                        i = cols[t]
                        y[t] = beq[i] - dw[i] * u[i]
                    for a in range(k):
                        s = 0.0
                        for t in range(nf):
                            s += C[a, cols[t]] * y[t]
                        r[a] = s
                    _gram_min_norm(C, cols, nf, R, r, x, nu, e)
                    for t in range(nf):
                        i = cols[t]
                        p[i] = (y[t] - x[t]) / dw[i]
            elif nf > 0:
                shared = not phase2 or uniform
                T, tau, perm, key = column_factor(C, dw, 0 if shared else 1, cols, nf, fw, iw)
                if not phase2:
                    for a in range(k):
                        s = b[a]
                        for j in range(m):
                            s -= C[a, j] * u[j]
                        r[a] = s
                    factored_min_norm(C, cols, nf, False, r, x, T, tau, perm, y, key)
                    for t in range(nf):
                        p[cols[t]] = x[t]
                elif key[1] == 0:  # rank of C_F uncertain: the reference's SVD null space
                    null_step_svd(Aeq, beq, C, u, cols, nf, p)
                elif nf > k:  # (else C_F has independent columns: no null space, no step)
                    _null_step(T, tau, k, beq, dw, u, cols, nf, p, y)
            full = blocking_step(u, p, W, lo, hi, cols, nf)
            tpos = record(trace, tpos, u)
            if not full:
                continue
        if not phase2:  # eq. (8.3) with A = C
            ls_gradient(C, b, u, g, r)
            for i in range(m):
                lam[i] = -W[i] * g[i]
        else:  # eq. (8.7), the gradient of ||D u - beq||^2 / 2 being D (D u - beq)
            for i in range(m):
                g[i] = dw[i] * (dw[i] * u[i] - beq[i])
            if not stepped and gram and nf > k:
                fast = _gram(C, tolC, cols, nf, fw, iw)
            if fast:  # C_F has full row rank: the free columns span range(C)
                _gram_multipliers(C, R, g, W, cols, nf, lam, nu, x, e)
            else:
                if nf > 0 and not shared:
                    T, tau, perm, key = column_factor(C, dw, 0, cols, nf, fw, iw)
                rank = factored_rank(T, nf, k, tolC) if nf > 0 else 0
                if rank >= target:  # the free columns span range(C): no bound is implied
                    factored_multipliers(C, g, W, cols, nf, lam, nu, x, y, T, tau, perm, key)
                else:
                    equality_multipliers(C, g, target, tolC, fixed, W, lam, nu, x, y, cols,
                                         ext, cand, fw, iw)
        for i in range(m):
            if W[i] == 0:
                lam[i] = 0.0
        if not stepped or release(W, lam, fixed, scale):
            if not stepped:
                break
            continue
        if phase2:
            converged = True
            break
        it1 = it  # phase 1 converged; phase 2 starts if an iteration is left
        if it == imax:
            break
        phase2 = True
        scale = ls_scale(normA, u, beq)
    if not phase2:
        it1 = it
    return it, converged, it1, tpos
