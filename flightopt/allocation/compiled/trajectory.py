"""``simulate_allocation(..., engine="compiled")``: the whole trajectory loop in one kernel."""

import time

import numpy as np
from numba import types

from ..._validate import as_vector, as_working_set, positive_int
from ...exceptions import ArgumentTypeError, InvalidValueError
from ..problem import SCALE_RANGE, check_range, magnitude
from ..result import frozen
from ..simulate import AllocationTrace, trajectory_inputs
from . import _kernels
from .solvers import _CODES, _PACKS_LOCK, _entry_points, _prepared

__all__ = ["run_trajectory", "check_options", "TRAJECTORY_METHODS"]

TRAJECTORY_METHODS = tuple(_CODES)  # the methods whose whole trajectory runs in one kernel

_SECONDS_PER_TICK = []
_KERNEL = []  # the callable of _kernels.trajectory (see _kernel)
_SCRATCH = {}  # {(m, k): the kernel's work arrays} (see _scratch)
_ND, _F8, _I8, _I64, _B1 = (np.ndarray, *map(np.dtype, (np.float64, np.int8, np.int64, np.bool_)))
_empty = np.empty
_LO, _HI = SCALE_RANGE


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


def signatures():
    """``{kernel: [argument types]}`` of the trajectory kernel: V, plim and rlim of any layout
    (read-only), the rest as this module allocates them."""
    C1, C2, A2 = types.float64[::1], types.float64[:, ::1], types.Array(types.float64, 2, "A",
                                                                        readonly=True)
    B2, B1 = types.int8[:, ::1], types.int8[::1]
    return {_kernels.trajectory: [
        (C1, types.int64[::1], C2, C2, A2, A2, A2, types.float64, types.int64, types.float64,
         C2, C2, C2, B2, B2, types.int64[::1], types.boolean[::1], C1, C1, C1, B1, C1, B1)]}


def _fast(v, plim, rlim, T):
    """Whether the arrays can go to the kernel as they are (float64 matrices, a float T with
    rate limits, at least one sample): the kernel checks their values, Python their shapes."""
    return (v.__class__ is plim.__class__ is _ND and v.dtype is plim.dtype is _F8
            and v.ndim == plim.ndim == 2 and v.shape[1] > 0
            and (rlim is None or (rlim.__class__ is _ND and rlim.dtype is _F8 and rlim.ndim == 2
                                  and T.__class__ is float and 0.0 < T < np.inf)))


