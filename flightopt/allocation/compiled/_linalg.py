"""Small dense linear algebra for the compiled active-set kernels (numba, no allocation on the
fast path).

The reference (:mod:`flightopt.allocation.active_set`) takes minimum-norm least-squares steps
with an SVD that drops singular values below ``_RANK_TOL`` times the largest, and decides ranks
with ``numpy.linalg.matrix_rank``. Here the free columns are factorised by Householder QR with
column pivoting, O(r c min(r, c)) flops. When the pivots show that a rank decision is *certain*
-- far from the SVD cut-off -- the QR answer equals the SVD answer up to rounding. Otherwise
(coplanar B, near dependence) the caller falls back to the reference's own SVD computations
(LAPACK ``gelsd``/``gesdd``), which allocate.
"""

import numpy as np
from numba import njit, types
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

RANK_TOL = 1e-10  # = active_set._RANK_TOL
CERTAIN = 1e-5    # pivot ratio that keeps a QR rank decision 1e5 away from the SVD cut-off
# Flags and counts passed between kernels as runtime values: numba compiles a callee once more
# for every literal argument (True, 0, an omitted default), so constants go as these.
NO, YES = np.bool_(False), np.bool_(True)
ZERO, ONE = np.int64(0), np.int64(1)
Q1_KEPT = -3  # key[key.size + Q1_KEPT] = key[S + 1] of a factor slot: 1 once kept_q1 formed Q_1


@intrinsic
def matrix_view(typingctx, x, rows, cols):
    """The first ``rows * cols`` entries of the contiguous vector ``x`` (at least that long) as a
    C-ordered (rows, cols) matrix, a view. ``reshape`` gives the same array but calls numba's
    runtime helper each time, a cost comparable to a small solve step in the kernels that carve
    their matrices out of flat buffers on every call."""
    if not (isinstance(x, types.Array) and x.ndim == 1 and x.layout == "C"):
        return None
    mat = x.copy(ndim=2, layout="C")
    return mat(x, rows, cols), _view_codegen(x, mat, lambda builder, data, r, c, size: (
        data, [r, c], [builder.mul(c, size), size]))


@intrinsic
def vector_view(typingctx, x, start, length):
    """The ``length`` entries of the contiguous vector ``x`` from ``start`` on, a view: ``x[start:
    start + length]`` without numba's normalisation of the slice (clamping, negative indices),
    a dozen instructions and branches for each of the few dozen views the kernels carve out of
    their flat buffers on every solve. The caller guarantees 0 <= start <= start + length <=
    x.size (the buffers' layouts are built that way)."""
    if not (isinstance(x, types.Array) and x.ndim == 1 and x.layout == "C"):
        return None
    return x(x, start, length), _view_codegen(x, x, lambda builder, data, s, n, size: (
        builder.gep(data, [s]), [n], [size]))


def _view_codegen(x, view, place):
    """The code generator of :func:`matrix_view` and :func:`vector_view`: a view of type ``view``
    of the contiguous vector ``x`` (the intrinsic's first argument), ``place(builder, data, a,
    b, itemsize)`` giving its data pointer, shape and strides from the two integer arguments."""
    def codegen(context, builder, signature, args):
        vec = make_array(x)(context, builder, args[0])
        out = make_array(view)(context, builder)
        a, b = (context.cast(builder, v, t, types.intp)
                for v, t in zip(args[1:], signature.args[1:]))
        data, shape, strides = place(builder, vec.data, a, b, vec.itemsize)
        populate_array(out, data=data, shape=shape, strides=strides, itemsize=vec.itemsize,
                       meminfo=vec.meminfo, parent=vec.parent)
        return impl_ret_borrowed(context, builder, view, out._getvalue())
    return codegen


