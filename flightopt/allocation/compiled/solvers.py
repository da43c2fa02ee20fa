"""Python entry points of the compiled allocators.

Three levels, all giving the iterates of the readable implementation:

* :func:`wls_alloc`, :func:`sls_alloc`, :func:`mls_alloc` -- the signatures and
  :class:`~flightopt.allocation.AllocationResult` of the reference functions, same validation.
* :class:`WlsSolver`, :class:`SlsSolver`, :class:`MlsSolver` -- B and the weights fixed once, a
  :meth:`Solver.solve` (or :meth:`Solver.solve_next`, hot-started from the previous solution)
  call per sample with little Python between the caller and the kernel.
* :func:`wls_alloc_batch` (and SLS/MLS twins) -- many independent problems in one call.
"""

import os
import queue
import sys
import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
from numba import types

from ..._validate import (
    as_array,
    as_matrix,
    as_vector,
    as_working_set,
    check_bounds,
    content_key,
    positive_float,
    positive_int,
)
from ...exceptions import ArgumentTypeError, DimensionError, InvalidValueError
from .. import kkt
from ..problem import AllocationProblem, iteration_cap, problem_gamma
from ..result import AllocationResult, Status
from . import _entry, _kernels, _sequences, _update
from ._active_set import new_work
from ._linalg import RANK_TOL
from ._notice import announce

__all__ = ["wls_alloc", "sls_alloc", "mls_alloc", "Solver", "WlsSolver", "SlsSolver",
           "MlsSolver", "Solution", "BatchResult", "wls_alloc_batch", "sls_alloc_batch",
           "mls_alloc_batch", "make_pack"]

_update_kernel = _update.update
_ND, _F8, _F4, _I8 = np.ndarray, np.dtype(np.float64), np.dtype(np.float32), np.dtype(np.int8)
_C1 = types.float64[::1]
_RO1, _RO2 = (types.Array(types.float64, n, "A", readonly=True) for n in (1, 2))
_new, _empty, _refs = tuple.__new__, np.empty, sys.getrefcount
_NO_W, _NO_F = np.zeros(0, np.int8), np.zeros(0)  # the W0 arguments not given (not read)
_NO_F4 = np.zeros(0, np.float32)  # (u0 not given, for the float32 entries)
_PACKED, _LENGTH_SHIFT = _entry.PACKED, _entry.LENGTH_SHIFT
_SEQUENCES = (list, tuple)  # (what _packed joins; `in` a tuple compares by identity first)
_REAL_KINDS = frozenset("fiub")  # dtypes whose astype(float64) is the value (as as_vector's)
_object_new, _object_setattr = object.__new__, object.__setattr__
_READY = set()  # the kernels compiled (or loaded) and frozen in this process (see _ready)
_CODES = {"wls": _kernels.WLS, "sls": _kernels.SLS, "mls": _kernels.MLS}
_OPTIMAL = Status.OPTIMAL
_KERNEL_OPTIMAL, _COND_REPORT = _kernels.OPTIMAL, kkt.COND_REPORT
_DIAG_MARGIN = 1e-5  # structured WLS steps only when sigma_min(A_F)/sigma_max(A_F) >> 1e-10


def _rank_data(C):
    tol = RANK_TOL * np.linalg.norm(C)  # = active_set.rank_tolerance
    return tol, int(np.linalg.matrix_rank(C, tol=tol)) if C.size else 0  # (k = 0: nothing)


def make_pack(method, B, Wv, Wu, ud, gamma=None, imax=100):
    """The packed problem ``(F, I)`` for the kernels (see :mod:`._kernels`), with fresh work
    buffers.

    Parameters
    ----------
    method : {"wls", "sls", "mls"}
    B : ndarray, shape (k, m)
    Wv : ndarray, shape (k, k)
    Wu : ndarray, shape (m, m)
    ud : ndarray, shape (m,)
    gamma : float
        WLS weight (required for ``"wls"``).
    imax : int
        Iteration cap stored in the header.

    Returns
    -------
    F : ndarray of float64
    I : ndarray of int64
        Its header holds the addresses of this process's compiled solves
        (:func:`solver_address`): a pack is for the kernels of the process that made it, not
        for pickling.
    """
    k, m = B.shape
    dw = np.diag(Wu).copy()
    diagonal = bool(np.array_equal(Wu, np.diag(dw)))
    if method == "mls" and not diagonal:
        raise InvalidValueError("mls_alloc requires a diagonal Wu (Lötstedt's change of variables)")
    if k == 0:  # no demand: every method projects ud onto the box in the Wu-norm, as WLS does
        method, gamma = "wls", 1.0
    ipar = np.zeros(4, np.int64)
    fpar = np.zeros(_kernels.NPAR)
    fpar[_kernels.COND] = kkt.condition(Wv @ B)  # for the check of ._kkt
    fpar[_kernels.MU] = 1.0 if method == "mls" else kkt.weight_floor(Wu)  # (MLS: ||z||^2 / 2)
    ipar[0] = _CODES[method]
    if method == "wls":
        sWv = np.sqrt(gamma) * Wv
        A1 = sWv @ B
        M1 = np.vstack([A1, Wu])
        fpar[0] = np.linalg.norm(M1)
        if diagonal and np.abs(dw).min() > _DIAG_MARGIN * fpar[0]:
            ipar[1] = k
            M2 = A1 / dw
        else:  # (k x m all the same: Solver.update may switch to the structured kernel)
            M2 = np.zeros((k, m))
        M3, c1, c2 = sWv, Wu @ ud, dw
    elif method == "sls":
        M1 = Wv @ B
        M2, M3, c1, c2 = Wu, Wv, Wu @ ud, dw
        fpar[0], fpar[1] = np.linalg.norm(M1), np.linalg.norm(Wu)
        fpar[2], ipar[3] = _rank_data(M1)
        ipar[2] = diagonal
    else:
        w = np.abs(dw)
        M1 = Wv @ B / w
        M2, M3, c1, c2 = np.zeros((1, 1)), Wv, Wv @ (B @ ud), w
        fpar[0], fpar[1] = np.linalg.norm(M1), np.linalg.norm(Wv @ B)
        fpar[2], ipar[3] = _rank_data(M1)
    fw, iw = new_work(max(M1.shape[0], m), m, k)
    offsets = _kernels.layout(M1.shape[0], m, M2.shape[0], M2.shape[1], k, c1.size, fw.size)
    F = np.empty(offsets[-1])
    for a, lo, hi in zip((M1, M2, M3, c1, c2, ud, fpar, np.zeros(m), np.zeros(m), fw), offsets,
                         offsets[1:]):
        F[lo:hi] = np.ravel(a)
    I = np.zeros(_kernels.HEADER + iw.size, np.int64)
    I[:4] = ipar
    I[4:10] = k, m, M1.shape[0], M2.shape[0], M2.shape[1], c1.size
    I[_kernels.IMAX] = imax
    I[_kernels.HEADER:] = iw
    I[_kernels.ADDRESS:_kernels.ADDRESS + 2] = solver_address(_kernels.pack_variant(I))
    return F, I


