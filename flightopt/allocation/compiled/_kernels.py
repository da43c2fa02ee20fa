"""Compiled drivers: one solve of WLS, SLS or MLS from a *packed* problem, the starting point
of §8.3.1, whole trajectories with rate limits and batches.

A packed problem is two flat arrays, ``F`` (float64) and ``I`` (int64), built by
:func:`flightopt.allocation.compiled.solvers.make_pack`, so that a call from Python passes few
arguments. ``I`` starts with a header (:data:`HEADER` entries: method, nk, diag, rank, k, m,
rows of M1, shape of M2, length of c1, imax) and ends with the integer work buffer; ``F`` holds
M1, M2, M3, c1, c2, ud, fpar, the multipliers, the solution of a :class:`~.solvers.Solver` and
the float work buffer, in that order:

===== ======================= ====================== ======================
item  WLS                     SLS                    MLS
===== ======================= ====================== ======================
M1    [sqrt(g) Wv B; Wu]      Wv B                   Wv B diag(w)^-1
M2    G = sqrt(g) Wv B / dw   Wu                     (unused, 1 x 1)
M3    sqrt(g) Wv              Wv                     Wv
c1    Wu ud                   Wu ud                  Wv B ud
c2    dw = diag(Wu)           dw = diag(Wu)          w = abs(diag(Wu))
fpar  [norm(M1), 0, 0,         [norm(M1), norm(Wu),   [norm(M1), norm(Wv B),
      cond, mu, kkt]          tol, cond, mu, kkt]    tol, cond, 1, kkt]
===== ======================= ====================== ======================

``cond`` is cond(Wv B) and ``mu`` sigma_min(Wu)^2 (the check of :mod:`._kkt`); the solve (:func:`_solver`)
writes the measured relative gap of its result to ``kkt`` (NaN when not checked).

``nk = k`` selects the structured WLS kernel for diagonal Wu (:mod:`._wls`), ``diag`` the
structured SLS kernel (:mod:`._sls`); ``rank`` and ``tol`` are those of
``active_set._independent_free_set``.

Compilation units: the solve of one problem is compiled once per *variant* (:func:`variant`:
the method and the kernel a pack's header selects, structured or generic), each a dispatcher of
its own (:data:`SOLVE`, :func:`_solver`) holding only that variant's branch. The kernels called
from Python -- the drop-in ``alloc``, the ``Solver`` entries, the batch and trajectory loops --
are compiled once for every method: they call the solve of a pack through the address of its
compiled function, which the pack carries (:data:`ADDRESS`, :func:`call_solver`), so that none
of them links, optimises and emits the solver's tree of functions again. The first WLS call
thus compiles the WLS kernel of its kind and the thin entry alone (docs/performance.md).
"""

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from ._active_set import (
    bounded_ls,
    carve,
    carve_held,
    carve_outer,
    equality_ls,
    mls_iterations,
    slot,
)
from ._kkt import kkt_tolerance, two_stage_residual, wls_residual
from ._linalg import NO, UPDATE_MIN, YES, matrix_view, svd_rank, vector_view
from ._sls import structured_sls
from ._wls import structured_wls

WLS, SLS, MLS = 0, 1, 2
ANY, STRUCTURED, GENERIC = 0, 1, 2  # kinds of a variant (see variant)
BAD_W0, NONFINITE, CROSSED, SHAPE = -1, -2, -3, -4  # error codes of run
RATE = -6  # error code of trajectory_inputs: rate limits not [min, max] around 0
HEADER = 16
NPAR = 6  # entries of fpar
COND, MU, KKT = 3, 4, 5  # their positions in fpar
CAP, OPTIMAL, INACCURATE = 0, 1, 2  # outcome codes of solve (converged: OPTIMAL or INACCURATE)
IMAX = 10  # position of imax in the header
ADDRESS = 11  # I[11], I[12]: the addresses of the pack's solve, structured and generic


def layout(n1, m, r2, c2, k, lc1, nfw):
    """Offsets of M1, M2, M3, c1, c2, ud, fpar, lam, u, fw in F and the length of F."""
    sizes = (n1 * m, r2 * c2, k * k, lc1, m, m, NPAR, m, m, nfw)
    offsets = [0]
    for size in sizes:
        offsets.append(offsets[-1] + size)
    return offsets