@njit(cache=True)
def qrcp(T, n, c, tau, perm):
    """Householder QR with column pivoting of ``T[:n, :c]`` in place.

    On return the upper triangle holds R (|R_00| >= |R_11| >= ...), the part below the diagonal
    the Householder vectors (unit leading entry implied), ``tau`` their factors and ``perm`` the
    column order: ``T_in[:, perm] = Q R``.
    """
    for j in range(c):
        perm[j] = j
    for j in range(min(n, c)):
        best, jb = -1.0, j
        for l in range(j, c):
            s = 0.0
            for i in range(j, n):
                s += T[i, l] * T[i, l]
            if s > best:
                best, jb = s, l
        if jb != j:
            for i in range(n):
                T[i, j], T[i, jb] = T[i, jb], T[i, j]
            perm[j], perm[jb] = perm[jb], perm[j]
        norm = np.sqrt(best)
        if norm == 0.0:
            tau[j] = 0.0
            continue
        alpha = T[j, j]
        beta = -norm if alpha >= 0.0 else norm
        scale = 1.0 / (alpha - beta)
        for i in range(j + 1, n):
            T[i, j] *= scale
        tau[j] = (beta - alpha) / beta
        T[j, j] = beta
        for l in range(j + 1, c):
            s = T[j, l]
            for i in range(j + 1, n):
                s += T[i, j] * T[i, l]
            s *= tau[j]
            T[j, l] -= s
            for i in range(j + 1, n):
                T[i, l] -= s * T[i, j]


@njit(cache=True, inline="always")
def _reflect(T, n, j, tau, y):
    s = y[j]
    for i in range(j + 1, n):
        s += T[i, j] * y[i]
    s *= tau[j]
    y[j] -= s
    for i in range(j + 1, n):
        y[i] -= s * T[i, j]


@njit(cache=True, inline="always")
def apply_qt(T, n, r, tau, y):
    """y <- Q^T y with the first ``r`` reflectors of :func:`qrcp`."""
    for j in range(r):
        _reflect(T, n, j, tau, y)


@njit(cache=True, inline="always")
def apply_q(T, n, r, tau, y):
    """y <- Q y with the first ``r`` reflectors of :func:`qrcp`."""
    for j in range(r - 1, -1, -1):
        _reflect(T, n, j, tau, y)


@njit(cache=True, inline="always")
def qr_solve(T, n, c, tau, perm, y, x):
    """x[perm] = R^-1 (Q^T y)[:c] from the factors of :func:`qrcp` of a full-column-rank
    ``T_in[:n, :c]``: its least-squares solution for the right-hand side y (overwritten)."""
    apply_qt(T, n, c, tau, y)
    for j in range(c - 1, -1, -1):
        s = y[j]
        for l in range(j + 1, c):
            s -= T[j, l] * y[l]
        y[j] = s / T[j, j]
    for j in range(c):
        x[perm[j]] = y[j]


@njit(cache=True, inline="always")
def kept_q1(T, n, c, tau, key):
    """Q_1, the first c columns of the orthogonal factor of a :func:`factor_columns` factor
    (:func:`qrcp` of ``T[:n, :c]``), in ``T[:n, c:2c]``, which is free when 2 c <= S (a slot
    is S x S, S >= 2 k: always for a matrix of k rows, whose factors have c <= k). Formed by
    the reflectors the first time the factor is used through it, then kept with it
    (``key[S + 1]`` = 1; :func:`factor_columns` clears it): its products are independent dot
    products where the reflectors are a chain of dependent ones, the bulk of a hot-started
    step. ``tau[c:2c]`` gets the reciprocals of R's diagonal (its back substitutions then
    multiply: a division's latency is that of several products)."""
    flag = key.size + Q1_KEPT
    if key[flag] != 1:
        for j in range(c):
            q = T[:n, c + j]
            for i in range(n):
                q[i] = 0.0
            q[j] = 1.0
            apply_q(T, n, c, tau, q)
            d = T[j, j]
            tau[c + j] = 1.0 / d if d != 0.0 else 0.0
        key[flag] = 1


@njit(cache=True, inline="always")
def q1_dots(T, n, c, y, z):
    """z = Q_1^T y[:n] (:func:`kept_q1`): c independent dot products."""
    for a in range(c):
        s = 0.0
        for i in range(n):
            s += T[i, c + a] * y[i]
        z[a] = s


