"""Every calling style of the compiled entries -- column slices, Fortran order, read-only
arrays, lists, tuples, float32, a float or int64 working set -- gives the answer of the
contiguous float64 call, without a failed numba dispatch on the way; results are the caller's."""

import numpy as np
import pytest

import flightopt.allocation as fa
from flightopt.allocation import compiled
from flightopt.allocation.compiled import _entry, _update, solvers
from flightopt.data import load_f18
from flightopt.exceptions import ArgumentTypeError, DimensionError, InvalidValueError

F18 = load_f18()
V = np.asfortranarray(F18.v)  # QCAT's layout: V[:, n] is contiguous, V.T[n] is not
LO, HI = np.ascontiguousarray(F18.plim[:, 0]), np.ascontiguousarray(F18.plim[:, 1])


def _styles(x):
    """The same vector in the ways users pass it."""
    ro = x.copy()
    ro.flags.writeable = False
    strided = np.repeat(x, 2)[::2]
    unaligned = np.zeros(8 * x.size + 1, np.uint8)[1:].view(np.float64)  # (np.frombuffer at
    unaligned[:] = x                                                      # an odd offset)
    return {"contiguous": x.copy(), "strided": strided, "read-only": ro, "list": list(x),
            "tuple": tuple(x), "float32": x.astype(np.float32), "column": x[:, None].copy(),
            "big-endian": x.astype(">f8"), "unaligned": unaligned}


@pytest.fixture
def no_failed_dispatch(monkeypatch):
    """Make a failed dispatch of any entry kernel fail the test instead of converting."""
    def fail(*args, **kw):
        raise AssertionError("a numba dispatch failed")
    for kernel in (_entry.solve, _entry.alloc, _update.update):
        monkeypatch.setattr(kernel, "_explain_matching_error", fail, raising=False)
        monkeypatch.setattr(kernel, "_compile_for_args", fail, raising=False)


def test_solver_styles_equal_the_contiguous_call(no_failed_dispatch):
    solver = compiled.WlsSolver(F18.B)
    n = 40
    prev = solver.solve(V[:, n - 1], LO, HI)
    want = solver.solve(np.ascontiguousarray(V[:, n]), LO, HI, prev.u, prev.W)
    W_float = prev.W.astype(float)
    for name, v in _styles(np.ascontiguousarray(V[:, n])).items():
        if name == "float32":
            continue  # v in single precision is another problem
        for wname, W0 in (("int8", prev.W), ("float", W_float), ("int64", prev.W.astype(np.int64)),
                          ("list", list(W_float))):
            for lo_name, lo in _styles(LO).items():
                if lo_name == "float32":
                    continue
                s = solver.solve(v, lo, HI, prev.u, W0)
                np.testing.assert_array_equal(s.u, want.u, err_msg=f"{name}/{wname}/{lo_name}")
                np.testing.assert_array_equal(s.W, want.W)
    s = solver.solve(V.T[n], LO, HI, prev.u, prev.W)  # a row of a C array of samples
    np.testing.assert_array_equal(s.u, want.u)


def test_public_function_styles_equal_the_contiguous_call(no_failed_dispatch):
    n = 60
    prev = fa.wls_alloc(F18.B, V[:, n - 1], LO, HI)
    want = fa.wls_alloc(F18.B, np.ascontiguousarray(V[:, n]), LO, HI, u0=prev.u, W0=prev.W)
    for name, v in _styles(np.ascontiguousarray(V[:, n])).items():
        if name == "float32":
            continue
        r = fa.wls_alloc(F18.B, v, LO, HI, u0=prev.u, W0=prev.W.astype(float))
        np.testing.assert_array_equal(r.u, want.u, err_msg=name)
        assert r.iterations == want.iterations and r.status is want.status
        np.testing.assert_array_equal(r.multipliers, want.multipliers)
    r = fa.sls_alloc(F18.B.tolist(), list(V[:, n]), tuple(LO), HI, W0=[0.0] * 8)
    ref = fa.sls_alloc(F18.B, V[:, n], LO, HI, W0=np.zeros(8), engine="numpy")
    np.testing.assert_allclose(r.u, ref.u, rtol=0, atol=1e-12)