@njit(cache=True, inline="always", _nrt=False)
def unpack(F, I):
    """Views (M1, M2, M3, c1, c2, ud, fpar, ipar, lam, fw, iw) of a packed problem."""
    k, m, n1, r2, c2n, lc1 = I[4], I[5], I[6], I[7], I[8], I[9]
    o1 = n1 * m
    o2 = o1 + r2 * c2n
    o3 = o2 + k * k
    o4 = o3 + lc1
    o5 = o4 + m
    o6 = o5 + m
    o7 = o6 + NPAR
    o8 = o7 + m
    o9 = o8 + m
    return (matrix_view(F, n1, m), matrix_view(vector_view(F, o1, o2 - o1), r2, c2n),
            matrix_view(vector_view(F, o2, k * k), k, k), vector_view(F, o3, lc1),
            vector_view(F, o4, m), vector_view(F, o5, m), vector_view(F, o6, NPAR),
            vector_view(I, 0, 4), vector_view(F, o7, m), vector_view(F, o9, F.size - o9),
            vector_view(I, HEADER, I.size - HEADER))


@njit(cache=True, inline="always", _nrt=False)
def packed_solution(F, I):
    """The solution vector of a :class:`~.solvers.Solver` (between the multipliers and the work)."""
    k, m, n1, r2, c2n, lc1 = I[4], I[5], I[6], I[7], I[8], I[9]
    o8 = n1 * m + r2 * c2n + k * k + lc1 + 3 * m + NPAR
    return vector_view(F, o8, m)


@intrinsic
def cycle_counter(typingctx):
    """The CPU time-stamp counter (``llvm.readcyclecounter``), for per-sample times."""
    def codegen(context, builder, signature, args):
        fn = builder.module.declare_intrinsic("llvm.readcyclecounter",
                                              fnty=ir.FunctionType(ir.IntType(64), []))
        return builder.call(fn, [])
    return types.uint64(), codegen


@njit(cache=True)
def ticks():
    """The time-stamp counter now."""
    return cycle_counter()


@njit(cache=True, inline="always", _nrt=False)
def start_point(umin, umax, u0, W0, has_u0, has_W0, u, W):
    """``active_set.initial_point`` into ``u``, ``W``; returns BAD_W0 for entries not in
    {-1, 0, 1}, else 0."""
    m = umin.size
    for i in range(m):
        if has_W0:
            w = W0[i]
            if w != -1.0 and w != 0.0 and w != 1.0:
                return BAD_W0
            W[i] = np.int8(w)
        else:
            W[i] = 0
        if has_u0:
            u[i] = min(max(u0[i], umin[i]), umax[i])
        else:
            u[i] = 0.5 * (umin[i] + umax[i])
        if W[i] > 0:
            u[i] = umax[i]
        elif W[i] < 0:
            u[i] = umin[i]
        if umin[i] == umax[i] and W[i] == 0:
            W[i] = 1
    return 0


def variant(method, kind=ANY):
    """The code of a compiled solve: ``method`` (WLS, SLS, MLS) and ``kind``, STRUCTURED or
    GENERIC for WLS and SLS (the kernel the pack's header selects), ANY for MLS (one kernel)."""
    return method + 4 * kind


def pack_variant(I):
    """The variant of the pack with header ``I``: its method and the kernel it runs now."""
    method = int(I[0])
    if method == MLS:
        return variant(MLS)
    structured = I[1] > 0 if method == WLS else I[2] != 0
    return variant(method, STRUCTURED if structured else GENERIC)


VARIANT_NAMES = {variant(WLS, STRUCTURED): "wls_structured", variant(WLS, GENERIC): "wls_generic",
                 variant(SLS, STRUCTURED): "sls_structured", variant(SLS, GENERIC): "sls_generic",
                 variant(MLS): "mls"}


