"""numba versions of the active-set iterations of :mod:`flightopt.allocation.active_set`.

Each kernel follows its reference line by line (blocking step, release rule, tolerances,
multipliers, iteration count); only the linear algebra differs (:mod:`._linalg`). All work
arrays come from two flat buffers carved by :func:`carve`, so a solve allocates nothing unless a
rank-deficient free set sends it to the SVD fallback.
"""

import numpy as np
from numba import njit

from ._linalg import (
    NO,
    ONE,
    RANK_TOL,
    UPDATE_MIN,
    YES,
    ZERO,
    apply_q,
    apply_qt,
    certainly_full_rank,
    factor_columns,
    factored_min_norm,
    factored_rank,
    full_rank_at,
    gather,
    gram_bounds,
    gram_factor,
    gram_min_norm,
    gram_multipliers,
    kept_q1,
    label,
    lstsq_svd,
    matrix_view,
    q1_solve,
    qr_solve,
    qrcp,
    svd_lstsq,
    svd_rank,
    truncated_min_norm,
    vector_view,
)

FEAS_TOL = 1e-12  # = active_set._FEAS_TOL
LAM_TOL = 1e-10   # = active_set._LAM_TOL
LAM1_TOL = 1e-12  # = mls._LAM1_TOL
TIE = 1e-12       # relative gap below which two candidates are equally good (see docs)
NOISE = 32 * np.finfo(np.float64).eps  # = active_set._NOISE
UNKNOWN = np.int64(-1)  # a rank decision not taken yet (decided_min_norm)
NO_FACTOR = np.int64(-1)  # _mls_multipliers: no certified Gram factor (an int64, not the literal
# -1, which numba would compile _mls_multipliers and gram_multipliers for a second time)



GRAM_COND = 1e-2  # least 1 / cond(M_F) (bounded from the factor) for an updated Gram factor
GRAM_MARGIN = 1e4  # sigma_min(C_F) > GRAM_MARGIN nf tol certifies rank k (as factored_rank)
GRAM_TAG = 2  # factor_slot tag of the reserved slots holding Gram factors (no lookup asks for
# it; QR factors have tags 0 and 1)
SCRATCH_TAG = 3  # factor_slot tag of the slot lent as work space (scratch_slot)

SLOTS = 4  # factor slots of large problems, a least-recently-used cache (factor_slot)
CACHE_SLOTS = 16  # slots of small problems (S <= 32)
MANY_SLOTS = 32  # slots of the smallest (S <= 16; F-18's WLS trajectory visits ~25 free sets)


def work_sizes(n, m, k):
    """Size S of the factor slots, their number and the lengths of the float and int work
    buffers for a matrix with n rows, m columns and k constraint rows (:func:`carve`,
    :func:`slot`)."""
    S = max(n, m, k) + k
    ns = MANY_SLOTS if S <= 16 else (CACHE_SLOTS if S <= 32 else SLOTS)
    return S, ns, ns * (S * S + S) + 4 * S + k + 7 * m, ns * (2 * S + 4) + 3 * S + 2 * m + 5


def new_work(n, m, k):
    """Fresh work buffers (float, int) with empty factor slots; the last two ints hold the
    number of slots and S."""
    S, ns, nf, ni = work_sizes(n, m, k)
    fw, iw = np.zeros(nf), np.full(ni, -1, np.int64)
    iw[-2], iw[-1] = ns, S
    return fw, iw


@njit(cache=True, inline="always")
def slot(fw, iw, i):
    """Factor slot i: (T (S x S), tau (S), perm (S), key (S + 4)) -- persistent across solves.

    ``key``: [number of columns (-1 empty), rank decision, the columns..., tag (key[S + 2]),
    last use (key[S + 3])]; see :func:`factor_slot`. key[S + 1] is the flag of a kept Q_1
    (``_linalg.Q1_KEPT``, :func:`._linalg.kept_q1`) for the QR factors of
    :func:`._linalg.factor_columns`, the free set's hash for the structured WLS's
    (``_wls._lookup``, which also keeps key[S])."""
    S = iw[iw.size - 1]
    o = i * (S * S + S)
    oi = i * (2 * S + 4)
    return (matrix_view(vector_view(fw, o, S * S), S, S), vector_view(fw, o + S * S, S),
            vector_view(iw, oi, S), vector_view(iw, oi + S, S + 4))


@njit(cache=True, inline="always", _nrt=False)
def _recent(iw, tag, cols, nc, first):
    """The most recently used slot of :func:`factor_slot` (``first`` or later) when it holds
    the factor of the columns ``cols[:nc]`` of the matrix ``tag``, marked used now; else -1
    (nothing changed)."""
    S, ns = iw[iw.size - 1], iw[iw.size - 2]
    stride = 2 * S + 4
    of = ns * stride + 3 * S
    mru = iw[of]
    if mru < max(first, iw[of + 2]):
        return -1
    o = mru * stride + S
    if iw[o] != nc or iw[o + S + 2] != tag:
        return -1
    for t in range(nc):
        if iw[o + 2 + t] != cols[t]:
            return -1
    clock = iw[of + 1] + 1
    iw[of + 1] = clock
    iw[o + S + 3] = clock
    return mru


