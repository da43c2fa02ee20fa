"""Primal-dual interior-point allocation (Petersen & Bodson), thesis §7.4.3."""

import numpy as np

from .._validate import positive_float, positive_int
from ._box import bound_set
from .kkt import weighted_verdict
from .methods import register_method
from .problem import AllocationProblem, problem_gamma
from .result import make_result

__all__ = ["ip_alloc"]

_STEP_FRACTION = 0.9995  # fraction of the step to the boundary of the positive orthant
_CENTERING = 0.1         # sigma of the first barrier parameter


def ip_alloc(B, v, umin, umax, ud=None, gamma=None, tol=1e-6, imax=100, *, Wv=None, Wu=None,
             gamma0=100.0):
    """Primal-dual interior-point solution of the weighted problem (7.26) (Petersen & Bodson).

    Solves min ||Wv(B u - v)||^2 + (1/gamma) ||Wu(u - ud)||^2 over the box (gamma^-1 times
    eq. (8.4)). With x = u - umin and the slack w = (umax - umin) - x, the
    KKT conditions ``H x + c - s + z = 0``, ``x s = mu``, ``w z = mu`` (x, w, s, z > 0) are
    followed by damped Newton steps from the box centre, with the barrier parameter
    ``mu = min(0.1, 100 g) g`` driven by the duality measure ``g = (x's + w'z) / (2m)``.
    The iteration stops when ``mu < tol``.

    Actuators with ``umin == umax`` are fixed and eliminated before the iteration.

    Parameters
    ----------
    B, v, umin, umax, ud
        As for :func:`flightopt.allocation.wls_alloc`.
    gamma : float, optional
        Weight of the allocation error; ``None`` uses eq. (8.5) with ``gamma0``
        (QCAT's default is 1e4).
    tol : float
        Stopping tolerance on the barrier parameter (QCAT's ``ip_alloc`` default is 1e-4,
        its ``qp_sim`` default 1e-6).
    imax : int
        Maximum number of Newton steps.
    Wv, Wu : array_like, optional
        Weights (default I; QCAT's ``ip_alloc`` handles unit weights only).
    gamma0 : float
        gamma0 of eq. (8.5).

    Returns
    -------
    AllocationResult
        When ``mu < tol`` was reached, the status of the scale-free check of the returned
        point for (8.4) (:func:`~flightopt.allocation.kkt.weighted_verdict`): OPTIMAL only
        when its relative gap is within :func:`~flightopt.allocation.kkt.kkt_tolerance`,
        else INACCURATE (the usual outcome: the iterates stay inside the box, and ``tol`` is
        absolute, in the units of the cost); ITERATION_LIMIT otherwise. ``iterations``
        counts Newton steps; ``info`` holds ``gamma``, ``duality_measure`` (g at the end) and
        the check's ``kkt_residual``.
    """
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    imax = positive_int(imax, "imax")
    tol = positive_float(tol, "tol")
    g = problem_gamma(prob, gamma, gamma0)
    free = prob.umin < prob.umax
    u = prob.umin.copy()
    gap, steps, converged = 0.0, 0, True
    if free.any():
        # min ||A x - b||^2 + h ||Wf (x - xd)||^2 over 0 <= x <= xmax, with the fixed
        # actuators moved into b and into the linear term of the control cost.
        A = prob.Wv @ prob.B[:, free]
        b = prob.Wv @ (prob.v - prob.B @ prob.umin)
        h = 1.0 / g
        Wf = prob.Wu[:, free]
        d = prob.Wu @ (prob.ud - prob.umin)  # Wu (u - ud) = Wf x - d
        H = 2.0 * (A.T @ A + h * Wf.T @ Wf)
        c = -2.0 * (A.T @ b + h * Wf.T @ d)
        x, gap, steps, converged = _path_following(H, c, prob.umax[free] - prob.umin[free],
                                                   tol, imax)
        u[free] += x
    status, info = weighted_verdict(prob, u, g, converged)
    return make_result(prob, u, bound_set(u, prob.umin, prob.umax), steps, status,
                       method="ip", gamma=g, duality_measure=float(gap), **info)


def _path_following(H, c, xmax, tol, imax):
    """Primal-dual path following for min x'Hx/2 + c'x, 0 <= x <= xmax (xmax > 0)."""
    n = xmax.size
    x = 0.5 * xmax
    w = xmax - x
    # Dual start satisfying H x + c - s + z = 0, with the larger multiplier on the side the
    # gradient pushes against.
    grad = H @ x + c
    s = np.where(grad > 0, 1.1 * grad, np.where(grad < 0, -0.1 * grad, 1.0))
    z = np.where(grad > 0, 0.1 * grad, np.where(grad < 0, -1.1 * grad, 1.0))
    gap = (x @ s + w @ z) / (2 * n)
    mu = _CENTERING * gap
    for it in range(imax + 1):
        if mu < tol:
            return x, gap, it, True
        if it == imax:
            break
        rx = (x * s - mu) / x
        rw = (w * z - mu) / w
        with np.errstate(all="ignore"):  # a breakdown ends the iteration (not converged)
            M = H + np.diag(s / x + z / w)
            try:
                dx = np.linalg.solve(M, rw - rx)
            except np.linalg.LinAlgError:
                return x, gap, it, False
            ds = -(s / x) * dx - rx
            dz = (z / w) * dx - rw
            alpha = min(1.0, _max_step(x, dx), _max_step(w, -dx), _max_step(s, ds),
                        _max_step(z, dz))
            step = _STEP_FRACTION * alpha
            nxt = x + step * dx, w - step * dx, s + step * ds, z + step * dz
            ngap = (nxt[0] @ nxt[2] + nxt[1] @ nxt[3]) / (2 * n)
        if not (np.all(np.isfinite(np.concatenate(nxt))) and np.isfinite(ngap)):
            return x, gap, it, False
        (x, w, s, z), gap = nxt, ngap
        mu = min(0.1, 100.0 * gap) * gap
    return x, gap, imax, False


def _max_step(y, dy):
    """Largest alpha with y + alpha dy >= 0 (inf when dy >= 0)."""
    neg = dy < 0
    return float(np.min(-y[neg] / dy[neg])) if neg.any() else np.inf


register_method("ip", lambda p, **options: ip_alloc(p.B, p.v, p.umin, p.umax, p.ud, Wv=p.Wv,
                                                    Wu=p.Wu, **options),
                warm_start=False, description="primal-dual interior point (Petersen & Bodson)")