def _packed_view(F, I, item):
    """The view of F holding item 7 (the multipliers) or 8 (the solution of a Solver)."""
    k, m, n1, r2, c2, lc1 = I[4:10]
    offsets = _kernels.layout(n1, m, r2, c2, k, lc1, 0)
    return F[offsets[item]:offsets[item + 1]]


def _gamma(prob, gamma, gamma0):
    return problem_gamma(prob, gamma, gamma0)


_PACKS = OrderedDict()  # prepared problems of the drop-in functions, least recently used first
_PACKS_MAX = 16
_PACKS_LOCK = threading.Lock()  # one kernel call on a pack at a time
_LAST = [None, None]  # the key and the _Pack of the last call (the common loop: one B)
_ALLOC = []  # the callables of _entry.alloc, float64 and float32 (see _entry_points)
_PACK = []  # the callable of _sequences.pack (see _packed)
_ADDRESSES = {}  # {variant: the address of its compiled _kernels.SOLVE} (see solver_address)


class _Pack(NamedTuple):
    """A prepared problem of the drop-in functions: the validated B and weights (``prob``, with
    placeholder v and box), gamma, the pack the kernel runs on, a pristine copy of it (batches
    start from copies of that, so that their answers do not depend on earlier calls), scratch
    and an empty trace."""

    prob: AllocationProblem
    gamma: float | None
    F: np.ndarray
    I: np.ndarray
    F0: np.ndarray
    I0: np.ndarray
    S: np.ndarray
    no_trace: np.ndarray
    cond: float
    """cond(Wv B) of the optimality check (``fpar[COND]``, fixed for a pack)."""
    k: int
    m: int


def problem_key(method, B, Wv, Wu, ud, *more):
    """The key of a prepared problem in :func:`cached`: ``method``, B, Wv, Wu, ud by content,
    then ``more`` (the options that fix it, each with its class)."""
    return (method, (B.shape, B.tobytes()) if B.__class__ is _ND and B.dtype is _F8
            else content_key(B), None if Wv is None else content_key(Wv),
            None if Wu is None else content_key(Wu), None if ud is None else content_key(ud),
            *more)


def cached(key, build):
    """The prepared problem of ``key`` (:func:`problem_key`), ``build()`` the first time and
    then kept (the last one compared first, without hashing; the least recently used of more
    than 16 dropped), so that a loop over samples does not validate and prepare B and the
    weights again. The caller holds ``_PACKS_LOCK``."""
    if key == _LAST[0]:
        return _LAST[1]
    hit = _PACKS.get(key)
    if hit is None:
        hit = _PACKS[key] = build()
        if len(_PACKS) > _PACKS_MAX:
            _PACKS.popitem(last=False)
    else:
        _PACKS.move_to_end(key)
    _LAST[:] = key, hit
    return hit


def _prepared(method, B, Wv, Wu, ud, gamma, gamma0, imax):
    """The :class:`_Pack` of (method, B, Wv, Wu, ud, gamma, gamma0, imax) (:func:`cached`;
    built with the full validation of :class:`~flightopt.allocation.AllocationProblem`, eq.
    (8.5) and the packing). The caller holds ``_PACKS_LOCK``."""
    # (problem_key written out: a call more costs 0.25 µs, 4 % of a drop-in call)
    key = (method, (B.shape, B.tobytes()) if B.__class__ is _ND and B.dtype is _F8
           else content_key(B), None if Wv is None else content_key(Wv),
           None if Wu is None else content_key(Wu), None if ud is None else content_key(ud),
           gamma.__class__, gamma, gamma0.__class__, gamma0, imax)
    if key == _LAST[0]:  # (before making the closure for a miss)
        return _LAST[1]
    if ud is None:
        return cached(key, lambda: _pack(method, B, Wv, Wu, None, gamma, gamma0, imax))
    # a new ud (dynamic allocation's, Lemma 9.1, every sample) derives from the pack of ud = 0
    return cached(key, lambda: _with_ud(_prepared(method, B, Wv, Wu, None, gamma, gamma0,
                                                   imax), ud))


def _with_ud(base, ud):
    """The :class:`_Pack` of ``base`` (made with ud = 0) for the desired control ``ud``,
    checked as :class:`~flightopt.allocation.AllocationProblem` checks it: copies of its
    pristine arrays with c1 and ud, the only entries of :func:`make_pack` that ud changes,
    computed as it computes them (the same bits as a pack made with ud)."""
    prob = base.prob.with_desired(ud)
    F, I = base.F0.copy(), base.I0.copy()
    k, m, n1, r2, c2, lc1 = I[4:10]
    at = _kernels.layout(n1, m, r2, c2, k, lc1, 0)  # (items 3 and 5 of make_pack's F)
    F[at[3]:at[4]] = prob.Wv @ (prob.B @ prob.ud) if I[0] == _kernels.MLS else prob.Wu @ prob.ud
    F[at[5]:at[6]] = prob.ud
    return base._replace(prob=prob, F=F, I=I, F0=F.copy(), I0=I.copy())


def fixed_problem(B, Wv, Wu, ud):
    """The validated :class:`~flightopt.allocation.AllocationProblem` of B and the weights,
    with v = 0 and the box [-1, 1] as placeholders (see ``AllocationProblem.with_demand``)."""
    B = as_matrix(_real(B, "B"), "B")
    k, m = B.shape
    return AllocationProblem(B, np.zeros(k), -np.ones(m), np.ones(m), Wv, Wu, ud)