@njit(cache=True, inline="always", _nrt=False)
def cache_tick(iw, first):
    """The layout of the factor slots' cache, ``(S, ns, stride, of, first, clock)``: slot size,
    slot count, ints per slot, offset of the cache's own three ints (most recently used slot,
    use counter, first slot of the cache), ``first`` raised to the cache's first slot, and the
    use counter advanced by one (the caller marks the slot it hands out with it)."""
    S, ns = iw[iw.size - 1], iw[iw.size - 2]
    stride = 2 * S + 4
    of = ns * stride + 3 * S
    clock = iw[of + 1] + 1
    iw[of + 1] = clock
    return S, ns, stride, of, max(first, iw[of + 2]), clock


@njit(cache=True, inline="always", _nrt=False)
def least_recent(iw, S, ns, stride, first):
    """The least recently used slot from ``first`` on (the first of equal ages)."""
    hit, oldest = first, iw[first * stride + 2 * S + 3]
    for i in range(first + 1, ns):
        age = iw[i * stride + 2 * S + 3]
        if age < oldest:
            hit, oldest = i, age
    return hit


@njit(cache=True, inline="always", _nrt=False)
def factor_slot(iw, tag, cols, nc, first):
    """(slot index, cached?) of the factor of the columns ``cols[:nc]`` of the matrix ``tag``
    among the slots ``first``...; marks the slot used now.

    The slots form a least-recently-used cache: the most recently used slot is tried first
    (:func:`_recent`), then the others; a miss hands out the least recently used one, which
    the caller then refactorises and labels. The matrices behind a tag are fixed for a pack,
    so a factor is reused -- bit for bit what recomputing it would give -- whenever a column
    set comes back, within a solve and from one sample of a trajectory to the next. The
    eviction order changes only the speed, never the answer. The two ints after the carve area
    hold the most recently used slot and the use counter, the third the first slot of the
    cache (:func:`reserve`)."""
    hit = _recent(iw, tag, cols, nc, first)
    if hit >= 0:
        return hit, True
    S, ns, stride, of, first, clock = cache_tick(iw, first)
    mru = iw[of]
    for i in range(first, ns):  # the first slot holding the factor (the search ends there)
        o = i * stride + S
        if i != mru and iw[o] == nc and iw[o + S + 2] == tag:
            hit = i
            for t in range(nc):
                if iw[o + 2 + t] != cols[t]:
                    hit = -1
                    break
            if hit >= 0:
                break
    fresh = hit < 0
    if fresh:
        hit = least_recent(iw, S, ns, stride, first)
        iw[hit * stride + 2 * S + 2] = tag
    iw[hit * stride + 2 * S + 3] = clock
    iw[of] = hit
    return hit, not fresh


@njit(cache=True, inline="always", _nrt=False)
def reserve(iw, first):
    """Keep the slots before ``first`` out of the cache of :func:`factor_slot` (for factors a
    kernel updates in place, as the Gram factor of SLS in slot 0)."""
    S, ns = iw[iw.size - 1], iw[iw.size - 2]
    iw[ns * (2 * S + 4) + 3 * S + 2] = first


@njit(cache=True, inline="always", _nrt=False)
def column_factor(M, dw, tag, cols, nc, fw, iw):
    """The factor slot (T, tau, perm, key) with the :func:`._linalg.factor_columns` QR of
    M[:, cols[:nc]] -- its columns divided by ``dw`` for tag 1 -- computed on a cache miss.
    Inlined: the usual lookup, the factor the previous one returned (the same free set in
    the next step, the multipliers, the optimality check), costs no call."""
    s = _recent(iw, tag, cols, nc, 0)
    if s < 0:
        s = _factor_slot(M, dw, tag, cols, nc, fw, iw)
    return slot(fw, iw, s)


@njit(cache=True, _nrt=False)
def _factor_slot(M, dw, tag, cols, nc, fw, iw):
    """The slot of :func:`column_factor` from the whole cache, factorised on a miss."""
    s, known = factor_slot(iw, tag, cols, nc, 0)
    if not known:
        T, tau, perm, key = slot(fw, iw, s)
        factor_columns(M, dw, tag == 1, cols, nc, T, tau, perm, key)
    return s


@njit(cache=True, _nrt=False)
def scratch_slot(fw, iw, cols):
    """(T, tau, perm) of a factor slot lent as work space: a slot of the cache whose key names
    no columns, found again by the next call unless evicted meanwhile. A miss takes the least
    recently used slot, never the factor looked up just before."""
    s, known = factor_slot(iw, SCRATCH_TAG, cols, 0, 0)
    T, tau, perm, key = slot(fw, iw, s)
    if not known:
        label(key, cols, 0, 0)
    return T, tau, perm


@njit(cache=True)
def column_rank(C, cols, nc, tol, certain, fw, iw):
    """``matrix_rank(C[:, cols[:nc]], tol)``: from the cached QR when ``certain`` (-1 if the
    pivots cannot decide), else by the reference's SVD (allocates)."""
    if nc == 0:
        return 0
    if not certain:
        return svd_rank(C, cols, nc, tol)
    T, _, _, _ = column_factor(C, fw, ZERO, cols, nc, fw, iw)
    return factored_rank(T, nc, C.shape[0], tol)


