"""Optional ahead-of-use compilation of the aircraft kernels.

The kernels are written in the subset of Python that numba compiles. numba is a core
dependency, so they normally run compiled (cached on disk); where numba cannot be installed
they run as plain Python, giving the same numbers, only about a thousand times slower.
"""

try:
    import numba
except ImportError:  # pragma: no cover - exercised only without numba
    numba = None
else:
    from .. import _kernel_cache  # noqa: F401  (before any kernel is defined: their cache stamp)

__all__ = ["jit", "COMPILED"]

COMPILED = numba is not None


def jit(func=None, *, nrt=True):
    """Compile ``func`` with numba (nopython, cached) when available, else return it.

    ``error_model="numpy"`` drops the per-division zero checks; inputs are validated before
    they reach a kernel. ``@jit(nrt=False)`` compiles without numba's reference counting: the
    kernel may not create arrays, and its array arguments cost no atomic increments and
    decrements per call (the table look-ups and the build-up, called thousands of times per
    simulated second). numba compiles a kernel that does not choose for itself with the flag of
    its first caller, so whatever such a kernel calls must not create arrays either.
    """
    if func is None:
        return lambda f: jit(f, nrt=nrt)
    if numba is None:  # pragma: no cover
        return func
    options = {} if nrt else {"_nrt": False}
    return numba.njit(cache=True, error_model="numpy", **options)(func)
