"""The scale-free optimality check of a returned allocation (the NumPy reference).

An active-set solver stops when its own release rule finds no negative multiplier. That rule
works with tolerances of its own, and its multipliers carry the rounding of the gradient, so
its verdict is re-examined here, on the returned point only, by quantities that bound the
distance to the optimum in the measure of each problem:

* **one stage** min f(u) = 1/2 ||A u - b||^2 over the box (WLS, eq. (8.4); stage 1 of (8.1)):
  with g = A^T (A u - b), the violation v_i is |g_i| for a free u_i, max(0, -g_i) at the lower
  bound, max(0, g_i) at the upper one (the minimum-norm subgradient of f plus the box's
  indicator). By convexity f(u) - f* <= sum_i v_i (umax_i - umin_i), and when f is strongly
  convex with modulus mu, f(u) - f* <= ||v||^2 / (2 mu); the smaller bound is the *gap*.
* **stage 2** min f2(u) = 1/2 ||Wu (u - ud)||^2 subject to C u = C u (C = Wv B) and the box:
  the same with g2 + C^T nu in place of g, nu the minimum-norm least-squares multiplier of the
  free components (C_F^T nu = -g2_F).

The residuals r = A u - b are computed with compensated products and sums
(:func:`accurate_residual`, as in twice the working precision), so the gradient is exact to
a few ulps of |A|^T |r| and the gap does not inherit the rounding of A u and b, which for a
large gamma or near-singular B drowns the multipliers.

The measured residual is the relative gap in the measure the fuzz campaign uses
(:mod:`flightopt.allocation.fuzz`): WLS gap / (f + ||b||^2 / 2); stage 1
min(||r||, 2 gap / ||r||) / (||A||_F s_u + ||b||) (an upper bound of ||r|| - ||r*||, s_u the box
scale); stage 2 2 gap / ||Wu (u - ud)||^2 (each denominator with a :func:`floor`). ``optimal`` requires it below
:func:`kkt_tolerance`. Each quantity is homogeneous in the units of u, B and v, so the verdict
does not depend on them. The compiled kernels compute the same (``_kernels.kkt_residual``).
"""

import math

import numpy as np

__all__ = ["accurate_residual", "kkt_tolerance", "wls_residual", "two_stage_residual",
           "weighted_verdict", "sequential_residual", "sequential_verdict", "KKT_TOL",
           "COND_REPORT"]

KKT_TOL = 5e-10
"""Relative gap below which a converged result is ``optimal`` (well-conditioned problems)."""
COND_REPORT = 1e8
"""cond(Wv B) above which results report their conditioning (``info["condition"]``)."""
U_FLOOR = 1e-8
"""Relative accuracy of u below which gaps are not resolved (:func:`floor`)."""
DECIDED = 1e-8
"""A stage-1 multiplier decides its bound when above this times its magnitude |C|^T |r|."""
NEAR = 1e-12
"""Distance to a bound, relative to |lo| + |hi|, within which the two-stage check takes a
component as at the bound (:func:`near_bounds`)."""
_EPS = np.finfo(float).eps
_SPLIT = 134217729.0  # 2^27 + 1, Dekker's splitting constant


def kkt_tolerance(cond):
    """The relative gap accepted as optimal: max(KKT_TOL, 5 cond eps), cond = cond(Wv B),
    half the threshold max(1e-9, 10 cond eps) by which the fuzz campaign calls a result
    wrong (accuracy one can expect from a problem of that conditioning)."""
    return max(KKT_TOL, 5.0 * cond * _EPS)


