"""The method registry behind :func:`allocate` and :func:`simulate_allocation`."""

from collections.abc import Callable
from dataclasses import dataclass

from ..exceptions import InvalidValueError
from .mls import mls_alloc
from .problem import AllocationProblem
from .sls import sls_alloc
from .wls import wls_alloc

__all__ = ["Method", "register_method", "methods", "get_method", "allocate"]


@dataclass(frozen=True)
class Method:
    """An allocation method.

    Attributes
    ----------
    name : str
    solve : callable
        ``solve(problem, u0=None, W0=None, **options) -> AllocationResult``.
    warm_start : bool
        Whether the method uses ``u0``/``W0`` (active-set methods).
    description : str
    position_box : bool
        Whether the method allocates against the position limits and is then clipped to the
        rate-limited box (QCAT's ``dir_sim`` semantics for direct allocation):
        :func:`simulate_allocation` then passes ``position_box=(pmin, pmax)``.
    engines : bool
        Whether ``solve`` takes the ``engine`` keyword (``"compiled"``, the default, or
        ``"numpy"``), which :func:`simulate_allocation` passes on.
    """

    name: str
    solve: Callable
    warm_start: bool
    description: str
    position_box: bool = False
    engines: bool = False


_METHODS: dict[str, Method] = {}


def register_method(name, solve, *, warm_start, description, position_box=False, engines=False):
    """Make ``solve`` available as ``allocate(problem, method=name)``."""
    _METHODS[name] = Method(name, solve, warm_start, description, position_box, engines)


def methods():
    """Names of the registered methods."""
    return sorted(_METHODS)


def get_method(name):
    """The :class:`Method` registered as ``name``; ``ValueError`` listing the known ones."""
    try:
        return _METHODS[name]
    except (KeyError, TypeError):
        raise InvalidValueError(f"unknown allocation method {name!r}; known: {', '.join(methods())}") from None


def allocate(problem, method="wls", **options):
    """Solve an :class:`AllocationProblem` with the method named ``method``.

    Parameters
    ----------
    problem : AllocationProblem
    method : str
        One of :func:`methods` (``"wls"``, ``"sls"``, ``"mls"``, ...).
    **options
        Passed to the method (``u0``, ``W0``, ``imax``, ``gamma``, ``trace`` ...; ``engine``
        for the methods with compiled kernels: wls, sls, mls, cgi, fxp).

    Returns
    -------
    AllocationResult
    """
    if not isinstance(problem, AllocationProblem):
        raise TypeError(f"problem must be an AllocationProblem, got {type(problem).__name__}")
    return get_method(method).solve(problem, **options)


def _l2(func):
    def solve(p, **options):
        return func(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, **options)
    return solve


register_method("wls", _l2(wls_alloc), warm_start=True, engines=True,
                description="weighted least squares, active set (Alg. 8.3)")
register_method("sls", _l2(sls_alloc), warm_start=True, engines=True,
                description="sequential least squares, active set (Alg. 8.2)")
register_method("mls", _l2(mls_alloc), warm_start=True, engines=True,
                description="minimal least squares, Lötstedt (diagonal Wu)")
