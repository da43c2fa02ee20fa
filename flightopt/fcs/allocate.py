"""The one call from the FCS into the active-set allocators (§11.1.2 step 4).

Dynamic allocation (9.1) merged by Lemma 9.1 into ``min ||W (u - u_d)||`` over
``Omega = argmin ||W_v (B u - v~)||`` within the box, solved by WLS (Alg. 8.3, weight γ of (8.5))
or SLS (Alg. 8.2), hot-started from the previous command and working set (§8.3.1). Every FCS
sample goes through :func:`allocate`, so that the solver back end is one edit away.
"""

import numpy as np

from ..allocation.compiled import sls_alloc, wls_alloc
from ..allocation.result import Status

__all__ = ["allocate", "SOLVERS"]

SOLVERS = ("wls", "sls")


def allocate(solver, B, v, lo, hi, w, ud, wv, gamma, u0, W0, imax):
    """Solve one allocation problem.

    Parameters
    ----------
    solver : {"wls", "sls"}
    B : ndarray, shape (3, n)
        Control effectiveness of the (ganged) variables (7.14).
    v : ndarray, shape (3,)
        Modified virtual control ṽ of (7.15).
    lo, hi : ndarray, shape (n,)
        The box of (7.7).
    w : ndarray, shape (n,)
        Diagonal of W = (W1² + W2²)^(1/2) (Lemma 9.1).
    ud : ndarray, shape (n,)
        u_d = W⁻²(W1² u_s + W2² u(t−T)).
    wv : ndarray, shape (3,)
        Diagonal of W_v.
    gamma : float
        WLS weight of (8.5) (ignored by SLS).
    u0 : ndarray, shape (n,)
        Hot start inside the box.
    W0 : ndarray of int8, shape (n,)
        Working set of the previous sample.
    imax : int
        Iteration cap.

    Returns
    -------
    u : ndarray, shape (n,)
        The allocator's iterate (inside the box; feasible even when not optimal).
    W : ndarray of int8, shape (n,)
    optimal : bool
        False when the solver stopped at ``imax``.
    iterations : int
    """
    Wv = np.diag(wv)
    Wu = np.diag(w)
    if solver == "wls":
        res = wls_alloc(B, v, lo, hi, Wv, Wu, ud, gamma, u0, W0, imax)
    else:
        res = sls_alloc(B, v, lo, hi, Wv, Wu, ud, u0, W0, imax)
    return res.u, np.asarray(res.W, np.int8), res.status == Status.OPTIMAL, int(res.iterations)
