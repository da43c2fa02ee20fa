"""Compile every allocation kernel ahead of time (``flightopt warmup``), so that no later
process -- a test worker, a simulation -- pays the one-time compile (see docs/performance.md)."""

import time

import numpy as np

from . import _kernels
from .heuristics import cgi_alloc, fxp_alloc
from .solvers import entry_compilations, wls_alloc_batch
from .trajectory import run_trajectory, seconds_per_tick

__all__ = ["warmup_steps", "warmup"]


def _problem():
    B = np.array([[1.0, 0.5, 0.2, -0.3], [0.0, 1.0, 0.4, 0.8]])
    return B, np.array([0.3, -0.2]), -np.ones(4), np.ones(4)


def _trajectory():
    B, v, lo, hi = _problem()
    plim, rlim = np.column_stack([lo, hi]), np.column_stack([-2 * hi, 2 * hi])
    V = np.column_stack([v, 2 * v])
    run_trajectory("wls", B, V, plim, lo, hi, rlim, 0.1, True, None, None, None, 10, None, None,
                   {})


def warmup_steps():
    """``(name, step)`` pairs: calling every ``step()`` in order compiles (or loads from numba's
    disk cache) every kernel of :mod:`flightopt.allocation.compiled`. The first dominates: it
    compiles the WLS, SLS and MLS solver kernels beneath the entry points."""
    yield from entry_compilations()
    B, v, lo, hi = _problem()
    yield "trajectory kernel", _trajectory
    yield "batch kernel", lambda: wls_alloc_batch(B, np.column_stack([v, v]), lo, hi, workers=1)
    yield "CGI kernel", lambda: cgi_alloc(B, v, lo, hi)
    yield "FXP kernel", lambda: fxp_alloc(B, v, lo, hi)
    yield "time-stamp counter", lambda: (_kernels.ticks(), seconds_per_tick())


def warmup(progress=None):
    """Run :func:`warmup_steps`; ``progress(name, done, total)`` is called before each step.

    Returns
    -------
    list of (name, seconds)
    """
    steps = list(warmup_steps())
    times = []
    for i, (name, step) in enumerate(steps):
        if progress is not None:
            progress(name, i, len(steps))
        t0 = time.perf_counter()
        step()
        times.append((name, time.perf_counter() - t0))
    return times
