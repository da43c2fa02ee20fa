"""l1-optimal allocation, eq. (7.18) with p = 1 and the weighted form (7.26), as linear programs."""

import numpy as np

from ..exceptions import SolverError
from ._box import bound_set
from ._lp import LP_TOL, checked_linprog
from .methods import register_method
from .problem import AllocationProblem, problem_gamma
from .result import Status, make_result

__all__ = ["l1_alloc"]


def l1_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, weighted=False, gamma=None, *,
             gamma0=100.0):
    """l1-optimal control allocation (thesis §7.4.2, eq. (7.18) with p = 1).

    Sequential form (default), two linear programs:

        r* = min ||Wv (B u - v)||_1  over the box,
        u  = argmin ||Wu (u - ud)||_1  s.t.  ||Wv (B u - v)||_1 <= r*  and the box.

    Weighted form (``weighted=True``), eq. (7.26) with p = 1:

        u = argmin ||Wu (u - ud)||_1 + gamma ||Wv (B u - v)||_1  over the box.

    The absolute values are written with the usual bounding variables
    (``-e <= Wv (B u - v) <= e``, ``-t <= Wu (u - ud) <= t``) and the LPs solved by scipy's
    HiGHS. l1 solutions need not be unique (ties between actuators of equal weighted
    efficiency); HiGHS then returns a vertex of the optimal face.

    Parameters
    ----------
    B, v, umin, umax, Wv, Wu, ud
        As for :func:`flightopt.allocation.wls_alloc`.
    weighted : bool
        Solve the one-stage weighted problem instead of the sequential one.
    gamma : float, optional
        Weight of the allocation error in the weighted form; ``None`` uses eq. (8.5) with
        ``gamma0`` (any gamma above the largest dual multiplier makes the weighted form exact).
    gamma0 : float

    Returns
    -------
    AllocationResult
        Status OPTIMAL when the LPs' optimality certificates check within
        :data:`~flightopt.allocation._lp.LP_TOL` (``info["lp_residual"]``, the largest relative
        residual; :mod:`flightopt.allocation._lp`), else INACCURATE (also when HiGHS refused
        the second LP and the first one's solution stands: ``info["stage_two"] =
        "refused"``). ``info`` holds ``error_l1`` = ||Wv(Bu - v)||_1 and ``control_l1`` =
        ||Wu(u - ud)||_1 (and ``gamma`` in the weighted form).
    """
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    return _l1(prob, weighted, gamma, gamma0)


def _unit(*arrays):
    """The largest magnitude in ``arrays`` (1 when all are zero): the unit of an LP block."""
    s = max(float(np.abs(a).max(initial=0.0)) for a in arrays)
    return s if s > 0.0 else 1.0


def _l1(prob, weighted, gamma, gamma0):
    k, m = prob.B.shape
    A, b = prob.Wv @ prob.B, prob.Wv @ prob.v
    wud = prob.Wu @ prob.ud
    # The LP in units of order one (HiGHS has absolute tolerances and calls entries beyond
    # 1e20 infinite): u = su x, the error rows in units of se, the control rows of st.
    su = _unit(prob.umin, prob.umax)
    se, st = _unit(A * su, b), _unit(prob.Wu * su, wud)
    As, bs, Ws, ws = A * (su / se), b / se, prob.Wu * (su / st), wud / st
    # Variables x = (u / su, e, t), e >= |A u - b| / se (k), t >= |Wu (u - ud)| / st (m).
    Ik, Im = np.eye(k), np.eye(m)
    Zkm, Zmk = np.zeros((k, m)), np.zeros((m, k))
    rows = np.block([[As, -Ik, Zkm], [-As, -Ik, Zkm], [Ws, Zmk, -Im], [-Ws, Zmk, -Im]])
    rhs = np.concatenate([bs, -bs, ws, -ws])
    bounds = list(zip(prob.umin / su, prob.umax / su, strict=True)) + [(0.0, None)] * (k + m)
    info = {}
    if weighted:
        g = problem_gamma(prob, gamma, gamma0)
        x, res = _lp(np.r_[np.zeros(m), (g * se / st) * np.ones(k), np.ones(m)], rows, rhs,
                     bounds)
        info["gamma"] = g
    else:
        x, res = _lp(np.r_[np.zeros(m), np.ones(k), np.zeros(m)], rows, rhs, bounds)
        r_star = x[m:m + k].sum()
        # Stage 2 keeps the stage-1 error level (the stage-1 solution is feasible for it, up
        # to the LP's feasibility tolerance, which the cap allows relative to the data).
        cap = np.r_[np.zeros(m), np.ones(k), np.zeros(m)]
        slack = 1e-9 * (r_star + np.abs(As).sum() * bounds_scale(prob) / su + np.abs(bs).sum())
        try:
            x, res2 = _lp(np.r_[np.zeros(m + k), np.ones(m)], np.vstack([rows, cap]),
                          np.r_[rhs, r_star + slack], bounds)
            res = max(res, res2)
        except SolverError:
            # stage 2 refused (tight boxes): the stage-1 solution stands, unchecked for (7.18)
            res = np.inf
            info["stage_two"] = "refused"
    u = np.clip(x[:m] * su, prob.umin, prob.umax) + 0.0  # + 0.0 turns -0.0 into 0.0
    info["error_l1"] = float(np.abs(A @ u - b).sum())
    info["control_l1"] = float(np.abs(prob.Wu @ (u - prob.ud)).sum())
    info["lp_residual"] = float(res)
    status = Status.OPTIMAL if res <= LP_TOL else Status.INACCURATE
    return make_result(prob, u, bound_set(u, prob.umin, prob.umax), 1, status, method="l1",
                       **info)


def bounds_scale(prob):
    """max(|umin|, |umax|) over the actuators."""
    return float(np.max(np.maximum(np.abs(prob.umin), np.abs(prob.umax)), initial=0.0))


def _lp(cost, A_ub, b_ub, bounds):
    return checked_linprog(cost, A_ub, b_ub, bounds=bounds, what="l1 allocation LP")


def _registered(problem, weighted=False, gamma=None, imax=None, gamma0=100.0):
    """Registry entry; ``imax`` (always passed by simulate_allocation) is not used."""
    return _l1(problem, weighted, gamma, gamma0)


register_method("l1", _registered, warm_start=False,
                description="l1-optimal allocation, sequential or weighted LP (eq. (7.18))")