def _pack(method, B, Wv, Wu, ud, gamma, gamma0, imax):
    """A new :class:`_Pack` (see :func:`_prepared`)."""
    prob = fixed_problem(B, Wv, Wu, ud)
    k, m = prob.B.shape
    if method == "mls" and not np.array_equal(prob.Wu, np.diag(np.diag(prob.Wu))):
        raise InvalidValueError("mls_alloc requires a diagonal Wu (Lötstedt's change of variables)")
    g = _gamma(prob, gamma, gamma0) if method == "wls" else None
    F, I = make_pack(method, prob.B, prob.Wv, prob.Wu, prob.ud, g, iteration_cap(imax, m))
    cond = float(_packed_view(F, I, 6)[_kernels.COND])
    return _Pack(prob, g, F, I, F.copy(), I.copy(), np.empty(k + 2 * m), np.empty((0, m)), cond,
                 k, m)


def _alloc(method, B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, trace, gamma=None, gamma0=None):
    """The :class:`~flightopt.allocation.AllocationResult` of one allocation of the drop-in
    functions, through the pack cache and :func:`._entry.alloc`: the status from the kernel's
    optimality check (:mod:`._kkt`, ``info`` that of :func:`kkt.verdict`), the arrays read-only
    and the caller's own (u, the multipliers and the residual are views of one new array).
    Checks every argument: the kernel the values, Python the rest (and the messages)."""
    # (a product of ndims, which are >= 0, is 1 only when each is: 40 ns less than a chain of ==)
    fast = (v.__class__ is umin.__class__ is umax.__class__ is u0.__class__ is W0.__class__ is _ND
            and v.dtype is umin.dtype is umax.dtype is u0.dtype is _F8
            and v.ndim * umin.ndim * umax.ndim * u0.ndim * W0.ndim == 1)
    if fast and W0.dtype is _F8:  # QCAT's hot start: a float working set
        W0, W0f, start = _NO_W, W0, 7
    elif fast and W0.dtype is _I8:  # a result's W
        W0f, start = _NO_F, 3
    else:
        given = v, umin, umax, u0, W0
        v, umin, umax, u0, W0, W0f, start = _entry_args(*given)
    if not (imax is None or (imax.__class__ is int and imax > 0)):
        imax = positive_int(imax, "imax")
    with _PACKS_LOCK:  # (the pack's fields as locals: one unpacking, not ten attribute loads)
        prob, g, F, I, _, _, S, no_trace, cond, k, m = _prepared(
            method, B, Wv, Wu, ud, gamma, gamma0, imax)
        kernel = (_ALLOC or _alloc_kernels())[v.dtype is _F4]
        out, W = _empty(2 * m + k), _empty(m, _I8)
        buf = _empty((int(I[_kernels.IMAX]) + 1, m)) if trace else no_trace
        it, outcome, it1, attained, gap = kernel(F, I, S, prob.B, v, umin, umax, u0, W0, W0f,
                                                 start, out, W, buf)
    if it < 0:
        if start & _PACKED:  # (set by _entry_args only: `given` holds the caller's vectors)
            _reject(it, prob, *given)
        _reject(it, prob, v, umin, umax, u0 if start & 1 else None,
                (W0f if start & 4 else W0) if start & 2 else None)
    out.setflags(False)  # (write=False: the keyword costs 0.15 µs more)
    W.setflags(False)
    if method == "wls":
        info = {"gamma": g}
    elif method == "sls":  # (k = 0: the WLS kernel's projection is phase 2)
        info = {"phase_iterations": (it1, it - it1) if k else (0, it)}
    else:
        info = {}
    if outcome == _KERNEL_OPTIMAL and cond <= _COND_REPORT:  # the common case, inline
        info["kkt_residual"] = gap
        status = _OPTIMAL
    else:
        status, more = kkt.verdict(outcome != _kernels.CAP, gap, cond)
        info.update(more)
    # (MLS records u = ud + z / w, which may round past a bound its z is on)
    if trace and start & _PACKED:
        umin, umax = v[k:k + m], v[k + m:k + 2 * m]
    iterates = tuple(np.minimum(np.maximum(row, umin), umax) for row in buf[:it + 1]) \
        if trace else None
    r = _object_new(AllocationResult)  # (as frozen, without the call)
    _object_setattr(r, "__dict__", {"u": out[:m], "W": W, "iterations": it, "status": status,
                                    "attained": attained, "multipliers": out[m:2 * m],
                                    "residual": out[2 * m:], "method": method,
                                    "trace": iterates, "info": MappingProxyType(info)})
    return r


def _alloc_kernels():
    """The callables of ``_entry.alloc`` (float64, float32 vectors), compiled (or loaded) on
    first use."""
    _ALLOC.extend(_entry_points(_entry.alloc_signatures())[_entry.alloc])
    return _ALLOC


def solver_address(variant):
    """The address of the compiled solve of ``variant`` (``_kernels.SOLVE``), compiled (or
    loaded) on first use: what a pack carries for the entry kernels to call
    (``_kernels.call_solver``). It is valid in this process only, so packs are not for
    pickling."""
    address = _ADDRESSES.get(variant)
    if address is None:
        kernel = _kernels.SOLVE[variant]
        _ready({kernel: [_kernels.SOLVER_ARGS]})
        compiled = kernel.overloads[_kernels.SOLVER_ARGS]
        address = _ADDRESSES[variant] = compiled.library.get_pointer_to_function(
            compiled.fndesc.llvm_func_name)
    return address


def _real(x, name):
    """``x``, refused when complex (converting it would drop the imaginary part)."""
    if np.iscomplexobj(x):
        raise ArgumentTypeError(f"{name} must be real, got a complex array (the imaginary part "
                                "would be dropped)")
    return x


