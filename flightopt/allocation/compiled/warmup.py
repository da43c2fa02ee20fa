"""Compile every allocation kernel and the flight-control kernels ahead of time
(``flightopt warmup``), so that no later process -- a test worker, a simulation -- pays the
one-time compile (see docs/performance.md).

The steps come in groups that compile disjoint sets of kernels, so that groups can run in
separate processes at the same time (:func:`warmup` with ``jobs > 1``): numba's disk cache is
one index file per function, and two processes adding *different* signatures of one function
at the same time can lose one of them (the index is read, extended and rewritten). A group that
calls kernels another group compiles waits for it (``needs``) and then loads them from the disk
cache instead of compiling them a second time.
"""

import multiprocessing
import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager

import numpy as np

from ...exceptions import InvalidValueError

__all__ = ["warmup_groups", "warmup_steps", "warmup", "compile_level"]

WORKER_OPT = "2"
"""LLVM's optimization level in the warmup's worker processes (``NUMBA_OPT``) unless the caller
set one: a fifth less compile time than numba's default 3 for the same results, bit for bit,
and the same speed within the benchmark's noise (docs/performance.md). numba's disk cache does
not key on the level, so every later process loads these kernels."""


def _problem():
    B = np.array([[1.0, 0.5, 0.2, -0.3], [0.0, 1.0, 0.4, 0.8]])
    return B, np.array([0.3, -0.2]), -np.ones(4), np.ones(4)


def _method_kernels(method):
    """A step compiling the solves of ``method`` (``_kernels.SOLVE`` of each of its variants:
    structured and generic for WLS and SLS) and the solver kernels beneath them: each method is
    its own compilation unit, called by the entry kernels through its address."""

    def step():
        from . import _kernels
        from .solvers import solver_address
        codes = [c for c in _kernels.VARIANT_NAMES if c & 3 == method]
        if method == _kernels.SLS:  # its generic kind first: it compiles the optimality
            # check's call that MLS loads (WLS keeps structured first, so that bounded_ls is
            # compiled by SLS's generic kind alone, not by both processes at once)
            codes.sort(key=lambda c: c >> 2 != _kernels.GENERIC)
        for code in codes:
            solver_address(code)
    return step


def _entries():
    """The kernels called from Python, each one for every method: the drop-in ``alloc``, the
    :class:`~.solvers.Solver` entry, :meth:`~.solvers.Solver.update` and the trajectory
    loop (they call a pack's solve through its address, so they compile without
    it). The batch loop is :func:`_batch`'s (it runs one WLS batch, so after the WLS group)."""
    from . import trajectory
    from .solvers import _ready, entry_signatures

    _ready({**entry_signatures(), **trajectory.signatures()})


def _batch():
    from .solvers import wls_alloc_batch

    B, v, lo, hi = _problem()
    wls_alloc_batch(B, np.column_stack([v, v]), lo, hi, workers=1)


def _heuristic(name):
    from . import heuristics

    return lambda: getattr(heuristics, name)(*_problem())


def _ticks():
    from . import _kernels
    from .trajectory import seconds_per_tick

    _kernels.ticks()
    seconds_per_tick()


def _aircraft():
    """A trim and 0.1 s of open-loop flight: the aircraft kernels beneath :func:`_fcs`, which
    share nothing with the allocation kernels."""
    from ...aircraft import simulate, trim

    simulate(trim(0.5, 1000.0), 0.1)


def _fcs():
    """0.1 s of :func:`flightopt.fcs.fly` with WLS: compiles the FCS kernels (and loads the
    aircraft and entry kernels it calls). The FCS reaches its allocator through the
    :class:`~.solvers.Solver` entries, which every method shares, so flying SLS compiles nothing
    more; not waiting for the SLS group lets this group run beside it."""
    from ...fcs import fly

    fly(0.5, 1000.0, {}, 0.1, solver="wls")


