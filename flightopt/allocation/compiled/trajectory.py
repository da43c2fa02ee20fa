"""``simulate_allocation(..., engine="compiled")``: the whole trajectory loop in one kernel."""

import time

import numpy as np

from ..._validate import as_vector
from ...exceptions import ArgumentTypeError, InvalidValueError
from ..problem import AllocationProblem
from . import _kernels
from ._notice import announce
from .solvers import _CODES, _gamma, make_pack

__all__ = ["run_trajectory", "check_options", "TRAJECTORY_METHODS"]

TRAJECTORY_METHODS = tuple(_CODES)  # the methods whose whole trajectory runs in one kernel

_SECONDS_PER_TICK = []


def seconds_per_tick():
    """Calibrate the time-stamp counter against ``time.perf_counter`` (once, over ~5 ms);
    0.0 on platforms where it does not advance."""
    if not _SECONDS_PER_TICK:
        _kernels.ticks()
        t0, c0 = time.perf_counter(), _kernels.ticks()
        while time.perf_counter() - t0 < 5e-3:
            pass
        t1, c1 = time.perf_counter(), _kernels.ticks()
        _SECONDS_PER_TICK.append((t1 - t0) / (c1 - c0) if c1 > c0 else 0.0)
    return _SECONDS_PER_TICK[0]


def check_options(method, options):
    """The method's options of a compiled trajectory: ``gamma`` and ``gamma0`` for WLS, none
    for SLS and MLS; raises for others."""
    if method not in _CODES:
        raise InvalidValueError(f"engine='compiled' supports the methods {sorted(_CODES)}, got {method!r}")
    allowed = {"gamma", "gamma0"} if method == "wls" else set()
    unknown = sorted(set(options) - allowed)
    if unknown:
        raise ArgumentTypeError(f"engine='compiled': unsupported option(s) {unknown} for {method!r}")


def run_trajectory(method, B, V, plim, pmin, pmax, rlim, T, hot_start, Wv, Wu, ud, imax,
                   u_init, W_init, options):
    """The loop of :func:`flightopt.allocation.simulate_allocation` in compiled code.

    Arguments are those of ``simulate_allocation`` after its validation (``B`` (k, m), ``V``
    (k, N), ``plim``/``rlim`` (m, 2) arrays, ``pmin``/``pmax`` (m,), ``T`` float or None).
    Per-sample times come from the CPU time-stamp counter calibrated against
    ``time.perf_counter`` (on platforms without such a counter each sample gets the mean).

    Returns
    -------
    AllocationTrace
    """
    from ..simulate import AllocationTrace

    check_options(method, options)
    k, m = B.shape
    N = V.shape[1]
    prob = AllocationProblem(B, V[:, 0], pmin, pmax, Wv, Wu, ud)
    if method == "mls" and not np.array_equal(prob.Wu, np.diag(np.diag(prob.Wu))):
        raise InvalidValueError("mls_alloc requires a diagonal Wu (Lötstedt's change of variables)")
    gamma = _gamma(prob, options.get("gamma"), options.get("gamma0", 100.0)) \
        if method == "wls" else None
    F, I = make_pack(method, prob.B, prob.Wv, prob.Wu, prob.ud, gamma, int(imax))
    if u_init is None:
        u_prev, W_prev = np.empty(m), np.empty(m, np.int8)
        _kernels.run(F, I, V[:, 0].copy(), pmin, pmax, pmin, W_prev, 0, u_prev, W_prev,
                     np.empty((0, m)))
    else:
        u_prev = np.clip(as_vector(u_init, "u_init", m), pmin, pmax)
        W_prev = np.zeros(m) if W_init is None else as_vector(W_init, "W_init", m)
        if not np.all(np.isin(W_prev, (-1, 0, 1))):
            raise InvalidValueError("W0 entries must be -1, 0 or +1")
        W_prev = W_prev.astype(np.int8)
    u_init_used, W_init_used = u_prev.copy(), W_prev.copy()

    has_rlim = rlim is not None
    rmin, rmax = (np.ascontiguousarray(rlim[:, 0]), np.ascontiguousarray(rlim[:, 1])) \
        if has_rlim else (pmin, pmax)
    U, Lo, Hi = np.empty((N, m)), np.empty((N, m)), np.empty((N, m))
    Ws, sat = np.empty((N, m), np.int8), np.empty((N, m), np.int8)
    iters, optimal = np.empty(N, np.int64), np.empty(N, np.bool_)
    ticks = np.zeros(N, np.uint64)
    Vt = np.ascontiguousarray(V.T)
    spt = seconds_per_tick()
    t0 = time.perf_counter()
    announce(_kernels.trajectory)
    _kernels.trajectory(F, I, Vt, pmin, pmax, rmin, rmax, float(T or 0.0), has_rlim,
                        bool(hot_start), u_prev, W_prev, U, Ws, iters, optimal, Lo, Hi, sat, ticks)
    wall = time.perf_counter() - t0
    times = ticks * spt if spt > 0 else np.full(N, wall / N)
    c = np.ascontiguousarray
    err = np.linalg.norm(B @ U.T - V, axis=0)
    return AllocationTrace(c(U.T), c(sat.T), c(Ws.T), iters, err, times, c(Lo.T), c(Hi.T),
                           optimal, u_init_used, W_init_used, method)
