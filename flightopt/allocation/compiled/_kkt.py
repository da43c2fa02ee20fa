"""numba version of :mod:`flightopt.allocation.kkt`: the scale-free optimality check of a
returned point, O(k m) for a diagonal Wu, the same quantities as the reference. SLS/MLS take
one QR factor of the free columns from the solver's cache. (The solver's own stage-2
multiplier is not a certificate: it bounds the gap on the set C u' = C u only, and at a point
merely near the stage-1 optimum of a near-singular C that set is not stage 2's; it passed two
wrong optima of the 10^5 campaign, near-singular 4975 and 90896, seed 0.)

The compensated residuals take each product's rounding error from one fused multiply-add
(exact, as the reference's Dekker splitting) and are compiled without fast-math flags, which
could reorder the compensated sums.
"""

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from ._active_set import column_factor, slot
from ._linalg import (
    NO,
    YES,
    ZERO,
    factored_min_norm,
    full_rank_at,
    kept_q1,
    lstsq_svd,
    q1_project,
    q1_solve,
)

KKT_TOL = 5e-10  # = kkt.KKT_TOL
DECIDED = 1e-8  # = kkt.DECIDED
U_FLOOR = 1e-8  # = kkt.U_FLOOR
NEAR = 1e-12  # = kkt.NEAR
EPS = 2.220446049250313e-16


@njit(cache=True, inline="always", _nrt=False)
def kkt_tolerance(cond):
    """``kkt.kkt_tolerance``."""
    return max(KKT_TOL, 5.0 * cond * EPS)


@intrinsic
def _fma(typingctx, a, x, y):
    """a * x + y rounded once (``llvm.fma.f64``)."""
    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)
    return types.float64(types.float64, types.float64, types.float64), codegen


@njit(cache=True, inline="always", _nrt=False)
def _acc(s, c, a, x):
    """Add a * x to the compensated sum (s, c): TwoProduct (its rounding error exactly, by one
    fused multiply-add: the error term of ``kkt._two_product``'s splitting, a third of the
    flops) and TwoSum, errors into c."""
    p = a * x
    c += _fma(a, x, -p)
    t = s + p
    z = t - s
    c += (s - (t - z)) + (p - z)
    return t, c


@njit(cache=True, inline="always", _nrt=False)
def residual(A, rows, x, b, r):
    """r[:rows] = A[:rows] x - b[:rows], compensated (``kkt.accurate_residual``)."""
    for i in range(rows):
        s, c = -b[i], 0.0
        for j in range(x.size):
            s, c = _acc(s, c, A[i, j], x[j])
        r[i] = s + c


@njit(cache=True, inline="always", _nrt=False)
def _violation(g, u, lo, hi):
    if lo == hi:
        return 0.0
    if lo < u < hi:
        return abs(g)
    if u <= lo:
        return max(-g, 0.0)
    return max(g, 0.0)


@njit(cache=True, inline="always", _nrt=False)
def _side(u, lo, hi):
    """``kkt.near_bounds`` of one component: (-1 at lo, 1 at hi, 0 free; its distance)."""
    t = NEAR * (abs(lo) + abs(hi))
    if u - lo <= t:
        return -1, u - lo
    if hi - u <= t:
        return 1, hi - u
    return 0, 0.0


@njit(cache=True, inline="always", _nrt=False)
def _sided(g, side, lo, hi):
    """``kkt.sided_violation`` of one component."""
    if lo == hi:
        return 0.0
    if side == 0:
        return abs(g)
    if side < 0:
        return max(-g, 0.0)
    return max(g, 0.0)


@njit(cache=True, inline="always", _nrt=False)
def _ratio(num, den):
    if num == 0.0:
        return 0.0
    return num / den if den > 0.0 else np.inf