@njit(cache=True, inline="always")
def q1_project(T, n, c, y, z):
    """y[:n] <- y - Q_1 Q_1^T y, the part of y orthogonal to range(Q_1) (:func:`kept_q1`;
    the reflectors' Q [0; (Q^T y)[c:]]); ``z`` (c) is work."""
    q1_dots(T, n, c, y, z)
    for i in range(n):
        s = y[i]
        for a in range(c):
            s -= T[i, c + a] * z[a]
        y[i] = s


@njit(cache=True, inline="always")
def q1_solve(T, n, c, tau, perm, y, z, x):
    """:func:`qr_solve` from :func:`kept_q1`: x[perm] = R^-1 Q_1^T y, ``y`` not overwritten,
    ``z`` (c) work."""
    q1_dots(T, n, c, y, z)
    for j in range(c - 1, -1, -1):
        s = z[j]
        for l in range(j + 1, c):
            s -= T[j, l] * z[l]
        z[j] = s * tau[c + j]
    for j in range(c):
        x[perm[j]] = z[j]


@njit(cache=True)
def gather(M, cols, nc, out, transpose):
    """``out[:r, :nc] = M[:, cols[:nc]]``, or its transpose into ``out[:nc, :r]``."""
    r = M.shape[0]
    if transpose:
        for j in range(nc):
            for i in range(r):
                out[j, i] = M[i, cols[j]]
    else:
        for j in range(nc):
            for i in range(r):
                out[i, j] = M[i, cols[j]]


@njit(cache=True)
def certainly_full_rank(T, n, c):
    """Whether the pivots of :func:`qrcp` put ``T[:n, :c]`` far above the relative cut-off."""
    q = min(n, c)
    r00 = abs(T[0, 0])
    return r00 > 0.0 and abs(T[q - 1, q - 1]) > CERTAIN * r00


@njit(cache=True, _nrt=True)  # allocates: keeps the runtime under _nrt=False callers
def svd_lstsq(S, d, rtol, atol):
    """Minimum-norm least-squares solution of ``S x = d`` from the SVD, singular values up to
    ``rtol`` times the largest or up to ``atol`` dropped -- LAPACK gelsd's rule with the
    reference's RANK_TOL, ``pinv(S) @ d`` with scipy's default cut-off for
    rtol = max(S.shape) * eps, or ``active_set._truncated_lstsq`` for rtol = 0."""
    U, s, Vt = np.linalg.svd(S, full_matrices=False)
    x = np.zeros(S.shape[1])
    if s.size == 0 or s[0] == 0.0:
        return x
    for i in range(s.size):
        if s[i] > rtol * s[0] and s[i] > atol:
            c = 0.0
            for r in range(S.shape[0]):
                c += U[r, i] * d[r]
            c /= s[i]
            for j in range(S.shape[1]):
                x[j] += c * Vt[i, j]
    return x


@njit(cache=True, _nrt=True)  # allocates: keeps the runtime under _nrt=False callers
def lstsq_svd(M, cols, nc, trans, d, x, rtol, atol):
    """Minimum-norm least squares for ``E = M[:, cols]`` (or its transpose) by
    :func:`svd_lstsq` (allocates; the rank-deficient path)."""
    r = M.shape[0]
    S = np.empty((nc, r)) if trans else np.empty((r, nc))
    gather(M, cols, nc, S, trans)
    sol = svd_lstsq(S, d[:S.shape[0]], rtol, atol)
    for j in range(sol.size):
        x[j] = sol[j]


@njit(cache=True, inline="always")
def label(key, cols, nc, decision):
    """Label a factor slot: ``key[0]`` = number of columns, ``key[1]`` = the rank decision,
    ``key[2:]`` = the columns (see :func:`._active_set.factor_slot`)."""
    key[0], key[1] = nc, decision
    for t in range(nc):
        key[2 + t] = cols[t]


