"""Argument checking shared by the whole package.

Each helper returns a fresh, C-contiguous float64 array or raises an error that names the
argument and the rule it broke.
"""

import numbers

import numpy as np

from .exceptions import ArgumentTypeError, DimensionError, InvalidValueError


def as_array(x, name, *, ndim=None, shape=None, finite=True):
    """Convert ``x`` to a float64 array and check its dimension, shape and finiteness.

    Parameters
    ----------
    x : array_like
        The value.
    name : str
        Argument name used in error messages.
    ndim : int, optional
        Required number of dimensions.
    shape : tuple, optional
        Required shape; ``None`` entries match any size.
    finite : bool
        Reject NaN and inf.
    """
    if isinstance(x, str | bytes) or x is None:
        raise ArgumentTypeError(f"{name} must be a numeric array, got {type(x).__name__}")
    try:
        a = np.array(x, dtype=float, order="C")
    except (TypeError, ValueError) as exc:
        raise ArgumentTypeError(f"{name} must be a numeric array: {exc}") from None
    if ndim is not None and a.ndim != ndim:
        raise DimensionError(f"{name} must be {ndim}-D, got shape {a.shape}")
    if shape is not None:
        if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
            want = "(" + ", ".join("*" if s is None else str(s) for s in shape) + ")"
            raise DimensionError(f"{name} must have shape {want}, got {a.shape}")
    if finite and not np.isfinite(a).all():
        raise InvalidValueError(f"{name} contains NaN or inf")
    return a


def as_vector(x, name, size=None, *, finite=True):
    """A 1-D float array of length ``size``; scalars and (n, 1)/(1, n) arrays are flattened."""
    a = as_array(x, name, finite=finite)
    if a.ndim == 0:
        a = a.reshape(1)
    elif a.ndim == 2 and 1 in a.shape:
        a = a.reshape(-1)
    if a.ndim != 1:
        raise DimensionError(f"{name} must be a vector, got shape {a.shape}")
    if size is not None and a.size != size:
        raise DimensionError(f"{name} must have length {size}, got {a.size}")
    return np.ascontiguousarray(a)


def content_key(x):
    """A key of the value of an argument, for the caches of prepared problems: equal keys mean
    equal dtype, shape and numbers. An array of Python objects (``dtype=object``, from a list
    of Fractions, say) gets a key equal to no other: its bytes are the objects' addresses, and
    an object at a reused address, or one changed in place, may hold another value."""
    if x.__class__ is not np.ndarray:
        x = np.asarray(x)
    if x.dtype.kind not in "biufc":
        return object()
    return x.dtype.str, x.shape, x.tobytes()


def as_working_set(x, name, size=None):
    """A working set: a vector (:func:`as_vector`, float) whose entries are -1, 0 or +1.
    (``np.isin`` would take ~50 µs for a vector of eight.)"""
    W = as_vector(x, name, size)
    if not np.all((W == 0.0) | (np.abs(W) == 1.0)):
        raise InvalidValueError(f"{name} entries must be -1, 0 or +1")
    return W


def as_matrix(x, name, rows=None, cols=None, *, finite=True):
    """A 2-D float array; a 1-D input is taken as one row."""
    a = as_array(x, name, finite=finite)
    if a.ndim == 1:
        a = a.reshape(1, -1)
    if a.ndim != 2:
        raise DimensionError(f"{name} must be a matrix, got shape {a.shape}")
    if (rows is not None and a.shape[0] != rows) or (cols is not None and a.shape[1] != cols):
        want = f"({'*' if rows is None else rows}, {'*' if cols is None else cols})"
        raise DimensionError(f"{name} must have shape {want}, got {a.shape}")
    return np.ascontiguousarray(a)


def weight_matrix(W, name, n):
    """An n-by-n nonsingular weight; ``None`` gives the identity, a vector a diagonal."""
    if W is None:
        return np.eye(n)
    a = as_array(W, name)
    if a.ndim == 0 and n == 1:
        a = a.reshape(1, 1)
    elif a.ndim == 1:
        if a.size != n:
            raise DimensionError(f"{name} given as a diagonal must have length {n}, got {a.size}")
        a = np.diag(a)
    a = as_matrix(a, name, n, n)
    s = np.linalg.svd(a, compute_uv=False)
    if s[-1] <= 1e-12 * max(s[0], 1e-300):
        raise InvalidValueError(f"{name} is singular (condition number {s[0] / max(s[-1], 1e-300):.3g})")
    return a


def plain_number(x):
    """A number as it reads in a message: ``0.5``, ``-2``, never ``np.float64(0.5)``."""
    if isinstance(x, numbers.Integral) and not isinstance(x, bool):
        return str(int(x))
    return repr(float(x))


def positive_int(x, name, *, minimum=1):
    """An integer not below ``minimum``."""
    if isinstance(x, bool) or not isinstance(x, numbers.Integral):
        raise ArgumentTypeError(f"{name} must be an integer, got {type(x).__name__}")
    if x < minimum:
        raise InvalidValueError(f"{name} must be >= {minimum}, got {plain_number(x)}")
    return int(x)


def positive_float(x, name, *, strict=True):
    """A finite float, > 0 (or >= 0 when ``strict`` is false)."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real):
        raise ArgumentTypeError(f"{name} must be a real number, got {type(x).__name__}")
    x = float(x)
    if not np.isfinite(x) or x < 0 or (strict and x == 0):
        raise InvalidValueError(f"{name} must be {'>' if strict else '>='} 0 and finite, got {x}")
    return x


def check_bounds(umin, umax, m, names=("umin", "umax")):
    """Two length-m vectors with umin <= umax elementwise."""
    lo = as_vector(umin, names[0], m)
    hi = as_vector(umax, names[1], lo.size)
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        i = int(bad[0])
        raise InvalidValueError(
            f"{names[0]} > {names[1]} for actuator {i}: {plain_number(lo[i])} > "
            f"{plain_number(hi[i])} (lower bound above upper bound)"
        )
    return lo, hi