@njit(cache=True, inline="always", _nrt=False)
def wls_residual(A, b, k, dw, diag, u, lo, hi, mu, normA, r, g):
    """``kkt.wls_residual`` for A = [A1 (k rows); Wu] (||A||_F = ``normA``): the Wu block is
    diag(dw) when ``diag`` (O(k m)), else the rows k: of A. ``r`` (k + m), ``g`` (m) are
    work."""
    n, m = A.shape
    residual(A, k if diag else n, u, b, r)
    if diag:
        for j in range(m):
            s, c = _acc(-b[k + j], 0.0, dw[j], u[j])
            r[k + j] = s + c
    rr, bb = 0.0, 0.0
    for i in range(n):
        rr += r[i] * r[i]
        bb += b[i] * b[i]
    gap, vv, su = 0.0, 0.0, 0.0
    for j in range(m):
        su = max(su, max(abs(lo[j]), abs(hi[j])))
        s = 0.0
        for i in range(k):
            s += A[i, j] * r[i]
        if diag:
            s += dw[j] * r[k + j]
        else:
            for i in range(k, n):
                s += A[i, j] * r[i]
        v = _violation(s, u[j], lo[j], hi[j])
        gap += v * (hi[j] - lo[j])
        vv += v * v
    if mu > 0.0:
        gap = min(gap, vv / (2.0 * mu))
    return _ratio(gap, 0.5 * rr + 0.5 * bb + 0.5 * (U_FLOOR * normA * su) ** 2)


@njit(cache=True, inline="always", _nrt=False)
def _distance(u, lo, hi, side):
    """The distance of ``u`` to the bound of ``side`` (< 0 lower, > 0 upper; 0 when free)."""
    if side < 0:
        return u - lo
    if side > 0:
        return hi - u
    return 0.0


