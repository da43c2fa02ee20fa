"""A new B and ud in a packed problem, in compiled code: the per-sample entry of the flight
control system (:meth:`~.solvers.Solver.update`), where B(x, delta0) and the ud of Lemma 9.1
change every sample.

:func:`update` writes into the pack exactly what :func:`.solvers.make_pack` computes from B and
ud (the weights Wv, Wu and gamma0 are fixed by the solver): the matrices M1, M2 (WLS), c1, the
norm in fpar and the rank data (SLS, MLS), and for WLS the weight gamma of eq. (8.5), from the
singular values of Wv B by one-sided Jacobi rotations (:func:`singular_values`, no allocation,
no LAPACK call). The cached factorisations of the old B are dropped; the solution and working
set of the last solve stay, so that ``solve_next`` hot-starts from them (§8.3.1).

The solver's parameter vector ``P`` (:func:`params`) holds what the update needs besides the
pack: the gamma mode, gamma0 ||Wu||_2^2, the gamma in use, ||Wu||_F^2, Wv and scratch.
"""

import numpy as np
from numba import njit

from ._kernels import COND, HEADER, MLS, WLS, unpack
from ._linalg import RANK_TOL, matrix_view

OK, NONFINITE, SHAPE, ZERO_B = 0, -2, -4, -5  # return codes of update
GAMMA_TOL = 1e-12  # singular values below this times the largest are zero in eq. (8.5)
DIAG_MARGIN = 1e-5  # = solvers._DIAG_MARGIN (structured WLS steps only well inside it)
_SWEEPS = 30  # one-sided Jacobi sweeps at most (a 3 x 7 matrix needs 4-6)
_NP = 5  # entries of P before Wv


def params(k, m, auto_gamma, gamma_scale, gamma, wu_fro2, diagonal, Wv):
    """The parameter vector P of :func:`update` for a solver with k rows and m actuators.

    Parameters
    ----------
    auto_gamma : bool
        gamma follows eq. (8.5) at every update (else ``gamma`` stays).
    gamma_scale : float
        gamma0 sigma_max(Wu)^2, the numerator of eq. (8.5).
    gamma : float
        The gamma of the current pack (WLS; 0 otherwise).
    wu_fro2 : float
        ||Wu||_F^2.
    diagonal : bool
        Wu is diagonal.
    Wv : ndarray, shape (k, k)
    """
    P = np.zeros(_NP + k * k + 2 * k * m + k)
    P[0], P[1], P[2], P[3], P[4] = float(auto_gamma), gamma_scale, gamma, wu_fro2, diagonal
    P[_NP:_NP + k * k] = np.ravel(Wv)
    return P


@njit(cache=True, _nrt=False)
def singular_values(X, s):
    """The singular values of X (r x c, overwritten) into ``s`` (r), unsorted: one-sided
    (Hestenes) Jacobi rotations of the rows of X until they are orthogonal to working
    precision; the values are then the row norms, each to high relative accuracy."""
    r, c = X.shape
    for _ in range(_SWEEPS):
        rotated = False
        for p in range(r - 1):
            for q in range(p + 1, r):
                a, b, g = 0.0, 0.0, 0.0
                for j in range(c):
                    a += X[p, j] * X[p, j]
                    b += X[q, j] * X[q, j]
                    g += X[p, j] * X[q, j]
                if g == 0.0 or abs(g) <= 1e-15 * np.sqrt(a * b):
                    continue
                rotated = True
                zeta = (b - a) / (2.0 * g)
                t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + np.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / np.sqrt(1.0 + t * t)
                sn = cs * t
                for j in range(c):
                    xp, xq = X[p, j], X[q, j]
                    X[p, j] = cs * xp - sn * xq
                    X[q, j] = sn * xp + cs * xq
        if not rotated:
            break
    for p in range(r):
        a = 0.0
        for j in range(c):
            a += X[p, j] * X[p, j]
        s[p] = np.sqrt(a)


@njit(cache=True, _nrt=False)
def _condition(s):
    """``kkt.condition`` from the singular values ``s``: the largest over the smallest above
    1e-12 times it; 1 when all are zero."""
    smax = 0.0
    for a in range(s.size):
        smax = max(smax, s[a])
    if smax == 0.0:
        return 1.0
    smin = smax
    for a in range(s.size):
        if s[a] > 1e-12 * smax:
            smin = min(smin, s[a])
    return smax / smin


@njit(cache=True, _nrt=False)
def _rank(s, tol):
    n = 0
    for i in range(s.size):
        if s[i] > tol:
            n += 1
    return n