def run_trajectory(method, B, v, plim, rlim, T, hot_start, Wv, Wu, ud, imax, u_init, W_init,
                   options):
    """The loop of :func:`flightopt.allocation.simulate_allocation` in compiled code.

    Arguments are those of ``simulate_allocation``. They get its checks (the messages of
    ``simulate.trajectory_inputs``): B and the weights once per B (the pack is kept, as for
    :func:`~.solvers.wls_alloc`), the values of ``v``, ``plim``, ``rlim`` in the kernel, and
    only the rest in Python. Per-sample times come from the CPU time-stamp counter calibrated
    against ``time.perf_counter`` (on platforms without such a counter each sample gets the
    mean).

    Returns
    -------
    AllocationTrace
    """
    if options or method not in _CODES:
        check_options(method, options)
    if not (imax is None or (imax.__class__ is int and imax > 0)):
        imax = positive_int(imax, "imax")
    if not _fast(v, plim, rlim, T):
        _, v, plim, _, _, rlim, T = trajectory_inputs(B, v, plim, rlim, T)
    flags = (rlim is not None) + 2 * bool(hot_start) + 4 * (u_init is None)
    spt = _SECONDS_PER_TICK[0] if _SECONDS_PER_TICK else seconds_per_tick()
    gamma, gamma0 = (options.get("gamma"), options.get("gamma0", 100.0)) if options else \
        (None, 100.0)
    with _PACKS_LOCK:
        prob, _, F, I, _, _, _, _, _, k, m = _prepared(method, B, Wv, Wu, ud, gamma, gamma0,
                                                       imax)
        N = v.shape[1]
        if v.shape[0] != k or plim.shape != (m, 2) or (rlim is not None and rlim.shape != (m, 2)):
            trajectory_inputs(prob.B, v, plim, rlim, T)  # raises, naming the argument
        fs, ws = _SCRATCH.get((m, k)) or _scratch(m, k)
        if u_init is None:
            u0, W0 = _empty(m), _empty(m, _I8)
        else:
            u0, W0 = _start(u_init, W_init, plim, m)
        kernel = _KERNEL[0] if _KERNEL else _kernel()
        # the caller's arrays (none is a view of another: each can be kept or resized alone)
        U, Lo, Hi = _empty((m, N)), _empty((m, N)), _empty((m, N))
        Ws, sat = _empty((m, N), _I8), _empty((m, N), _I8)
        iters, optimal, err, times = _empty(N, _I64), _empty(N, _B1), _empty(N), _empty(N)
        if spt == 0.0:
            t0 = time.perf_counter()
        code, su, vmin, vmax = kernel(
            F, I, prob.B, prob.Wv, v, plim, plim if rlim is None else rlim,
            0.0 if T is None else float(T), flags, spt, U, Lo, Hi, Ws, sat, iters, optimal, err,
            times, u0, W0, fs, ws)
        if spt == 0.0:
            times[:] = (time.perf_counter() - t0) / N
    if code != 0:
        trajectory_inputs(prob.B, v, plim, rlim, T)  # raises, naming the argument
        raise InvalidValueError(f"invalid input (kernel code {code})")
    if not ((su <= _HI and (su >= _LO or su == 0.0)) and vmin >= _LO and vmax <= _HI):
        _check_magnitudes(su, vmin, vmax, prob.Wv, v)
    return frozen(AllocationTrace, u=U, saturation=sat, W=Ws, iterations=iters, err=err,
                  time=times, umin=Lo, umax=Hi, optimal=optimal, u_init=u0, W_init=W0,
                  method=method)


def _scratch(m, k):
    """The work arrays of the trajectory kernel for k x m, made once and kept (the kernel runs
    under ``_PACKS_LOCK``)."""
    nf, ni = _kernels.trajectory_scratch(m, k)
    _SCRATCH[m, k] = pair = _empty(nf), _empty(ni, _I8)
    return pair


def _kernel():
    """The callable of the trajectory kernel (``solvers._entry_points``), compiled (or loaded)
    on first use."""
    _KERNEL.append(_entry_points(signatures())[_kernels.trajectory][0])
    return _KERNEL[0]


def _start(u_init, W_init, plim, m):
    """The caller's state before the first sample: ``u_init`` clipped to the position limits,
    ``W_init`` (default 0) as int8, both new arrays. A float64 vector of m finite values and an
    int8 one of -1, 0, +1 (a trace's or a Solution's) are taken without the general checks (a
    few µs instead of about 20)."""
    if not (u_init.__class__ is _ND and u_init.dtype is _F8 and u_init.shape == (m,)
            and np.isfinite(u_init).all()):
        u_init = as_vector(u_init, "u_init", m)
    u_prev = np.minimum(np.maximum(u_init, plim[:, 0]), plim[:, 1])
    if W_init is None:
        return u_prev, np.zeros(m, _I8)
    if (W_init.__class__ is _ND and W_init.dtype is _I8 and W_init.shape == (m,)
            and ((W_init >= -1) & (W_init <= 1)).all()):  # (not abs: int8 -128 stays -128)
        return u_prev, W_init.copy()
    return u_prev, as_working_set(W_init, "W_init", m).astype(_I8)


def _check_magnitudes(su, vmin, vmax, Wv, V):
    """Refuse a box or a demand ``||Wv v||`` outside :data:`SCALE_RANGE` (the kernel's
    max(|plim|) ``su`` and least nonzero and largest ||Wv v_n|| ``vmin``, ``vmax``), as
    ``AllocationProblem`` does, naming the first sample at fault."""
    check_range(su, "max(|umin|, |umax|)")
    if vmin < _LO or vmax > _HI:
        for n in range(V.shape[1]):
            check_range(magnitude(Wv @ V[:, n]), "||Wv v||")
