"""The structured WLS kernel: Alg. 8.3 for a diagonal Wu, in one compiled function.

``active_set.bounded_least_squares`` on A = [A1; D] (A1 = sqrt(gamma) Wv B, k x m; D = Wu
diagonal), with the step, the multipliers and the release rule of :mod:`._active_set` written
out in one loop (the blocking step is :func:`._active_set.blocking_step`): a hot-started solve
of the F-18 problem is a few hundred flops, so the structure around them matters.

The step over the free set F: with q = D_F p and G = A1 D^-1,
min ||G_F q - r1||^2 + ||q - r2||^2, (r1, r2) = b - A u, solved

* for |F| <= k from a QR of the (k + |F|) x |F| matrix [G_F; I] (primal),
* for |F| > k as q = r2 + G_F^T w, w minimising ||G_F^T w||^2 + ||w - c||^2, c = r1 - G_F r2,
  from a QR of the (|F| + k) x k matrix [G_F^T; I] (dual),

O(k^2 |F|) flops per factorisation, O(k |F|) per reuse. Both matrices have full column rank
(the identity block), so the step is the reference's unique least-squares step without a
rank decision, and no normal equations are formed.

Factors are kept in the solver's slots (:func:`._active_set.slot`), labelled by their free set
and reused -- bit for bit what refactorising would give -- whenever the free set comes back,
within a solve and from one sample to the next. All slots of a structured-WLS pack form a cache:
the most recently used slot is tried first, then the others; a miss refactorises the least
recently used one. The eviction order changes only the speed, never the answer.
"""

import numpy as np
from numba import njit

from ._active_set import _SUMS, LAM_TOL, TIE, blocking_step, carve, factor_slot, ls_scale, record, slot
from ._linalg import NO, UPDATE_MIN, ZERO, cholesky_solve, gram_factor, label, qr_solve, qrcp


@njit(cache=True, fastmath=_SUMS, error_model="numpy", _nrt=False)
def structured_wls(A, b, k, G, dw, lo, hi, normA, u, W, imax, lam, trace, tpos, fw, iw):
    """Alg. 8.3 on ``u``, ``W`` in place for A = [A[:k]; diag(dw)], G = A[:k] / dw.

    Parameters
    ----------
    A : (k + m, m) array
        The stacked WLS matrix (only its first k rows are read).
    b : (k + m,) array
        The stacked right-hand side [sqrt(gamma) Wv v; Wu ud].
    k : int
    G : (k, m) array
    dw : (m,) array
        diag(Wu), all entries nonzero.
    lo, hi : (m,) arrays
        The box; entries with lo == hi are fixed actuators (never released).
    normA : float
        ||A||_F, for the multiplier scale of the reference.
    u, W : (m,) arrays
        Feasible start and working set (updated).
    imax : int
    lam : (m,) array
        Receives the multipliers (eq. (8.3)), zero off the working set.
    trace : (rows, m) array
        Iterates are recorded from row ``tpos`` when it has rows.
    fw, iw : arrays
        The work buffers of the pack.

    Returns
    -------
    (iterations, converged, tpos)
    """
    m = u.size
    y, r, x, _, p, _, _, cols, _, _ = carve(fw, iw, m, 1)
    scale = ls_scale(normA, lo, hi, b)
    it, converged = 0, False
    while it < imax:
        it += 1
        nf = ZERO  # (a literal 0 would compile gram_factor and blocking_step twice)
        for i in range(m):
            p[i] = 0.0
            if W[i] == 0:
                cols[nf] = i
                nf += 1
        if nf > 0:
            primal = nf <= k
            nr, cc = nf + k, (nf if nf <= k else k)
            update = not primal and m >= UPDATE_MIN
            if update:
                T, tau, _, key = slot(fw, iw, 0)
                gram_factor(G, dw, NO, k, cols, nf, T, key, tau, 1.0)
            else:
                s_, known = factor_slot(iw, 0, cols, nf, 1 if m >= UPDATE_MIN else 0)
                T, tau, perm, key = slot(fw, iw, s_)
            if not update and not known:
                if primal:
                    for t in range(nf):
                        for a in range(k):
                            T[a, t] = G[a, cols[t]]
                        for c in range(nf):
                            T[k + c, t] = 1.0 if t == c else 0.0
                else:
                    for a in range(k):
                        for t in range(nf):
                            T[t, a] = G[a, cols[t]]
                        for c in range(k):
                            T[nf + c, a] = 1.0 if a == c else 0.0
                qrcp(T, nr, cc, tau, perm)
                label(key, cols, nf, 1)
            for a in range(k):
                s = b[a]
                for j in range(m):
                    s -= A[a, j] * u[j]
                r[a] = s
            for t in range(nf):
                i = cols[t]
                x[t] = b[k + i] - dw[i] * u[i]
            if primal:
                for a in range(k):
                    y[a] = r[a]
                for t in range(nf):
                    y[k + t] = x[t]
            else:
                for t in range(nf):
                    y[t] = 0.0
                for a in range(k):
                    s = r[a]
                    for t in range(nf):
                        s -= G[a, cols[t]] * x[t]
                    y[nf + a] = s
            if update:  # w = (I + G_F G_F^T)^-1 c with one step of iterative refinement
                for a in range(k):
                    r[a] = y[nf + a]
                cholesky_solve(T, k, r)
                for t in range(nf):
                    s = 0.0
                    for a in range(k):
                        s += G[a, cols[t]] * r[a]
                    y[t] = s
                for a in range(k):
                    s = y[nf + a] - r[a]
                    for t in range(nf):
                        s -= G[a, cols[t]] * y[t]
                    tau[k + a] = s
                cholesky_solve(T, k, tau[k:2 * k])
                for a in range(k):
                    r[a] += tau[k + a]
            else:
                qr_solve(T, nr, cc, tau, perm, y, r)  # r <- q (primal) or w (dual)
            for t in range(nf):
                i = cols[t]
                if primal:
                    s = r[t]
                else:
                    s = x[t]
                    for a in range(k):
                        s += G[a, i] * r[a]
                p[i] = s / dw[i]
        full = blocking_step(u, p, W, lo, hi, cols, nf)
        tpos = record(trace, tpos, u)
        if full or it == imax:
            # multipliers lam = -W A^T (A u - b) (eq. (8.3)), then active_set._release
            for a in range(k):
                s = -b[a]
                for j in range(m):
                    s += A[a, j] * u[j]
                r[a] = s
            best = np.inf
            for j in range(m):
                s = 0.0
                for a in range(k):
                    s += A[a, j] * r[a]
                lam[j] = -W[j] * (s + dw[j] * (dw[j] * u[j] - b[k + j]))
                if W[j] != 0 and lo[j] != hi[j]:
                    best = min(best, lam[j])
            if not full:
                break
            if best == np.inf or best >= -LAM_TOL * scale:
                converged = True
                break
            for j in range(m):
                if W[j] != 0 and lo[j] != hi[j] and lam[j] <= best + TIE * scale:
                    W[j] = 0
                    break
    for i in range(m):
        if W[i] == 0:
            lam[i] = 0.0
    return it, converged, tpos