@njit(cache=True, _nrt=False)
def update(Z, P, B, ud):
    """Put B (k x m) and ud (m) into the solver buffer ``Z`` (:func:`._kernels.solver_buffer`)
    with the parameters ``P`` (:func:`params`).

    For WLS the choice of the structured kernel (a diagonal Wu with min |diag(Wu)| >
    1e-5 ||M1||_F, as in ``make_pack``) is made again for the new B.

    Returns OK (0), SHAPE or NONFINITE (nothing changed), or ZERO_B (WLS with eq. (8.5): Wv B
    has no nonzero singular value; nothing changed)."""
    nF, nI = np.int64(Z[0]), np.int64(Z[1])
    F = Z[4:4 + nF]
    I = Z[4 + nF:4 + nF + nI].view(np.int64)
    k, m = I[4], I[5]
    if B.shape[0] != k or B.shape[1] != m or ud.size != m:
        return SHAPE
    for i in range(m):
        if not np.isfinite(ud[i]):
            return NONFINITE
        for a in range(k):
            if not np.isfinite(B[a, i]):
                return NONFINITE
    M1, M2, M3, c1, c2, udp, fpar, ipar, _, _, iw = unpack(F, I)
    o = _NP + k * k
    Wv = matrix_view(P[_NP:o], k, k)
    X = matrix_view(P[o:o + k * m], k, m)  # Wv B (MLS: Wv B diag(w)^-1)
    Y = matrix_view(P[o + k * m:o + 2 * k * m], k, m)  # work of singular_values
    s = P[o + 2 * k * m:o + 2 * k * m + k]
    method = ipar[0]
    w = c2  # diag(Wu) (WLS, SLS), |diag(Wu)| (MLS)
    for a in range(k):
        for i in range(m):
            acc = 0.0
            for b in range(k):
                acc += Wv[a, b] * B[b, i]
            X[a, i] = acc / w[i] if method == MLS else acc
            Y[a, i] = X[a, i]
    if method == WLS:
        gamma = P[2]
        singular_values(Y, s)
        cond = _condition(s)  # for the optimality check of ._kkt
        if P[0] != 0.0:  # eq. (8.5)
            smax = 0.0
            for a in range(k):
                smax = max(smax, s[a])
            if smax == 0.0:
                return ZERO_B
            smin = smax
            for a in range(k):
                if s[a] > GAMMA_TOL * smax:
                    smin = min(smin, s[a])
            gamma = P[1] / (smin * smin)
        sg = np.sqrt(gamma)
        n2 = P[3]
        for a in range(k):
            for i in range(m):
                n2 += (sg * X[a, i]) ** 2
        structured = P[4] != 0.0
        for i in range(m):
            structured = structured and abs(w[i]) > DIAG_MARGIN * np.sqrt(n2)
        ipar[1] = k if structured else 0  # (M2 is k x m for either kernel)
        P[2] = gamma
        fpar[0], fpar[COND] = np.sqrt(n2), cond
        for a in range(k):
            for i in range(m):
                M1[a, i] = sg * X[a, i]
                if structured:
                    M2[a, i] = sg * X[a, i] / w[i]
            for b in range(k):
                M3[a, b] = sg * Wv[a, b]
    else:
        n2 = 0.0
        for a in range(k):
            for i in range(m):
                M1[a, i] = X[a, i]
                n2 += X[a, i] * X[a, i]
        fpar[0] = np.sqrt(n2)
        singular_values(Y, s)
        tol = RANK_TOL * fpar[0]  # = active_set.rank_tolerance (relative, no floor)
        fpar[2], ipar[3] = tol, _rank(s, tol)
        if method == MLS:  # the check's condition and norm are those of Wv B, not Wv B / w
            n2 = 0.0
            for a in range(k):
                for i in range(m):
                    Y[a, i] = X[a, i] * w[i]
                    n2 += Y[a, i] * Y[a, i]
            fpar[1] = np.sqrt(n2)
            singular_values(Y, s)
        fpar[COND] = _condition(s)
    for i in range(m):
        udp[i] = ud[i]
    if method == MLS:  # c1 = Wv (B ud)
        for b in range(k):
            acc = 0.0
            for j in range(m):
                acc += B[b, j] * ud[j]
            s[b] = acc
        for a in range(k):
            acc = 0.0
            for b in range(k):
                acc += Wv[a, b] * s[b]
            c1[a] = acc
    else:  # c1 = Wu ud, Wu = the lower block of M1 (WLS) or M2 (SLS)
        Wu = M1[k:] if method == WLS else M2
        for i in range(m):
            acc = 0.0
            for j in range(m):
                acc += Wu[i, j] * ud[j]
            c1[i] = acc
    for j in range(HEADER, I.size - 2):  # forget the factors of the old B
        I[j] = -1
    return OK
