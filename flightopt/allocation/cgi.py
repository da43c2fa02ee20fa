"""Cascaded generalized inverse (redistributed pseudoinverse) allocation, thesis §7.4.3."""

import numpy as np
import scipy.linalg

from .._validate import positive_int
from ._box import bound_set
from ._engine import compiled_engine
from .methods import register_method
from .problem import AllocationProblem
from .result import Status, make_result

__all__ = ["cgi_alloc"]


def cgi_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, imax=100, *, engine="compiled"):
    """Cascaded generalized inverse allocation (thesis §7.4.3, "redistributed pseudoinverse").

    Start from the weighted pseudoinverse solution (7.27). Repeat: saturate every component
    that violates its bound, remove it from the free set, and re-solve the pseudoinverse
    problem for the remaining free components only (the saturated ones contribute
    ``B_S u_S`` to the demand). Stop when a pass creates no new violation, when no free
    component is left, or after ``imax`` pseudoinverse solutions.

    Each pass solves, for the free set F and the current u,

        min ||[Wu (u + p - ud)]_F||  over the minimisers of  ||Wv (B_F p_F - (v - B u))||,

    which for ``F = all`` is eq. (7.27). The method is *not* optimal: when the first
    saturations are "wrong" it can stop with an attainable v unattained (thesis Ex. 7.6).

    Parameters
    ----------
    B, v, umin, umax, Wv, Wu, ud
        As for :func:`flightopt.allocation.wls_alloc`. The principal submatrices of ``Wu``
        must be nonsingular (true for diagonal or positive definite ``Wu``).
    imax : int
        Maximum number of pseudoinverse solutions.
    engine : {"compiled", "numpy"}
        As for :func:`flightopt.allocation.wls_alloc`.

    Returns
    -------
    AllocationResult
        Status HEURISTIC; ``iterations`` is the number of pseudoinverse solutions (QCAT's count).
    """
    fast = compiled_engine(engine)
    if fast is not None:
        return fast.cgi_alloc(B, v, umin, umax, Wv, Wu, ud, imax)
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    return _cgi(prob, positive_int(imax, "imax"))


def _cgi(prob, imax):
    B, Wv, Wu, ud = prob.B, prob.Wv, prob.Wu, prob.ud
    u = ud.copy()
    free = np.ones(prob.m, dtype=bool)
    iterations = 0
    while free.any() and iterations < imax:
        iterations += 1
        Wff = Wu[np.ix_(free, free)]
        c = Wu[free] @ (u - ud)  # [Wu (u - ud)]_F before the step
        A = Wv @ scipy.linalg.solve(Wff.T, B[:, free].T).T  # Wv B_F Wff^-1
        y = scipy.linalg.pinv(A) @ (Wv @ (prob.v - B @ u) + A @ c)
        u[free] += scipy.linalg.solve(Wff, y - c)
        low, high = u < prob.umin, u > prob.umax
        if not (low.any() or high.any()):
            break
        u = np.clip(u, prob.umin, prob.umax)
        free &= ~(low | high)
    return make_result(prob, u, bound_set(u, prob.umin, prob.umax), iterations,
                       Status.HEURISTIC, method="cgi")


def _registered(p, imax=100, engine="compiled"):
    return cgi_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, imax, engine=engine)


register_method("cgi", _registered, warm_start=False, engines=True,
                description="cascaded generalized inverse (§7.4.3)")
