"""Entry kernels of :class:`~.solvers.Solver`: every calling style at the speed of the
contiguous one, and results in arrays the caller keeps.

The solver kernels of :mod:`._kernels` are compiled for C-contiguous float64 vectors and an int8
working set. These entries (one dispatcher each for every method: the solve is the pack's,
``_kernels.packed_solve``) are compiled once each for *read-only, any-layout* float64 vectors (numba
converts every float64 vector -- C or Fortran order, a column slice such as ``V[:, n]``, a
read-only result -- to that type without a copy) and a working set as int8 or float64 (QCAT
and many users keep W as doubles), in two arguments of which a flag picks one (Python gives
any other working set, int64 say, as float64). They copy the inputs into the solver's
contiguous scratch, check them there (sizes, finite values, crossed bounds, W0 in {-1, 0, 1}),
run the solver's kernel and copy u and W into the output arrays the caller passes, so that a
result is never overwritten by a later solve.

Each entry has a second signature for float32 vectors (v, umin, umax and u0 all float32, the
working set as above), so that float32 inputs are read as they are, not copied first (the
kernel widens them as it copies them into the scratch). Python converts only what numba cannot
take (lists, tuples, scalars, other dtypes, float32 mixed with float64), decided by the class,
dtype and dimension of each argument -- never by a failed dispatch.
"""

import numpy as np
from numba import njit, types

from ._kernels import BAD_W0, CAP, CROSSED, KKT, NONFINITE, OPTIMAL, SHAPE, _views, packed_solution, run_checked, unpack
from ._linalg import matrix_view, vector_view

NONFINITE_U = -7  # error code of alloc (besides those of _kernels.run)
PACKED = 16  # start bit: v, umin, umax, u0, W0 (those given) are one array, passed as v
LENGTH_SHIFT = 5  # (with PACKED: start >> LENGTH_SHIFT is the length of the caller's v)
_RO1 = types.Array(types.float64, 1, "A", readonly=True)
_RO1_F4 = types.Array(types.float32, 1, "A", readonly=True)
_W0 = types.Array(types.int8, 1, "A", readonly=True)
_OUT = (types.float64[::1], types.int8[::1])


def solver_signatures():
    """``{kernel: [argument types]}`` of the entry of a :class:`~.solvers.Solver`:
    :func:`solve` for ``Solver.solve`` and ``Solver.solve_next`` both, with float64 vectors
    and with float32 ones (v, umin, umax, u0)."""
    return {solve: [(types.float64[::1], f, f, f, f, _W0, _RO1, types.int64) + _OUT
                    for f in (_RO1, _RO1_F4)]}


def alloc_signatures():
    """``{kernel: [argument types]}`` of :func:`alloc`, with float64 vectors and with float32
    ones (v, umin, umax, u0)."""
    C1, C2 = types.float64[::1], types.float64[:, ::1]
    return {alloc: [(C1, types.int64[::1], C1, C2, f, f, f, f, _W0, _RO1, types.int64) + _OUT
                    + (C2,) for f in (_RO1, _RO1_F4)]}


@njit(cache=True, inline="always", _nrt=False)
def _finish(Z, F, I, W, it, uo, Wo):
    u = packed_solution(F, I)
    for i in range(u.size):
        uo[i], Wo[i] = u[i], W[i]
    Z[2] = 3.0  # a next solve (start bit 3) hot-starts from here on
    return 2 * it[0] + (it[1] == OPTIMAL)


@njit(cache=True, inline="always", _nrt=False)
def _load(v, umin, umax, u0, W0, W0f, start, k, m, S, u, W):
    """Check the inputs (sizes, finite values, bounds not crossed, W0 in {-1, 0, 1}) and copy
    them, in one pass: v, umin, umax into the scratch ``S``, u0 into ``u``, W0 (``W0f`` when
    bit 2 of ``start`` is set: a float working set) into ``W``; with the bit ``PACKED`` all of
    them are the consecutive pieces of ``v`` (one conversion of the caller's lists). Returns (0 or the error code
    of ``_kernels.run``, v, umin, umax as contiguous vectors), ready for
    ``_kernels.run_checked``."""
    has_u0, has_W0, wf = (start & 1) != 0, (start & 2) != 0, (start & 4) != 0
    vs, lo, hi = S[:k], S[k:k + m], S[k + m:k + 2 * m]
    packed, wp = v, -1  # (wp: where a packed W0 starts in packed; W0f keeps its own type)
    if start & PACKED:  # v holds v, umin, umax, then u0 and W0 (float) when given
        n = k + 2 * m
        if (start >> LENGTH_SHIFT) != k or v.size != n + (m if has_u0 else 0) + (
                m if has_W0 else 0):
            return SHAPE, vs, lo, hi
        umin, umax = v[k:k + m], v[k + m:n]
        if has_u0:
            u0 = v[n:n + m]
            n += m
        if has_W0:
            wp = n
        v = v[:k]
    if (v.size != k or umin.size != m or umax.size != m or (has_u0 and u0.size != m)
            or (has_W0 and wp < 0 and (W0f.size if wf else W0.size) != m)):
        return SHAPE, vs, lo, hi
    for i in range(k):
        vs[i] = v[i]
        if not np.isfinite(vs[i]):
            return NONFINITE, vs, lo, hi
    for i in range(m):
        lo[i], hi[i] = umin[i], umax[i]
        if not (np.isfinite(lo[i]) and np.isfinite(hi[i])):
            return NONFINITE, vs, lo, hi
        if lo[i] > hi[i]:
            return CROSSED, vs, lo, hi
        if has_u0:
            u[i] = u0[i]
            if not np.isfinite(u[i]):
                return NONFINITE, vs, lo, hi
        if has_W0:
            w = packed[wp + i] if wp >= 0 else (W0f[i] if wf else W0[i])
            if w != -1 and w != 0 and w != 1:
                return BAD_W0, vs, lo, hi
            W[i] = np.int8(w)
    return 0, vs, lo, hi