def _two_product(a, b):
    """(a * b, its rounding error), elementwise, by Dekker's splitting."""
    p = a * b
    t = _SPLIT * a
    ah = t - (t - a)
    al = a - ah
    t = _SPLIT * b
    bh = t - (t - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def accurate_residual(A, x, b):
    """A x - b (shape (n,)) with the products' rounding errors kept and every row summed by
    :func:`math.fsum`: accurate to about eps^2 |A| |x| plus a rounding of the result."""
    p, e = _two_product(A, x[None, :])
    return np.array([math.fsum([*p[i], *e[i], -b[i]]) for i in range(A.shape[0])])


def violation(g, u, lo, hi):
    """The minimum-norm subgradient magnitudes v_i of f plus the box indicator (module doc);
    0 for fixed actuators (lo == hi)."""
    free = (u > lo) & (u < hi)
    v = np.where(free, np.abs(g), np.where(u <= lo, np.maximum(-g, 0.0), np.maximum(g, 0.0)))
    return np.where(lo == hi, 0.0, v)


def near_bounds(u, lo, hi):
    """(free, at_lo, dist) of the two-stage check: a component within NEAR (|lo| + |hi|) of a
    bound (the solvers' feasibility tolerance) is taken as at that bound -- the engines leave
    a free component that has reached its bound there exactly or a few ulps inside, and which
    of the two decided the free columns of a coplanar B, hence nu and the verdict -- with
    ``dist`` its distance to it; the gap bounds then add sum_j |g_j| dist_j (convexity)."""
    t = NEAR * (np.abs(lo) + np.abs(hi))
    at_lo = u - lo <= t
    at_hi = ~at_lo & (hi - u <= t)
    free = ~at_lo & ~at_hi
    return free, at_lo, np.where(at_lo, u - lo, np.where(at_hi, hi - u, 0.0))


def sided_violation(g, free, at_lo, lo, hi):
    """:func:`violation` with the sides of :func:`near_bounds`."""
    v = np.where(free, np.abs(g), np.where(at_lo, np.maximum(-g, 0.0), np.maximum(g, 0.0)))
    return np.where(lo == hi, 0.0, v)


def gap_bound(v, lo, hi, mu):
    """Upper bound of f(u) - f* from the violations (module doc); mu = 0 when f is not known
    to be strongly convex."""
    gap = float(v @ (hi - lo))
    if mu > 0.0:
        gap = min(gap, float(v @ v) / (2.0 * mu))
    return gap


def _ratio(num, den):
    if num == 0.0:
        return 0.0
    return num / den if den > 0.0 else math.inf


def box_scale(lo, hi):
    """s_u = max(|lo|, |hi|) over the actuators."""
    return float(np.max(np.maximum(np.abs(lo), np.abs(hi)), initial=0.0))


def floor(M, lo, hi):
    """(U_FLOOR ||M||_F s_u)^2 / 2: the cost of a relative error U_FLOOR in u, which keeps the
    relative gaps finite when the optimal cost and the data vanish together (v = 0, ud = 0)."""
    return 0.5 * (U_FLOOR * np.linalg.norm(M) * box_scale(lo, hi)) ** 2


def wls_residual(A, b, u, lo, hi, mu):
    """Relative gap of the WLS point u: gap / (f(u) + ||b||^2 / 2 + :func:`floor`),
    f = ||A u - b||^2 / 2; ``mu`` a lower bound of sigma_min(A)^2 (sigma_min(Wu)^2), or 0."""
    r = accurate_residual(A, u, b)
    gap = gap_bound(violation(A.T @ r, u, lo, hi), lo, hi, mu)
    return _ratio(gap, 0.5 * float(r @ r) + 0.5 * float(b @ b) + floor(A, lo, hi))


def stage_one_residual(C, d, u, lo, hi, unit=None, tol=0.0):
    """(min(||r||, 2 gap / ||r||) / (||C||_F s_u + ||d||), decided, reach), r = C u - d: an
    upper bound of the relative excess of ||r|| over its minimum on the box; the bounds that
    stage 1 decides; and how far they can move together keeping C u.

    Which bounds can move is judged by h = C^T (r - P r), P the projection onto the range of
    the free columns C_F (singular values up to ``tol`` dropped): h_F = 0, and every u' in the
    box with C u' = C u has h^T (u' - u) = 0. A bound is *decided* when h_i has the sign of
    optimality and is nonzero beyond rounding (:data:`DECIDED` times (|C|^T |r|)_i); the
    decided ones then move by sum_i |h_i| |u'_i - u_i| <= G at most, G = sum_j v_j (hi_j -
    lo_j) over the violations v_j of h at the other bounds, and ``reach`` is G / |h_i| (0 when
    no bound violates: the decided bounds hold at every point of the stage-2 set). At a
    stage-1 minimiser r is orthogonal to range(C_F) and h = C^T r are its multipliers; h
    leaves out the rounding of the free components' gradient, which a near-singular C
    amplifies."""
    r = accurate_residual(C, u, d)
    g = C.T @ r
    free, at_lo, dist = near_bounds(u, lo, hi)
    gap = gap_bound(sided_violation(g, free, at_lo, lo, hi), lo, hi, 0.0) + \
        float(np.abs(g) @ dist)
    nr = float(np.linalg.norm(r))
    su = box_scale(lo, hi)
    unit = np.linalg.norm(C) * su if unit is None else unit
    res = _ratio(min(nr, _ratio(2.0 * gap, nr)), unit + np.linalg.norm(d))
    rp = r
    if free.any():
        U, s, _ = np.linalg.svd(C[:, free], full_matrices=False)
        Uk = U[:, s > tol]
        rp = r - Uk @ (Uk.T @ r)
    h = C.T @ rp
    v = np.where(free, 0.0, sided_violation(h, free, at_lo, lo, hi))
    bound = ~free & (lo < hi)
    decided = bound & (v == 0.0) & (np.abs(h) > DECIDED * (np.abs(C).T @ np.abs(r)))
    G = float(v @ (hi - lo)) + float(np.abs(h) @ np.where(free, 0.0, dist))
    reach = np.divide(G, np.abs(h), out=np.zeros(u.size), where=decided)
    return res, decided, reach


def stage_two_residual(C, Aeq, beq, u, lo, hi, mu, tol, decided, reach, unit=None):
    """2 gap / (||Aeq u - beq||^2 + 2 :func:`floor`) for min ||Aeq u - beq||^2 / 2 s.t.
    C u = C u and the box, nu the minimum-norm solution of C_F^T nu = -g2_F with singular
    values up to ``tol`` dropped. The components ``decided`` by stage 1 move together by
    sum_i |h_i| |u'_i - u_i| <= G (:func:`stage_one_residual`, ``reach`` = G / |h_i|):
    their violations v_i add at most min(sum_i v_i (hi_i - lo_i), max_i v_i reach_i) to the
    gap bound of the others (:func:`gap_bound`). Free and bound as by :func:`near_bounds`."""
    e = accurate_residual(Aeq, u, beq)
    g = Aeq.T @ e
    free, at_lo, dist = near_bounds(u, lo, hi)
    if free.any() and C.size:
        U, s, Vt = np.linalg.svd(C[:, free].T, full_matrices=False)
        keep = s > tol
        nu = Vt[keep].T @ ((U[:, keep].T @ -g[free]) / s[keep])
        g = g + C.T @ nu
    v = sided_violation(g, free, at_lo, lo, hi)
    gap = gap_bound(np.where(decided, 0.0, v), lo, hi, mu) + float(np.abs(g) @ dist)
    vd = np.where(decided, v, 0.0)
    gap += min(float(vd @ (hi - lo)), float(np.max(vd * reach, initial=0.0)))
    fl = 2.0 * floor(Aeq, lo, hi) if unit is None else (U_FLOOR * unit) ** 2
    return _ratio(2.0 * gap, float(e @ e) + fl)


def two_stage_residual(C, d, Aeq, beq, u, lo, hi, mu, tol, units=None):
    """The larger relative gap of the two stages of eq. (8.1) (SLS, MLS).

    ``units``: (||Wv B||_F s_u, ||Wu||_F s_u) of the problem in its own variables when C, Aeq,
    u and the box are those of a change of variables (MLS works in z = Wu (u - ud), where a
    tiny weight would make ||C||_F huge and hide a wrong stage 1); the gaps themselves do not
    depend on a diagonal change of variables. Default: ||C||_F s_u, ||Aeq||_F s_u."""
    unit1, unit2 = (None, None) if units is None else units
    res1, decided, reach = stage_one_residual(C, d, u, lo, hi, unit1, tol)
    return max(res1, stage_two_residual(C, Aeq, beq, u, lo, hi, mu, tol, decided, reach,
                                        unit2))


def condition(C):
    """cond(C) over its singular values above 1e-12 times the largest (as eq. (8.5) counts
    them); 1 for a zero or empty C."""
    s = np.linalg.svd(C, compute_uv=False) if C.size else np.zeros(0)
    if s.size == 0 or s[0] == 0.0:
        return 1.0
    s = s[s > 1e-12 * s[0]]
    return float(s[0] / s[-1])


def verdict(converged, residual, cond):
    """(status, info) of a finished active-set run: OPTIMAL when it converged and the
    relative gap ``residual`` is within :func:`kkt_tolerance`, INACCURATE when it converged
    otherwise, ITERATION_LIMIT when it did not converge. ``info`` holds ``kkt_residual`` (NaN
    when not checked) and, for cond(Wv B) > :data:`COND_REPORT` or an inaccurate result,
    ``condition`` and ``expected_accuracy`` (10 cond eps)."""
    from .result import Status

    if not converged:
        status = Status.ITERATION_LIMIT
    elif residual <= kkt_tolerance(cond):
        status = Status.OPTIMAL
    else:
        status = Status.INACCURATE
    info = {"kkt_residual": float(residual)}
    if cond > COND_REPORT or status is Status.INACCURATE:
        info.update(condition=float(cond), expected_accuracy=10.0 * cond * _EPS)
    return status, info


def weighted_verdict(prob, u, gamma, converged=True):
    """(status, info) of :func:`verdict` for ``u`` as the answer to the weighted problem
    (8.4) of the :class:`~flightopt.allocation.problem.AllocationProblem` ``prob`` with
    ``gamma``, checked by :func:`wls_residual` (for methods that reach (8.4) otherwise than
    by the active-set iteration, e.g. the interior-point method; the gap bound is then an
    upper bound of the true gap, loose for points strictly inside the box)."""
    sg = math.sqrt(gamma)
    A = np.vstack([sg * prob.Wv @ prob.B, prob.Wu])
    b = np.concatenate([sg * prob.Wv @ prob.v, prob.Wu @ prob.ud])
    res = wls_residual(A, b, u, prob.umin, prob.umax, weight_floor(prob.Wu)) \
        if converged else math.nan
    return verdict(converged, res, condition(prob.Wv @ prob.B))


def sequential_residual(prob, u, stage_two=True):
    """The relative gap of ``u`` as the answer to the sequential problem (8.1) of ``prob``
    (:func:`two_stage_residual` in the variables u; with ``stage_two=False`` stage 1 alone,
    :func:`stage_one_residual`: the answer is then only claimed to minimise ||Wv(B u - v)||)."""
    from .active_set import rank_tolerance

    A1 = prob.Wv @ prob.B
    tol = rank_tolerance(A1)
    if not stage_two:
        return stage_one_residual(A1, prob.Wv @ prob.v, u, prob.umin, prob.umax, tol=tol)[0]
    return two_stage_residual(A1, prob.Wv @ prob.v, prob.Wu, prob.Wu @ prob.ud, u, prob.umin,
                              prob.umax, weight_floor(prob.Wu), tol)


def sequential_verdict(prob, u, converged=True, stage_two=True):
    """(status, info) of :func:`verdict` for ``u`` by :func:`sequential_residual` (SLS as
    printed in Alg. 8.2, Lötstedt's MLS, the reference QP method)."""
    res = sequential_residual(prob, u, stage_two) if converged else math.nan
    return verdict(converged, res, condition(prob.Wv @ prob.B))


def weight_floor(Wu):
    """sigma_min(Wu)^2, the strong-convexity modulus of ||Wu (u - ud)||^2 / 2."""
    return float(np.linalg.svd(Wu, compute_uv=False)[-1] ** 2) if Wu.size else 0.0
