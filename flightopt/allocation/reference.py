"""Reference solutions of the l2 allocation problems by independent solvers.

These formulations do not share code with flightopt's active-set solvers; they state the
problems of thesis ch. 8 directly as quadratic programs and hand them to third-party solvers
with explicitly set tolerances:

* WLS, eq. (8.4): min ||A u - b||^2 over the box with the stacked A, b of Alg. 8.3.
* SLS/MLS, eq. (8.1): stage 1 min ||Wv (B u - v)||^2 over the box; stage 2
  min ||Wu (u - ud)||^2 subject to Wv B u = Wv B u1 and the box (Wv B u is the same for every
  stage-1 minimiser). Stage 1 has a singular Hessian whenever m > k, which the QP backends
  handle poorly (DAQP's answer moved c = Wv B u1 by up to 1e-2, quadprog needs a positive
  definite Hessian), so u1 always comes from scipy's exact BVLS and only stage 2 is solved by
  the named backend; ``cvxpy`` solves both stages itself.

Backends: ``daqp``, ``quadprog``, ``osqp``, ``clarabel``, ``highs`` (via qpsolvers), ``proxqp``
(ProxSuite's dense backend called directly, box constraints as such), ``cvxpy`` (its own
modelling, solved by Clarabel) and ``bvls`` (scipy ``lsq_linear``, WLS only).

ProxQP stops on absolute residuals; it is given the objective divided by its largest
coefficient, so that its tolerance ``tol`` (default 1e-14) is relative to the problem's own
magnitude: unscaled, a WLS Hessian of norm 1e15 (gamma of eq. (8.5) on a near-singular B) made
1e-12 unattainable and ProxQP ran through its iteration cap for minutes.
"""

import contextlib
import importlib.util
import warnings
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidValueError, MissingDependencyError, SolverError

__all__ = ["BACKENDS", "available_backends", "reference_wls", "reference_sls", "sls_stage_one",
           "ReferenceSolution"]

#: backend name -> (python module that must be importable, qpsolvers name or None)
BACKENDS = {
    "daqp": ("daqp", "daqp"),
    "quadprog": ("quadprog", "quadprog"),
    "proxqp": ("proxsuite", "proxqp"),
    "osqp": ("osqp", "osqp"),
    "clarabel": ("clarabel", "clarabel"),
    "highs": ("highspy", "highs"),
    "cvxpy": ("cvxpy", None),
    "bvls": ("scipy", None),
}

#: ProxQP's runs, tried in turn until one converges: its defaults, then (for the
#: ill-conditioned Hessians of WLS on near-singular B, where the default proximal step
#: rho = 1e-6 dominates the small eigenvalues and ProxQP crawls for 1e5 iterations) a small
#: rho with a tolerance tightened to keep the accuracy it costs
_PROXQP_RUNS = (dict(max_iter=1000), dict(max_iter=1000, rho=1e-10, tol_factor=1e-3))

#: Backends that are exact (active-set or direct) as opposed to first-order / interior point.
EXACT_BACKENDS = ("daqp", "quadprog", "bvls")

_TOLERANCES = {
    "osqp": dict(eps_abs=1e-11, eps_rel=1e-11, max_iter=200000, polish=True, verbose=False),
    "clarabel": dict(tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12, verbose=False),
    "highs": dict(primal_feasibility_tolerance=1e-10, dual_feasibility_tolerance=1e-10,
                  output_flag=False),
    "daqp": dict(),
    "quadprog": dict(),
}


@dataclass(frozen=True)
class ReferenceSolution:
    """A reference solution: ``u`` (m,) and the backend that produced it."""

    u: np.ndarray
    backend: str


def available_backends():
    """The backends whose packages are importable here."""
    return [n for n, (mod, _) in BACKENDS.items() if importlib.util.find_spec(mod) is not None]


def _require(backend):
    if backend not in BACKENDS:
        raise InvalidValueError(f"unknown reference backend {backend!r}; known: {', '.join(BACKENDS)}")
    mod = BACKENDS[backend][0]
    if importlib.util.find_spec(mod) is None:
        raise MissingDependencyError(
            f"backend {backend!r} needs the package {mod!r}: pip install 'flightopt[crossval]'")