@njit(cache=True, inline="always", _nrt=False)
def _scratch(Z, k, m):
    """The float scratch (k + 2 m) at the end of a solver buffer (``solver_buffer(...,
    scratch=k + 2 m)``)."""
    return vector_view(Z, Z.size - (k + 2 * m), k + 2 * m)


@njit(cache=True, _nrt=False)
def solve(Z, v, umin, umax, u0, W0, W0f, start, uo, Wo):
    """``_kernels.run`` on the buffer ``Z`` of a :class:`~.solvers.Solver`
    (``_kernels.solver_buffer``, with k + 2 m floats of scratch) for arguments of any
    layout, the solution copied into ``uo``, ``Wo``. ``start``: bit 0 use ``u0``, bit 1 use
    a working set, bit 2 it is the float ``W0f`` (else the int8 ``W0``), bit 4 (``PACKED``)
    the vectors given are the pieces of ``v`` (:func:`_load`); or 8 alone, the
    next solve (``Solver.solve_next``): hot-started from the solver's last solution and W
    (cold before the first solve; u0, W0, W0f are not read). Returns ``2 iterations +
    optimal`` (optimal: the outcome OPTIMAL of the solve, ``_kernels.SOLVE``, converged and
    the optimality check passed), or the error code (< 0) of ``_kernels.run``: one integer,
    not the output arrays again (the caller holds them; boxing them back is work for
    nothing, if little under ``_nrt=False``)."""
    F, I, W = _views(Z)
    k, m = I[4], I[5]
    if uo.size != m or Wo.size != m:
        return SHAPE
    u = packed_solution(F, I)
    code, vs, lo, hi = _load(v, umin, umax, u0, W0, W0f, start, k, m, _scratch(Z, k, m), u,
                             W)
    if code != 0:
        return code
    mode = np.int64(Z[2]) if start & 8 else start & 3  # (one entry: one compile)
    it = run_checked(F, I, vs, lo, hi, u, W, mode, u, W, matrix_view(F[:0], 0, m))
    if it[0] < 0:
        return it[0]
    return _finish(Z, F, I, W, it, uo, Wo)


@njit(cache=True, _nrt=False)
def alloc(F, I, S, B, v, umin, umax, u0, W0, W0f, start, out, W, trace):
    """One allocation of the drop-in functions (``wls_alloc`` ...) on the packed problem
    ``F``, ``I`` of B: the checks and copies of :func:`solve` (the same ``start`` bits),
    ``_kernels.run``, then u, the multipliers and the residual B u - v into ``out`` (length
    2 m + k, in that order: one array for the three, which the caller splits) and the
    working set into ``W``.

    Returns (iterations or an error code < 0, outcome, phase-1 iterations, attained, gap):
    the error codes of ``_kernels.run``, or NONFINITE_U when the solution is not finite
    (never expected); the outcome of the solve, ``_kernels.SOLVE`` (CAP, OPTIMAL or INACCURATE; at
    OPTIMAL the multipliers are clipped at 0, what is left below is rounding).
    ``attained``: |B u - v| <= 1e-9 (|B| max(|umin|, |umax|) + |v|) in every row, the test
    of ``result.make_result``; ``gap``: the relative gap the optimality check measured
    (``fpar[KKT]``)."""
    k, m = I[4], I[5]
    if out.size != 2 * m + k:
        return SHAPE, CAP, 0, False, 0.0
    u, lam, res = out[:m], out[m:2 * m], out[2 * m:]
    code, vs, lo, hi = _load(v, umin, umax, u0, W0, W0f, start, k, m, S, u, W)
    if code != 0:
        return code, CAP, 0, False, 0.0
    it, conv, it1 = run_checked(F, I, vs, lo, hi, u, W, start & 3, u, W, trace)
    if it < 0:
        return it, CAP, 0, False, 0.0
    packed = unpack(F, I)
    lam_packed = packed[8]
    attained = True
    for i in range(m):
        lam[i] = max(lam_packed[i], 0.0) if conv == OPTIMAL else lam_packed[i]
        if not np.isfinite(u[i]):
            return NONFINITE_U, CAP, 0, False, 0.0
    for a in range(k):
        r, scale = -vs[a], 0.0
        for j in range(m):
            r += B[a, j] * u[j]
            scale += abs(B[a, j]) * max(abs(lo[j]), abs(hi[j]))
        res[a] = r
        attained = attained and abs(r) <= 1e-9 * (scale + abs(vs[a]))
    return it, conv, it1, attained, packed[6][KKT]