def _real_vector(x, name):
    """A float64 vector of ``x`` (values are checked by the kernel); complex input refused.
    One cheap conversion for the common kinds: a vector of another real dtype (float32,
    integers, booleans, big-endian float64: ``astype``) and a flat list or tuple of real
    numbers (``np.array``; not ``np.array(x, float64)``, which drops the imaginary part of numpy
    complex scalars with a mere warning). Anything else (nesting, (n, 1) arrays, complex
    values, strings) takes the checks of ``as_vector``, which name the argument."""
    if x.__class__ is list or x.__class__ is tuple:
        try:
            x = np.array(x)
        except (TypeError, ValueError):
            return as_vector(_real(x, name), name, finite=False)
    if x.__class__ is _ND and x.ndim == 1 and x.dtype.kind in _REAL_KINDS:
        return x if x.dtype is _F8 else x.astype(_F8)
    return as_vector(_real(x, name), name, finite=False)


def _reject(code, prob, v, umin, umax, u0, W0):
    """Raise the error naming the argument at fault (kernel ``code`` < 0)."""
    m = prob.m
    as_vector(v, "v", prob.k)
    check_bounds(umin, umax, m)
    if u0 is not None:
        as_vector(u0, "u0", m)
    if W0 is not None:
        as_working_set(W0, "W0", m)
    if code == _entry.NONFINITE_U:
        raise FloatingPointError("non-finite actuator command")  # never leaves a solver
    raise InvalidValueError(f"invalid input (kernel code {code})")


def wls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, gamma=None, u0=None, W0=None,
              imax=None, *, gamma0=100.0, trace=False):
    """Compiled :func:`flightopt.allocation.wls_alloc` (thesis Alg. 8.3), the default engine
    of that function: same arguments, same result. With diagonal Wu each iteration costs
    O(k^2 m) (a QR with k or |F| columns)."""
    return _alloc("wls", B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, trace, gamma, gamma0)


def sls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=None, *,
              trace=False):
    """Compiled :func:`flightopt.allocation.sls_alloc` (thesis Alg. 8.2): same arguments, same
    result (``info["phase_iterations"]`` included)."""
    return _alloc("sls", B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, trace)


def mls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=None, *,
              trace=False):
    """Compiled :func:`flightopt.allocation.mls_alloc` (Lötstedt's method, diagonal Wu)."""
    return _alloc("mls", B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, trace)


class Solution(NamedTuple):
    """Result of :meth:`Solver.solve` (no residual or multipliers, for speed).

    ``u`` and ``W`` are the caller's to keep: no later solve writes them while anything refers
    to them (the solver reuses the arrays of a result before last only once the caller holds
    nothing of it), or they are the ``out`` arrays passed to the solve. Passing them back as
    ``u0``/``W0`` is the hot start of §8.3.1."""

    u: np.ndarray
    """Actuator positions, shape (m,), inside the box."""
    W: np.ndarray
    """Working set (int8, shape (m,)), the hot start of the next sample."""
    iterations: int
    optimal: bool
    """The solver converged *and* the kernel's scale-free optimality check of ``u`` passed
    (False at the iteration cap and for results the full API reports ``inaccurate``)."""



def _update_signatures():
    return {_update_kernel: [(_C1, _C1, _RO2, _RO1)]}


def entry_signatures():
    """``{kernel: [argument types]}`` of every entry kernel called from Python: the
    :class:`Solver` entry and :meth:`Solver.update` and the drop-in functions' ``alloc`` (each
    one dispatcher for every method), and the packing of lists (:func:`_packed`). Arguments of
    other types are
    converted by the caller before the call, so a call never fails in numba's dispatcher."""
    return {**_update_signatures(), **_entry.solver_signatures(), **_entry.alloc_signatures(),
            **_sequences.signatures()}


def _ready(signatures):
    """Compile (or load from numba's disk cache) the kernels of ``signatures`` (``{kernel:
    [argument types]}``) for their types and freeze them, once per process, after the one-line
    compile notice when one of them is not in the disk cache; the kernels of other variants are
    left alone (each method is its own compilation unit)."""
    todo = [kernel for kernel in signatures if kernel not in _READY]
    if todo:
        announce(*todo)
        for kernel in todo:
            for sig in signatures[kernel]:
                kernel.compile(sig)
            kernel.disable_compile()
            _READY.add(kernel)


def _entry_points(signatures):
    """``{kernel: (callable, ...)}``, one callable per signature of ``signatures``, in their
    order, after :func:`_ready`: the compiled overload's entry point, which a call reaches
    without numba's type dispatch (the dispatcher's ``typeof`` of every argument, about 30 ns
    each), or the dispatcher itself when numba does not expose that overload.

    The entry point converts each argument as the signature says, without checking it: a caller
    passes only arrays of exactly the signature's class, dtype and dimension (what
    :func:`_entry_args` and the checks before each call guarantee; the layouts are 'A', read-only,
    or the callers' own C-contiguous buffers)."""
    _ready(signatures)
    out = {}
    for kernel, sigs in signatures.items():
        overloads = getattr(kernel, "overloads", {})
        out[kernel] = tuple(getattr(overloads.get(tuple(sig)), "entry_point", None) or kernel
                            for sig in sigs)
    return out


def _entry_args(v, umin, umax, u0, W0):
    """The vector arguments ``(v, umin, umax, u0, W0, W0f, start)`` of the entry kernels
    (:func:`._entry.solve`, :func:`._entry.alloc`) for inputs of any kind: float64 vectors of
    any layout as they are, anything else converted (values are checked by the kernel, complex
    input refused); the working set as the int8 ``W0`` or the float64 ``W0f`` and the ``start``
    bits saying which are given. Vectors all given as lists or tuples are one array
    (:func:`_packed`); v, umin, umax and u0 all float32 vectors stay float32, for the entries'
    float32 signature (the caller picks it by ``v.dtype``)."""
    if v.__class__ is list or v.__class__ is tuple:
        packed = _packed(v, umin, umax, u0, W0)
        if packed is not None:
            return packed
    start, W0f = 0, _NO_F
    if W0 is None:
        W0 = _NO_W
    elif W0.__class__ is _ND and W0.dtype is _I8 and W0.ndim == 1:
        start = 2
    else:
        W0, W0f, start = _other_working_set(W0)
    if _single(v, umin, umax, u0):
        return v, umin, umax, _NO_F4 if u0 is None else u0, W0, W0f, start + (u0 is not None)
    if u0 is None:
        u0 = _NO_F
    else:
        start += 1
        if not (u0.__class__ is _ND and u0.dtype is _F8 and u0.ndim == 1):
            u0 = _real_vector(u0, "u0")
    if not (v.__class__ is _ND and v.dtype is _F8 and v.ndim == 1):  # (each alone: one
        v = _real_vector(v, "v")                                       # list, one conversion)
    if not (umin.__class__ is _ND and umin.dtype is _F8 and umin.ndim == 1):
        umin = _real_vector(umin, "umin")
    if not (umax.__class__ is _ND and umax.dtype is _F8 and umax.ndim == 1):
        umax = _real_vector(umax, "umax")
    return v, umin, umax, u0, W0, W0f, start


