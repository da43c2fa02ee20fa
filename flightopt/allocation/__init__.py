"""Control allocation (thesis ch. 7-10).

The l2 core: :class:`AllocationProblem`, :func:`rate_limited_bounds`, the active-set solvers
:func:`sls_alloc`, :func:`wls_alloc`, :func:`mls_alloc`, the generic :func:`allocate` and
:func:`simulate_allocation` over trajectories with rate limits.
"""

from .mls import mls_alloc
from .problem import AllocationProblem, default_gamma, rate_limited_bounds
from .result import AllocationResult, Status
from .sls import sls_alloc
from .wls import wls_alloc

__all__ = [
    "AllocationProblem", "AllocationResult", "Status", "default_gamma", "rate_limited_bounds",
    "sls_alloc", "wls_alloc", "mls_alloc",
]

from .methods import Method, allocate, get_method, methods, register_method  # noqa: E402
from .simulate import AllocationTrace, saturation_codes, simulate_allocation  # noqa: E402

__all__ += ["Method", "allocate", "get_method", "methods", "register_method",
            "AllocationTrace", "saturation_codes", "simulate_allocation"]

from .cgi import cgi_alloc  # noqa: E402
from .daisy import daisy_chain_alloc  # noqa: E402
from .direct import dir_alloc  # noqa: E402
from .fxp import fxp_alloc  # noqa: E402
from .ip import ip_alloc  # noqa: E402
from .l1 import l1_alloc  # noqa: E402
from .pinv import pinv_alloc, pinv_solution, weighted_pinv  # noqa: E402

__all__ += ["cgi_alloc", "daisy_chain_alloc", "dir_alloc", "fxp_alloc", "ip_alloc", "l1_alloc",
            "pinv_alloc", "pinv_solution", "weighted_pinv"]

from .dynamic import (  # noqa: E402
    DynamicAllocationFilter,
    FilterEigenvalueCheck,
    MergedObjective,
    SteadyStateDistribution,
    dynamic_allocate,
    dynamic_allocation_filter,
    filter_eigenvalue_check,
    merged_objective,
    simulate_dynamic_allocation,
    steady_state_distribution,
)

__all__ += ["DynamicAllocationFilter", "FilterEigenvalueCheck", "MergedObjective",
            "SteadyStateDistribution", "dynamic_allocate", "dynamic_allocation_filter",
            "filter_eigenvalue_check", "merged_objective", "simulate_dynamic_allocation",
            "steady_state_distribution"]

from .attainable import AttainableSet, attainable_set, linear_reach, volume_ratio  # noqa: E402
from .attainable_plot import plot_attainable_set  # noqa: E402  (imports matplotlib lazily)
from .comparison import compare_f18, comparison_markdown  # noqa: E402  (registers "qp")

__all__ += ["AttainableSet", "attainable_set", "linear_reach", "volume_ratio",
            "plot_attainable_set", "compare_f18", "comparison_markdown"]

from .mls_lotstedt import mls_lotstedt_alloc  # noqa: E402  (registers "mls-lotstedt")

__all__ += ["mls_lotstedt_alloc"]
