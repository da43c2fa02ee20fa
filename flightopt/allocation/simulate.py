"""Allocation along a virtual-control trajectory with position and rate limits (QCAT's qp_sim)."""

import time
from dataclasses import dataclass

import numpy as np

from .._validate import as_matrix, as_vector, as_working_set, check_bounds, positive_float
from ..exceptions import DimensionError, InvalidValueError
from ._engine import compiled_engine
from .methods import get_method
from .problem import AllocationProblem, check_rate_limits, rate_limited_bounds

__all__ = ["AllocationTrace", "SUMMARY_UNITS", "simulate_allocation", "saturation_codes",
           "run_samples", "trajectory_inputs", "solve_with"]


@dataclass(frozen=True)
class AllocationTrace:
    """Per-sample record of :func:`simulate_allocation`.

    Attributes
    ----------
    u : ndarray, shape (m, N)
        Allocated controls.
    saturation : ndarray of int8, shape (m, N)
        +1/-1 at the upper/lower position limit, +2/-2 at the upper/lower rate limit, 0 free.
    W : ndarray of int8, shape (m, N)
        The solver's own working set per sample (hot-start input to the next sample).
    iterations : ndarray of int, shape (N,)
    err : ndarray, shape (N,)
        ||B u - v||_2 per sample.
    time : ndarray, shape (N,)
        Wall-clock solve time per sample [s].
    umin, umax : ndarray, shape (m, N)
        The box given to the solver at each sample (eq. (7.7)).
    optimal : ndarray of bool, shape (N,)
        Whether the solver reported OPTIMAL at each sample.
    u_init, W_init : ndarray, shape (m,)
        The state before the first sample.
    """

    u: np.ndarray
    saturation: np.ndarray
    W: np.ndarray
    iterations: np.ndarray
    err: np.ndarray
    time: np.ndarray
    umin: np.ndarray
    umax: np.ndarray
    optimal: np.ndarray
    u_init: np.ndarray
    W_init: np.ndarray
    method: str

    def summary(self):
        """Mean/max error, mean number of saturated actuators, mean/max iterations and time.

        Returns
        -------
        dict
            Plain numbers keyed as :data:`SUMMARY_UNITS`, which gives each one's unit;
            :meth:`summary_text` prints them with it.
        """
        return {
            "mean_err": float(self.err.mean()), "max_err": float(self.err.max()),
            "mean_sat": float(np.count_nonzero(self.saturation, axis=0).mean()),
            "mean_iter": float(self.iterations.mean()), "max_iter": int(self.iterations.max()),
            "mean_time": float(self.time.mean()), "max_time": float(self.time.max()),
        }

    def summary_text(self):
        """:meth:`summary` as one line per entry, each with its unit."""
        return "\n".join(f"{key:9s} {value:.4g} {SUMMARY_UNITS[key]}"
                         for key, value in self.summary().items())


#: Unit of each entry of :meth:`AllocationTrace.summary` (errors are ||B u - v||_2, in the units
#: of the virtual control v).
SUMMARY_UNITS = {"mean_err": "(units of v)", "max_err": "(units of v)",
                 "mean_sat": "actuators", "mean_iter": "iterations", "max_iter": "iterations",
                 "mean_time": "s", "max_time": "s"}


def saturation_codes(u, lo, hi, plim):
    """QCAT's per-actuator code: +-1 at a position limit, +-2 at a rate limit, 0 free."""
    code = np.zeros(u.shape, dtype=np.int8)
    code[u == hi] = 2
    code[u == lo] = -2
    code[(u == hi) & (hi == plim[:, 1])] = 1
    code[(u == lo) & (lo == plim[:, 0])] = -1
    return code