def _single(v, umin, umax, u0):
    """v, umin, umax and u0 (when given) are all float32 vectors: the entries' float32
    signature takes them as they are."""
    return (v.__class__ is umin.__class__ is umax.__class__ is _ND
            and v.dtype is umin.dtype is umax.dtype is _F4 and v.ndim * umin.ndim * umax.ndim == 1
            and (u0 is None or (u0.__class__ is _ND and u0.dtype is _F4 and u0.ndim == 1)))


def _packed(v, umin, umax, u0, W0):
    """The entry arguments of vectors that are all lists or tuples: their concatenation in one
    new float64 array, written by the compiled :func:`._sequences.pack` (about 10 ns a number,
    a third of ``np.array``'s time), passed as v with the start bit ``_entry.PACKED`` and
    len(v) in the bits above it (the entry kernel checks that and the total length). None when
    one is of another kind, their lengths differ, or an item is not a float, int or bool: then
    each is converted alone (and named in the messages)."""
    if umin.__class__ not in _SEQUENCES:  # (so that len() is that of a list or tuple)
        return None
    X = _empty(len(v) + len(umin) * (2 + (u0 is not None) + (W0 is not None)))
    start = (_PACK or _pack_kernel())[0](v, umin, umax, u0, W0, X)
    if start < 0:
        return None
    return X, _NO_F, _NO_F, _NO_F, _NO_W, _NO_F, start


def _pack_kernel():
    """The callable of ``_sequences.pack``, compiled (or loaded) on first use."""
    _PACK.extend(_entry_points(_sequences.signatures())[_sequences.pack])
    return _PACK


def _other_working_set(W0):
    """The W0 arguments ``(int8 W0, float W0, start bits)`` of the entry kernels for a W0 that
    is not an int8 vector: the float64 ``W0f`` of :func:`_real_vector`, whose entries the
    kernel checks to be -1, 0 or +1."""
    return _NO_W, _real_vector(W0, "W0"), 6


def _out_arrays(out, m):
    """The ``out`` arrays (u, W) of :meth:`Solver.solve`, checked: a pair of arrays of shape
    (m,), float64 and int8, C-contiguous, aligned and writeable (``flags.carray``)."""
    if out.__class__ is tuple and len(out) == 2:
        uo, Wo = out
        if (uo.__class__ is Wo.__class__ is _ND and uo.dtype is _F8 and Wo.dtype is _I8
                and uo.ndim == Wo.ndim == 1 and len(uo) == len(Wo) == m and uo.flags.carray
                and Wo.flags.carray):
            return uo, Wo
    try:
        uo, Wo = out
    except (TypeError, ValueError):
        raise ArgumentTypeError("out must be a pair (u, W) of arrays") from None
    for a, name, dt in ((uo, "out[0]", _F8), (Wo, "out[1]", _I8)):
        flags = a.flags if isinstance(a, np.ndarray) else None
        if not (flags is not None and a.dtype == dt and a.shape == (m,)
                and flags.c_contiguous and flags.writeable and flags.aligned):
            raise ArgumentTypeError(f"{name} must be a writeable C-contiguous {dt} "
                                    f"array of shape ({m},)")
    return uo, Wo


def _unreferenced():
    """``sys.getrefcount`` of an array that only a result pair and the checking call's locals
    hold, counted as ``Solver.solve`` counts it (the same statements), with no tracer: a
    debugger that reads a frame's locals keeps a copy of them on Python <= 3.12, and a count
    taken under it would be one too high, so that a kept result would look free. A count
    above 3 (none on CPython 3.11-3.13) turns the reuse off (-1 equals no count)."""
    tracer = sys.gettrace()
    sys.settrace(None)
    try:
        spare = (_empty(1), _empty(1))
        uo, Wo = spare  # (both unpacked, as in solve)
        count = _refs(uo)
    finally:
        sys.settrace(tracer)
    return count if count <= 3 else -1


_UNREFERENCED = _unreferenced()


