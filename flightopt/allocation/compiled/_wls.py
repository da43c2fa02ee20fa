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
rank decision, and no normal equations are formed. Their singular values are
sqrt(1 + s_i^2), s_i those of G_F, so cond <= sqrt(1 + ||G_F||_F^2), known before factorising:

* when that bound is at most ``WELL`` (F-18 at the gamma of eq. (8.5): <= 92), the
  factorisation (Householder QR without pivoting, :func:`_factor`) keeps K = R^-1 Q_1^T, the
  matrix's pseudo-inverse, so that a step from a kept factor is a few independent dot products
  (the reflectors applied one after the other are a chain of dependent ones, the bulk of a
  hot-started solve);
* otherwise the reflectors are kept (:func:`._linalg.qrcp`) and applied to each step's
  right-hand side (:func:`._linalg.qr_solve`): a step from K carries rounding of order
  cond eps ||y|| / sigma_min where the reflectors' carries eps ||y|| / sigma_min (the
  right-hand side is mostly residual near the optimum), which at large gamma on a
  rank-deficient B (cond 2e4-6e4) left the reference's iterates by 5e-10 and stalled the
  solve at the optimum.

With many actuators (m >= ``UPDATE_MIN``) the dual steps use the updated Cholesky factor of
I + G_F G_F^T (:func:`._linalg.gram_factor`) in slot 0 instead.

