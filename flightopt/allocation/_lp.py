"""Linear programs by scipy's HiGHS with the returned optimality certificate checked
(l1-optimal and direct allocation, §7.4.2 and §7.3.2).

HiGHS's "optimal" means its own primal and dual feasibility tolerances held. The check here
re-examines the certificate it returns -- the point x and the multipliers of every row and
bound -- by the LP's optimality conditions, each relative to the magnitudes it compares:
primal feasibility (row by row, against |A| s + |b|, s the scale of the variables), the signs of the multipliers and
stationarity c = A^T y + z (against |c| + |A|^T |y| + |z|), and complementarity (the duality
gap, against |c|^T |x| + |b|^T |y| + |bounds|^T |z|). The largest of these is the LP's relative
residual; the methods report ``optimal`` only when it is within :data:`LP_TOL`.
"""

import numpy as np
from scipy.optimize import linprog

from ..exceptions import SolverError

__all__ = ["LP_TOL", "checked_linprog", "certificate_residual"]

LP_TOL = 1e-7
"""Relative residual of the LP's optimality conditions accepted as optimal (HiGHS's own
feasibility tolerances, on LPs posed in units of order one)."""


def _ratio(num, den):
    return float(np.max(np.divide(num, den, out=np.zeros_like(num), where=den > 0.0),
                        initial=0.0)) if np.all((den > 0.0) | (num == 0.0)) else np.inf


def certificate_residual(c, x, A_ub, b_ub, y_ub, A_eq, b_eq, y_eq, lo, hi, z_lo, z_hi):
    """The relative residual (module doc) of the point ``x`` and multipliers of
    min c^T x s.t. A_ub x <= b_ub, A_eq x = b_eq, lo <= x <= hi, in scipy's sign convention
    (the multipliers are the derivatives of the optimal cost with respect to each right-hand
    side: y_ub <= 0, z_lo >= 0, z_hi <= 0). Empty blocks are (0, n) / (0,) arrays; infinite
    bounds carry zero multipliers. Rows are measured against |A| s + |b|, bound violations
    against max(s), s the larger of |x| and the finite bounds of each variable."""
    aub, aeq = np.abs(A_ub), np.abs(A_eq)
    fin_lo, fin_hi = np.isfinite(lo), np.isfinite(hi)
    # the scale of each variable: its value or its finite bounds (a row is measured against
    # |A| s + |b|, not |A| |x|, which vanishes with x)
    s = np.maximum(np.abs(x), np.maximum(np.where(fin_lo, np.abs(lo), 0.0),
                                         np.where(fin_hi, np.abs(hi), 0.0)))
    out = np.maximum(np.where(fin_lo, lo - x, 0.0), np.where(fin_hi, x - hi, 0.0))
    primal = max(_ratio(np.maximum(A_ub @ x - b_ub, 0.0), aub @ s + np.abs(b_ub)),
                 _ratio(np.abs(A_eq @ x - b_eq), aeq @ s + np.abs(b_eq)),
                 _ratio(np.maximum(out, 0.0), np.full(x.size, float(np.max(s, initial=0.0)))))
    stationarity = c - A_ub.T @ y_ub - A_eq.T @ y_eq - z_lo - z_hi
    dual_scale = np.abs(c) + aub.T @ np.abs(y_ub) + aeq.T @ np.abs(y_eq) + np.abs(z_lo) + \
        np.abs(z_hi)
    sign = np.concatenate([np.maximum(y_ub, 0.0), np.maximum(-z_lo, 0.0),
                           np.maximum(z_hi, 0.0)])
    dual = max(_ratio(np.abs(stationarity), dual_scale),
               _ratio(sign, np.full(sign.size, float(np.max(dual_scale, initial=0.0)))))
    if np.any(z_lo[~fin_lo]) or np.any(z_hi[~fin_hi]):
        return np.inf
    slack_lo = np.where(fin_lo, x - lo, 0.0)
    slack_hi = np.where(fin_hi, hi - x, 0.0)
    comp = (float(np.abs(y_ub) @ np.abs(b_ub - A_ub @ x)) + float(np.abs(z_lo) @ np.abs(slack_lo))
            + float(np.abs(z_hi) @ np.abs(slack_hi)))
    size = (float(np.abs(c) @ np.abs(x)) + float(np.abs(y_ub) @ np.abs(b_ub))
            + float(np.abs(y_eq) @ np.abs(b_eq))
            + float(np.abs(z_lo) @ np.where(fin_lo, np.abs(lo), 0.0))
            + float(np.abs(z_hi) @ np.where(fin_hi, np.abs(hi), 0.0)))
    gap = comp / size if size > 0.0 else (0.0 if comp == 0.0 else np.inf)
    return max(primal, dual, gap)


def checked_linprog(c, A_ub=None, b_ub=None, A_eq=None, b_eq=None, bounds=None, what="LP"):
    """``(x, residual)``: scipy's ``linprog(method="highs")`` on the LP with its cost scaled
    to a largest entry of 1, and the :func:`certificate_residual` of its solution.
    ``bounds`` a list of (lo, hi) pairs (None for unbounded). Raises
    :class:`~flightopt.exceptions.SolverError` naming ``what`` when HiGHS reports no optimal
    solution."""
    n = len(c)
    # The cost in units of its largest entry (the same minimisers; the l1 weighted form's
    # gamma of eq. (8.5) spans 1e-15..1e22 across units, which HiGHS does not solve).
    c = np.asarray(c, float)
    c = c / max(float(np.max(np.abs(c), initial=0.0)), np.finfo(float).tiny)
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status != 0:
        raise SolverError(f"{what} failed: {res.message}")

    def block(A, b, part):
        if A is None:
            return np.zeros((0, n)), np.zeros(0), np.zeros(0)
        return np.asarray(A, float), np.asarray(b, float), part.marginals

    A_ub, b_ub, y_ub = block(A_ub, b_ub, res.ineqlin)
    A_eq, b_eq, y_eq = block(A_eq, b_eq, res.eqlin)
    lo = np.array([-np.inf if b[0] is None else b[0] for b in bounds], float)
    hi = np.array([np.inf if b[1] is None else b[1] for b in bounds], float)
    return res.x, certificate_residual(c, res.x, A_ub, b_ub, y_ub, A_eq,
                                       b_eq, y_eq, lo, hi, res.lower.marginals,
                                       res.upper.marginals)