class Solver:
    """A compiled allocator with the weights fixed, for repeated calls.

    Parameters
    ----------
    method : {"wls", "sls", "mls"}
    B : array_like, shape (k, m)
        The control effectiveness; :meth:`update` replaces it (and ud) between solves.
    Wv, Wu, ud :
        As for :func:`flightopt.allocation.wls_alloc` (validated once here).
    gamma : float, optional
        WLS weight; ``None`` uses eq. (8.5) with ``gamma0`` (for every new B). Ignored by SLS
        and MLS.
    gamma0 : float
    imax : int, optional
        Iteration cap of every solve; ``None`` (default) gives max(100, 8 m)
        (:func:`~flightopt.allocation.problem.iteration_cap`).

    Notes
    -----
    Inputs of every layout are taken at the same speed: float64 vectors in C or Fortran order,
    column slices such as ``V[:, n]``, read-only arrays (a previous result), a working set as
    int8, int64 or float64. Lists, tuples and other dtypes are converted first (one copy).
    """

    def __init__(self, method, B, Wv=None, Wu=None, ud=None, gamma=None, *, gamma0=100.0,
                 imax=None):
        if method not in _CODES:
            raise InvalidValueError(f"method must be one of {sorted(_CODES)}, got {method!r}")
        prob = fixed_problem(B, Wv, Wu, ud)
        k, m = prob.B.shape
        self.method, self.k, self.m = method, k, m
        self.imax = iteration_cap(imax, m)
        g = _gamma(prob, gamma, gamma0) if method == "wls" else None
        F, I = make_pack(method, prob.B, prob.Wv, prob.Wu, prob.ud, g, self.imax)
        # (the scratch at its end takes contiguous copies of v, umin, umax)
        self._Z, self._F, self._I, self._W = _kernels.solver_buffer(F, I, m, k + 2 * m)
        gamma_scale = positive_float(gamma0, "gamma0") * np.linalg.norm(prob.Wu, 2) ** 2
        self._P = _update.params(k, m, method == "wls" and gamma is None, gamma_scale, g or 0.0,
                                 np.linalg.norm(prob.Wu) ** 2,
                                 np.array_equal(prob.Wu, np.diag(np.diag(prob.Wu))), prob.Wv)
        self._ud = _packed_view(self._F, self._I, 5)
        if self._I[0] == _kernels.WLS:  # (k = 0 packs WLS for every method)
            # update() chooses the WLS kernel again for every new B: both solves in the pack
            self._I[_kernels.ADDRESS:_kernels.ADDRESS + 2] = [
                solver_address(_kernels.variant(_kernels.WLS, kind))
                for kind in (_kernels.STRUCTURED, _kernels.GENERIC)]
        calls = _entry_points({**_entry.solver_signatures(), **_update_signatures(),
                               **_sequences.signatures()})
        self._update = calls[_update_kernel][0]
        # (lists and tuples: the packing kernel and the lengths of v, umin, umax + u0, W0)
        self._lists = calls[_sequences.pack][0], (k + 2 * m, k + 3 * m, k + 4 * m)
        # (the callable and buffer of solve and solve_next: one attribute lookup per call)
        self._hot = calls[_entry.solve][0], self._Z, m
        self._solve32 = calls[_entry.solve][1]  # (float32 vectors)
        # the (u, W) arrays of the last two results: see _result_arrays
        self._spare, self._last = (_empty(m), _empty(m, _I8)), (_empty(m), _empty(m, _I8))

    @property
    def gamma(self):
        """The WLS weight in use (eq. (8.5) for the current B unless fixed); None for SLS, MLS."""
        return float(self._P[2]) if self.method == "wls" else None

    def solve(self, v, umin, umax, u0=None, W0=None, *, out=None):
        """Allocate ``v`` (shape (k,)) in the box ``[umin, umax]`` (shape (m,)), optionally
        hot-started from ``u0``/``W0`` (§8.3.1).

        Parameters
        ----------
        v : array_like, shape (k,)
        umin, umax : array_like, shape (m,)
        u0 : array_like, shape (m,), optional
        W0 : array_like of {-1, 0, 1}, shape (m,), optional
            int8, int64 or float64.
        out : tuple (u, W), optional
            C-contiguous arrays of shape (m,), float64 and int8, to write the solution into
            instead of new arrays (no garbage, about as fast: docs/performance.md).

        Returns
        -------
        Solution
        """
        solve, Z, m = self._hot
        if (v.__class__ is umin.__class__ is umax.__class__ is u0.__class__ is W0.__class__ is _ND
                and v.dtype is umin.dtype is umax.dtype is u0.dtype is _F8
                and v.ndim * umin.ndim * umax.ndim * u0.ndim * W0.ndim == 1):
            if W0.dtype is _F8:  # a float working set (QCAT's)
                W0, W0f, start = _NO_W, W0, 7
            elif W0.dtype is _I8:  # the hot start of §8.3.1 with a Solution's W
                W0f, start = _NO_F, 3
            else:  # (int64 say: one conversion, the vectors as they are)
                W0, W0f, start = _other_working_set(W0)
                start += 1
        else:
            given = v, umin, umax, u0, W0
            start = -1
            if v.__class__ in _SEQUENCES:  # (all lists or tuples: _packed, with m and k known)
                pack, lengths = self._lists
                X = _empty(lengths[(u0 is not None) + (W0 is not None)])
                start = pack(v, umin, umax, u0, W0, X)
            if start >= 0:
                v, umin, umax, u0, W0, W0f = X, _NO_F, _NO_F, _NO_F, _NO_W, _NO_F
            else:
                v, umin, umax, u0, W0, W0f, start = _entry_args(*given)
                if v.dtype is _F4:
                    solve = self._solve32
        if out is None:  # (_result_arrays written out: its call is 3 % of a WLS solve)
            spare = self._spare
            uo, Wo = spare
            if _refs(uo) == _UNREFERENCED and _refs(Wo) == _UNREFERENCED:
                self._spare, self._last = self._last, spare
            else:
                uo, Wo = fresh = _empty(m), _empty(m, _I8)
                self._spare, self._last = self._last, fresh
        else:
            uo, Wo = _out_arrays(out, m)
        r = solve(Z, v, umin, umax, u0, W0, W0f, start, uo, Wo)  # 2 iterations + optimal
        if r < 0:
            if start & _PACKED:  # (set by _entry_args only: `given` holds the caller's vectors)
                self._reject(r, *given)
            self._reject(r, v, umin, umax, u0 if start & 1 else None,
                         (W0f if start & 4 else W0) if start & 2 else None)
        return _new(Solution, (uo, Wo, r >> 1, (r & 1) == 1))

    def solve_next(self, v, umin, umax, *, out=None):
        """:meth:`solve` hot-started from the previous solution and working set of this solver
        (cold the first time): the real-time loop of §8.3.1 with the fewest arguments."""
        solve, Z, m = self._hot
        no_u0, start, given = _NO_F, 8, (v, umin, umax)  # (8: the next solve)
        if not (v.__class__ is umin.__class__ is umax.__class__ is _ND
                and v.dtype is umin.dtype is umax.dtype is _F8
                and v.ndim * umin.ndim * umax.ndim == 1):
            packed = -1
            if v.__class__ in _SEQUENCES:  # (as in solve)
                pack, lengths = self._lists
                X = _empty(lengths[0])
                packed = pack(v, umin, umax, None, None, X)
            if packed >= 0:
                v, umin, umax, start = X, _NO_F, _NO_F, packed | 8
            elif _single(v, umin, umax, None):
                solve, no_u0 = self._solve32, _NO_F4
            else:
                v, umin, umax = self._vectors(v, umin, umax)
        uo, Wo = self._result_arrays() if out is None else _out_arrays(out, m)
        r = solve(Z, v, umin, umax, no_u0, _NO_W, _NO_F, start, uo, Wo)
        if r < 0:
            self._reject(r, *given, None, None)
        return _new(Solution, (uo, Wo, r >> 1, (r & 1) == 1))

    def _result_arrays(self):
        """New (u, W) arrays for a result, the caller's to keep: those of the result before
        last when nothing but this solver refers to them any more (the caller dropped that
        result and every view of it: ``sys.getrefcount`` counts only the solver's pair, this
        call's locals and the argument, :data:`_UNREFERENCED`), else two ``np.empty``. In the
        hot-started loop ``sol = solver.solve(v, lo, hi, sol.u, sol.W)`` the arrays of the
        result before last are free again, so the loop allocates nothing; a result that is
        kept (in a list, a variable, a view of its u) is never written again. The locals take
        their references before the count, so a thread switching in between sees the pair in
        use (the Solver stays safe to share between threads: the GIL orders its kernels)."""
        spare = self._spare
        uo, Wo = spare
        if _refs(uo) == _UNREFERENCED and _refs(Wo) == _UNREFERENCED:
            self._spare, self._last = self._last, spare
            return spare
        self._spare, self._last = self._last, (_empty(self.m), _empty(self.m, _I8))
        return self._last

    def update(self, B, ud=None):
        """Replace B (and ud) for the following solves: the per-sample entry of a flight control
        system whose B(x, delta0) and ud (Lemma 9.1) change every sample.

        ``solver.update(B, ud).solve_next(v, umin, umax)`` is one allocation with the new data,
        hot-started from the previous solution and working set (§8.3.1); the weights Wv, Wu
        (and gamma0, or a fixed gamma) stay those of the constructor. For WLS with
        ``gamma=None`` the weight follows eq. (8.5) for the new B, computed in the kernel from
        the singular values of Wv B (see :attr:`gamma`). The answers are those of a new solver
        built with this B and ud, up to rounding; a few microseconds for 3 x 7
        (docs/performance.md).

        Parameters
        ----------
        B : array_like, shape (k, m)
        ud : array_like, shape (m,), optional
            The desired control; ``None`` keeps the current one.

        Returns
        -------
        Solver
            ``self``.

        Raises
        ------
        DimensionError, InvalidValueError
            Wrong shapes, NaN/inf, or (WLS with eq. (8.5)) a zero B; the solver is then
            unchanged.
        """
        if not (B.__class__ is _ND and B.dtype is _F8 and B.ndim == 2):
            B = as_matrix(_real(B, "B"), "B", finite=False)
        if ud is None:
            ud = self._ud
        elif not (ud.__class__ is _ND and ud.dtype is _F8 and ud.ndim == 1):
            ud = _real_vector(ud, "ud")
        c = self._update(self._Z, self._P, B, ud)
        if c != 0:
            as_matrix(B, "B", self.k, self.m)
            as_vector(ud, "ud", self.m)
            if c == _update.ZERO_B:
                raise InvalidValueError("B is zero: the WLS weight of eq. (8.5) is undefined")
            raise InvalidValueError(f"invalid input (update code {c})")
        return self

    def _vectors(self, v, umin, umax):
        """v, umin, umax as float64 vectors (values are checked by the kernel)."""
        return tuple(_real_vector(x, name) for x, name in ((v, "v"), (umin, "umin"),
                                                          (umax, "umax")))

    def _reject(self, code, v, umin, umax, u0, W0):
        """Raise the error naming the argument at fault (kernel ``code`` < 0)."""
        m = self.m
        as_vector(v, "v", self.k)
        check_bounds(umin, umax, m)
        if u0 is not None:
            as_vector(u0, "u0", m)
        if W0 is not None:
            as_working_set(W0, "W0", m)
        raise InvalidValueError(f"invalid input (kernel code {code})")