Factors are kept in the solver's slots (:func:`._active_set.slot`), labelled by their free set
and reused -- bit for bit what refactorising would give -- whenever the free set comes back,
within a solve and from one sample to the next. All slots of a structured-WLS pack form a
least-recently-used cache (:func:`_lookup`), found by a hash of the free set. The eviction order
changes only the speed, never the answer.
"""

import numpy as np
from numba import njit

from ._active_set import (
    LAM_TOL,
    TIE,
    blocking_step,
    cache_tick,
    carve,
    least_recent,
    ls_scale,
    record,
    slot,
)
from ._linalg import NO, ONE, UPDATE_MIN, ZERO, cholesky_solve, gram_factor, label, qr_solve, qrcp

TAG = 4  # tag of the structured-WLS factors in the slots (see _lookup; the other kernels' are 0-3)
WELL = 1e3  # bound on cond([G_F; I]) up to which a factor is kept as its pseudo-inverse


@njit(cache=True, inline="always", _nrt=False)
def _holds(iw, o, S, h, cols, nf):
    """Whether the slot whose key starts at ``iw[o]`` holds the factor of the free set
    ``cols[:nf]`` with hash ``h``."""
    if iw[o + S + 1] != h or iw[o + S + 2] != TAG or iw[o] != nf:
        return False
    for t in range(nf):
        if iw[o + 2 + t] != cols[t]:
            return False
    return True


@njit(cache=True, inline="always", _nrt=False)
def _lookup(iw, h, cols, nf, first):
    """(slot index, cached?) of the factor of the free set ``cols[:nf]`` among the slots
    ``first``..., marked used now: the least-recently-used cache of
    :func:`._active_set.factor_slot` (the same bookkeeping: most recently used slot, use
    counter, first slot of the cache), found by the free set's hash ``h`` (a bit per column,
    ``key[S + 1]``; the columns compared on a match) and the tag :data:`TAG`: the most
    recently used slot, then the one that was used after it the last time (``key[S]``, the
    next free set of a solve or a trajectory mostly comes back in the same order), then all,
    one compare per slot. A miss hands out the least recently used slot, already tagged and
    hashed: the caller factorises it (:func:`_factor`) and labels it with the columns."""
    S, ns, stride, of, first, clock = cache_tick(iw, first)
    mru = hit = iw[of]
    if not (hit >= first and _holds(iw, hit * stride + S, S, h, cols, nf)):
        hit = iw[mru * stride + 2 * S] if mru >= first else -1  # what followed it last time
        if not (first <= hit < ns and _holds(iw, hit * stride + S, S, h, cols, nf)):
            hit = -1
            for i in range(first, ns):
                if _holds(iw, i * stride + S, S, h, cols, nf):
                    hit = i
                    break
    known = hit >= 0
    if not known:
        hit = least_recent(iw, S, ns, stride, first)
        o = hit * stride + S
        iw[o], iw[o + S + 1], iw[o + S + 2] = -1, h, TAG
    if mru >= first and mru != hit:
        iw[mru * stride + 2 * S] = hit  # (key[S] of the slot used before)
    iw[hit * stride + 2 * S + 3] = clock
    iw[of] = hit
    return hit, known


@njit(cache=True, error_model="numpy", _nrt=False)
def _factor(G, dw, k, cols, nf, T, tau, perm, key):
    """Factorise A = [G_F; I] (c = nf <= k columns) or [G_F^T; I] (c = k < nf), (nf + k) x c,
    and label the slot (``key``) with the free set and which factor it keeps (``key[1]``).

    ``key[1] = 1`` when cond(A) <= sqrt(1 + ||G_F||_F^2) <= ``WELL``: Householder QR (no
    pivoting: the identity block gives full column rank) stored by columns: row l of ``T``
    holds column l of A, then R[j, l] = T[l, j] (j <= l) and the reflectors' vectors to its
    right (unit leading entry implied, factors in ``tau``). Rows c...2c - 1 of ``T`` get
    K = R^-1 Q_1^T (c x (nf + k), Q_1 the first c columns of Q, by back substitution from the
    rows (Q e_j)^T), so that a step is c independent dot products (:func:`_solve`); in the
    dual case rows 2k...3k - 1 a contiguous copy of G_F. ``tau[c + t]`` gets 1 / dw of the
    free column t.

    ``key[1] = 0`` otherwise: :func:`._linalg.qrcp` of A stored by rows, for
    :func:`._linalg.qr_solve`."""
    primal = nf <= k
    n, c = nf + k, (nf if primal else k)
    fro = 1.0
    for t in range(nf):
        for a in range(k):
            fro += G[a, cols[t]] * G[a, cols[t]]
    if fro > WELL * WELL:
        for t in range(nf):
            for a in range(k):
                if primal:
                    T[a, t] = G[a, cols[t]]
                else:
                    T[t, a] = G[a, cols[t]]
        for i in range(k if primal else nf, n):
            for j in range(c):
                T[i, j] = 0.0
            T[i, i - n + c] = 1.0
        qrcp(T, n, c, tau, perm)
        label(key, cols, nf, 0)
        return
    for l in range(c):
        for i in range(n):
            T[l, i] = 0.0
        if primal:
            for a in range(k):
                T[l, a] = G[a, cols[l]]
            T[l, k + l] = 1.0
        else:
            for t in range(nf):
                T[l, t] = G[l, cols[t]]
            T[l, nf + l] = 1.0
    for j in range(c):
        ss = 0.0
        for i in range(j, n):
            ss += T[j, i] * T[j, i]
        alpha = T[j, j]
        beta = -np.sqrt(ss) if alpha >= 0.0 else np.sqrt(ss)
        d = 1.0 / (alpha - beta)
        for i in range(j + 1, n):
            T[j, i] *= d
        tau[j] = (beta - alpha) / beta
        T[j, j] = beta
        for l in range(j + 1, c):
            s = T[l, j]
            for i in range(j + 1, n):
                s += T[j, i] * T[l, i]
            s *= tau[j]
            T[l, j] -= s
            for i in range(j + 1, n):
                T[l, i] -= s * T[j, i]
    for j in range(c):  # Q e_j = H_0 ... H_j e_j
        q = T[c + j]
        for i in range(n):
            q[i] = 0.0
        q[j] = 1.0
        for h in range(j, -1, -1):
            s = q[h]
            for i in range(h + 1, n):
                s += T[h, i] * q[i]
            s *= tau[h]
            q[h] -= s
            for i in range(h + 1, n):
                q[i] -= s * T[h, i]
    for j in range(c - 1, -1, -1):  # K_j = (e_j^T Q_1^T - sum_{l > j} R[j, l] K_l) / R[j, j]
        for i in range(0 if primal else nf, n):  # (a dual step reads the last k columns)
            s = T[c + j, i]
            for l in range(j + 1, c):
                s -= T[l, j] * T[c + l, i]
            T[c + j, i] = s / T[j, j]
    for t in range(nf):
        tau[c + t] = 1.0 / dw[cols[t]]
        if not primal:
            for a in range(k):
                T[2 * k + a, t] = G[a, cols[t]]
    label(key, cols, nf, 1)


@njit(cache=True, inline="always", _nrt=False)
def _solve(T, c, o, n, y, z):
    """z[:c] = K y = R^-1 Q_1^T y (:func:`_factor`; A with c columns), the entries
    ``o``...``n - 1`` of y only (the others are zero): A's least-squares solution."""
    for j in range(c):
        s = 0.0
        for i in range(o, n):
            s += T[c + j, i] * y[i]
        z[j] = s


@njit(cache=True, inline="always", _nrt=False)
def _dual_rhs(G, cols, nf, k, r, x, y):
    """``y[nf:nf + k] = r - G_F x``: the right-hand side c of the dual step (``x`` = r2 on
    the free set)."""
    for a in range(k):
        s = r[a]
        for t in range(nf):
            s -= G[a, cols[t]] * x[t]
        y[nf + a] = s