@njit(cache=True, _nrt=False)
def gram_slot(C, dw, scaled, s, cols, nf, fw, iw):
    """(R, bound): the Cholesky factor R in slot ``s`` (kept out of the cache by
    :func:`reserve`), R^T R = M_F M_F^T for M = C -- its columns divided by ``dw`` when
    ``scaled`` -- brought to the free set ``cols[:nf]`` (nf > k) by
    :func:`._linalg.gram_factor`, and a lower bound of sigma_min(M_F) when R may replace a QR
    of M_F^T: when 1 / (||R||_F ||R^-1||_F), a lower bound of 1 / cond(M_F), exceeds
    :data:`GRAM_COND`; else 0."""
    k = C.shape[0]
    R, tau, _, key = slot(fw, iw, s)
    S = iw[iw.size - 1]
    if key[S + 2] != GRAM_TAG:
        key[0] = -1
        key[S + 2] = GRAM_TAG
    if not gram_factor(C, dw, scaled, k, cols, nf, R, key, tau, 0.0):
        return R, 0.0
    lo, nr = gram_bounds(R, k, tau[k:2 * k])
    return R, (lo if lo > GRAM_COND * nr else 0.0)


@njit(cache=True, inline="always", _nrt=False)
def full_row_rank(lo, nf, tol):
    """True when the bound ``lo`` of sigma_min(C_F) (:func:`gram_slot`) certifies that the nf
    free columns have full row rank at the rank tolerance ``tol``: the minimum-norm steps are
    unique and the free columns span range(C), so the set of ``_independent_free_set`` is the
    free set itself."""
    return lo > GRAM_MARGIN * nf * tol


@njit(cache=True, inline="always")
def carve(fw, iw, m, k):
    """Scratch vectors: y, r, x (S), nu (k), p, g, lam2 (m); cols, ext, flag (S)."""
    S, ns = iw[iw.size - 1], iw[iw.size - 2]
    o = ns * (S * S + S)
    y, r, x = vector_view(fw, o, S), vector_view(fw, o + S, S), vector_view(fw, o + 2 * S, S)
    o += 3 * S
    nu = vector_view(fw, o, k)
    o += k
    p, g, lam2 = vector_view(fw, o, m), vector_view(fw, o + m, m), vector_view(fw, o + 2 * m, m)
    oi = ns * (2 * S + 4)
    return (y, r, x, nu, p, g, lam2, vector_view(iw, oi, S), vector_view(iw, oi + S, S),
            vector_view(iw, oi + 2 * S, S))


@njit(cache=True, inline="always")
def carve_held(fw, iw, m, k):
    """Views for the release rule of SLS and MLS (:func:`release_sl`): the rounding levels of
    the multipliers (m floats) and the held flags (m ints)."""
    S, ns = iw[iw.size - 1], iw[iw.size - 2]
    o = ns * (S * S + S) + 3 * S + k + 3 * m
    oi = ns * (2 * S + 4) + 3 * S + 3
    return vector_view(fw, o, m), vector_view(iw, oi, m)


@njit(cache=True, inline="always")
def carve_outer(fw, iw, m):
    """Views for the driver (:func:`._kernels.solve`): the right-hand side (S), z, lo, hi
    (m each) and the fixed flags (m)."""
    S = iw[iw.size - 1]
    o = fw.size - S - 3 * m
    oi = iw.size - 2 - m
    return (vector_view(fw, o, S), vector_view(fw, o + S, m), vector_view(fw, o + S + m, m),
            vector_view(fw, o + S + 2 * m, m), vector_view(iw, oi, m))


@njit(cache=True, inline="always")
def free_columns(W, cols):
    nf = ZERO
    for i in range(W.size):
        if W[i] == 0:
            cols[nf] = i
            nf += 1
    return nf


@njit(cache=True, error_model="numpy")
def blocking_step(u, p, W, lo, hi, cols, nf):
    """:func:`inline_blocking_step` as a call, for callers compiled with fast-math flags
    (which would contract its updates u + a p if it were inlined into them)."""
    return inline_blocking_step(u, p, W, lo, hi, cols, nf)


@njit(cache=True, inline="always", error_model="numpy")
def inline_blocking_step(u, p, W, lo, hi, cols, nf):
    """``active_set._blocking_step``: True when the full step stays in the box. Inlined into
    the kernels of this module and :mod:`._sls` (a hot-started solve takes one to three
    steps: the call's argument passing, seven arrays, cost as much as the step).

    Of bounds hit at the same step length (within TIE, as for symmetric actuator pairs) the
    lowest index enters the working set, the reference's ``argmin`` order made independent of
    rounding.
    """
    amin = np.inf
    for t in range(nf):
        i = np.uint64(cols[t])  # (unsigned: no wrap-around code for negative indices)
        a = _step_to_bound(u[i], p[i], lo[i], hi[i])
        amin = min(amin, a)
    if amin == np.inf:
        for t in range(nf):
            i = np.uint64(cols[t])
            u[i] = min(max(u[i] + p[i], lo[i]), hi[i])
        return True
    hit = -1
    for t in range(nf):
        i = np.uint64(cols[t])
        if _step_to_bound(u[i], p[i], lo[i], hi[i]) <= amin + TIE:
            hit = cols[t]
            break
    upper = u[hit] + p[hit] > hi[hit]
    a = min(max(amin, 0.0), 1.0)
    for t in range(nf):
        i = np.uint64(cols[t])
        u[i] = min(max(u[i] + a * p[i], lo[i]), hi[i])
    if upper:
        u[hit], W[hit] = hi[hit], 1
    else:
        u[hit], W[hit] = lo[hit], -1
    return False


