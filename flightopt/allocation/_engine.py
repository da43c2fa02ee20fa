"""The ``engine`` keyword of the public allocators: ``"compiled"`` (the default, the numba
kernels of :mod:`flightopt.allocation.compiled`) or ``"numpy"`` (the readable iteration, the
specification the compiled kernels follow iterate for iterate).

:mod:`flightopt.allocation.compiled` (and numba) is imported on the first compiled call, not by
``import flightopt.allocation``; its kernels compile (or load from the disk cache) on first use.
"""

from ..exceptions import InvalidValueError

__all__ = ["ENGINES", "compiled_engine", "compiled_alloc"]

ENGINES = ("compiled", "numpy")
_MODULE = []  # [the module flightopt.allocation.compiled, its drop-in allocation]


def compiled_engine(engine):
    """The module :mod:`flightopt.allocation.compiled` for ``engine="compiled"``, None for
    ``"numpy"``; any other value raises ``InvalidValueError``."""
    if engine == "compiled":
        if not _MODULE:
            from . import compiled
            from .compiled.solvers import _alloc

            _MODULE[:] = compiled, _alloc
        return _MODULE[0]
    if engine == "numpy":
        return None
    raise InvalidValueError(f"engine must be 'compiled' or 'numpy', got {engine!r}")


def compiled_alloc(engine):
    """For ``engine="compiled"`` the one function behind the compiled ``wls_alloc``,
    ``sls_alloc`` and ``mls_alloc``, ``alloc(method, B, v, umin, umax, Wv, Wu, ud, u0, W0, imax,
    trace, gamma=None, gamma0=None)`` (the public functions call it directly: one Python call
    fewer per allocation); None for ``"numpy"``; any other value raises ``InvalidValueError``."""
    if engine == "compiled" and _MODULE:  # (the common case first)
        return _MODULE[1]
    return None if compiled_engine(engine) is None else _MODULE[1]