def test_float32_inputs_are_their_float64_values():
    v32 = np.ascontiguousarray(V[:, 30]).astype(np.float32)
    a = compiled.SlsSolver(F18.B).solve(v32, LO.astype(np.float32), HI)
    b = compiled.SlsSolver(F18.B).solve(v32.astype(float), LO.astype(np.float32).astype(float), HI)
    np.testing.assert_array_equal(a.u, b.u)


def test_solutions_are_the_callers_to_keep():
    solver = compiled.WlsSolver(F18.B)
    kept = [solver.solve_next(V[:, n], LO, HI) for n in range(0, 80, 10)]
    for n, s in zip(range(0, 80, 10), kept):
        if n == 0:
            continue
        assert not np.shares_memory(s.u, kept[0].u)
    ref = [fa.wls_alloc(F18.B, V[:, n], LO, HI, engine="numpy").u for n in range(0, 80, 10)]
    assert not all(np.array_equal(kept[0].u, s.u) for s in kept[1:])  # not one buffer
    for s, r in zip(kept, ref):  # each kept answer is that of its own sample
        np.testing.assert_allclose(s.u, r, rtol=0, atol=1e-12)
    results = [fa.wls_alloc(F18.B, V[:, n], LO, HI) for n in (10, 20)]
    assert not np.array_equal(results[0].u, results[1].u)
    assert not results[0].u.flags.writeable and not results[0].multipliers.flags.writeable


def test_result_arrays_are_reused_only_when_nothing_refers_to_them():
    """A solver reuses the arrays of a result before last only when the caller holds nothing
    of it: whatever the caller keeps (the result, its u or W, a view, a memoryview) keeps its
    values through any number of further solves, each equal to the readable engine's."""
    solver = compiled.SlsSolver(F18.B)
    ref = {n: fa.sls_alloc(F18.B, V[:, n], LO, HI, engine="numpy").u for n in range(0, 80, 5)}
    kept = {}
    sol = solver.solve(V[:, 0], LO, HI)
    ids = set()
    for n in range(5, 80, 5):
        sol = solver.solve(V[:, n], LO, HI, sol.u, sol.W)
        ids.add(id(sol.u))
        holder = {15: lambda s: s, 25: lambda s: s.u, 35: lambda s: s.u[2:5],
                  45: lambda s: memoryview(s.u), 55: lambda s: s.W, 65: lambda s: s.u.reshape(2, 4)}
        if n in holder:
            kept[n] = (holder[n](sol), sol.u.copy(), sol.W.copy())
    assert len(ids) <= 8  # 6 kept, the other 9 in two pairs
    for n in range(20):  # the loop keeping nothing allocates nothing
        sol = solver.solve(V[:, n], LO, HI, sol.u, sol.W)
        ids.add(id(sol.u))
    assert len(ids) <= 8
    for n, (obj, u, W) in kept.items():
        if n == 15:
            np.testing.assert_array_equal(obj.u, u)
            np.testing.assert_array_equal(obj.W, W)
        elif n == 55:
            np.testing.assert_array_equal(obj, W)
        else:
            np.testing.assert_array_equal(np.asarray(obj).ravel(), u.ravel()[2:5] if n == 35 else u)
        np.testing.assert_allclose(u, ref[n], rtol=0, atol=1e-12)
    s1, s2, s3 = (solver.solve_next(V[:, n], LO, HI) for n in (1, 2, 3))
    assert len({id(s1.u), id(s2.u), id(s3.u), id(s1.W), id(s2.W), id(s3.W)}) == 6


def test_a_solver_shared_by_threads_keeps_every_result_apart():
    """Threads sharing one solver (the GIL orders its kernels), switching as often as Python
    allows: every result a thread keeps is its own sample's answer, and no two kept results
    share memory, while the results each thread drops are reused."""
    import sys
    import threading

    solver = compiled.WlsSolver(F18.B)
    ref = {n: compiled.WlsSolver(F18.B).solve(V[:, n], LO, HI).u for n in range(0, 85, 3)}
    kept, errors = [], []

    def work(offset):
        try:
            for rep in range(40):
                for n in range(offset, 85, 3):
                    sol = solver.solve(V[:, n], LO, HI)
                    if rep == 0:
                        kept.append((n, sol))
        except Exception as exc:  # (reported below: a thread's exception is not raised)
            errors.append(exc)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=work, args=(0,)) for _ in range(3)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(old)
    assert not errors
    for n, sol in kept:
        np.testing.assert_allclose(sol.u, ref[n], rtol=0, atol=1e-12)
    for i, (_, a) in enumerate(kept):
        for _, b in kept[i + 1:]:
            assert not np.shares_memory(a.u, b.u) and not np.shares_memory(a.W, b.W)


