"""The one call from the FCS into the active-set allocators (§11.1.2 step 4).

Dynamic allocation (9.1) merged by Lemma 9.1 into ``min ||W (u - u_d)||`` over
``Omega = argmin ||W_v (B u - v~)||`` within the box, solved by WLS (Alg. 8.3, weight γ of (8.5))
or SLS (Alg. 8.2), hot-started from the previous command and working set (§8.3.1). Every FCS
sample goes through :class:`Allocator`: one persistent compiled solver per run
(:class:`flightopt.allocation.compiled.Solver`), given the new B(x, δ0) and u_d each sample by
``Solver.update(B, ud)`` (γ of (8.5) computed in the kernel), so a sample does no validation,
no packing and no SVD in Python.
"""

import numpy as np

from ..allocation.compiled import SlsSolver, WlsSolver

__all__ = ["Allocator", "SOLVERS"]

SOLVERS = ("wls", "sls")


class Allocator:
    """The allocator of one FCS run: W_v, W and γ0 fixed, B and u_d new every sample.

    Parameters
    ----------
    solver : {"wls", "sls"}
    wv : ndarray, shape (3,)
        Diagonal of W_v.
    w : ndarray, shape (n,)
        Diagonal of W = (W1² + W2²)^(1/2) (Lemma 9.1), constant over a run.
    gamma0 : float
        γ0 of (8.5) (WLS).
    imax : int
        Iteration cap.
    """

    def __init__(self, solver, wv, w, gamma0, imax):
        self._args = (solver, np.diag(np.asarray(wv, float)), np.diag(np.asarray(w, float)),
                      float(gamma0), int(imax))
        self._solvers = {}

    def solver(self, B, frozen=False):
        """The persistent :class:`~flightopt.allocation.compiled.Solver` (``frozen``: a second
        one with imax = 1), built with ``B`` on first use; :meth:`__call__` is its
        ``update(B, ud).solve(v, lo, hi, u0, W0)``."""
        s = self._solvers.get(frozen)
        if s is None:
            method, Wv, Wu, gamma0, imax = self._args
            imax = 1 if frozen else imax
            s = (WlsSolver(B, Wv, Wu, gamma0=gamma0, imax=imax) if method == "wls"
                 else SlsSolver(B, Wv, Wu, imax=imax))
            self._solvers[frozen] = s
        return s

    def __call__(self, B, v, lo, hi, ud, u0, W0, frozen=False):
        """Solve one allocation problem.

        Parameters
        ----------
        B : ndarray, shape (3, n)
            Control effectiveness of the (ganged) variables (7.14).
        v : ndarray, shape (3,)
            Modified virtual control ṽ of (7.15).
        lo, hi : ndarray, shape (n,)
            The box of (7.7).
        ud : ndarray, shape (n,)
            u_d = W⁻²(W1² u_s + W2² u(t−T)).
        u0 : ndarray, shape (n,)
            Hot start inside the box.
        W0 : ndarray of int8, shape (n,)
            Working set of the previous sample.
        frozen : bool
            One iteration only (imax = 1): the equality-constrained problem of ``W0``.

        Returns
        -------
        u : ndarray, shape (n,)
            The allocator's iterate (inside the box; feasible even when not optimal).
        W : ndarray of int8, shape (n,)
        optimal : bool
            False when the solver stopped at ``imax``.
        iterations : int
        gamma : float
            The WLS weight of (8.5) used (0 for SLS).
        """
        s = self.solver(B, frozen).update(B, ud)
        sol = s.solve(v, lo, hi, u0, W0)
        return sol.u, sol.W, sol.optimal, sol.iterations, s.gamma or 0.0