@njit(cache=True)
def factor_columns(M, dw, scaled, cols, nc, T, tau, perm, key):
    """:func:`qrcp` of E = M[:, cols[:nc]] (its columns divided by ``dw`` when ``scaled``) in
    the tall orientation -- T = E^T (nc x r) when nc >= r, else E (r x nc) -- and label the
    slot ``key`` with the columns and whether E certainly has full rank.

    One orientation for every use (minimum-norm steps in either direction, null spaces, rank
    tests) lets the kernels share one factor of a free set among all of them."""
    r = M.shape[0]
    trans = nc >= r
    for t in range(nc):
        i = cols[t]
        for a in range(r):
            e = M[a, i] / dw[i] if scaled else M[a, i]
            if trans:
                T[t, a] = e
            else:
                T[a, t] = e
    rows, cc = (nc, r) if trans else (r, nc)
    qrcp(T, rows, cc, tau, perm)
    label(key, cols, nc, certainly_full_rank(T, rows, cc))
    key[key.size + Q1_KEPT] = 0  # (no Q_1 kept yet: kept_q1)


@njit(cache=True)
def factored_min_norm(M, cols, nc, trans, d, x, T, tau, perm, y, key):
    """x = minimum-norm least-squares solution of ``E x = d``, ``E = M[:, cols[:nc]]`` (or its
    transpose when ``trans``), the step of ``active_set._min_norm_lstsq``, from the factor of
    :func:`factor_columns` in ``T``, ``tau``, ``perm``, ``key``; ``y`` (length >= max(r, nc))
    is work. Returns False when the factor's rank was uncertain and the SVD fallback ran."""
    r = M.shape[0]
    if key[1] == 0:
        lstsq_svd(M, cols, nc, trans, d, x, RANK_TOL, 0.0)
        return False
    ft = nc >= r  # the factor holds M[:, cols]^T
    rows, cc = (nc, r) if ft else (r, nc)
    q1 = 2 * cc <= T.shape[1]  # (always for M of k rows; a tall WLS matrix may not leave room)
    if q1:
        kept_q1(T, rows, cc, tau, key)
    if ft == trans:  # E is the (tall) factored matrix: unique least-squares solution
        if q1:
            q1_solve(T, rows, cc, tau, perm, d, y, x)
        else:
            for i in range(rows):
                y[i] = d[i]
            qr_solve(T, rows, cc, tau, perm, y, x)
        return True
    # E wide, E^T P = Q R: E[perm] = R^T Q^T and x = Q [R^-T d[perm]; 0] = Q_1 R^-T d[perm]
    for j in range(cc):
        s = d[perm[j]]
        for l in range(j):
            s -= T[l, j] * y[l]
        y[j] = s * tau[cc + j] if q1 else s / T[j, j]
    if q1:
        for i in range(rows):
            s = 0.0
            for a in range(cc):
                s += T[i, cc + a] * y[a]
            x[i] = s
        return True
    for j in range(cc, rows):
        y[j] = 0.0
    apply_q(T, rows, cc, tau, y)
    for j in range(rows):
        x[j] = y[j]
    return True


@njit(cache=True, inline="always")
def factored_rank(T, nc, r, tol):
    """``matrix_rank(M[:, cols[:nc]], tol)`` from its :func:`factor_columns` factor (M has r
    rows) when the pivots decide it beyond doubt, else -1.

    With column pivoting sigma_{q+1} <= sqrt(nc) |R_qq|, and sigma_q is within a modest factor
    (here allowed 1e4 nc) of |R_{q-1,q-1}|; both hold in either orientation."""
    q = min(r, nc)
    rank = 0
    while rank < q and abs(T[rank, rank]) > tol:
        rank += 1
    if (rank < q and np.sqrt(nc) * abs(T[rank, rank]) > 0.1 * tol) or \
            (rank > 0 and abs(T[rank - 1, rank - 1]) < 1e4 * nc * tol):
        return -1
    return rank


