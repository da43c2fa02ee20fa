"""Direct allocation (Durham), eq. (7.20)-(7.21), as the linear program of Bodson (2002)."""

import numpy as np

from .._validate import check_bounds
from ..exceptions import InvalidValueError
from ._box import bound_set
from ._lp import LP_TOL, checked_linprog
from .methods import register_method
from .problem import AllocationProblem
from .result import Status, make_result
from .sls import sls_alloc

__all__ = ["dir_alloc"]


def dir_alloc(B, v, umin, umax):
    """Direct control allocation, eq. (7.20)-(7.21).

    Solves the linear program (Bodson 2002) with scipy's HiGHS,

        a* = max a   s.t.   B u = a v,  umin <= u <= umax,  a >= 0,

    and returns ``u*/a*`` when ``a* > 1`` (v is attainable; it is produced exactly) or ``u*``
    when ``a* <= 1`` (the largest attainable virtual control in the direction of v). Either way
    ``B u`` is parallel to ``v``.

    The maximiser u* is not unique when ``a* v`` lies on an edge or face of the attainable set
    rather than at a vertex, or when B has a null space there (Durham's example
    ``B = [1 1 0; 0 0 1]``, ``v = (0, 1)``: every ``u = (t, -t, 1)`` is optimal). This function
    resolves it deterministically by taking the *minimum-norm* maximiser,
    ``u* = argmin ||u||_2`` s.t. ``B u = a* v`` and the box (unique by strict convexity;
    computed with :func:`flightopt.allocation.sls_alloc` against the demand ``a* v``).

    Parameters
    ----------
    B : array_like, shape (k, m)
    v : array_like, shape (k,)
    umin, umax : array_like, shape (m,)
        Actuator box; it must contain u = 0 (§7.3.2: direct allocation scales towards the
        origin of the attainable set, which must be the image of a feasible u).

    Returns
    -------
    AllocationResult
        Status OPTIMAL when the LP's optimality certificate checks within
        :data:`~flightopt.allocation._lp.LP_TOL` (``info["lp_residual"]``;
        :mod:`flightopt.allocation._lp`) and the tie-break's u produces a* v (to 1e-9
        relative), INACCURATE otherwise; HEURISTIC when the registry entry clipped the result
        into a rate-limited box. ``info["tie_break"]`` is the status of the minimum-norm
        tie-break (its own claim; its check cannot always certify a demand on the boundary
        of the attainable set, where stage 2's multipliers need not exist). ``info["scale"]`` holds a* (``inf``
        for v = 0, where ``u = 0``).

    Raises
    ------
    InvalidValueError
        When the box does not contain 0.
    """
    prob = AllocationProblem(B, v, umin, umax)
    return _direct(prob, prob.umin, prob.umax)


def _direct(prob, lo, hi):
    """Direct allocation of ``prob.v`` against the box [lo, hi]; the result is clipped to
    the box of ``prob`` (QCAT's dir_sim semantics when the two differ)."""
    outside = np.flatnonzero((lo > 0) | (hi < 0))
    if outside.size:
        i = int(outside[0])
        raise InvalidValueError(
            f"direct allocation needs 0 in the actuator box (§7.3.2); actuator {i} has "
            f"bounds [{lo[i]!r}, {hi[i]!r}]")
    k, m = prob.B.shape
    lp_res, tie_break, produced = 0.0, Status.OPTIMAL, True
    if not np.any(prob.v):
        u, scale = np.zeros(m), np.inf
    else:
        # x = (a, u): minimise -a subject to [-w B] x = 0 and the bounds, for the unit
        # direction w = v/||v|| (a tiny v would make a* huge), with a bounded by the largest
        # ||B u|| over the box (a bound that never binds, so that the LP is never unbounded).
        # The LP is posed in units where the box and the reach are 1 (a = reach a', u = s u'),
        # so that HiGHS sees the same problem in any units (B ~ 1e22 made it fail).
        norm = float(np.linalg.norm(prob.v))
        w = prob.v / norm
        s = float(np.max(np.maximum(-lo, hi)))
        reach = float(np.linalg.norm(prob.B, axis=0) @ np.maximum(-lo, hi))
        if s > 0.0 and reach > 0.0:
            x, lp_res = checked_linprog(
                np.r_[-1.0, np.zeros(m)], A_eq=np.column_stack([-w, prob.B * (s / reach)]),
                b_eq=np.zeros(k), bounds=[(0.0, 2.0)] + list(zip(lo / s, hi / s, strict=True)),
                what="direct allocation LP")
            a = float(x[0]) * reach
        else:  # the box is {0} or B is zero on it: nothing is attainable
            a = 0.0
        scale = a / norm
        u = np.zeros(m)
        if scale > 0:
            tie = sls_alloc(prob.B, a * w, lo, hi)
            u, tie_break = tie.u, tie.status
            # u is a maximiser of the LP when it produces a* w (the claim of (7.20)-(7.21);
            # the minimum norm among them is the tie-break's own, in info["tie_break"])
            produced = bool(np.all(np.abs(prob.B @ u - a * w)
                                   <= 1e-9 * (np.abs(prob.B) @ np.abs(u) + a)))
        if scale > 1.0:
            u = u / scale
    clipped = np.clip(u, prob.umin, prob.umax)
    # Clipping into a rate-limited box ends the LP's optimality claim.
    if not np.array_equal(clipped, u):
        status = Status.HEURISTIC
    elif lp_res <= LP_TOL and produced:
        status = Status.OPTIMAL
    else:
        status = Status.INACCURATE
    return make_result(prob, clipped, bound_set(clipped, prob.umin, prob.umax), 1, status,
                       method="dir", scale=scale, lp_residual=float(lp_res),
                       tie_break=tie_break.value)


def _registered(problem, position_box=None, imax=None):
    """Registry entry (``imax``, passed by simulate_allocation, is not used).

    ``position_box=(pmin, pmax)`` gives QCAT's ``dir_sim`` semantics under rate limits:
    allocate against the position limits, then clip into the problem's (rate-limited) box.
    Without it the allocation is against the problem's own box.
    """
    if position_box is None:
        if np.any((problem.umin > 0) | (problem.umax < 0)):
            raise InvalidValueError(
                "direct allocation needs 0 in the actuator box (§7.3.2); under rate limits "
                "pass position_box=(pmin, pmax) to allocate against the position limits and "
                "clip to the rate-limited box (QCAT's dir_sim)")
        return _direct(problem, problem.umin, problem.umax)
    if len(position_box) != 2:
        raise InvalidValueError("position_box must be a pair (pmin, pmax)")
    lo, hi = check_bounds(position_box[0], position_box[1], problem.m,
                          names=("position_box[0]", "position_box[1]"))
    return _direct(problem, lo, hi)


register_method("dir", _registered, warm_start=False, position_box=True,
                description="direct allocation, LP of Bodson (eq. (7.20)-(7.21))")