@njit(cache=True, inline="always", _nrt=False)
def _dual_step(G, dw, cols, nf, k, x, w, p):
    """The dual step from w: ``p_F = (x + G_F^T w) / dw_F`` (q = D_F p)."""
    for t in range(nf):
        i = cols[t]
        s = x[t]
        for a in range(k):
            s += G[a, i] * w[a]
        p[i] = s / dw[i]


@njit(cache=True, error_model="numpy", _nrt=False)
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
    y, r, x, _, p, g, _, cols, _, _ = carve(fw, iw, m, 1)
    scale = ls_scale(normA, lo, hi, b)
    first = 1 if m >= UPDATE_MIN else 0  # (slot 0: the updated Gram factor)
    it, converged = 0, False
    resid = False  # r[:k] holds A[:k] u - b[:k] (the multipliers' residual) for this u
    while it < imax:
        it += 1
        nf = ZERO  # (a literal 0 would compile gram_factor and blocking_step twice)
        h = ZERO
        for i in range(m):  # (p is read on the free set only)
            if W[i] == 0:
                cols[nf] = i
                x[nf] = b[k + i] - dw[i] * u[i]
                nf += 1
                h |= ONE << (i & 63)
        if nf > 0:
            primal = nf <= k
            update = not primal and m >= UPDATE_MIN
            if update:
                T, tau, _, key = slot(fw, iw, 0)
                gram_factor(G, dw, NO, k, cols, nf, T, key, tau, 1.0)
            else:
                s_, known = _lookup(iw, h, cols, nf, first)
                T, tau, perm, key = slot(fw, iw, s_)
                if not known:
                    _factor(G, dw, k, cols, nf, T, tau, perm, key)
            for a in range(k):
                if resid:  # (after a release u is where the multipliers were computed)
                    r[a] = -r[a]
                else:
                    s = b[a]
                    for j in range(m):
                        s -= A[a, j] * u[j]
                    r[a] = s
            resid = False
            pinv = not update and key[1] != 0  # (K kept, else the reflectors of qrcp)
            if primal:  # q = argmin ||[G_F; I] q - [r1; r2]||, p = D_F^-1 q
                for a in range(k):
                    y[a] = r[a]
                for t in range(nf):
                    y[k + t] = x[t]
                if pinv:
                    _solve(T, nf, 0, nf + k, y, r)
                    for t in range(nf):
                        p[cols[t]] = r[t] * tau[nf + t]
                else:
                    qr_solve(T, nf + k, nf, tau, perm, y, r)
                    for t in range(nf):
                        p[cols[t]] = r[t] / dw[cols[t]]
            elif pinv:  # c = r1 - G_F r2, w = argmin ||[G_F^T; I] w - [0; c]|| from K,
                GF = T[2 * k:3 * k]  # p = D_F^-1 (r2 + G_F^T w)
                for a in range(k):
                    s = r[a]
                    for t in range(nf):
                        s -= GF[a, t] * x[t]
                    y[nf + a] = s
                _solve(T, k, nf, nf + k, y, r)
                for t in range(nf):
                    y[t] = x[t]
                for a in range(k):  # r2 + G_F^T w, by rows of G_F
                    s = r[a]
                    for t in range(nf):
                        y[t] += GF[a, t] * s
                for t in range(nf):
                    p[cols[t]] = y[t] * tau[k + t]
            elif not update:  # the same from the reflectors
                for t in range(nf):
                    y[t] = 0.0
                _dual_rhs(G, cols, nf, k, r, x, y)
                qr_solve(T, nf + k, k, tau, perm, y, r)
                _dual_step(G, dw, cols, nf, k, x, r, p)
            else:  # the same with w = (I + G_F G_F^T)^-1 c and one step of iterative refinement
                _dual_rhs(G, cols, nf, k, r, x, y)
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
                _dual_step(G, dw, cols, nf, k, x, r, p)
        full = blocking_step(u, p, W, lo, hi, cols, nf)
        tpos = record(trace, tpos, u)
        if full or it == imax:
            # multipliers lam = -W A^T (A u - b) (eq. (8.3)), then active_set._release
            for a in range(k):
                s = -b[a]
                for j in range(m):
                    s += A[a, j] * u[j]
                r[a] = s
            resid = True
            for j in range(m):
                g[j] = dw[j] * (dw[j] * u[j] - b[k + j])
            for a in range(k):  # g = A^T (A u - b), by rows of A
                s = r[a]
                for j in range(m):
                    g[j] += A[a, j] * s
            best = np.inf
            for j in range(m):
                lam[j] = -W[j] * g[j]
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