def _solver(variant):
    """The solve of one problem for the constant ``variant`` (:func:`variant`), a dispatcher of
    its own compiled for :data:`SOLVER_ARGS` only and called through its address
    (:func:`call_solver`): ``solve(F, I, v, umin, umax, u, W, trace)`` solves the packed
    problem ``F``, ``I`` from the start ``u``, ``W`` (in place); the multipliers go to the
    ``lam`` view of F. The branches of the other methods and kinds are pruned before typing, so
    it compiles the solver kernels of one method and kind only.

    Returns (iterations, outcome, phase-1 iterations): outcome CAP (stopped at the header's
    ``imax``),
    OPTIMAL (converged and the check of :mod:`._kkt` passed) or INACCURATE (converged, the
    check failed); ``fpar[KKT]`` gets the measured gap. ``u`` is clipped to the box.
    """
    method, kind = variant & 3, variant >> 2

    def solve(F, I, v, umin, umax, u, W, trace):
        M1, M2, M3, c1, c2, ud, fpar, ipar, lam, fw, iw = unpack(F, I)
        imax = I[IMAX]
        k, m = M3.shape[0], umin.size
        n = M1.shape[0]
        b, z, lo, hi, fixed = carve_outer(fw, iw, m)
        for i in range(m):
            fixed[i] = umin[i] == umax[i]
        for i in range(k):  # b[:k] = M3 v
            s = 0.0
            for j in range(k):
                s += M3[i, j] * v[j]
            b[i] = s
        tpos = record_start(trace, u)
        if method == WLS:
            for i in range(k, n):
                b[i] = c1[i - k]
            if kind == STRUCTURED:
                it, conv, tpos = structured_wls(M1, b[:n], ipar[1], M2, c2, umin, umax, fpar[0],
                                                u, W, imax, lam, trace, tpos, fw, iw)
            else:
                it, conv, tpos = bounded_ls(M1, b[:n], umin, umax, fixed, fpar[0], u, W, imax,
                                            lam, trace, tpos, fw, iw, NO, NO)
            it1 = it
            fpar[KKT] = wls_gap(M1, b, c2, ipar[1] > 0, fpar, u, umin, umax, conv, fw, iw)
        elif method == SLS:
            mode = np.int64(1 if ipar[2] != 0 else 0)
            it = it1 = np.int64(0)
            fine = NO
            while True:  # both phases (Alg. 8.2): the structured kernel for a diagonal Wu, else
                budget = imax - it  # bounded_ls and equality_ls
                if kind == STRUCTURED:
                    n, conv, n1, tpos = structured_sls(M1, b[:k], M2, c1, c2, ipar[3], fpar[2],
                                                       umin, umax, fixed, fpar[0], fpar[1], u, W,
                                                       budget, lam, trace, tpos, fw, iw, fine)
                else:
                    n1, conv, tpos = bounded_ls(M1, b[:k], umin, umax, fixed, fpar[0], u, W,
                                                budget, lam, trace, tpos, fw, iw, YES, fine)
                    n = n1
                    if conv and budget - n1 >= 1:
                        n2, conv, tpos = equality_ls(M2, c1, M1, ipar[3], fpar[2], umin, umax,
                                                     fixed, fpar[1], u, W, budget - n1, lam,
                                                     trace, tpos, fw, iw, fine)
                        n += n2
                    else:
                        conv = False
                it, it1 = it + n, it1 + n1
                if kind == STRUCTURED:
                    fpar[KKT] = inline_two_stage_gap(M1, b, M2, c1, c2, mode, fpar, u, umin, umax,
                                                     umin, umax, conv, fw, iw, fpar[2])
                else:
                    fpar[KKT] = two_stage_gap(M1, b, M2, c1, c2, mode, fpar, u, umin, umax, umin,
                                              umax, conv, fw, iw, fpar[2])
                if fine or not (conv and fpar[KKT] > kkt_tolerance(fpar[COND]) and imax - it >= 2):
                    break
                fine = YES  # the check rejects the answer: both phases again from there with
                # the per-bound release levels (as sls.sls_alloc)
        else:
            w = c2
            for i in range(k):
                b[i] -= c1[i]
            for i in range(m):
                z[i] = w[i] * (u[i] - ud[i])
                lo[i] = w[i] * (umin[i] - ud[i])
                hi[i] = w[i] * (umax[i] - ud[i])
                fixed[i] = lo[i] == hi[i]
            tol, rank, fine, it = fpar[2], ipar[3], NO, np.int64(0)
            while True:  # once more with the per-bound levels (as mls.mls_alloc) when the
                # multipliers reject the checked answer and the budget allows
                n, conv, tpos = mls_iterations(M1, b[:k], rank, tol, lo, hi, fixed, fpar[0], z,
                                               W, imax - it, lam, ud, w, trace, tpos, fw, iw, fine)
                it += n
                fpar[KKT] = two_stage_gap(M1, b, M2, c1, c2, np.int64(2), fpar, z, lo, hi, umin,
                                          umax, conv, fw, iw, tol)
                if fine or not conv or _accepted(fpar, lam, W, fw, iw, k):
                    break
                conv, fpar[KKT] = False, np.nan
                if imax - it < 1:
                    break
                tol = graded_tolerance(M1, fpar[2])
                cols = carve(fw, iw, m, k)[7]
                for j in range(m):
                    cols[j] = j
                rank, fine = svd_rank(M1, cols, m, tol), YES
            it1 = it
            for i in range(m):
                if conv:  # negative multipliers left are within their rounding, or held
                    lam[i] = max(lam[i], 0.0)
                u[i] = umax[i] if W[i] > 0 else (umin[i] if W[i] < 0 else ud[i] + z[i] / w[i])
                lam[i] *= w[i]
        for i in range(m):
            u[i] = min(max(u[i], umin[i]), umax[i])
        if not conv:
            return it, CAP, it1
        return it, (OPTIMAL if fpar[KKT] <= kkt_tolerance(fpar[COND]) else INACCURATE), it1
    solve.__name__ = solve.__qualname__ = f"solve_{VARIANT_NAMES[variant]}"
    return njit(cache=True, _nrt=False)(solve)


