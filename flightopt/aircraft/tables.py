"""Ragged, piecewise-linear, end-clamped table look-up (ADMIRE/GAM data, SPEC §2).

A d-dimensional table (d = 1...4) is a tree: one strictly increasing breakpoint list for axis 0,
under each axis-0 breakpoint its own list for axis 1, and so on; each innermost breakpoint holds
one value. Evaluation picks, per node, the bracketing pair of breakpoints (or a single end child
when the argument is at or beyond an end: clamping, never extrapolation), evaluates both children
in the inner axes and blends them linearly. scipy's regular-grid interpolators cannot represent
these grids, because inner breakpoint lists differ from block to block.

All tables of ``aerodata.npz`` and ``engine.npz`` are flattened into one *forest* of nodes, held
in module-level arrays that numba compiles in as constants (passing them as arguments made every
look-up two to three times slower). Node g (a breakpoint of some table on some axis) is stored as

``_NF[2g] = breakpoint``, ``_NF[2g + 1] = value`` (innermost nodes only), and
``_NI[2g], _NI[2g + 1]`` = the range of its children (the next axis's breakpoints);

table t has its axis-0 nodes in ``_ROOTS[3t] ... _ROOTS[3t + 1] - 1`` and ``_ROOTS[3t + 2]``
axes. Interleaving keeps a node's data together in memory.
"""

from enum import IntEnum
from importlib import resources

import numpy as np

from .._validate import as_array
from ..exceptions import ArgumentTypeError, DimensionError
from ._jit import jit

__all__ = ["TABLE_NAMES", "Tab", "cached_lookup_kernel", "lookup_kernel", "new_cache_kernel", "table",
           "table_dim"]


def _flatten(files):
    """Forest arrays and table names from the CSR breakpoint trees of ADMIRE .npz files."""
    bp, lo, hi, val = [], [], [], []
    root_lo, root_hi, dims, names = [], [], [], []
    n = 0
    for data in files:
        for name in (str(s) for s in data["__names__"]):
            levels = [data[f"{name}.bp0"]]
            ptrs = [None]
            while f"{name}.bp{len(levels)}" in data:
                ptrs.append(data[f"{name}.ptr{len(levels)}"])
                levels.append(data[f"{name}.bp{len(levels)}"])
            d = len(levels)
            offsets = np.cumsum([0] + [lv.size for lv in levels]) + n
            names.append(name)
            root_lo.append(offsets[0])
            root_hi.append(offsets[0] + levels[0].size)
            dims.append(d)
            for k, lv in enumerate(levels):
                bp.append(lv)
                if k + 1 < d:
                    lo.append(ptrs[k + 1][:-1] + offsets[k + 1])
                    hi.append(ptrs[k + 1][1:] + offsets[k + 1])
                    val.append(np.zeros(lv.size))
                else:
                    lo.append(np.zeros(lv.size, dtype=np.int64))
                    hi.append(np.zeros(lv.size, dtype=np.int64))
                    val.append(np.asarray(data[f"{name}.val"], dtype=float))
            n = offsets[-1]
    node_f = np.column_stack([np.concatenate(bp), np.concatenate(val)]).astype(float).ravel()
    node_i = np.column_stack([np.concatenate(lo), np.concatenate(hi)]).astype(np.int64).ravel()
    roots = np.column_stack([root_lo, root_hi, dims]).astype(np.int64).ravel()
    return tuple(names), node_f, node_i, roots


def _read(filename):
    with resources.files(__package__).joinpath("data", filename).open("rb") as fh:
        with np.load(fh) as npz:
            return {k: npz[k] for k in npz.files}


TABLE_NAMES, _NF, _NI, _ROOTS = _flatten([_read("aerodata.npz"), _read("engine.npz")])
"""All 198 tables: the aerodynamic tables of ``aerodata.npz`` then thrust01, thrust02, fuel01,
fuel02 of ``engine.npz``."""

Tab = IntEnum("Tab", [(name, i) for i, name in enumerate(TABLE_NAMES)])
"""Table indices by name, usable inside compiled code (``Tab.ctzero``)."""


@jit
def _bracket(lo, hi, x):
    """Index j of the left breakpoint of the interval holding x, or -1-j for a single child j."""
    if hi - lo == 1 or x <= _NF[2 * lo]:
        return -1 - lo
    if x >= _NF[2 * (hi - 1)]:
        return -1 - (hi - 1)
    # the last j in [lo, hi - 1) with breakpoint j <= x, by halving with a trip count set by
    # hi - lo alone and a conditional move, not a branch, per step (no mispredictions)
    a = lo
    n = hi - 1 - lo
    while n > 1:
        half = n >> 1
        a = a + half if _NF[2 * (a + half)] <= x else a
        n -= half
    return a


@jit
def _blend(c, x, f0, f1):
    return f0 + (x - _NF[2 * c]) * (f1 - f0) / (_NF[2 * c + 2] - _NF[2 * c])


# One function per remaining depth (not recursion: numba cannot cache recursive functions).
@jit
def _depth1(lo, hi, x):
    j = _bracket(lo, hi, x)
    if j < 0:
        return _NF[2 * (-1 - j) + 1]
    return _blend(j, x, _NF[2 * j + 1], _NF[2 * j + 3])