@njit(cache=True, inline="always")
def full_rank_at(T, key, nc, r, tol):
    """Whether the :func:`factor_columns` factor of M[:, cols[:nc]] (M has r rows) is certainly
    of full rank both relative to its largest pivot and at the absolute rank tolerance ``tol``:
    then QR solves and null spaces are those of the SVD truncated at ``tol``."""
    return key[1] != 0 and factored_rank(T, nc, r, tol) == min(nc, r)


@njit(cache=True)
def truncated_min_norm(M, cols, nc, trans, d, x, T, tau, perm, y, key, tol):
    """:func:`factored_min_norm` with the singular values of E up to ``tol`` dropped, as
    ``active_set._truncated_lstsq``: by QR when :func:`full_rank_at`, else by the SVD."""
    if full_rank_at(T, key, nc, M.shape[0], tol):
        factored_min_norm(M, cols, nc, trans, d, x, T, tau, perm, y, key)
    else:
        lstsq_svd(M, cols, nc, trans, d, x, 0.0, tol)


@njit(cache=True, _nrt=True)  # allocates: keeps the runtime under _nrt=False callers
def svd_rank(M, cols, nc, tol):
    """``numpy.linalg.matrix_rank(M[:, cols[:nc]], tol)`` (allocates)."""
    if nc == 0:
        return 0
    S = np.empty((M.shape[0], nc))
    gather(M, cols, nc, S, NO)
    s = np.linalg.svd(S)[1]
    n = 0
    for i in range(s.size):
        if s[i] > tol:
            n += 1
    return n


# ---------------------------------------------------------------------------------------------
# Updated Cholesky factors of Gram matrices (the many-actuator steps of WLS and SLS)

UPDATE_MIN = 24  # actuators from which factors of free sets are updated rather than recomputed
REFRESH = 64  # rank-one changes after which the factor is recomputed (bounds drift)


@njit(cache=True, inline="always", _nrt=False)
def rank_one(R, k, g, sign):
    """R^T R + sign g g^T = R'^T R' in place (upper triangular R, k x k; g overwritten):
    LINPACK's rank-one Cholesky update (sign = +1) or downdate (-1). False if a downdate would
    lose positive definiteness (the caller then refactorises)."""
    for j in range(k):
        d2 = R[j, j] * R[j, j] + sign * g[j] * g[j]
        if not d2 > 0.0:
            return False
        d = np.sqrt(d2)
        c, sn = d / R[j, j], g[j] / R[j, j]
        R[j, j] = d
        for l in range(j + 1, k):
            R[j, l] = (R[j, l] + sign * sn * g[l]) / c
            g[l] = c * g[l] - sn * R[j, l]
    return True


@njit(cache=True, inline="always", _nrt=False)
def cholesky_solve(R, k, y):
    """y <- (R^T R)^-1 y."""
    for j in range(k):
        s = y[j]
        for l in range(j):
            s -= R[l, j] * y[l]
        y[j] = s / R[j, j]
    for j in range(k - 1, -1, -1):
        s = y[j]
        for l in range(j + 1, k):
            s -= R[j, l] * y[l]
        y[j] = s / R[j, j]