class WlsSolver(Solver):
    """:class:`Solver` for WLS (Alg. 8.3): ``WlsSolver(B, Wv, Wu, gamma).solve(v, umin, umax,
    u0, W0)``."""

    def __init__(self, B, Wv=None, Wu=None, gamma=None, ud=None, *, gamma0=100.0, imax=None):
        super().__init__("wls", B, Wv, Wu, ud, gamma, gamma0=gamma0, imax=imax)


class SlsSolver(Solver):
    """:class:`Solver` for SLS (Alg. 8.2)."""

    def __init__(self, B, Wv=None, Wu=None, ud=None, *, imax=None):
        super().__init__("sls", B, Wv, Wu, ud, imax=imax)


class MlsSolver(Solver):
    """:class:`Solver` for MLS (Lötstedt, diagonal Wu)."""

    def __init__(self, B, Wv=None, Wu=None, ud=None, *, imax=None):
        super().__init__("mls", B, Wv, Wu, ud, imax=imax)


@dataclass(frozen=True)
class BatchResult:
    """Outcome of a batch of independent allocations (one column per problem).

    Attributes
    ----------
    u : ndarray, shape (m, N)
    W : ndarray of int8, shape (m, N)
    iterations : ndarray of int, shape (N,)
    optimal : ndarray of bool, shape (N,)
        Converged and passed the kernel's optimality check (as :attr:`Solution.optimal`).
    residual : ndarray, shape (k, N)
        ``B u - v`` per column.
    method : str
    """

    u: np.ndarray
    W: np.ndarray
    iterations: np.ndarray
    optimal: np.ndarray
    residual: np.ndarray
    method: str


def _columns(x, name, m, N):
    """A (m,) vector shared by N problems as an (m, 1) float array, or an (m, N) one. Values
    are checked by the batch kernel, which reports the first bad column."""
    if np.ndim(x) <= 1:
        return as_vector(_real(x, name), name, m, finite=False)[:, None]
    return as_matrix(_real(x, name), name, m, N, finite=False)