def test_the_unreferenced_count_ignores_a_debugger_reading_locals():
    """A tracer that reads every frame's locals (as pdb or an IDE does; on Python <= 3.12 the
    frame keeps that copy, one reference more) must not raise the count below which a
    solver reuses arrays: measured under it, a kept result would look free."""
    import sys

    def tracer(frame, event, arg):
        frame.f_locals  # noqa: B018 (the read is the point)
        return tracer

    plain = solvers._unreferenced()
    sys.settrace(tracer)
    try:
        traced = solvers._unreferenced()
    finally:
        sys.settrace(None)
    assert traced == plain == solvers._UNREFERENCED


def test_out_arrays_are_written_and_checked():
    solver = compiled.MlsSolver(F18.B)
    u, W = np.empty(8), np.empty(8, np.int8)
    s = solver.solve(V[:, 50], LO, HI, out=(u, W))
    assert s.u is u and s.W is W
    np.testing.assert_array_equal(u, compiled.MlsSolver(F18.B).solve(V[:, 50], LO, HI).u)
    t = solver.solve_next(V[:, 51], LO, HI, out=(u, W))
    assert t.u is u
    with pytest.raises(ArgumentTypeError, match="out\\[1\\]"):
        solver.solve(V[:, 50], LO, HI, out=(u, np.empty(8)))
    with pytest.raises(ArgumentTypeError, match="out must be a pair"):
        solver.solve(V[:, 50], LO, HI, out=u)


def test_bad_values_name_the_argument_in_every_style():
    solver = compiled.WlsSolver(F18.B)
    with pytest.raises(InvalidValueError, match="W0 entries"):
        solver.solve(V[:, 1], LO, HI, LO, [0.5] * 8)
    with pytest.raises(InvalidValueError, match="umin > umax"):
        solver.solve(V[:, 1], HI, LO)
    with pytest.raises(InvalidValueError, match="v contains NaN"):
        solver.solve_next([np.nan, 0, 0], LO, HI)
    with pytest.raises(InvalidValueError, match="W0 entries"):
        fa.wls_alloc(F18.B, V[:, 1], LO, HI, W0=np.full(8, 2.0))
    with pytest.raises(InvalidValueError, match="u0 contains NaN"):
        fa.mls_alloc(F18.B, V[:, 1], LO, HI, u0=np.full(8, np.nan))