SOLVE = {code: _solver(code) for code in VARIANT_NAMES}
"""``{variant: solve}`` (:func:`_solver`), each compiled on its first use only."""

_C1, _C2, _I1, _B1 = types.float64[::1], types.float64[:, ::1], types.int64[::1], types.int8[::1]
SOLVER_ARGS = (_C1, _I1, _C1, _C1, _C1, _C1, _B1, _C2)
"""The argument types of every :data:`SOLVE` (the one signature each is compiled for)."""
SOLVER_RESULT = types.UniTuple(types.int64, 3)


@intrinsic
def call_solver(typingctx, address, F, I, v, umin, umax, u, W, trace):
    """Call the compiled :data:`SOLVE` at ``address`` (the jitted function itself, numba's
    calling convention) with arguments of exactly :data:`SOLVER_ARGS`: a call through a
    pointer, so the caller links nothing of the solver and its disk cache stays valid (the
    address is data of the pack, of this process)."""
    args = (F, I, v, umin, umax, u, W, trace)
    if not (isinstance(address, types.Integer) and args == SOLVER_ARGS):
        return None

    def codegen(context, builder, signature, llargs):
        argtys = signature.args[1:]
        fnty = context.call_conv.get_function_type(SOLVER_RESULT, argtys)
        fn = builder.inttoptr(llargs[0], fnty.as_pointer())
        status, out = context.call_conv.call_function(builder, fn, SOLVER_RESULT, argtys,
                                                      llargs[1:])
        with cgutils.if_unlikely(builder, status.is_error):
            context.call_conv.return_status_propagate(builder, status)
        return out
    return SOLVER_RESULT(address, *args), codegen


@njit(cache=True, inline="always", _nrt=False)
def packed_solve(F, I, v, umin, umax, u, W, trace):
    """The solve of the pack ``F``, ``I`` (:func:`_solver`): the structured kernel's address
    (``I[ADDRESS]``) when the header selects it (WLS ``nk > 0``, SLS ``diag``), else the
    generic one's (MLS: its one kernel)."""
    address = I[ADDRESS] if I[1] > 0 or I[2] != 0 else I[ADDRESS + 1]
    return call_solver(address, F, I, v, umin, umax, u, W, trace)


@njit(cache=True, inline="always", _nrt=False)
def wls_gap(M1, b, c2, structured, fpar, u, umin, umax, conv, fw, iw):
    """The relative gap of :mod:`._kkt` of the WLS point ``u``, NaN when the run did not
    converge."""
    if not conv:
        return np.nan
    m = umin.size
    k = M1.shape[0] - m
    _, r, _, _, _, g, _, _, _, _ = carve(fw, iw, m, k)
    return wls_residual(M1, b, k, c2, structured, u, umin, umax, fpar[MU], fpar[0], r, g)