@njit(cache=True, inline="always")
def _step_to_bound(u, p, lo, hi):
    """Step fraction to the bound that ``u + p`` violates (inf when inside the box)."""
    target = u + p
    tol = FEAS_TOL * (abs(lo) + abs(hi))  # relative to the box, as the reference
    if target < lo - tol:
        return (lo - u) / p
    if target > hi + tol:
        return (hi - u) / p
    return np.inf


@njit(cache=True)
def release(W, lam, fixed, scale):
    """``active_set._release``: free the bound with the most negative multiplier (the lowest
    index among those within TIE * scale of it); False when none is below -LAM_TOL * scale."""
    best = np.inf
    for j in range(W.size):
        if W[j] != 0 and not fixed[j]:
            best = min(best, lam[j])
    if best == np.inf or best >= -LAM_TOL * scale:
        return False
    for j in range(W.size):
        if W[j] != 0 and not fixed[j] and lam[j] <= best + TIE * scale:
            W[j] = 0
            return True
    return False


@njit(cache=True, inline="always")
def _candidate(W, lam, fixed, noise, fine, held, thr, j):
    return W[j] != 0 and not fixed[j] and held[j] == 0 and lam[j] < -(noise[j] if fine else thr)


@njit(cache=True, inline="always")
def release_sl(W, lam, fixed, noise, fine, held, scale):
    """``active_set._release_sl`` with the levels of ``active_set.release_levels``: the
    rounding levels ``noise`` when ``fine``, else LAM_TOL * scale. Returns (index, side), or
    (-1, 0) when no bound is released. (Inlined: no call per iteration; comparisons only, the
    same under any caller's flags.)"""
    thr = LAM_TOL * scale
    best = np.inf
    for j in range(W.size):
        if _candidate(W, lam, fixed, noise, fine, held, thr, j):
            best = min(best, lam[j])
    if best == np.inf:
        return -1, 0
    for j in range(W.size):
        if _candidate(W, lam, fixed, noise, fine, held, thr, j) and lam[j] <= best + TIE * scale:
            side = W[j]
            W[j] = 0
            return j, side
    return -1, 0


@njit(cache=True, inline="always")
def hold(W, held, last, side, mark):
    """``active_set._hold``: after a blocked step, hold the bound released just before if the
    step re-added it at the same side (``held`` = ``mark``), else make the bounds held with
    mark 1 stale (2)."""
    if last >= 0 and W[last] == side:
        held[last] = mark
    else:
        for j in range(W.size):
            if held[j] == 1:
                held[j] = 2


@njit(cache=True, inline="always")
def retest(held):
    """``active_set._retest``: free the stale held bounds; whether there were any."""
    any_ = False
    for j in range(held.size):
        if held[j] == 2:
            held[j] = 0
            any_ = True
    return any_


@njit(cache=True)
def noise_level(A, u, b, out, s):
    """``active_set.noise_level`` into ``out`` (without the extra part): NOISE
    (|A|^T (|A| |u| + |b|)); ``s`` (rows of A) is work. A call, for the callers that need it
    only with the per-bound release levels (``fine``)."""
    noise_rows(A, u, b, s)
    for j in range(A.shape[1]):
        out[j] = noise_column(A, s, j)


@njit(cache=True, inline="always")
def noise_rows(A, u, b, s):
    """s = |A| |u| + |b|: the vector that ``active_set.noise_level`` multiplies by |A|^T."""
    n, m = A.shape
    for i in range(n):
        t = abs(b[i])
        for j in range(m):
            t += abs(A[i, j]) * abs(u[j])
        s[i] = t


@njit(cache=True, inline="always")
def noise_column(A, s, j):
    """NOISE (|A|^T s)_j: entry j of ``active_set.noise_level`` from the rows ``s`` of
    :func:`noise_rows`."""
    t = 0.0
    for i in range(A.shape[0]):
        t += abs(A[i, j]) * s[i]
    return NOISE * t


@njit(cache=True, inline="always")
def add_nu_noise(C, nu, out):
    """out += NOISE |C|^T |nu| (the part of C^T nu in ``active_set._equality_multipliers``)."""
    k, m = C.shape
    for j in range(m):
        t = 0.0
        for a in range(k):
            t += abs(C[a, j]) * abs(nu[a])
        out[j] += NOISE * t


@njit(cache=True, inline="always")
def record(trace, tpos, u):
    if trace.shape[0] > 0:
        for j in range(u.size):
            trace[tpos, j] = u[j]
    return tpos + 1


@njit(cache=True, inline="always")
def ls_scale(normA, lo, hi, b):
    """``active_set.multiplier_scale``: ||A|| (||A|| max(|lo|, |hi|)_inf + |b|_inf)."""
    su = 0.0
    for i in range(lo.size):
        su = max(su, max(abs(lo[i]), abs(hi[i])))
    bmax = 0.0
    for i in range(b.size):
        bmax = max(bmax, abs(b[i]))
    return normA * (normA * su + bmax)