@jit
def _depth2(lo, hi, x, y):
    j = _bracket(lo, hi, x)
    c = j if j >= 0 else -1 - j
    f0 = _depth1(_NI[2 * c], _NI[2 * c + 1], y)
    if j < 0:
        return f0
    return _blend(c, x, f0, _depth1(_NI[2 * c + 2], _NI[2 * c + 3], y))


@jit
def _depth3(lo, hi, x, y, z):
    j = _bracket(lo, hi, x)
    c = j if j >= 0 else -1 - j
    f0 = _depth2(_NI[2 * c], _NI[2 * c + 1], y, z)
    if j < 0:
        return f0
    return _blend(c, x, f0, _depth2(_NI[2 * c + 2], _NI[2 * c + 3], y, z))


@jit
def _depth4(lo, hi, x, y, z, w):
    j = _bracket(lo, hi, x)
    c = j if j >= 0 else -1 - j
    f0 = _depth3(_NI[2 * c], _NI[2 * c + 1], y, z, w)
    if j < 0:
        return f0
    return _blend(c, x, f0, _depth3(_NI[2 * c + 2], _NI[2 * c + 3], y, z, w))


@jit
def lookup_kernel(t, x0, x1, x2, x3):
    """Value of table ``t`` (a :data:`Tab` index) at (x0...x3); extra arguments are ignored."""
    lo = _ROOTS[3 * t]
    hi = _ROOTS[3 * t + 1]
    d = _ROOTS[3 * t + 2]
    if d == 1:
        return _depth1(lo, hi, x0)
    if d == 2:
        return _depth2(lo, hi, x0, x1)
    if d == 3:
        return _depth3(lo, hi, x0, x1, x2)
    return _depth4(lo, hi, x0, x1, x2, x3)


CACHE_WAYS = 8
"""Remembered argument tuples per table in a look-up cache (replaced round-robin)."""
_STRIDE = 1 + 5 * CACHE_WAYS
_CACHE_SIZE = len(TABLE_NAMES) * _STRIDE


@jit
def new_cache_kernel():
    """An empty look-up cache for :func:`cached_lookup_kernel`.

    Per table: the number of values stored so far, then :data:`CACHE_WAYS` slots of
    (x0, x1, x2, x3, value). Only the counters need initialising.
    """
    cache = np.empty(_CACHE_SIZE)
    for t in range(len(_ROOTS) // 3):
        cache[t * _STRIDE] = 0.0
    return cache


@jit(nrt=False)
def cached_lookup_kernel(cache, t, x0, x1, x2, x3):
    """:func:`lookup_kernel` memoised in ``cache`` (:func:`new_cache_kernel`; an empty array:
    no cache, one predictable branch, so that the build-up is compiled once for both uses).

    The tables are constant, so a stored value is exact for its arguments: a hit returns the
    same number a look-up would (NaN arguments never hit).
    """
    if cache.size == 0:
        return lookup_kernel(t, x0, x1, x2, x3)
    base = t * _STRIDE
    n = int(cache[base])
    for s in range(min(n, CACHE_WAYS)):
        e = base + 1 + 5 * s
        if cache[e] == x0 and cache[e + 1] == x1 and cache[e + 2] == x2 and cache[e + 3] == x3:
            return cache[e + 4]
    value = lookup_kernel(t, x0, x1, x2, x3)
    e = base + 1 + 5 * (n % CACHE_WAYS)
    cache[e] = x0
    cache[e + 1] = x1
    cache[e + 2] = x2
    cache[e + 3] = x3
    cache[e + 4] = value
    cache[base] = n + 1.0
    return value


@jit
def _lookup_many(t, args):
    out = np.empty(args.shape[0])
    for i in range(args.shape[0]):
        out[i] = lookup_kernel(t, args[i, 0], args[i, 1], args[i, 2], args[i, 3])
    return out


def table_dim(name):
    """Number of axes of table ``name``."""
    return int(_ROOTS[3 * _index(name) + 2])


def _index(name):
    try:
        return TABLE_NAMES.index(name)
    except ValueError:
        raise ArgumentTypeError(f"name: unknown table {name!r}") from None


def table(name, *args):
    """Evaluate table ``name`` at broadcast arguments (one per axis, in axis order).

    Parameters
    ----------
    name : str
        Table name (see ``tables.md`` of the data set), e.g. ``"cnmdea"``.
    *args : array_like
        One array per axis, broadcast together, in the table's units (degrees, Mach, m ...).
        Arguments beyond an end of a breakpoint list are clamped to that end.

    Returns
    -------
    ndarray or float
        Table values, shape of the broadcast arguments.
    """
    t = _index(name)
    d = table_dim(name)
    if len(args) != d:
        raise DimensionError(f"args: table {name!r} has {d} axes, got {len(args)} arguments")
    arrs = np.broadcast_arrays(*[as_array(a, f"args[{i}]") for i, a in enumerate(args)])
    packed = np.zeros((arrs[0].size, 4))
    for i, a in enumerate(arrs):
        packed[:, i] = a.ravel()
    out = _lookup_many(t, packed).reshape(arrs[0].shape)
    return float(out) if out.ndim == 0 else out
