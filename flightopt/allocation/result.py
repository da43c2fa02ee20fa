"""The result object shared by every allocation method."""

import enum
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

__all__ = ["Status", "AllocationResult"]


class Status(enum.Enum):
    """How an allocation method stopped."""

    OPTIMAL = "optimal"
    """The optimality conditions of the method's problem hold (KKT within tolerance)."""
    ITERATION_LIMIT = "iteration_limit"
    """The method stopped at ``imax`` before its optimality test passed; ``u`` is feasible."""
    HEURISTIC = "heuristic"
    """The method finished normally but makes no optimality claim (pinv, CGI, FXP, daisy chain)."""
    INACCURATE = "inaccurate"
    """The method's own test passed but the independent, scale-free optimality check of the
    returned point did not (:mod:`flightopt.allocation.kkt`): ``u`` is feasible, its measured
    relative gap is ``info["kkt_residual"]`` (with ``info["condition"]``, cond(Wv B), and
    ``info["expected_accuracy"]``)."""


@dataclass(frozen=True)
class AllocationResult:
    """Outcome of one allocation.

    Attributes
    ----------
    u : ndarray, shape (m,)
        Actuator positions, always inside ``[umin, umax]``.
    W : ndarray of int8, shape (m,)
        Working set: +1 at the upper bound, -1 at the lower bound, 0 free.
    iterations : int
        QCAT's count: number of working-set changes + 1 (for active-set methods).
    status : Status
        Why the method stopped.
    attained : bool
        ``Bu = v`` within a tolerance relative to the size of ``B`` and ``v``.
    multipliers : ndarray, shape (m,)
        Lagrange multipliers lambda of eq. (8.3)/(8.7) for actuators in the working set (>= 0
        at an optimum), 0 for free ones.
    residual : ndarray, shape (k,)
        ``Bu - v``.
    method : str
        Name of the method that produced the result.
    trace : tuple of ndarray or None
        The iterates u^0, u^1, ... when asked for with ``trace=True``.
    info : mapping
        Method-specific extras (e.g. ``gamma``, ``duality_measure``, ``phase_iterations``).
    """

    u: np.ndarray
    W: np.ndarray
    iterations: int
    status: Status
    attained: bool
    multipliers: np.ndarray
    residual: np.ndarray
    method: str
    trace: tuple | None = None
    info: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    @property
    def optimal(self):
        """True when ``status`` is OPTIMAL."""
        return self.status is Status.OPTIMAL

    @property
    def error(self):
        """``||Bu - v||_2``."""
        return float(np.linalg.norm(self.residual))


def frozen(cls, **fields):
    """An instance of the frozen dataclass ``cls`` with ``fields`` (all of them), built
    without its ``__init__``, which sets the fields one ``object.__setattr__`` at a time (for
    a result of ten fields a third of the time of a whole hot-started F-18 solve); the test
    suite checks that the fields are those of the readable solvers' results."""
    r = object.__new__(cls)
    object.__setattr__(r, "__dict__", fields)
    return r


def make_result(problem, u, W, iterations, status, multipliers=None, method="", trace=None,
                **info):
    """Build an :class:`AllocationResult`, enforcing the box exactly and computing the residual."""
    u = np.minimum(np.maximum(np.asarray(u, dtype=float), problem.umin), problem.umax)
    if not np.isfinite(u).all():
        raise FloatingPointError(f"{method}: non-finite actuator command")  # never leaves a solver
    W = np.asarray(W, dtype=np.int8).copy()
    residual = problem.B @ u - problem.v
    scale = np.abs(problem.B) @ np.maximum(np.abs(problem.umin), np.abs(problem.umax))
    attained = bool((np.abs(residual) <= 1e-9 * (scale + np.abs(problem.v))).all())
    lam = np.zeros(problem.m) if multipliers is None else np.asarray(multipliers, dtype=float)
    if status is Status.OPTIMAL:  # verified optimal: what is left below 0 is rounding
        lam = np.maximum(lam, 0.0)
    for a in (u, W, lam, residual):
        a.setflags(write=False)
    return frozen(AllocationResult, u=u, W=W, iterations=int(iterations), status=status,
                  attained=attained, multipliers=lam, residual=residual, method=method,
                  trace=None if trace is None else tuple(trace), info=MappingProxyType(dict(info)))