@njit(cache=True, error_model="numpy")
def ls_gradient(A, b, u, g, r):
    """g = A^T (A u - b)."""
    n, m = A.shape
    for i in range(n):
        s = -b[i]
        for j in range(m):
            s += A[i, j] * u[j]
        r[i] = s
    for j in range(m):
        s = 0.0
        for i in range(n):
            s += A[i, j] * r[i]
        g[j] = s


@njit(cache=True, error_model="numpy")
def bounded_ls(A, b, lo, hi, fixed, normA, u, W, imax, lam, trace, tpos, fw, iw, two_stage,
               fine):
    """``active_set.bounded_least_squares`` on ``u``, ``W`` in place, with minimum-norm QR
    steps (SVD fallback). WLS with a diagonal Wu has its own structured kernel
    (:func:`._wls.structured_wls`). ``two_stage`` (phase 1 of SLS): the release rule
    :func:`release_sl` with held bounds, per-bound levels when ``fine``.

    Returns (iterations, converged, tpos); ``lam`` receives the multipliers.
    """
    n, m = A.shape
    y, r, x, _, p, g, _, cols, _, _ = carve(fw, iw, m, 1)
    noise, held = carve_held(fw, iw, m, 1)
    held[:] = 0
    last, side, mark = -1, 0, 1
    scale = ls_scale(normA, lo, hi, b)
    it, converged = 0, False
    while it < imax:
        it += 1
        nf = free_columns(W, cols)
        for i in range(m):
            p[i] = 0.0
        if nf > 0:
            for i in range(n):
                s = b[i]
                for j in range(m):
                    s -= A[i, j] * u[j]
                r[i] = s
            T, tau, perm, key = column_factor(A, fw, ZERO, cols, nf, fw, iw)
            factored_min_norm(A, cols, nf, NO, r, x, T, tau, perm, y, key)
            for t in range(nf):
                p[cols[t]] = x[t]
        full = inline_blocking_step(u, p, W, lo, hi, cols, nf)
        tpos = record(trace, tpos, u)
        if not full and two_stage:
            hold(W, held, last, side, mark)
            last = -1
        if full:
            ls_gradient(A, b, u, g, r)
            for i in range(m):
                lam[i] = -W[i] * g[i]
            if two_stage:
                if fine:
                    noise_level(A, u, b, noise, r)
                last, side = release_sl(W, lam, fixed, noise, fine, held, scale)
                if last < 0 and retest(held):
                    last, side = release_sl(W, lam, fixed, noise, fine, held, scale)
                    mark = 3
                stop = last < 0
            else:
                stop = not release(W, lam, fixed, scale)
            if stop:
                converged = True
                break
    if not converged:
        ls_gradient(A, b, u, g, r)
        for i in range(m):
            lam[i] = -W[i] * g[i]
    for i in range(m):
        if W[i] == 0:
            lam[i] = 0.0
    return it, converged, tpos


# ---------------------------------------------------------------------------------------------
# Rank-aware pieces shared by SLS phase 2 and MLS


@njit(cache=True)
def independent_free_set(C, W, cand, target, tol, cols, ext, fw, iw):
    """``active_set._independent_free_set``: fills ``ext`` (ascending column indices) and
    returns its length. QR decides the ranks when it can; otherwise the SVD version runs."""
    m = W.size
    nf = free_columns(W, ext)
    for attempt in range(2):
        certain = attempt == 0
        ne = nf
        for t in range(nf):
            cols[t] = ext[t]
        rank = column_rank(C, cols, ne, tol, certain, fw, iw)
        ok = rank >= 0
        for j in range(m):
            if not ok:
                break
            if not cand[j]:
                continue
            if rank >= target:
                break
            cols[ne] = j
            rr = column_rank(C, cols, ne + 1, tol, certain, fw, iw)
            if rr < 0:
                ok = False
            elif rr > rank:
                ne, rank = ne + 1, rr
        if ok:
            break
    # ascending order, as the reference's boolean mask (insertion: free part already sorted)
    for t in range(ne):
        c, s = cols[t], t
        while s > 0 and ext[s - 1] > c:
            ext[s] = ext[s - 1]
            s -= 1
        ext[s] = c
    return ne


@njit(cache=True, inline="always", _nrt=False)
def decided_min_norm(exact, M, cols, nc, trans, d, x, T, tau, perm, y, key, tol):
    """:func:`._linalg.truncated_min_norm` when the caller may know whether
    :func:`._linalg.full_rank_at` holds: ``exact`` 1 (the QR solve), 0 (the SVD) or
    :data:`UNKNOWN` (tested here)."""
    if exact < 0:
        truncated_min_norm(M, cols, nc, trans, d, x, T, tau, perm, y, key, tol)
    elif exact:
        factored_min_norm(M, cols, nc, trans, d, x, T, tau, perm, y, key)
    else:
        lstsq_svd(M, cols, nc, trans, d, x, 0.0, tol)


