"""Fixed-point allocation of Burken et al., thesis §7.4.3."""

import numpy as np

from .._validate import as_vector, positive_int
from ._box import bound_set
from ._engine import compiled_engine
from .methods import register_method
from .problem import AllocationProblem, problem_gamma
from .result import Status, make_result

__all__ = ["fxp_alloc", "fxp_map", "fxp_gain", "fxp_start"]


def fxp_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, gamma=None, u0=None, imax=100, *,
              gamma0=100.0, engine="compiled"):
    """Fixed-point iteration for the weighted problem (7.26) (Burken et al., thesis §7.4.3).

    With x = u - ud, epsilon = 1/(gamma + 1) the cost (1 - epsilon)||Wv(B u - v)||^2 +
    epsilon ||Wu(u - ud)||^2 (gamma times it is (7.26)/(8.4) up to a constant) has Hessian
    ``2H``, ``H = (1 - epsilon) B^T Wv^T Wv B + epsilon Wu^T Wu``. The method takes exactly
    ``imax`` saturated gradient steps of length ``omega = 1/||H||_F``:

        x <- sat( x - omega (H x - (1 - epsilon) B^T Wv^T Wv (v - B ud)) ).

    Parameters
    ----------
    B, v, umin, umax, Wv, Wu, ud
        As for :func:`flightopt.allocation.wls_alloc`.
    gamma : float, optional
        Weight of the allocation error; ``None`` uses eq. (8.5) with ``gamma0``.
        (QCAT's fixed default is 1e3.)
    u0 : array_like, shape (m,), optional
        Starting point, projected into the box (default: the box midpoint).
    imax : int
        Number of iterations (always all of them: the method has no stopping test).
    gamma0 : float
        gamma0 of eq. (8.5).
    engine : {"compiled", "numpy"}
        As for :func:`flightopt.allocation.wls_alloc`.

    Returns
    -------
    AllocationResult
        Status HEURISTIC, ``iterations == imax``; ``info["gamma"]``.

    Notes
    -----
    QCAT's ``fxp_alloc`` uses ``v`` where ``v - B ud`` belongs; the two agree for ``ud = 0``.
    """
    fast = compiled_engine(engine)
    if fast is not None:
        return fast.fxp_alloc(B, v, umin, umax, Wv, Wu, ud, gamma, u0, imax, gamma0=gamma0)
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    imax = positive_int(imax, "imax")
    G, f, xmin, xmax, x, g = fxp_map(prob, gamma, u0, gamma0)
    for _ in range(imax):
        x = np.clip(G @ x + f, xmin, xmax)
    u = x + prob.ud
    return make_result(prob, u, bound_set(u, prob.umin, prob.umax), imax, Status.HEURISTIC,
                       method="fxp", gamma=g)


def fxp_map(prob, gamma=None, u0=None, gamma0=100.0):
    """The iteration of :func:`fxp_alloc` for a validated :class:`AllocationProblem`.

    Returns
    -------
    G : ndarray, shape (m, m)
    f : ndarray, shape (m,)
    xmin, xmax : ndarray, shape (m,)
        The box in x = u - ud; each step is ``x <- clip(G x + f, xmin, xmax)``.
    x0 : ndarray, shape (m,)
        The starting point in x.
    gamma : float
        The weight used (eq. (8.5) when ``gamma`` is None).
    """
    G, M, g = fxp_gain(prob, gamma, gamma0)
    return (G, *fxp_start(prob, M, u0), g)


def fxp_gain(prob, gamma=None, gamma0=100.0):
    """The part of :func:`fxp_map` fixed by B, the weights and gamma: ``(G, M, gamma)``, G
    (m, m) C-contiguous and M (m, k) with ``f = M (v - B ud)``."""
    g = problem_gamma(prob, gamma, gamma0)
    eps = 1.0 / (g + 1.0)
    BtQ = prob.B.T @ prob.Wv.T @ prob.Wv
    H = (1.0 - eps) * BtQ @ prob.B + eps * prob.Wu.T @ prob.Wu
    omega = 1.0 / np.linalg.norm(H, "fro")
    return np.ascontiguousarray(np.eye(prob.m) - omega * H), (1.0 - eps) * omega * BtQ, g


def fxp_start(prob, M, u0=None):
    """The part of :func:`fxp_map` that each v, box and u0 give: ``(f, xmin, xmax, x0)``."""
    f = M @ (prob.v - prob.B @ prob.ud)
    xmin, xmax = prob.umin - prob.ud, prob.umax - prob.ud
    start = 0.5 * (prob.umin + prob.umax) if u0 is None else as_vector(u0, "u0", prob.m)
    return f, xmin, xmax, np.clip(start, prob.umin, prob.umax) - prob.ud


def _registered(p, u0=None, W0=None, **options):
    """Registry entry: hot start from ``u0``; ``W0`` is not used (no working set)."""
    return fxp_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, u0=u0, **options)


register_method("fxp", _registered, warm_start=True, engines=True,
                description="fixed-point iteration of Burken et al. (§7.4.3)")