def warmup_groups():
    """``(group, needs, steps)`` triples, ``steps`` a list of ``(name, step)``: calling every
    ``step()`` compiles (or loads from numba's disk cache) every kernel of
    :mod:`flightopt.allocation.compiled` and :mod:`flightopt.fcs`. A group runs after the groups
    in ``needs``. One group per method (WLS, SLS, MLS: each its own compilation unit, so they
    run side by side; a low-level kernel both compile gets the same signature from each) and
    "entries", which needs none of them; "batch" runs a WLS batch, "heuristics"
    (``svd_lstsq``) loads kernels the methods compile, and "FCS" flies a WLS Solver, so they
    wait for those."""
    from ._kernels import MLS, SLS, WLS

    methods = [(name, (), [(f"{name} solves and solver kernels", _method_kernels(code))])
               for name, code in (("WLS", WLS), ("SLS", SLS), ("MLS", MLS))]
    # (the order in which two processes take them: WLS, entries, aircraft, MLS, batch, FCS on
    # one; SLS, heuristics on the other)
    return [
        *methods[:2],
        ("entries", (), [("entry kernels (drop-in, Solver, update, trajectory)", _entries)]),
        ("aircraft", (), [("aircraft kernels", _aircraft)]),
        methods[2],
        ("batch", ("WLS", "entries"), [("batch kernel", _batch)]),
        ("heuristics", ("WLS", "SLS", "MLS"), [("CGI kernel", _heuristic("cgi_alloc")),
                                               ("FXP kernel", _heuristic("fxp_alloc")),
                                               ("time-stamp counter", _ticks)]),
        ("FCS", ("WLS", "entries", "aircraft"), [("FCS kernels", _fcs)]),
    ]


def warmup_steps():
    """``(name, step)`` pairs of every group of :func:`warmup_groups`, in an order that runs
    each group after those it needs."""
    for _, _, steps in warmup_groups():
        yield from steps


def _run_group(group):
    """Run the steps of ``group``; ``[(name, seconds)]``. The kernels' own "compiling..." line
    is not printed: the caller of :func:`warmup` reports the progress."""
    from . import _notice

    _notice._SAID.append(True)
    times = []
    for name, step in dict((g, s) for g, _, s in warmup_groups())[group]:
        t0 = time.perf_counter()
        step()
        times.append((name, time.perf_counter() - t0))
    return times


def compile_level():
    """numba's LLVM optimization level in this process (``numba.core.config.OPT``)."""
    from numba.core import config

    return int(config.OPT)


@contextmanager
def _worker_level():
    """``NUMBA_OPT`` = :data:`WORKER_OPT` for the processes started inside (they read it when
    they import numba), unless it is set already; restored after."""
    given = os.environ.get("NUMBA_OPT")
    if given is None:
        os.environ["NUMBA_OPT"] = WORKER_OPT
    try:
        yield
    finally:
        if given is None:
            os.environ.pop("NUMBA_OPT", None)


def warmup(progress=None, jobs=1):
    """Run every step of :func:`warmup_groups`, ``jobs`` groups at a time.

    Parameters
    ----------
    progress : callable, optional
        ``progress(group, done, total)``, called after each finished group.
    jobs : int
        Groups compiled at the same time: 1 runs them in this process (which then keeps the
        compiled kernels; numba's optimization level of the process); more runs them in that
        many fresh processes ('spawn'), at most one per group, at :data:`WORKER_OPT` unless
        ``NUMBA_OPT`` is set.

    Returns
    -------
    list of (group, name, seconds)
        In the order of :func:`warmup_steps`.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs < 1:
        raise InvalidValueError(f"jobs must be a positive integer, got {jobs!r}")
    groups = [(g, needs) for g, needs, _ in warmup_groups()]
    done = {}

    def finish(group, times):
        done[group] = times
        if progress is not None:
            progress(group, len(done), len(groups))

    if jobs == 1:
        for group, _ in groups:
            finish(group, _run_group(group))
    else:
        ctx = multiprocessing.get_context("spawn")
        with _worker_level(), ProcessPoolExecutor(min(jobs, len(groups)), mp_context=ctx) as pool:
            running = {}
            while len(done) < len(groups):
                for group, needs in groups:
                    if (group not in done and group not in running.values()
                            and all(n in done for n in needs)):
                        running[pool.submit(_run_group, group)] = group
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in finished:
                    finish(running.pop(future), future.result())
    return [(group, name, s) for group, _ in groups for name, s in done[group]]
