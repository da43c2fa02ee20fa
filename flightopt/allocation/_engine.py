"""The ``engine`` keyword of the public allocators: ``"compiled"`` (the default, the numba
kernels of :mod:`flightopt.allocation.compiled`) or ``"numpy"`` (the readable iteration, the
specification the compiled kernels follow iterate for iterate).

:mod:`flightopt.allocation.compiled` (and numba) is imported on the first compiled call, not by
``import flightopt.allocation``; its kernels compile (or load from the disk cache) on first use.
"""

from ..exceptions import InvalidValueError

__all__ = ["ENGINES", "compiled_engine"]

ENGINES = ("compiled", "numpy")
_MODULE = []


def compiled_engine(engine):
    """The module :mod:`flightopt.allocation.compiled` for ``engine="compiled"``, None for
    ``"numpy"``; any other value raises ``InvalidValueError``."""
    if engine == "compiled":
        if not _MODULE:
            from . import compiled

            _MODULE.append(compiled)
        return _MODULE[0]
    if engine == "numpy":
        return None
    raise InvalidValueError(f"engine must be 'compiled' or 'numpy', got {engine!r}")