@njit(cache=True, _nrt=False)
def graded_tolerance(A, tol):
    """``mls.graded_tolerance``: ``tol`` times the ratio of the smallest to the largest nonzero
    column norm of A."""
    lo, hi = np.inf, 0.0
    for j in range(A.shape[1]):
        s = 0.0
        for a in range(A.shape[0]):
            s += A[a, j] * A[a, j]
        if s > 0.0:
            lo, hi = min(lo, np.sqrt(s)), max(hi, np.sqrt(s))
    return tol * (lo / hi) if hi > 0.0 else tol


@njit(cache=True, _nrt=False)
def _accepted(fpar, lam, W, fw, iw, k):
    """``mls._accepted``: the check passed and no multiplier of an unheld bound is below its
    rounding level (:func:`._active_set.carve_held`)."""
    if not fpar[KKT] <= kkt_tolerance(fpar[COND]):
        return False
    noise, held = carve_held(fw, iw, W.size, k)
    for j in range(W.size):
        if W[j] != 0 and held[j] == 0 and lam[j] < -noise[j]:
            return False
    return True


@njit(cache=True, _nrt=False)
def two_stage_gap(M1, b, M2, c1, c2, mode, fpar, u, lo, hi, umin, umax, conv, fw, iw, tol):
    """:func:`inline_two_stage_gap` as a call, for the generic SLS and the MLS solves, which
    share its one compilation (an inlined copy is typed and optimised anew in each solve: about
    15 s of compile); the structured SLS solve inlines it (there a call costs about 7 % of an
    F-18 sample, in the MLS solve nothing measurable)."""
    return inline_two_stage_gap(M1, b, M2, c1, c2, mode, fpar, u, lo, hi, umin, umax, conv, fw,
                                iw, tol)


@njit(cache=True, inline="always", _nrt=False)
def inline_two_stage_gap(M1, b, M2, c1, c2, mode, fpar, u, lo, hi, umin, umax, conv, fw, iw,
                         tol):
    """The relative gap of :mod:`._kkt` of SLS (``mode`` 0 generic, 1 diagonal Wu) or MLS
    (``mode`` 2: ``u`` are the variables z in their box [lo, hi]); [umin, umax] is always the
    box of the actuators, whose scale makes the gap relative; ``tol`` the rank tolerance of
    stage 2's multipliers; the solver's multiplier of stage 2 in the ``nu`` of :func:`carve`.
    NaN when the run did not converge."""
    if not conv:
        return np.nan
    m = lo.size
    k = M1.shape[0]
    y, r, x, nu, p, g, _, cols, _, flag = carve(fw, iw, m, k)
    su = 0.0
    for j in range(m):
        su = max(su, max(abs(umin[j]), abs(umax[j])))
    if mode == 2:  # in u, not z: ||Wv B||_F (fpar[1] of an MLS pack) and ||Wu||_F = ||w||
        nw = 0.0
        for j in range(m):
            nw += c2[j] * c2[j]
        unit1, unit2 = fpar[1] * su, np.sqrt(nw) * su
    else:
        unit1, unit2 = fpar[0] * su, fpar[1] * su  # ||Wv B||_F, ||Wu||_F
    return two_stage_residual(M1, b[:k], M2, c1, c2, mode, u, lo, hi, fpar[MU], tol, unit1,
                              unit2, r, p, g, x, y, nu, cols, flag,
                              fw, iw)


@njit(cache=True, inline="always", _nrt=False)
def record_start(trace, u):
    """Record the start point (if ``trace`` has rows); the position of the next record. (An
    int64, not the literal 1: a literal would make every solver kernel it is passed to compile
    once for it and again for the int64 it returns.)"""
    if trace.shape[0] > 0:
        for j in range(u.size):
            trace[0, j] = u[j]
    return np.int64(1)