@njit(cache=True, inline="always", _nrt=False)
def factored_multipliers(C, rhs, W, ext, ne, tol, lam, nu, x, y, T, tau, perm, key, exact):
    """lam = -W (rhs + C^T nu), nu = argmin ||C_ext^T nu + rhs_ext|| (minimum norm, singular
    values up to the rank tolerance ``tol`` dropped), from the :func:`._linalg.factor_columns`
    factor of C[:, ext[:ne]] in ``T``, ``tau``, ``perm``, ``key`` (not read when ne = 0).
    ``exact``: whether :func:`._linalg.full_rank_at` holds for that factor at ``tol``, when the
    caller knows it (1 or 0), else :data:`UNKNOWN` (see :func:`decided_min_norm`)."""
    k, m = C.shape
    for a in range(k):
        nu[a] = 0.0
    if ne > 0:
        for t in range(ne):
            x[t] = -rhs[np.uint64(ext[t])]
        if exact > 0 and ne >= k:  # (the factor holds C_ext^T: its least-squares solve)
            kept_q1(T, ne, k, tau, key)
            q1_solve(T, ne, k, tau, perm, x, y, nu)
        else:
            decided_min_norm(exact, C, ext, ne, YES, x, nu, T, tau, perm, y, key, tol)
    for j in range(m):  # (row by row: each sum in the order of a column loop)
        lam[j] = rhs[j]
    for a in range(k):
        for j in range(m):
            lam[j] += C[a, j] * nu[a]
    for j in range(m):
        lam[j] = -W[j] * lam[j]


@njit(cache=True)
def dual_multipliers(C, rhs, W, ext, ne, tol, lam, nu, x, y, fw, iw):
    """:func:`factored_multipliers` with the factor of C[:, ext[:ne]] from the cache."""
    T, tau, perm, key = slot(fw, iw, 0)
    if ne > 0:
        T, tau, perm, key = column_factor(C, fw, ZERO, ext, ne, fw, iw)
    factored_multipliers(C, rhs, W, ext, ne, tol, lam, nu, x, y, T, tau, perm, key, UNKNOWN)


# ---------------------------------------------------------------------------------------------
# SLS phase 2: equality-constrained least squares, eq. (8.8)


@njit(cache=True, _nrt=True)  # allocates: keeps the runtime under _nrt=False callers
def null_step_svd(Aeq, beq, C, u, cols, nf, tol, p):
    """The reference's step: Z = null space of C_F at the rank tolerance ``tol``,
    p_F = Z lstsq(A_F Z, b - A u) (allocates; the fallback of :func:`null_step_qr` and of the
    structured SLS step for uncertain or deficient ranks)."""
    k, m = C.shape
    S = np.empty((k, nf))
    gather(C, cols, nf, S, NO)
    _, s, vh = np.linalg.svd(S)
    num = 0
    for i in range(s.size):
        if s[i] > tol:
            num += 1
    nz = nf - num
    if nz == 0:
        return
    AZ = np.zeros((m, nz))  # A_F Z with Z = vh[num:].T
    for i in range(m):
        for t in range(nf):
            a = Aeq[i, cols[t]]
            if a != 0.0:
                for c in range(nz):
                    AZ[i, c] += a * vh[num + c, t]
    d = beq.copy()
    for i in range(m):
        for j in range(m):
            d[i] -= Aeq[i, j] * u[j]
    w = svd_lstsq(AZ, d, RANK_TOL, 0.0)
    for t in range(nf):
        q = 0.0
        for c in range(nz):
            q += vh[num + c, t] * w[c]
        p[cols[t]] = q


@njit(cache=True, _nrt=False)
def null_step_qr(Aeq, beq, u, cols, nf, T, tau, k, p, d, y, fw, iw):
    """The step of eq. (8.8) for a general A = Aeq from the QR (nf x k, nf > k, full rank) of
    C_F^T in ``T``, ``tau``: Z = Q[:, k:] spans null(C_F), A_F Z = (Q^T A_F^T)[k:]^T is
    factorised in a scratch slot and p_F = Z w, w = argmin ||A_F Z w - (beq - A u)||.

    ``d`` (m) and ``y`` (nf) are work. False (``p`` untouched) when A_F Z is not certainly of
    full column rank; then the SVD step decides."""
    m = Aeq.shape[0]
    nz = nf - k
    AZ, tz, pz = scratch_slot(fw, iw, cols)
    for i in range(m):
        for t in range(nf):
            y[t] = Aeq[i, cols[t]]
        apply_qt(T, nf, k, tau, y)
        for c in range(nz):
            AZ[i, c] = y[k + c]
    qrcp(AZ, m, nz, tz, pz)
    if not certainly_full_rank(AZ, m, nz):
        return False
    for i in range(m):
        s = beq[i]
        for j in range(m):
            s -= Aeq[i, j] * u[j]
        d[i] = s
    qr_solve(AZ, m, nz, tz, pz, d, y[k:])
    for a in range(k):
        y[a] = 0.0
    apply_q(T, nf, k, tau, y)
    for t in range(nf):
        p[cols[t]] = y[t]
    return True