def _lsq(A, b, lb, ub, backend, Aeq=None, beq=None, tol=1e-14):
    """min ||A u - b||^2  s.t. lb <= u <= ub (and Aeq u = beq); ``tol`` is ProxQP's tolerance
    relative to the problem's magnitude."""
    m = lb.size
    if backend == "bvls":
        from scipy.optimize import lsq_linear

        fixed = lb == ub
        u = lb.copy()
        if (~fixed).any():
            r = lsq_linear(A[:, ~fixed], b - A[:, fixed] @ lb[fixed],
                           bounds=(lb[~fixed], ub[~fixed]), method="bvls", max_iter=10000,
                           tol=1e-14)
            if r.status <= 0:
                raise SolverError(f"bvls stopped without convergence (status {r.status})")
            u[~fixed] = r.x
        return u
    if backend == "cvxpy":
        import cvxpy as cp

        u = cp.Variable(m)
        cons = [u >= lb, u <= ub]
        if Aeq is not None:
            cons.append(Aeq @ u == beq)
        prob = cp.Problem(cp.Minimize(cp.sum_squares(A @ u - b)), cons)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "may be inaccurate": we check the answer ourselves
            try:
                prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12,
                           tol_feas=1e-12)
            except cp.error.SolverError as exc:
                raise SolverError(f"cvxpy/Clarabel failed: {exc}") from None
        if prob.status not in ("optimal", "optimal_inaccurate") or u.value is None:
            raise SolverError(f"cvxpy/Clarabel failed: {prob.status}")
        return np.asarray(u.value, dtype=float)
    fixed = lb == ub
    if fixed.any():
        # Solve for the free variables only: fixed ones (lb == ub) make the constraint set
        # linearly dependent, which quadprog rejects.
        u = lb.copy()
        if (~fixed).any():
            rhs = None
            Ae = None
            if Aeq is not None:
                rhs_full = beq - Aeq[:, fixed] @ lb[fixed]
                Q = _row_basis(Aeq[:, ~fixed])
                Ae, rhs = Q.T @ Aeq[:, ~fixed], Q.T @ rhs_full
                if Ae.shape[0] == 0:
                    Ae = rhs = None
            u[~fixed] = _lsq(A[:, ~fixed], b - A[:, fixed] @ lb[fixed], lb[~fixed], ub[~fixed],
                             backend, Ae, rhs, tol)
        return u
    P = A.T @ A
    if backend == "proxqp":
        return _proxqp(P, -A.T @ b, Aeq, beq, lb, ub, tol)
    import qpsolvers

    name = BACKENDS[backend][1]
    quiet = _quiet() if backend in ("osqp", "highs") else contextlib.nullcontext()
    with warnings.catch_warnings(), quiet:
        warnings.simplefilter("ignore")
        try:
            sol = qpsolvers.solve_qp(np.ascontiguousarray(P), np.ascontiguousarray(-A.T @ b),
                                     A=Aeq, b=beq, lb=np.ascontiguousarray(lb),
                                     ub=np.ascontiguousarray(ub), solver=name, **_TOLERANCES[name])
        except (ValueError, qpsolvers.QPError) as exc:
            raise SolverError(f"{backend} failed: {exc}") from None
    if sol is None or not np.all(np.isfinite(sol)):
        raise SolverError(f"{backend} found no solution")
    return np.asarray(sol, dtype=float)


def _proxqp(P, q, Aeq, beq, lb, ub, tol):
    """min u'P u / 2 + q'u by ProxQP (dense), the objective scaled to a largest coefficient of
    one so that ``tol`` on its residuals is relative. Each entry of :data:`_PROXQP_RUNS` is
    tried in turn until one converges."""
    from proxsuite import proxqp

    s = max(np.abs(P).max(initial=0.0), np.abs(q).max(initial=0.0)) or 1.0
    if Aeq is not None and Aeq.shape[0] == 0:
        Aeq = beq = None
    for run in _PROXQP_RUNS:
        settings = dict(run)
        eps = tol * settings.pop("tol_factor", 1.0)
        r = proxqp.dense.solve(P / s, q / s, Aeq, beq, None, None, None, l_box=lb, u_box=ub,
                               eps_abs=eps, eps_rel=0.0, verbose=False, **settings)
        if r.info.status == proxqp.QPSolverOutput.PROXQP_SOLVED and np.all(np.isfinite(r.x)):
            return np.array(r.x, dtype=float)
    raise SolverError(f"proxqp found no solution ({r.info.status.name})")