def simulate_allocation(B, v, plim, rlim=None, T=None, method="wls", hot_start=True, Wv=None,
                        Wu=None, ud=None, imax=None, u_init=None, W_init=None, *,
                        engine="compiled", **options):
    """Allocate every sample of a trajectory, with the rate-limited box of eq. (7.7).

    Parameters
    ----------
    B : array_like, shape (k, m)
    v : array_like, shape (k, N)
        Virtual control demand per sample.
    plim : array_like, shape (m, 2)
        Position limits ``[min, max]``.
    rlim : array_like, shape (m, 2), optional
        Rate limits ``[min, max]`` [unit/s]; needs ``T``. Without it only position limits apply.
    T : float, optional
        Sample time [s].
    method : str
        A registered method (see :func:`flightopt.allocation.methods`). Direct allocation
        (``"dir"``) follows QCAT's ``dir_sim`` under rate limits: it allocates against the
        position limits and the result is clipped into the rate-limited box.
    hot_start : bool
        Start each sample from the previous solution and working set (snapped, §8.3.1).
    Wv, Wu, ud, imax, **options
        Passed to the method.
    u_init, W_init : array_like, shape (m,), optional
        State before the first sample. Default: the first sample solved by the same method
        against the position limits only (cold start).
    engine : {"compiled", "numpy"}
        Implementation: ``"compiled"`` (default) runs the whole loop in one numba kernel for
        wls, sls and mls (:mod:`flightopt.allocation.compiled`, the same iterates as
        ``"numpy"``; the per-sample ``time`` then comes from the CPU time-stamp counter) and
        the compiled cgi and fxp per sample; ``"numpy"`` loops in Python over the readable
        solvers. Other methods have one implementation, used by both.

    Returns
    -------
    AllocationTrace
    """
    fast = compiled_engine(engine)
    if fast is not None and method in fast.TRAJECTORY_METHODS:  # checks as trajectory_inputs
        return fast.run_trajectory(method, B, v, plim, rlim, T, hot_start, Wv, Wu, ud, imax,
                                   u_init, W_init, options)
    meth = get_method(method)
    B, V, plim, pmin, pmax, rlim, T = trajectory_inputs(B, v, plim, rlim, T)
    m = B.shape[1]
    opts = dict(options) if imax is None else dict(options, imax=imax)  # None: the method's default
    if meth.engines:
        opts["engine"] = engine
    if meth.position_box and rlim is not None:
        opts.setdefault("position_box", (pmin, pmax))
    def solve(lo, hi, vn, u0, W0):
        prob = AllocationProblem(B, vn, lo, hi, Wv, Wu, ud)
        return solve_with(meth, prob, u0, W0, opts)

    if u_init is None:
        first = solve(pmin, pmax, V[:, 0], None, None)
        u_prev, W_prev = first.u.copy(), first.W.copy()
    else:
        u_prev = np.clip(as_vector(u_init, "u_init", m), pmin, pmax)
        W_prev = np.zeros(m, np.int8) if W_init is None else as_working_set(W_init, "W_init", m).astype(np.int8)

    def sample(n, lo, hi, u_prev, W_prev):
        return solve(lo, hi, V[:, n], u_prev if hot_start else None, W_prev if hot_start else None)

    return run_samples(B, V, plim, rlim, T, sample, u_prev, W_prev, method)


def solve_with(meth, problem, u0, W0, opts):
    """Call a registered method, passing the warm start only to methods that use one."""
    if meth.warm_start:
        return meth.solve(problem, u0=u0, W0=W0, **opts)
    return meth.solve(problem, **opts)


def trajectory_inputs(B, v, plim, rlim, T):
    """Validate the trajectory arguments shared by the trajectory simulators.

    Returns
    -------
    B (k, m), V (k, N), plim (m, 2), pmin, pmax (m,), rlim (m, 2) or None, T float or None
    """
    B = as_matrix(B, "B")
    k, m = B.shape
    V = as_matrix(v, "v")
    if V.shape[0] != k and V.shape[1] == k:
        raise DimensionError(f"v must have shape ({k}, N) (one column per sample), got {V.shape}")
    V = as_matrix(V, "v", k, None)
    plim = as_matrix(plim, "plim", m, 2)
    pmin, pmax = check_bounds(plim[:, 0], plim[:, 1], m, names=("plim[:, 0]", "plim[:, 1]"))
    if rlim is not None:
        rlim = as_matrix(rlim, "rlim", m, 2)
        check_rate_limits(rlim[:, 0], rlim[:, 1], m, names=("rlim[:, 0]", "rlim[:, 1]"))
        if T is None:
            raise InvalidValueError("T (sample time) is required with rlim")
        T = positive_float(T, "T")
    return B, V, plim, pmin, pmax, rlim, T


def run_samples(B, V, plim, rlim, T, sample, u_prev, W_prev, method):
    """The sample loop: box of eq. (7.7) around the previous solution, then ``sample``.

    Parameters
    ----------
    B, V, plim, rlim, T
        As returned by :func:`trajectory_inputs`.
    sample : callable
        ``sample(n, lo, hi, u_prev, W_prev) -> AllocationResult`` solves sample n in the box.
    u_prev, W_prev : ndarray, shape (m,)
        The state before the first sample.
    method : str
        Recorded in the trace.

    Returns
    -------
    AllocationTrace
    """
    m, N = B.shape[1], V.shape[1]
    pmin, pmax = plim[:, 0], plim[:, 1]
    u_init_used, W_init_used = u_prev.copy(), W_prev.copy()
    out = {name: np.empty((m, N)) for name in ("u", "umin", "umax")}
    Ws = np.empty((m, N), np.int8)
    sat = np.empty((m, N), np.int8)
    iters = np.empty(N, int)
    times = np.empty(N)
    optimal = np.empty(N, bool)
    for n in range(N):
        if rlim is None:
            lo, hi = pmin, pmax
        else:
            lo, hi = rate_limited_bounds(pmin, pmax, u_prev, rlim[:, 0], rlim[:, 1], T)
        t0 = time.perf_counter()
        res = sample(n, lo, hi, u_prev, W_prev)
        times[n] = time.perf_counter() - t0
        out["u"][:, n], out["umin"][:, n], out["umax"][:, n] = res.u, lo, hi
        Ws[:, n], iters[n], optimal[n] = res.W, res.iterations, res.optimal
        sat[:, n] = saturation_codes(res.u, lo, hi, plim)
        u_prev, W_prev = res.u, res.W
    err = np.linalg.norm(B @ out["u"] - V, axis=0)
    return AllocationTrace(out["u"], sat, Ws, iters, err, times, out["umin"], out["umax"],
                           optimal, u_init_used, W_init_used, method)