@njit(cache=True)
def equality_ls(Aeq, beq, C, target, tolC, lo, hi, fixed, normA, u, W, imax, lam, trace, tpos,
                fw, iw, fine):
    """``active_set.equality_least_squares`` (A = Aeq, b = beq) on ``u``, ``W`` in place: SLS
    phase 2 for a general Wu (a diagonal Wu has the structured kernel
    :func:`._sls.structured_sls`). The null-space steps come from the cached QR of C_F
    (:func:`null_step_qr`) when it decides the rank; else the reference's SVD step runs.
    ``target``/``tolC`` are the rank of C and the tolerance of ``_independent_free_set``;
    the release rule is :func:`release_sl` (per-bound levels when ``fine``).
    Returns (iterations, converged, tpos).
    """
    k, m = C.shape
    y, r, x, nu, p, g, _, cols, ext, flag = carve(fw, iw, m, k)
    noise, held = carve_held(fw, iw, m, k)
    held[:] = 0
    last, side, mark = -1, 0, 1
    scale = ls_scale(normA, lo, hi, beq)
    it, converged = 0, False
    while it < imax:
        it += 1
        nf = free_columns(W, cols)
        p[:] = 0.0
        if nf > 0:
            T, tau, _, key = column_factor(C, fw, ZERO, cols, nf, fw, iw)
            # a certain full rank with nf <= k: independent columns, no null space, no step
            if not full_rank_at(T, key, nf, k, tolC) or \
                    (nf > k and not null_step_qr(Aeq, beq, u, cols, nf, T, tau, k, p, r, y, fw,
                                                 iw)):
                null_step_svd(Aeq, beq, C, u, cols, nf, tolC, p)
        full = inline_blocking_step(u, p, W, lo, hi, cols, nf)
        tpos = record(trace, tpos, u)
        if not full:
            hold(W, held, last, side, mark)
            last = -1
        if full:
            ls_gradient(Aeq, beq, u, g, x)
            equality_multipliers(C, g, target, tolC, fixed, W, lam, nu, x, y, cols, ext, flag,
                                 fw, iw)
            if fine:
                noise_level(Aeq, u, beq, noise, x)
                add_nu_noise(C, nu, noise)
            last, side = release_sl(W, lam, fixed, noise, fine, held, scale)
            if last < 0 and retest(held):
                last, side = release_sl(W, lam, fixed, noise, fine, held, scale)
                mark = 3
            if last < 0:
                converged = True
                break
    if not converged:
        ls_gradient(Aeq, beq, u, g, x)
        equality_multipliers(C, g, target, tolC, fixed, W, lam, nu, x, y, cols, ext, flag, fw,
                             iw)
    return it, converged, tpos


@njit(cache=True)
def equality_multipliers(C, g, target, tolC, fixed, W, lam, nu, x, y, cols, ext, cand, fw, iw):
    """``active_set._equality_multipliers`` into ``lam`` for the gradient g = A^T (A u - b) of
    the objective: eq. (8.7) over the free set extended by ``independent_free_set``."""
    m = W.size
    for j in range(m):
        cand[j] = W[j] != 0 and not fixed[j]
    ne = independent_free_set(C, W, cand, target, tolC, cols, ext, fw, iw)
    dual_multipliers(C, g, W, ext, ne, tolC, lam, nu, x, y, fw, iw)
    for t in range(ne):
        lam[ext[t]] = 0.0
    for j in range(m):
        if W[j] == 0:
            lam[j] = 0.0


# ---------------------------------------------------------------------------------------------
# MLS (Lötstedt), mls.mls_alloc in the variables z = w (u - ud)


@njit(cache=True, error_model="numpy")
def mls_iterations(A, b, target, tolA, lo, hi, fixed, normA, z, W, imax, lam, ud, w, trace,
                   tpos, fw, iw, fine):
    """The iteration of ``mls._iterate`` on ``z``, ``W`` in place; ``lam`` gets the deciding
    multipliers in z-variables, :func:`carve_held` their rounding levels and the held bounds
    (release levels of ``fine``). Returns (iterations, converged, tpos).

    With many actuators (m >= ``UPDATE_MIN``) and more free columns than rows, the step and
    the multipliers use the updated Gram factor of A_F in slot 0 (:func:`gram_slot`) when it is
    certified of full row rank, else the QR factor from the cache."""
    k, m = A.shape
    y, r, x, nu, p, g, lam2, cols, _, _ = carve(fw, iw, m, k)
    noise, held = carve_held(fw, iw, m, k)
    held[:] = 0
    last, side, mark = -1, 0, 1
    scale = ls_scale(normA, lo, hi, b)
    uu = lam2  # scratch for recording u = ud + z / w
    gram = m >= UPDATE_MIN
    reserve(iw, 1 if gram else 0)
    R, _, _, _ = slot(fw, iw, 0)
    e = R[k, :k]  # work (a row below the k x k factor)
    it, converged = 0, False
    while it < imax:
        it += 1
        nf = free_columns(W, cols)
        p[:] = 0.0
        fast = False
        decided = UNKNOWN  # full_rank_at of the QR factor of the free columns, when taken
        if nf > 0:
            for a in range(k):
                s = b[a]
                for j in range(m):
                    if W[j] != 0:
                        s -= A[a, j] * z[j]
                r[a] = s
            if gram and nf > k:
                R, sig = gram_slot(A, w, NO, ZERO, cols, nf, fw, iw)
                fast = full_row_rank(sig, nf, tolA)
            T, tau, perm, key = slot(fw, iw, 0)
            if fast:
                gram_min_norm(A, w, NO, cols, nf, R, r, x, nu, e)
            else:
                T, tau, perm, key = column_factor(A, fw, ZERO, cols, nf, fw, iw)
                decided = ONE if full_rank_at(T, key, nf, k, tolA) else ZERO
                decided_min_norm(decided, A, cols, nf, NO, r, x, T, tau, perm, y, key, tolA)
            if fine:  # mls._iterate's refinement: r - A_F x, its solution added to x
                for a in range(k):
                    s = r[a]
                    for t in range(nf):
                        s -= A[a, cols[t]] * x[t]
                    r[a] = s
                if fast:
                    gram_min_norm(A, w, NO, cols, nf, R, r, g, nu, e)
                else:
                    decided_min_norm(decided, A, cols, nf, NO, r, g, T, tau, perm, y, key,
                                     tolA)
                for t in range(nf):
                    x[t] += g[t]
            for t in range(nf):
                i = np.uint64(cols[t])
                p[i] = x[t] - z[i]
        full = inline_blocking_step(z, p, W, lo, hi, cols, nf)
        if trace.shape[0] > 0:
            for j in range(m):
                uu[j] = ud[j] + z[j] / w[j]
            tpos = record(trace, tpos, uu)
        else:
            tpos += 1
        if not full:
            hold(W, held, last, side, mark)
            fine = fine or (last >= 0 and held[last] != 0)  # (as mls._iterate)
            last = -1
        if full:
            _mls_multipliers(A, b, target, tolA, fixed, scale, z, W, lam, nf if fast else NO_FACTOR,
                             decided, fw, iw, fine)
            last, side = release_sl(W, lam, fixed, noise, fine, held, scale)
            if last < 0 and retest(held):  # stale held bounds: their multipliers again
                _mls_multipliers(A, b, target, tolA, fixed, scale, z, W, lam,
                                 nf if fast else NO_FACTOR, decided, fw, iw, fine)
                last, side = release_sl(W, lam, fixed, noise, fine, held, scale)
                mark = 3
            if last < 0:
                converged = True
                break
    if not converged:
        _mls_multipliers(A, b, target, tolA, fixed, scale, z, W, lam, NO_FACTOR, UNKNOWN, fw, iw,
                         fine)
    return it, converged, tpos