@contextlib.contextmanager
def _quiet():
    """Silence solvers that print from C code (OSQP's polish note, HiGHS's banner)."""
    import os
    import sys

    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)


def reference_wls(problem, gamma, backend="daqp", *, tol=1e-14):
    """WLS optimum of eq. (8.4) at weight ``gamma`` by ``backend`` (``tol``: ProxQP's
    relative tolerance)."""
    _require(backend)
    sg = np.sqrt(gamma)
    A = np.vstack([sg * problem.Wv @ problem.B, problem.Wu])
    b = np.concatenate([sg * problem.Wv @ problem.v, problem.Wu @ problem.ud])
    return ReferenceSolution(np.clip(_lsq(A, b, problem.umin, problem.umax, backend, tol=tol),
                                     problem.umin, problem.umax), backend)


def reference_sls(problem, backend="daqp", *, tol=1e-14, stage_one=None):
    """Two-stage optimum of eq. (8.1) by ``backend`` (stage 1 residual, then min ||Wu(u-ud)||).

    ``tol`` is ProxQP's relative tolerance; ``stage_one`` the :func:`sls_stage_one` of the
    same problem, when several backends solve stage 2 of it (stage 1 is BVLS for all but
    ``cvxpy``)."""
    _require(backend)
    if backend == "bvls":
        raise InvalidValueError("bvls cannot pose the equality-constrained stage 2 of SLS")
    if backend == "cvxpy" or stage_one is None:
        stage_one = sls_stage_one(problem, backend == "cvxpy")
    lo, hi, Aeq, beq = stage_one
    if Aeq.shape[0] == 0:
        Aeq = beq = None
    u = _lsq(problem.Wu, problem.Wu @ problem.ud, lo, hi, backend, Aeq, beq, tol)
    return ReferenceSolution(np.clip(u, problem.umin, problem.umax), backend)


def sls_stage_one(problem, by_cvxpy=False):
    """Stage 1 of eq. (8.1) by BVLS (or cvxpy), as the data of stage 2: its box (bounds
    decided by stage 1 fixed) and independent equality rows ``Aeq u = beq``.

    The rows are an orthonormal basis of the row space of Wv B restricted to the free
    actuators: Wv B u = Wv B u1 with the fixed ones held is Aeq (u - u1) = 0. The same set as
    Wv B u = Wv B u1, but conditioned like the identity: with rows (Wv B) itself, cond(Wv B) =
    1e7 made DAQP fail or disagree with ProxQP on one near-singular problem in eight."""
    A1 = problem.Wv @ problem.B
    u1 = _lsq(A1, problem.Wv @ problem.v, problem.umin, problem.umax,
              "cvxpy" if by_cvxpy else "bvls")
    u1 = np.clip(u1, problem.umin, problem.umax)
    # A bound whose stage-1 multiplier is nonzero holds at every stage-1 minimiser (moving off
    # it would change Wv B u); fixing those keeps the stage-2 constraints less degenerate.
    g1 = A1.T @ (A1 @ u1 - problem.Wv @ problem.v)
    tol = 1e-9 * (1.0 + np.abs(g1).max())
    at_bound = (u1 == problem.umin) | (u1 == problem.umax)
    lo = np.where(at_bound & (np.abs(g1) > tol), u1, problem.umin)
    hi = np.where(at_bound & (np.abs(g1) > tol), u1, problem.umax)
    free = lo < hi
    rows = _row_basis(A1[:, free].T).T  # independent rows: solvers reject a dependent Aeq
    Aeq = np.zeros((rows.shape[0], A1.shape[1]))
    Aeq[:, free] = rows
    return lo, hi, Aeq, Aeq @ u1


def _row_basis(A):
    """Orthonormal basis (columns) of range(A), so that the equality rows are independent."""
    import scipy.linalg

    return scipy.linalg.orth(A, rcond=1e-10)
