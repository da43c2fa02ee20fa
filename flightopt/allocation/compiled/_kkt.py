"""numba version of :mod:`flightopt.allocation.kkt`: the scale-free optimality check of a
returned point, O(k m) for a diagonal Wu (plus a k x |F| factor for the stage-2 multiplier nu,
usually from the solver's cache), the same quantities as the reference.

The compensated residuals take each product's rounding error from one fused multiply-add
(exact, as the reference's Dekker splitting) and are compiled without fast-math flags, which
could reorder the compensated sums.
"""

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from ._active_set import column_factor, factored_multipliers
from ._linalg import NO, ZERO, truncated_min_norm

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


@njit(cache=True, _nrt=False)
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


@njit(cache=True, _nrt=False)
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


@njit(cache=True)
def two_stage_residual(C, d, Aeq, beq, dw, mode, u, lo, hi, mu, tol, unit1, unit2, W, r, e, g,
                       x, y, nu, lam, cols, decided, fw, iw):
    """``kkt.two_stage_residual`` (SLS, MLS): stage 1 for C u - d, stage 2 for
    Aeq u - beq -- a general Aeq (``mode`` 0), diag(dw) (1) or the identity and beq = 0 (2,
    MLS in its variables z) -- with C u fixed. ``r`` (k), ``e``, ``g``,
    ``lam`` (m), ``x``, ``y`` (S), ``nu`` (k), ``cols``, ``decided`` (m ints) are work; the
    factor of the free columns of C comes from the cache of the pack; ``unit1``, ``unit2``
    are ``units`` of ``kkt.two_stage_residual``: ||Wv B||_F s_u and ||Wu||_F s_u in the
    problem's own variables (for MLS not those of C and Aeq, which are in z)."""
    k, m = C.shape
    residual(C, k, u, d, r)
    rr, dd = 0.0, 0.0
    for a in range(k):
        rr += r[a] * r[a]
        dd += d[a] * d[a]
    gap = 0.0
    nf = ZERO
    for j in range(m):
        s = 0.0
        for a in range(k):
            s += C[a, j] * r[a]
        side, dist = _side(u[j], lo[j], hi[j])
        gap += _sided(s, side, lo[j], hi[j]) * (hi[j] - lo[j]) + abs(s) * dist
        if side == 0:
            cols[nf] = j
            nf += 1
    nr = np.sqrt(rr)
    res1 = _ratio(min(nr, _ratio(2.0 * gap, nr)), unit1 + np.sqrt(dd))
    # the decided bounds, by h = C^T (r - P r), P onto range(C_F) (kkt.stage_one_residual)
    for a in range(k):
        nu[a] = r[a]
    if nf > 0 and k > 0:
        T, tau, perm, key = column_factor(C, fw, ZERO, cols, nf, fw, iw)
        truncated_min_norm(C, cols, nf, NO, r, x, T, tau, perm, y, key, tol)
        for a in range(k):
            s = nu[a]
            for t in range(nf):
                s -= C[a, cols[t]] * x[t]
            nu[a] = s
    G = 0.0
    for j in range(m):
        decided[j] = False
        side, dist = _side(u[j], lo[j], hi[j])
        if side == 0 or lo[j] == hi[j]:
            continue
        s, sa = 0.0, 0.0
        for a in range(k):
            s += C[a, j] * nu[a]
            sa += abs(C[a, j]) * abs(r[a])
        v = _sided(s, side, lo[j], hi[j])
        G += v * (hi[j] - lo[j]) + abs(s) * dist
        decided[j] = v == 0.0 and abs(s) > DECIDED * sa
    for a in range(k):
        r[a] = nu[a]  # r - P r, for the reach of the decided bounds below
    # stage 2
    if mode == 2:
        for j in range(m):
            e[j] = u[j]
            g[j] = u[j]
    elif mode == 1:
        for j in range(m):
            s, c = _acc(-beq[j], 0.0, dw[j], u[j])
            e[j] = s + c
            g[j] = dw[j] * e[j]
    else:
        residual(Aeq, m, u, beq, e)
        for j in range(m):
            s = 0.0
            for i in range(m):
                s += Aeq[i, j] * e[i]
            g[j] = s
    if nf > 0 and k > 0:
        T, tau, perm, key = column_factor(C, fw, ZERO, cols, nf, fw, iw)
        factored_multipliers(C, g, W, cols, nf, tol, lam, nu, x, y, T, tau, perm, key)
        for j in range(m):
            s = g[j]
            for a in range(k):
                s += C[a, j] * nu[a]
            g[j] = s
    gap, vv, ee, held, most, near = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for j in range(m):
        ee += e[j] * e[j]
        side, dist = _side(u[j], lo[j], hi[j])
        v = _sided(g[j], side, lo[j], hi[j])
        near += abs(g[j]) * dist
        if decided[j]:
            # the decided bounds move by sum |h_j| |du_j| <= G (kkt.stage_two_residual)
            s = 0.0
            for a in range(k):
                s += C[a, j] * r[a]
            held += v * (hi[j] - lo[j])
            most = max(most, v * (G / abs(s)))
            continue
        gap += v * (hi[j] - lo[j])
        vv += v * v
    if mu > 0.0:
        gap = min(gap, vv / (2.0 * mu))
    held = min(held, most)
    return max(res1, _ratio(2.0 * (gap + near + held), ee + (U_FLOOR * unit2) ** 2))