@njit(cache=True)
def _mls_multipliers(A, b, target, tolA, fixed, scale, z, W, lam, nf, decided, fw, iw, fine):
    """``mls._mls_multipliers`` into ``lam``, their rounding levels into the ``noise`` of
    :func:`carve_held` for the bounds of the working set (the only ones read; the entries of
    free variables are left as they were). ``nf`` >= 0: ``cols[:nf]`` (:func:`carve`) is the
    free set and R, in slot 0, its Gram factor, certified of full row rank (the free set is
    the independent set of ``_independent_free_set``); :data:`NO_FACTOR`: no such factor. ``decided``:
    :func:`._linalg.full_rank_at` of the QR factor of the free columns at ``tolA`` (1 or 0,
    from the step), or :data:`UNKNOWN`. The work views are carved here from ``fw``, ``iw``
    (a call with the views as arguments passes seven numbers for each)."""
    k, m = A.shape
    y, _, x, nu, _, _, lam2, cols, ext, undecided = carve(fw, iw, m, k)
    noise, held = carve_held(fw, iw, m, k)
    R, _, _, _ = slot(fw, iw, 0)
    e = R[k, :k]
    rr = 0.0
    for a in range(k):
        s = -b[a]
        for j in range(m):
            s += A[a, j] * z[j]
        nu[a] = s
        rr += s * s
    noise_rows(A, z, b, x)
    part = tolA * np.sqrt(rr)
    zero = LAM1_TOL * scale + part  # as mls._mls_multipliers
    some = False  # lam2 and nu are read only for undecided bounds (lam2 only where W != 0)
    for j in range(m):
        s = 0.0
        for a in range(k):
            s += A[a, j] * nu[a]
        lam[j] = -W[j] * s  # lam1
        open_ = W[j] != 0 and not fixed[j] and held[j] == 0
        # the level of a bound in the working set (no other is read); without ``fine`` an
        # undecided bound gets its own one below, so its sum is skipped
        if W[j] != 0 and (fine or not open_ or abs(lam[j]) > zero):
            noise[j] = noise_column(A, x, j) + part
        undecided[j] = open_ and abs(lam[j]) <= (noise[j] if fine else zero)
        some = some or undecided[j]
    if some and nf >= 0:
        gram_multipliers(A, R, z, W, cols, nf, lam2, nu, x, e)
    elif some:
        nfree = free_columns(W, ext)
        T, tau, perm, key = slot(fw, iw, 0)
        spans = False  # the free columns certainly span range(A): _independent_free_set's set
        if nfree > 0:
            T, tau, perm, key = column_factor(A, fw, ZERO, ext, nfree, fw, iw)
            if decided < 0:
                decided = ONE if full_rank_at(T, key, nfree, k, tolA) else ZERO
            spans = decided > 0 and min(nfree, k) >= target
        if spans:
            ne = nfree
            factored_multipliers(A, z, W, ext, ne, tolA, lam2, nu, x, y, T, tau, perm, key, ONE)
        else:
            ne = independent_free_set(A, W, undecided, target, tolA, cols, ext, fw, iw)
            dual_multipliers(A, z, W, ext, ne, tolA, lam2, nu, x, y, fw, iw)
        for t in range(ne):
            lam2[ext[t]] = 0.0
    for j in range(m):
        if W[j] == 0:
            lam[j] = 0.0
        elif undecided[j]:
            lam[j] = lam2[j]
            s = abs(z[j])
            for a in range(k):
                s += abs(A[a, j]) * abs(nu[a])
            noise[j] = NOISE * s