@njit(cache=True, inline="always", _nrt=False)
def run(F, I, v, umin, umax, u0, W0, start, u, W, trace):
    """Input checks, :func:`start_point` and the solve (:func:`packed_solve`) of the packed
    problem ``F``, ``I``: one call per allocation from Python.
    ``start``: bit 0 use ``u0``, bit 1 use ``W0``.

    Returns (iterations, outcome, phase-1 iterations) of the solve; iterations is an error
    code < 0 for non-finite input, crossed bounds or a bad W0 (the caller then names the
    argument). The multipliers are left in the ``lam`` view of F."""
    has_u0, has_W0 = (start & 1) != 0, (start & 2) != 0
    k, m = I[4], I[5]
    if (v.size != k or umin.size != m or umax.size != m or u.size != m or W.size != m
            or (has_u0 and u0.size != m) or (has_W0 and W0.size != m)):
        return SHAPE, CAP, 0
    for i in range(umin.size):
        if not (np.isfinite(umin[i]) and np.isfinite(umax[i])) or (has_u0 and not np.isfinite(u0[i])):
            return NONFINITE, CAP, 0
        if umin[i] > umax[i]:
            return CROSSED, CAP, 0
    for i in range(v.size):
        if not np.isfinite(v[i]):
            return NONFINITE, CAP, 0
    return run_checked(F, I, v, umin, umax, u0, W0, start, u, W, trace)


@njit(cache=True, inline="always", _nrt=False)
def run_checked(F, I, v, umin, umax, u0, W0, start, u, W, trace):
    """:func:`run` for inputs its caller has checked (sizes, finite values, bounds not
    crossed): :func:`start_point` and the solve."""
    if start_point(umin, umax, u0, W0, (start & 1) != 0, (start & 2) != 0, u, W) != 0:
        return BAD_W0, CAP, 0
    return packed_solve(F, I, v, umin, umax, u, W, trace)


