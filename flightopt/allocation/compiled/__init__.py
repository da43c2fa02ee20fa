"""Compiled (numba) allocators: the iterates of :mod:`flightopt.allocation`'s readable WLS,
SLS and MLS active-set solvers (and the heuristics CGI and FXP) at real-time speed.

The kernels are compiled on first use and cached on disk next to the sources (``cache=True``,
stamped with every kernel source: :mod:`flightopt._kernel_cache`), so only the first import
after installation or an edit pays the compile time (see docs/performance.md).
numba is a core dependency of flightopt.
"""

try:
    import numba  # noqa: F401
except ImportError as exc:  # pragma: no cover - exercised only without numba
    from ...exceptions import MissingDependencyError

    raise MissingDependencyError(
        "flightopt.allocation.compiled needs numba (a core dependency): pip install numba") from exc

from ... import _kernel_cache  # noqa: F401  (before any kernel is defined: their cache stamp)
from .heuristics import cgi_alloc, fxp_alloc
from .solvers import (
    BatchResult,
    MlsSolver,
    SlsSolver,
    Solution,
    Solver,
    WlsSolver,
    make_pack,
    mls_alloc,
    mls_alloc_batch,
    sls_alloc,
    sls_alloc_batch,
    wls_alloc,
    wls_alloc_batch,
)
from .trajectory import TRAJECTORY_METHODS, check_options, run_trajectory

__all__ = ["wls_alloc", "sls_alloc", "mls_alloc", "cgi_alloc", "fxp_alloc", "Solver", "WlsSolver",
           "SlsSolver", "MlsSolver", "Solution", "BatchResult", "wls_alloc_batch", "sls_alloc_batch",
           "mls_alloc_batch", "make_pack", "run_trajectory", "check_options",
           "TRAJECTORY_METHODS"]