@njit(cache=True, _nrt=False)
def gram_factor(G, dw, scaled, k, cols, nf, R, key, g, shift):
    """Keep R^T R = shift I + G_F G_F^T for the free set ``cols[:nf]`` (shift = 1: the normal
    matrix of [G_F^T; I], the dual WLS step; shift = 0: the Gram matrix of the free columns,
    the SLS and MLS steps), G's columns divided by ``dw`` when ``scaled``: rank-one updates and
    downdates from the free set R was last made for (``key[2:]``, ``key[0]`` columns, -1 for
    none), O(k^2) per actuator that entered or left --
    the columns that joined first, so that every downdate ends at a superset of F and never
    below its Gram matrix -- or a refactorisation, O(k^2 |F|), when a downdate fails or after
    :data:`REFRESH` changes (``key[1]`` counts them). The solves refine their solutions with the
    exact matrix, so the drift of R does not reach them. False (and the slot marked empty) when
    the refactorisation finds the matrix not positive definite (shift = 0, dependent rows)."""
    nf0 = key[0]
    ok = nf0 > k
    changes = 0
    if ok:  # merge the sorted free sets: pass 0 adds the columns that joined, pass 1 removes
        for rnd in range(2):  # those that left
            a, b = 0, 0
            while ok and (a < nf or b < nf0):
                if b >= nf0 or (a < nf and cols[a] < key[2 + b]):
                    i, sign, a = cols[a], 1.0, a + 1
                elif a >= nf or key[2 + b] < cols[a]:
                    i, sign, b = key[2 + b], -1.0, b + 1
                else:
                    a, b = a + 1, b + 1
                    continue
                if (sign > 0.0) != (rnd == 0):
                    continue
                d = dw[i] if scaled else 1.0
                for t in range(k):
                    g[t] = G[t, i] / d
                ok = rank_one(R, k, g, sign)
                changes += 1
        changes += key[1]  # updates since the last refactorisation
        ok = ok and changes <= REFRESH
    if not ok:
        changes = 0
        for a in range(k):
            for c in range(a, k):
                s = shift if a == c else 0.0
                for t in range(nf):
                    i = cols[t]
                    d = dw[i] * dw[i] if scaled else 1.0
                    s += G[a, i] * G[c, i] / d
                R[a, c] = s
        for j in range(k):  # Cholesky, upper: R^T R = the matrix above
            s = R[j, j]
            for l in range(j):
                s -= R[l, j] * R[l, j]
            if not s > 0.0:
                key[0] = -1
                return False
            R[j, j] = np.sqrt(s)
            for c in range(j + 1, k):
                s = R[j, c]
                for l in range(j):
                    s -= R[l, j] * R[l, c]
                R[j, c] = s / R[j, j]
    label(key, cols, nf, changes)
    return True


@njit(cache=True, _nrt=False)
def gram_bounds(R, k, z):
    """(1 / ||R^-1||_F, ||R||_F) of the upper triangular k x k factor R (``z``: k of scratch).
    For R^T R = G_F G_F^T the first is a lower bound of sigma_min(G_F), and their ratio one
    of 1 / cond(G_F)."""
    nr, nx = 0.0, 0.0
    for j in range(k):  # column j of R^-1 (upper triangular), and the norms
        for i in range(j, -1, -1):
            s = 1.0 if i == j else 0.0
            for l in range(i + 1, j + 1):
                s -= R[i, l] * z[l]
            z[i] = s / R[i, i]
            nx += z[i] * z[i]
            nr += R[i, j] * R[i, j]
    return 1.0 / np.sqrt(nx), np.sqrt(nr)


@njit(cache=True, _nrt=False)
def gram_min_norm(C, dw, scaled, cols, nf, R, d, x, w, e):
    """x = M_F^T w, (M_F M_F^T) w = d: the minimum-norm solution of M_F x = d (full row rank),
    M = C, or C with its columns divided by ``dw`` when ``scaled``, by the seminormal equations
    with the factor R (R^T R = M_F M_F^T), corrected once with the exact M_F."""
    k = C.shape[0]
    for a in range(k):
        w[a] = d[a]
    cholesky_solve(R, k, w)
    for rnd in range(2):
        for t in range(nf):
            i = cols[t]
            s = 0.0
            for a in range(k):
                s += C[a, i] * w[a]
            x[t] = s / dw[i] if scaled else s
        if rnd == 1:
            break
        for a in range(k):
            s = d[a]
            for t in range(nf):
                i = cols[t]
                s -= (C[a, i] / dw[i] if scaled else C[a, i]) * x[t]
            e[a] = s
        cholesky_solve(R, k, e)
        for a in range(k):
            w[a] += e[a]


@njit(cache=True, _nrt=False)
def gram_multipliers(C, R, g, W, cols, nf, lam, nu, x, e):
    """lam = -W (g + C^T nu), nu = argmin ||C_F^T nu + g_F|| = -(C_F C_F^T)^-1 C_F g_F from the
    factor R (R^T R = C_F C_F^T), corrected once: the multipliers over the free set when C_F
    has full row rank."""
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