def solver_buffer(F, I, m, scratch=0):
    """One float64 buffer ``Z`` holding a packed problem for :class:`~.solvers.Solver`: a
    4-entry header (lengths of F and I, the start mode of a next solve, ``Solver.solve_next``), F, the bits of I,
    the working set W (int8) and ``scratch`` floats of work at the end, so that a call passes
    one array for all of them.

    Returns ``(Z, F, I, W)``, the last three views of ``Z``."""
    nw = -(-m // 8)
    Z = np.zeros(4 + F.size + I.size + nw + scratch)
    Z[0], Z[1] = F.size, I.size
    Fz, Iz, Wz = Z[4:4 + F.size], Z[4 + F.size:4 + F.size + I.size].view(np.int64), \
        Z[4 + F.size + I.size:].view(np.int8)[:m]
    Fz[:], Iz[:] = F, I
    return Z, Fz, Iz, Wz


@njit(cache=True, inline="always", _nrt=False)
def _views(Z):
    nF, nI = np.int64(Z[0]), np.int64(Z[1])
    I = Z[4 + nF:4 + nF + nI].view(np.int64)
    return Z[4:4 + nF], I, Z[4 + nF + nI:].view(np.int8)[:I[5]]



@njit(cache=True, _nrt=False, nogil=True)
def batch(F, I, V, Umin, Umax, U0, W0, start, n0, n1, U, Ws, iters, conv, fs, ws):
    """Independent problems, one per *column* n0 <= n < n1 of V (k x N) and of Umin, Umax, U0,
    W0 (m x N, or m x 1 when shared by all); the answers go to the columns of U, Ws (m x N),
    iters and conv (N).

    ``fs`` (float, >= k + 3 m) and ``ws`` (int8, >= m) are scratch for one problem's contiguous
    vectors, so the caller passes its arrays without transposing them. The inputs are checked
    here, column by column, as by :func:`run`: returns ``(0, 0)``, or ``(code, n)`` for the
    first column n with non-finite values, crossed bounds or a bad W0 (the caller then names
    the argument). Each column then goes to :func:`run`. Runs without the GIL:
    threads with their own copy of the pack ``F``, ``I`` and scratch may solve disjoint column
    ranges at the same time."""
    fw, iw = unpack(F, I)[9:]
    k = V.shape[0]
    m = U.shape[0]
    v, lo, hi, u = fs[:k], fs[k:k + m], fs[k + m:k + 2 * m], fs[k + 2 * m:k + 3 * m]
    W = ws[:m]
    has_W0 = (start & 2) != 0
    trace = matrix_view(fw[:0], 0, m)
    for n in range(n0, n1):
        for a in range(k):
            v[a] = V[a, n]
            if not np.isfinite(v[a]):
                return NONFINITE, n
        for i in range(m):
            lo[i] = Umin[i, min(n, Umin.shape[1] - 1)]
            hi[i] = Umax[i, min(n, Umax.shape[1] - 1)]
            u[i] = U0[i, min(n, U0.shape[1] - 1)]
            if not (np.isfinite(lo[i]) and np.isfinite(hi[i]) and np.isfinite(u[i])):
                return NONFINITE, n
            if lo[i] > hi[i]:
                return CROSSED, n
        if has_W0:
            for i in range(m):
                w = W0[i, min(n, W0.shape[1] - 1)]
                if w != -1.0 and w != 0.0 and w != 1.0:
                    return BAD_W0, n
                W[i] = np.int8(w)
        if m >= UPDATE_MIN:  # updated Gram factors carry the history of earlier solves: start
            for s in range(2):  # them afresh, so that answers do not depend on the split into
                slot(fw, iw, s)[3][0] = -1  # column ranges (thread count)
        iters[n], outcome, _ = run(F, I, v, lo, hi, u, W, start, u, W, trace)
        conv[n] = outcome == OPTIMAL
        for i in range(m):
            U[i, n], Ws[i, n] = u[i], W[i]
    return 0, 0


@njit(cache=True, inline="always", _nrt=False)
def rate_limited_box(pmin, pmax, u_prev, rmin, rmax, T, lo, hi):
    """``problem.rate_limited_bounds`` into ``lo``, ``hi``."""
    for i in range(pmin.size):
        lo[i] = max(pmin[i], u_prev[i] + T * rmin[i])
        hi[i] = min(pmax[i], u_prev[i] + T * rmax[i])
        if lo[i] > hi[i]:
            snap = lo[i] if u_prev[i] > pmax[i] else hi[i]
            lo[i] = snap
            hi[i] = snap


@njit(cache=True, _nrt=False)
def scaled_norm(x):
    """||x||_2 without the under- or overflow of its squares (``problem.magnitude``)."""
    a = 0.0
    for i in range(x.size):
        a = max(a, abs(x[i]))
    if a == 0.0 or not np.isfinite(a):
        return a
    s = 0.0
    for i in range(x.size):
        s += (x[i] / a) ** 2
    return a * np.sqrt(s)


@njit(cache=True, inline="always", _nrt=False)
def quick_norm(x):
    """||x||_2 from the plain sum of squares when that neither under- nor overflows, else
    :func:`scaled_norm` (the same value to rounding, half the work)."""
    s = 0.0
    for i in range(x.size):
        s += x[i] * x[i]
    if 1e-280 < s < 1e280:
        return np.sqrt(s)
    return scaled_norm(x)


@njit(cache=True, _nrt=False)
def trajectory_inputs(Wv, V, plim, rlim, has_rlim, m, v, y, out):
    """The checks of ``simulate.trajectory_inputs`` on the values (the caller checked the
    shapes): 0, or NONFINITE / CROSSED / RATE for the first bad entry of V, plim or rlim (the
    caller then names it). ``out`` gets max(|plim|) and the least nonzero and the largest
    ||Wv v_n|| over the samples (the magnitudes ``AllocationProblem`` refuses outside
    ``SCALE_RANGE``); ``v``, ``y`` (length k) are work."""
    su = 0.0
    for i in range(m):
        lo, hi = plim[i, 0], plim[i, 1]
        if not (np.isfinite(lo) and np.isfinite(hi)):
            return NONFINITE
        if lo > hi:
            return CROSSED
        su = max(su, max(abs(lo), abs(hi)))
        if has_rlim:
            if not (np.isfinite(rlim[i, 0]) and np.isfinite(rlim[i, 1])):
                return NONFINITE
            if rlim[i, 0] > rlim[i, 1] or rlim[i, 0] > 0.0 or rlim[i, 1] < 0.0:
                return RATE
    k = v.size
    vmin, vmax = np.inf, 0.0
    for n in range(V.shape[1]):
        for a in range(k):
            v[a] = V[a, n]
            if not np.isfinite(v[a]):
                return NONFINITE
        for a in range(k):
            s = 0.0
            for b in range(k):
                s += Wv[a, b] * v[b]
            y[a] = s
        mag = quick_norm(y)
        if mag > 0.0:
            vmin = min(vmin, mag)
        vmax = max(vmax, mag)
    out[0], out[1], out[2] = su, vmin, vmax
    return 0


def trajectory_scratch(m, k):
    """Lengths of the float and int8 scratch of :func:`trajectory` for k x m: (floats, ints)."""
    return 8 * m + 2 * k + 3, 2 * m


@njit(cache=True, _nrt=False)
def trajectory(F, I, B, Wv, V, plim, rlim, T, flags, spt, U, Lo, Hi, Ws, sat, iters, conv, err,
               times, u_init, W_init, fs, ws):
    """The loop of ``simulate.simulate_allocation`` on the pack ``F``, ``I`` of B (k x m)
    and Wv: the input checks of :func:`trajectory_inputs`, then the state before the first
    sample, and one solve per column n of V (k x N) in the box of eq. (7.7) (bit 0 of
    ``flags``: with the rate limits ``rlim`` and the sample time ``T``) from the state (bit 1:
    hot-started from it), which it updates.

    ``u_init``, ``W_init`` (m) are the state before the first sample: the caller's when bit 2
    is clear, else written here, from the first sample solved in the position limits. Column
    n of U, Lo, Hi, Ws and sat (m x N) and entry n of iters, conv, err (||B u - v_n||) and
    times (``spt`` times the time-stamp counter ticks of the start point and the solve) get
    sample n; ``fs``, ``ws`` (lengths :func:`trajectory_scratch`) are work.

    Returns (code, su, vmin, vmax): the code of :func:`trajectory_inputs` (0: the loop ran)
    and the magnitudes it measured, max(|plim|) and the least nonzero and the largest
    ||Wv v_n|| (the caller refuses them outside ``SCALE_RANGE``)."""
    k, m = I[4], I[5]
    has_rlim, hot, first = (flags & 1) != 0, (flags & 2) != 0, (flags & 4) != 0
    pmin, pmax, rmin, rmax = fs[:m], fs[m:2 * m], fs[2 * m:3 * m], fs[3 * m:4 * m]
    lo, hi, u, u_prev = fs[4 * m:5 * m], fs[5 * m:6 * m], fs[6 * m:7 * m], fs[7 * m:8 * m]
    v, y, out = fs[8 * m:8 * m + k], fs[8 * m + k:8 * m + 2 * k], fs[8 * m + 2 * k:]
    W, W_prev = ws[:m], ws[m:2 * m]
    code = trajectory_inputs(Wv, V, plim, rlim, has_rlim, m, v, y, out)
    if code != 0:
        return code, 0.0, 0.0, 0.0
    for i in range(m):
        pmin[i], pmax[i] = plim[i, 0], plim[i, 1]
        if has_rlim:
            rmin[i], rmax[i] = rlim[i, 0], rlim[i, 1]
    trace = matrix_view(F[:0], 0, m)
    if first:
        for a in range(k):
            v[a] = V[a, 0]
        start_point(pmin, pmax, u, W, NO, NO, u_init, W_init)
        packed_solve(F, I, v, pmin, pmax, u_init, W_init, trace)
    for i in range(m):
        u_prev[i], W_prev[i] = u_init[i], W_init[i]
    for n in range(V.shape[1]):
        for a in range(k):
            v[a] = V[a, n]
        if has_rlim:
            rate_limited_box(pmin, pmax, u_prev, rmin, rmax, T, lo, hi)
        else:
            for i in range(m):
                lo[i], hi[i] = pmin[i], pmax[i]
        t0 = cycle_counter()
        start_point(lo, hi, u_prev, W_prev, hot, hot, u, W)
        iters[n], outcome, _ = packed_solve(F, I, v, lo, hi, u, W, trace)
        conv[n] = outcome == OPTIMAL
        times[n] = np.float64(cycle_counter() - t0) * spt
        for i in range(m):
            ui, li, hi_ = u[i], lo[i], hi[i]
            if ui == li and li == pmin[i]:  # (a position limit before a rate limit)
                c = -1
            elif ui == hi_ and hi_ == pmax[i]:
                c = 1
            elif ui == li:
                c = -2
            elif ui == hi_:
                c = 2
            else:
                c = 0
            sat[i, n] = c
            U[i, n], Ws[i, n], Lo[i, n], Hi[i, n] = ui, W[i], li, hi_
            u_prev[i], W_prev[i] = ui, W[i]
        e2 = 0.0
        for a in range(k):
            r = -v[a]
            for j in range(m):
                r += B[a, j] * u[j]
            e2 += r * r
        err[n] = np.sqrt(e2)
    return 0, out[0], out[1], out[2]
