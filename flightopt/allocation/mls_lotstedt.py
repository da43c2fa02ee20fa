"""Lötstedt's minimal least-squares method (1984) as the thesis describes it.

The thesis's MLS rows (Tables 8.2-8.4) come from Lötstedt's "direct method" with QR
decompositions; it is not printed as an algorithm. From §7.4.3 (problem (7.30)), §8.3.2 and
§8.4.1 it is the two-phase active-set method of Alg. 8.2 in the scaled variables
z = Wu (u - ud) (diagonal Wu keeps the box a box), A = Wv B Wu^-1, b = Wv (v - B ud):

* phase 1: min ||A z - b|| over the box by Alg. 8.1, the minimum-norm perturbation when the
  free variables outnumber k (as SLS phase 1);
* phase 2: min ||z|| subject to A z = A z_Omega over the box, whose null-space step is
  q2 = Q2^T d (§8.4.1: "the minimum norm case, A = Wu = I").

By default phase 2 also runs when the demand is infeasible: all minimisers of phase 1 share
A z (the cost is strictly convex in A z), so phase 2 then gives the minimal solution of (7.30)
too. ``stop_if_infeasible=True`` applies Alg. 8.2's rule instead (stop after phase 1 when
B u != v), which is what the thesis's iteration counts of Table 8.4 need.

:func:`flightopt.allocation.mls_alloc` (the default ``"mls"`` method) solves the same problem in
a single active-set loop and needs fewer iterations on the F-18 cases (1.54 / 1.84 / 2.44 per
sample in cases 1-3, against 2.54 / 2.84 here and, in case 3, 5.84 — or 2.49 with
``stop_if_infeasible``, the thesis's MLS row: printed 2.5 / 2.8 / 2.5); it stays the default.
"""

import numpy as np

from .._validate import positive_int
from ..exceptions import InvalidValueError
from .active_set import bounded_least_squares, equality_least_squares, initial_point
from .kkt import sequential_verdict
from .methods import register_method
from .problem import AllocationProblem
from .result import make_result

__all__ = ["mls_lotstedt_alloc", "alg82_phases"]


def alg82_phases(A1, b1, A2, b2, lo, hi, u, W, imax, stop_if_infeasible):
    """The two phases of Alg. 8.2 on min ||A2 u - b2|| over argmin_{lo <= u <= hi} ||A1 u - b1||.

    Phase 1 is :func:`~flightopt.allocation.active_set.bounded_least_squares`, phase 2
    :func:`~flightopt.allocation.active_set.equality_least_squares` keeping A1 u. With
    ``stop_if_infeasible`` phase 2 is skipped when A1 u != b1 after phase 1 (Alg. 8.2, step 3).

    Returns
    -------
    (ActiveSetRun, ActiveSetRun or None, bool)
        Phase 1, phase 2 (None when not run) and whether the last phase run converged.
    """
    run1 = bounded_least_squares(A1, b1, lo, hi, u, W, imax)
    left = imax - run1.iterations
    infeasible = (np.linalg.norm(A1 @ run1.u - b1)
                  > 1e-9 * (1.0 + np.abs(A1).sum(axis=1).max() * np.abs(run1.u).max()
                            + np.linalg.norm(b1)))
    if not run1.converged or (stop_if_infeasible and infeasible):
        return run1, None, run1.converged
    if left < 1:
        return run1, None, False
    run2 = equality_least_squares(A2, b2, A1, lo, hi, run1.u, run1.W, left)
    return run1, run2, run2.converged


def mls_lotstedt_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=100,
                       *, stop_if_infeasible=False):
    """Minimal least-squares allocation by Lötstedt's two-phase method (see the module).

    Parameters
    ----------
    B, v, umin, umax, Wv, ud, u0, W0
        As for :func:`flightopt.allocation.sls_alloc`.
    Wu : array_like, shape (m, m) or (m,), optional
        Must be diagonal (default I).
    imax : int
        Iteration cap shared by both phases.
    stop_if_infeasible : bool
        Stop after phase 1 when the demand is not attained (Alg. 8.2's rule; the result is then
        a minimiser of ||Wv(Bu - v)||, not necessarily the minimal one).

    Returns
    -------
    AllocationResult
        ``iterations`` is the sum over both phases, ``info["phase_iterations"]`` each. The
        status is the scale-free check's (:func:`~flightopt.allocation.kkt.sequential_verdict`):
        of both stages, or of stage 1 alone when phase 2 was not run.
    """
    prob = AllocationProblem(B, v, umin, umax, Wv, Wu, ud)
    imax = positive_int(imax, "imax")
    w = np.diag(prob.Wu)
    if not np.array_equal(prob.Wu, np.diag(w)):
        raise InvalidValueError("mls_lotstedt_alloc requires a diagonal Wu (Lötstedt's change "
                                "of variables)")
    w = np.abs(w)
    lo, hi = w * (prob.umin - prob.ud), w * (prob.umax - prob.ud)
    A = prob.Wv @ prob.B / w
    b = prob.Wv @ (prob.v - prob.B @ prob.ud)
    u, W = initial_point(prob.umin, prob.umax, u0, W0)
    z = np.clip(w * (u - prob.ud), lo, hi)
    run1, run2, converged = alg82_phases(A, b, np.eye(prob.m), np.zeros(prob.m), lo, hi, z, W,
                                         imax, stop_if_infeasible)
    run = run2 or run1
    it2 = run2.iterations if run2 else 0
    zz = np.where(run.W > 0, hi, np.where(run.W < 0, lo, run.u))
    u = np.clip(prob.ud + zz / w, prob.umin, prob.umax)
    status, info = sequential_verdict(prob, u, converged, stage_two=run2 is not None)
    return make_result(prob, u, run.W, run1.iterations + it2, status, run.multipliers * w,
                       "mls-lotstedt", None, phase_iterations=(run1.iterations, it2), **info)


def _registered(p, u0=None, W0=None, **options):
    return mls_lotstedt_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, u0=u0, W0=W0,
                              **options)


register_method("mls-lotstedt", _registered, warm_start=True,
                description="Lötstedt's two-phase minimal least squares (§8.3.2, §8.4.1)")