@njit(cache=True, inline="always")
def two_stage_residual(C, d, Aeq, beq, dw, mode, u, lo, hi, mu, tol, unit1, unit2, r,
                       e, g, x, y, nu, cols, sides, fw, iw):
    """``kkt.two_stage_residual`` (SLS, MLS): stage 1 for C u - d, stage 2 for
    Aeq u - beq -- a general Aeq (``mode`` 0), diag(dw) (1) or the identity and beq = 0 (2,
    MLS in its variables z) -- with C u fixed. ``nu``, ``r`` (k), ``e``, ``g`` (m), ``x``,
    ``y`` (S), ``cols``, ``sides`` (m ints) are work; ``unit1``, ``unit2`` are ``units`` of
    ``kkt.two_stage_residual``: ||Wv B||_F s_u and ||Wu||_F s_u in the problem's own variables
    (for MLS not those of C and Aeq, which are in z).

    It takes one QR factor of the free columns C_F (those of ``kkt.near_bounds``) from the
    cache of the pack, where the solver left the factor of its free set; when that factor decides the rank at ``tol``
    (:func:`._linalg.full_rank_at`), stage 1's projection comes from its orthogonal factor --
    none when C_F has full row rank: r - P r = 0 decides no bound -- and nu from one solve
    with it, else from the reference's SVD computations.

    Inlined into the solve (once per solve, of ~2 µs when hot-started): a call would pass its
    23 arguments, the arrays as seven numbers each."""
    k, m = C.shape
    residual(C, k, u, d, r)
    rr, dd = 0.0, 0.0
    for a in range(k):
        rr += r[a] * r[a]
        dd += d[a] * d[a]
    gap = 0.0
    nf = ZERO
    # s = C^T r into e (work until stage 2), row by row: each sum in the same order as a
    # column loop, but over contiguous rows of C
    for j in range(m):
        e[j] = 0.0
    for a in range(k):
        for j in range(m):
            e[j] += C[a, j] * r[a]
    for j in range(m):
        s = e[j]
        side, dist = _side(u[j], lo[j], hi[j])
        sides[j] = side
        gap += _sided(s, side, lo[j], hi[j]) * (hi[j] - lo[j]) + abs(s) * dist
        if side == 0:
            cols[nf] = j
            nf += 1
    nr = np.sqrt(rr)
    res1 = _ratio(min(nr, _ratio(2.0 * gap, nr)), unit1 + np.sqrt(dd))
    # stage 2: e = Aeq u - beq, g its gradient
    ee = 0.0
    if mode == 2:
        for j in range(m):
            e[j] = u[j]
            g[j] = u[j]
            ee += u[j] * u[j]
    elif mode == 1:
        for j in range(m):
            s, c = _acc(-beq[j], 0.0, dw[j], u[j])
            e[j] = s + c
            g[j] = dw[j] * e[j]
            ee += e[j] * e[j]
    else:
        residual(Aeq, m, u, beq, e)
        for j in range(m):
            s = 0.0
            for i in range(m):
                s += Aeq[i, j] * e[i]
            g[j] = s
            ee += e[j] * e[j]
    den = ee + (U_FLOOR * unit2) ** 2
    factored = nf > 0 and k > 0
    T, tau, perm, key = slot(fw, iw, 0)
    exact = False  # the QR factor of C_F decides its rank at tol
    if factored:
        T, tau, perm, key = column_factor(C, fw, ZERO, cols, nf, fw, iw)
        exact = full_rank_at(T, key, nf, k, tol)
    G = 0.0
    if not (exact and nf >= k):
        # the decided bounds (sides +-2), by h = C^T (r - P r), P onto range(C_F)
        # (kkt.stage_one_residual); r - P r into nu
        for a in range(k):
            nu[a] = r[a]
        if exact:  # C_F = Q [R; 0] (k x nf): r - P r = r - Q_1 Q_1^T r
            kept_q1(T, k, nf, tau, key)
            q1_project(T, k, nf, nu, x)
        elif factored:
            lstsq_svd(C, cols, nf, NO, r, x, 0.0, tol)
            for a in range(k):
                s = r[a]
                for t in range(nf):
                    s -= C[a, cols[t]] * x[t]
                nu[a] = s
        for j in range(m):
            side = sides[j]
            if side == 0 or lo[j] == hi[j]:
                continue
            s, sa = 0.0, 0.0
            for a in range(k):
                s += C[a, j] * nu[a]
                sa += abs(C[a, j]) * abs(r[a])
            v = _sided(s, side, lo[j], hi[j])
            G += v * (hi[j] - lo[j]) + abs(s) * _distance(u[j], lo[j], hi[j], side)
            if v == 0.0 and abs(s) > DECIDED * sa:
                sides[j] = 2 * side
        for a in range(k):
            r[a] = nu[a]
    # nu = argmin ||C_F^T nu + g_F|| (singular values up to tol dropped)
    for a in range(k):
        nu[a] = 0.0
    if factored:
        for t in range(nf):
            x[t] = -g[cols[t]]
        if exact and nf >= k:  # (the factor holds C_F^T: its least-squares solve)
            kept_q1(T, nf, k, tau, key)
            q1_solve(T, nf, k, tau, perm, x, y, nu)
        elif exact:
            factored_min_norm(C, cols, nf, YES, x, nu, T, tau, perm, y, key)
        else:
            lstsq_svd(C, cols, nf, YES, x, nu, 0.0, tol)
    # 2 gap / den of stage 2 (kkt.stage_two_residual) for the multiplier nu: the violations of
    # g + C^T nu at the sides of _side (+-2 for the bounds stage 1 decided, with h = C^T r and
    # their reach G / |h_j|)
    gap, vv, held, most, near = 0.0, 0.0, 0.0, 0.0, 0.0
    for j in range(m):  # g + C^T nu into x (free now), row by row as stage 1's sums
        x[j] = g[j]
    for a in range(k):
        for j in range(m):
            x[j] += C[a, j] * nu[a]
    for j in range(m):
        s = x[j]
        side = sides[j]
        v = _sided(s, side, lo[j], hi[j])
        near += abs(s) * _distance(u[j], lo[j], hi[j], side)
        if side == 2 or side == -2:
            # the decided bounds move by sum |h_j| |du_j| <= G (kkt.stage_two_residual)
            h = 0.0
            for a in range(k):
                h += C[a, j] * r[a]
            held += v * (hi[j] - lo[j])
            most = max(most, v * (G / abs(h)))
            continue
        gap += v * (hi[j] - lo[j])
        vv += v * v
    if mu > 0.0:
        gap = min(gap, vv / (2.0 * mu))
    return max(res1, _ratio(2.0 * (gap + near + min(held, most)), den))