def _bad_column(code, n, V, lo, hi, U0, W0, m):
    """Raise the error that names the argument at fault in column n (kernel ``code``)."""
    col = lambda a: a[:, min(n, a.shape[1] - 1)]
    if code == _kernels.BAD_W0:
        raise InvalidValueError(f"W0[:, {n}] entries must be -1, 0 or +1, got {col(W0)}")
    as_vector(col(V), f"V[:, {n}]")
    as_vector(col(U0), f"u0[:, {n}]")
    check_bounds(col(lo), col(hi), m, (f"umin[:, {n}]", f"umax[:, {n}]"))
    raise InvalidValueError(f"invalid input in problem {n} (kernel code {code})")


MIN_CHUNK = 256  # problems per thread below which a batch is not worth splitting
CHUNKS = 4  # column ranges per thread


def default_workers(N):
    """Threads for a batch of N problems: one per usable CPU, at most one per MIN_CHUNK."""
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(cpus or 1, N // MIN_CHUNK))


def _batch(method, B, V, umin, umax, Wv, Wu, ud, gamma, u0, W0, imax, gamma0, workers):
    Bs = as_array(_real(B, "B"), "B")
    many = Bs.ndim == 3
    B0 = as_matrix(Bs[0] if many else Bs, "B")
    k, m = B0.shape
    V = as_matrix(_real(V, "V"), "V", k, None, finite=False)
    N = V.shape[1]
    if N == 0:
        raise DimensionError("V must have at least one column (one problem per column)")
    if many and Bs.shape != (N, k, m):
        raise DimensionError(f"B must have shape ({k}, {m}) or (N, {k}, {m}) with N = {N}, got {Bs.shape}")
    lo, hi = _columns(umin, "umin", m, N), _columns(umax, "umax", m, N)
    U0 = _columns(u0, "u0", m, N) if u0 is not None else np.zeros((m, 1))
    W0c = _columns(W0, "W0", m, N) if W0 is not None else np.zeros((m, 1))
    start = (u0 is not None) + 2 * (W0 is not None)
    imax = iteration_cap(imax, m)
    workers = default_workers(N) if workers is None else positive_int(workers, "workers")
    U, Ws = np.empty((m, N)), np.empty((m, N), np.int8)
    iters, conv = np.empty(N, np.int64), np.empty(N, np.bool_)

    def pack(n):
        if many:
            prob = AllocationProblem(Bs[n], np.zeros(k), -np.ones(m), np.ones(m), Wv, Wu, ud)
            g = _gamma(prob, gamma, gamma0) if method == "wls" else None
            return make_pack(method, prob.B, prob.Wv, prob.Wu, prob.ud, g, imax)
        with _PACKS_LOCK:  # one B for all: prepared once for repeated batches
            pack = _prepared(method, B0, Wv, Wu, ud, gamma, gamma0, imax)
        return pack.F0.copy(), pack.I0.copy()

    kernel = _kernels.batch

    def solve(F, I, n0, n1):  # own pack and scratch: the kernel runs without the GIL
        return kernel(F, I, V, lo, hi, U0, W0c, start, n0, n1, U, Ws, iters, conv,
                      np.empty(k + 5 * m), np.empty(m, np.int8))

    announce(kernel)
    if many:  # one pack per problem
        outcomes = [solve(*pack(n), n, n + 1) for n in range(N)]
    else:
        F, I = pack(0)
        if workers == 1:
            outcomes = [solve(F, I, 0, N)]
        else:  # several ranges per thread, so that a thread on a busy core takes fewer
            packs = queue.SimpleQueue()
            for _ in range(workers):
                packs.put((F.copy(), I.copy()))

            def task(a, b):
                own = packs.get()
                try:
                    return solve(*own, a, b)
                finally:
                    packs.put(own)
            edges = np.linspace(0, N, min(CHUNKS * workers, N) + 1).astype(int)
            with ThreadPoolExecutor(workers) as pool:
                outcomes = list(pool.map(task, edges[:-1], edges[1:]))
    bad = [(n, code) for code, n in outcomes if code != 0]
    if bad:
        n, code = min(bad)
        _bad_column(code, n, V, lo, hi, U0, W0c, m)
    res = np.einsum("nkm,mn->kn", Bs, U) if many else B0 @ U
    return BatchResult(U, Ws, iters, conv, res - V, method)


def wls_alloc_batch(B, V, umin, umax, Wv=None, Wu=None, ud=None, gamma=None, u0=None, W0=None,
                    imax=None, *, gamma0=100.0, workers=None):
    """WLS allocation (Alg. 8.3) of many independent problems in one compiled loop.

    Parameters
    ----------
    B : array_like, shape (k, m) or (N, k, m)
        One effectiveness matrix for all problems, or one per problem (then each problem is
        prepared separately, eq. (8.5) per B when ``gamma`` is None). A single B and its
        weights are prepared once and kept (compared by content) for later batches, each of
        which starts from a fresh copy.
    V : array_like, shape (k, N)
        One virtual control demand per column.
    umin, umax : array_like, shape (m,) or (m, N)
        Bounds, shared or per problem.
    u0, W0 : array_like, shape (m,) or (m, N), optional
        Starting points (default: cold start, the box midpoint).
    Wv, Wu, ud, gamma, imax, gamma0
        As for :func:`flightopt.allocation.wls_alloc`.
    workers : int, optional
        Threads solving contiguous column ranges at the same time (the kernel releases the GIL;
        each thread has its own copy of the solver's work buffers). Default: one per usable
        CPU, at most one per 256 problems. The answers do not depend on it, bit for bit (from
        m = 24 actuators on, the updated factorisations start afresh for every problem).

    Returns
    -------
    BatchResult
    """
    return _batch("wls", B, V, umin, umax, Wv, Wu, ud, gamma, u0, W0, imax, gamma0, workers)


def sls_alloc_batch(B, V, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=None, *,
                    workers=None):
    """SLS allocation (Alg. 8.2) of many problems; arguments as :func:`wls_alloc_batch`."""
    return _batch("sls", B, V, umin, umax, Wv, Wu, ud, None, u0, W0, imax, None, workers)


def mls_alloc_batch(B, V, umin, umax, Wv=None, Wu=None, ud=None, u0=None, W0=None, imax=None, *,
                    workers=None):
    """MLS allocation (diagonal Wu) of many problems; arguments as :func:`wls_alloc_batch`."""
    return _batch("mls", B, V, umin, umax, Wv, Wu, ud, None, u0, W0, imax, None, workers)