def test_entry_points_answer_as_the_dispatchers(monkeypatch):
    """Solver and the drop-ins call the compiled overload of their signature directly (no type
    dispatch; the Python checks guarantee the types); through numba's dispatcher, the fallback
    when numba does not expose that overload, every answer is the same, bit for bit."""
    fast, slow = compiled.WlsSolver(F18.B), compiled.WlsSolver(F18.B)
    assert fast._hot[0] is not _entry.solve
    slow._hot = (_entry.solve,) + slow._hot[1:]
    assert fast._update is not _update.update
    slow._update = _update.update

    def drop_ins():
        solvers._PACKS.clear()
        solvers._LAST[:] = None, None
        out, prev = [], None
        for n in range(0, 85, 7):
            for name in ("wls", "sls", "mls"):
                r = getattr(fa, f"{name}_alloc")(F18.B, V[:, n], LO, HI,
                                                 *(() if prev is None else (None,) * 3),
                                                 **({} if prev is None else
                                                    {"u0": prev.u, "W0": prev.W.astype(float)}))
                out.append(r)
            prev = out[-3]
        return out

    want = drop_ins()
    monkeypatch.setattr(solvers, "_ALLOC", [_entry.alloc])
    for a, b in zip(want, drop_ins()):
        for field in ("u", "W", "multipliers", "residual"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
        assert (a.iterations, a.status, a.attained, dict(a.info)) == \
            (b.iterations, b.status, b.attained, dict(b.info))
    for n in range(0, 85, 3):
        for s, t in ((fast.solve(V[:, n], LO, HI), slow.solve(V[:, n], LO, HI)),
                     (fast.solve_next(V[:, n], LO, HI), slow.solve_next(V[:, n], LO, HI))):
            np.testing.assert_array_equal(s.u, t.u)
            np.testing.assert_array_equal(s.W, t.W)
            assert s[2:] == t[2:]
    for n in range(0, 85, 5):  # a new B every sample (Solver.update)
        B = F18.B * (1.0 + 0.01 * np.sin(n + np.arange(8)))
        s = fast.update(B).solve_next(V[:, n], LO, HI)
        t = slow.update(B).solve_next(V[:, n], LO, HI)
        np.testing.assert_array_equal(s.u, t.u)
        assert s[2:] == t[2:] and fast.gamma == slow.gamma


def test_entry_points_fall_back_to_the_dispatcher(monkeypatch):
    from numba import njit, types

    kernel = njit(lambda x: 2.0 * x)
    sig = (types.float64,)
    assert solvers._entry_points({kernel: [sig]})[kernel] == (kernel.overloads[sig].entry_point,)
    monkeypatch.setattr(kernel, "overloads", {})  # (as a numba without that overload)
    (call,) = solvers._entry_points({kernel: [sig]})[kernel]
    assert call is kernel and call(1.5) == 3.0


def test_what_the_entry_points_cannot_take_is_converted_or_refused():
    """Arrays of another dimension or dtype never reach a kernel as they are (its entry point
    would read them as the signature's type): (k, 1) is a vector, (k, m) and 0-d are refused,
    int64 values are converted."""
    solver = compiled.SlsSolver(F18.B)
    v = np.ascontiguousarray(V[:, 20])
    want = solver.solve(v, LO, HI)
    np.testing.assert_array_equal(solver.solve(v[:, None], LO, HI).u, want.u)
    with pytest.raises(DimensionError, match="v must be a vector"):
        solver.solve(np.zeros((3, 8)), LO, HI)
    with pytest.raises(DimensionError, match="v must have length 3"):
        fa.sls_alloc(F18.B, np.array(0.1), LO, HI)
    ints = np.array([0, 1, -1, 0, 0, 0, 0, 1])
    np.testing.assert_array_equal(
        solver.solve(v, LO, HI, (LO + HI) / 2, ints).u,
        solver.solve(v, LO, HI, (LO + HI) / 2, ints.astype(np.int8)).u)
    r = fa.wls_alloc(F18.B, v.astype(np.int64), np.full(8, -1), np.ones(8, np.int64))
    ref = fa.wls_alloc(F18.B, v.astype(np.int64).astype(float), -np.ones(8), np.ones(8),
                       engine="numpy")
    np.testing.assert_allclose(r.u, ref.u, rtol=0, atol=1e-12)


def test_drop_in_results_are_read_only_and_separate():
    """u, multipliers and residual are views of one new array per call: read-only, disjoint,
    and the caller's (a later call does not change them)."""
    a = fa.mls_alloc(F18.B, V[:, 10], LO, HI)
    kept = {f: getattr(a, f).copy() for f in ("u", "W", "multipliers", "residual")}
    fa.mls_alloc(F18.B, V[:, 70], LO, HI)
    for f, x in kept.items():
        arr = getattr(a, f)
        np.testing.assert_array_equal(arr, x)
        assert not arr.flags.writeable
    assert not np.shares_memory(a.u, a.multipliers) and not np.shares_memory(a.u, a.residual)
    assert a.u.shape == (8,) and a.multipliers.shape == (8,) and a.residual.shape == (3,)


def test_other_real_dtypes_are_their_float64_values(no_failed_dispatch):
    """Integer, unsigned, boolean, float16 and big-endian vectors and integer lists are
    converted once (``astype``/``np.array``) to the float64 values ``as_vector`` gives: the
    answers equal the NumPy engine's on those values."""
    solver = compiled.MlsSolver(F18.B)
    v = np.array([1, 0, -1])
    lo, hi = np.full(8, -1, np.int16), np.ones(8, np.uint8)
    u0 = np.zeros(8, np.float16)
    for args in ((v, lo, hi, u0), (v.tolist(), lo.tolist(), hi.astype(bool), u0.astype(">f4"))):
        ref = fa.mls_alloc(F18.B, v.astype(float), -np.ones(8), np.ones(8), u0=np.zeros(8),
                           engine="numpy")
        r = fa.mls_alloc(F18.B, *args[:3], u0=args[3])
        np.testing.assert_allclose(r.u, ref.u, rtol=0, atol=1e-12)
        assert r.iterations == ref.iterations
        np.testing.assert_array_equal(solver.solve(*args).u, r.u)


def test_working_sets_of_any_dtype_are_checked_by_value():
    """A W0 that is not int8 or float64 is read by value: a uint8 255 or an int64 2**53 + 1 is
    refused (not wrapped to -1, not rounded to a float that happens to be valid); a list of
    ints, a bool or int16 vector of -1, 0, 1 is the int8 working set."""
    solver = compiled.WlsSolver(F18.B)
    v, u0 = np.ascontiguousarray(V[:, 40]), (LO + HI) / 2
    W = np.array([0, 1, -1, 0, 0, 0, 0, 1], np.int8)
    want = solver.solve(v, LO, HI, u0, W)
    for W0 in (W.tolist(), tuple(W.tolist()), W.astype(np.int16), W.astype(np.int64),
               W.astype(np.float32)):
        np.testing.assert_array_equal(solver.solve(v, LO, HI, u0, W0).u, want.u)
        np.testing.assert_array_equal(fa.wls_alloc(F18.B, v, LO, HI, u0=u0, W0=W0).W, want.W)
    np.testing.assert_array_equal(solver.solve(v, LO, HI, u0, np.ones(8, bool)).W,
                                  solver.solve(v, LO, HI, u0, np.ones(8, np.int8)).W)
    for bad in (np.array([0, 255, 0, 0, 0, 0, 0, 0], np.uint8),
                np.array([0, 2**53 + 1, 0, 0, 0, 0, 0, 0], np.int64), [0, 2, 0, 0, 0, 0, 0, 0]):
        with pytest.raises(InvalidValueError, match="W0 entries"):
            solver.solve(v, LO, HI, u0, bad)
        with pytest.raises(InvalidValueError, match="W0 entries"):
            fa.sls_alloc(F18.B, v, LO, HI, u0=u0, W0=bad)
    with pytest.raises(ArgumentTypeError, match="v must be real"):
        solver.solve([0.1, 0.2j, 0.0], LO, HI)


def test_vectors_given_as_lists_are_converted_as_one_and_checked_each():
    """When v, umin, umax (and u0, W0) are all lists or tuples they go to the kernel as one
    array: the answers, iterates and errors are those of the arrays, and a wrong length is
    named even when the total length is right (v one longer, every m-vector one shorter)."""
    v, u0 = np.ascontiguousarray(V[:, 40]), (LO + HI) / 2
    W = np.array([0, 1, -1, 0, 0, 0, 0, 1], np.int8)
    for method in ("wls", "sls", "mls"):
        f, solver = getattr(fa, f"{method}_alloc"), compiled.Solver(method, F18.B)
        want = f(F18.B, v, LO, HI, u0=u0, W0=W, trace=True)
        got = f(F18.B, v.tolist(), tuple(LO), HI.tolist(), u0=list(u0), W0=W.tolist(), trace=True)
        np.testing.assert_array_equal(got.u, want.u)
        assert got.iterations == want.iterations and got.status is want.status
        assert len(got.trace) == len(want.trace)
        for a, b in zip(got.trace, want.trace, strict=True):
            np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(solver.solve(list(v), list(LO), list(HI), list(u0)).u,
                                      solver.solve(v, LO, HI, u0).u)
    solver = compiled.SlsSolver(F18.B)
    lists = [list(v) + [0.0], list(LO)[:-1], list(HI)[:-1], list(u0)[:-1], list(W)[:-1]]
    with pytest.raises(DimensionError, match="v must have length 3, got 4"):
        solver.solve(*lists)
    with pytest.raises(DimensionError, match="v must have length 3, got 4"):
        fa.mls_alloc(F18.B, *lists[:3], u0=lists[3], W0=lists[4])
    with pytest.raises(DimensionError, match="u0 must have length 8"):
        fa.wls_alloc(F18.B, list(v), list(LO), list(HI), u0=list(u0)[:-1])
    with pytest.raises(InvalidValueError, match="umin > umax"):
        solver.solve(list(v), list(HI), list(LO))
    with pytest.raises(InvalidValueError, match="W0 entries"):
        fa.sls_alloc(F18.B, list(v), list(LO), list(HI), u0=list(u0), W0=[3] * 8)
    with pytest.raises(ArgumentTypeError, match="v must be real"):
        fa.wls_alloc(F18.B, [0.1, 1j, 0.0], list(LO), list(HI))


def test_lists_of_numpy_complex_scalars_are_refused():
    """``np.array(x, float64)`` of a list holding numpy complex scalars drops their imaginary
    parts with only a warning: every list path (all five packed, one list alone, a W0 list)
    refuses them instead, naming the argument."""
    c = np.complex128(1 + 1e-3j)
    v, u0 = list(np.ascontiguousarray(V[:, 40]) * c), list((LO + HI) / 2)
    solver = compiled.MlsSolver(F18.B)
    for call, name in ((lambda: solver.solve(v, list(LO), list(HI), u0, [0] * 8), "v"),
                       (lambda: fa.wls_alloc(F18.B, v, list(LO), list(HI)), "v"),
                       (lambda: solver.solve(V[:, 40], LO, HI, u0, [0, c, 0, 0, 0, 0, 0, 0]), "W0"),
                       (lambda: fa.sls_alloc(F18.B, V[:, 40], list(LO * c), HI), "umin")):
        with pytest.raises(ArgumentTypeError, match=f"{name} must be real"):
            call()


def test_float32_vectors_take_the_float32_entry(monkeypatch):
    """v, umin, umax (and u0) all float32 -- contiguous or strided -- reach the entries' float32
    signature as they are (no copy) and give the answers of the float64 call on their widened
    values, bit for bit, with every working-set kind, in ``solve_next`` and the drop-ins (with
    a trace); float32 mixed with float64 is widened first; bad values are named as before."""
    calls = []
    solver = compiled.SlsSolver(F18.B)
    ref = compiled.SlsSolver(F18.B)
    fast32 = solver._solve32
    solver._solve32 = lambda *a: calls.append(1) or fast32(*a)
    kernels = solvers._ALLOC or solvers._alloc_kernels()
    monkeypatch.setattr(solvers, "_ALLOC", [kernels[0], lambda *a: calls.append(2) or kernels[1](*a)])
    wide = lambda x: x.astype(np.float64)
    lo32, hi32 = LO.astype(np.float32), np.repeat(HI.astype(np.float32), 2)[::2]
    prev = ref.solve(V[:, 10], LO, HI)
    for n in (20, 40, 60):
        v32 = V[:, n].astype(np.float32)
        u32 = prev.u.astype(np.float32)
        for W0 in (None, prev.W, prev.W.astype(float), prev.W.astype(np.int64)):
            u0 = None if W0 is None else u32
            got = solver.solve(v32, lo32, hi32, u0, W0)
            want = ref.solve(wide(v32), wide(lo32), wide(hi32), None if u0 is None else wide(u0), W0)
            np.testing.assert_array_equal(got.u, want.u)
            np.testing.assert_array_equal(got.W, want.W)
            assert got[2:] == want[2:]
        mixed = solver.solve(v32, LO, HI)
        np.testing.assert_array_equal(mixed.u, ref.solve(wide(v32), LO, HI).u)
        np.testing.assert_array_equal(solver.solve_next(v32, lo32, hi32).u,
                                      ref.solve_next(wide(v32), wide(lo32), wide(hi32)).u)
        for name in ("wls", "sls", "mls"):
            f = getattr(fa, f"{name}_alloc")
            r = f(F18.B, v32, lo32, hi32, u0=u32, W0=prev.W, trace=True)
            s = f(F18.B, wide(v32), wide(lo32), wide(hi32), u0=wide(u32), W0=prev.W, trace=True)
            np.testing.assert_array_equal(r.u, s.u)
            assert r.status == s.status and r.iterations == s.iterations
            np.testing.assert_array_equal(np.array(r.trace), np.array(s.trace))
        prev = want
    assert calls.count(1) == 15 and calls.count(2) == 9  # (the mixed calls widened instead)
    bad = V[:, 5].astype(np.float32)
    bad[1] = np.nan
    with pytest.raises(InvalidValueError, match="v contains NaN"):
        solver.solve(bad, lo32, hi32)
    with pytest.raises(InvalidValueError, match="umin > umax"):
        fa.wls_alloc(F18.B, V[:, 5].astype(np.float32), hi32 + 1, hi32)
    with pytest.raises(DimensionError, match="umin must have length 8"):
        solver.solve(V[:, 5].astype(np.float32), lo32[:7], hi32)
