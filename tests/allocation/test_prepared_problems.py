"""Problems prepared once per B and weights (``AllocationProblem.with_demand``, the pack cache
of the compiled drop-ins, CGI and FXP): the same fields, answers and messages as a problem
validated from scratch, and no answer from a stale entry when the caller's arrays change."""

import re

import numpy as np
import pytest

import flightopt.allocation as fa
from flightopt.allocation import AllocationProblem
from flightopt.allocation.compiled import solvers
from flightopt.data import load_f18
from flightopt.exceptions import ArgumentTypeError, DimensionError, InvalidValueError

F18 = load_f18()
LO, HI = np.ascontiguousarray(F18.plim[:, 0]), np.ascontiguousarray(F18.plim[:, 1])


def _fields(p):
    return {f: getattr(p, f) for f in ("B", "v", "umin", "umax", "Wv", "Wu", "ud")}


def test_with_demand_equals_a_problem_built_from_scratch():
    rng = np.random.default_rng(3)
    for _ in range(50):
        k, m = rng.integers(1, 5), rng.integers(1, 9)
        B, Wv, Wu = rng.standard_normal((k, m)), rng.random(k) + 0.1, rng.random(m) + 0.1
        ud = rng.standard_normal(m)
        base = AllocationProblem(B, np.zeros(k), -np.ones(m), np.ones(m), Wv, Wu, ud)
        v, lo = rng.standard_normal(k), -rng.random(m)
        hi = lo + rng.random(m)
        for args in ((v, lo, hi), (v.tolist(), tuple(lo), hi.astype(np.float32)),
                     (v[:, None], lo, hi)):
            got, want = base.with_demand(*args), AllocationProblem(B, *args, Wv, Wu, ud)
            for name, x in _fields(want).items():
                np.testing.assert_array_equal(_fields(got)[name], x, err_msg=name)
            assert got.k == k and got.m == m


@pytest.mark.parametrize("bad, error, match", [
    ((np.array([np.nan, 0.0, 0.0]), LO, HI), InvalidValueError, "v contains NaN or inf"),
    ((np.zeros(3), HI, LO), InvalidValueError, "umin > umax"),
    ((np.zeros(4), LO, HI), DimensionError, "v must have length 3"),
    ((np.zeros(3), LO[:-1], HI[:-1]), DimensionError, "umin must have length 8"),
    ((np.zeros(3, complex), LO, HI), ArgumentTypeError, "v must be real"),
    ((np.zeros(3), LO * 1e70, HI * 1e70), InvalidValueError, "max\\(\\|umin\\|, \\|umax\\|\\)"),
    ((np.full(3, 1e70), LO, HI), InvalidValueError, "\\|\\|Wv v\\|\\|"),
])
def test_with_demand_and_the_heuristics_name_bad_input_as_the_constructor(bad, error, match):
    base = AllocationProblem(F18.B, np.zeros(3), -np.ones(8), np.ones(8))
    with pytest.raises(error, match=match):
        AllocationProblem(F18.B, *bad)
    with pytest.raises(error, match=match):
        base.with_demand(*bad)
    for f in (fa.cgi_alloc, fa.fxp_alloc):
        with pytest.raises(error, match=match):
            f(F18.B, *bad)


def test_heuristics_follow_a_changed_B_and_weights():
    """The caller's B (one array object) changed in place between calls, other weights and
    gammas: each answer is the NumPy engine's on the data of that call."""
    B = F18.B.copy()
    v = np.ascontiguousarray(F18.v[:, 40])
    for step in range(4):
        for kw in ({}, {"Wu": np.linspace(1.0, 2.0, 8)}, {"Wv": [1.0, 2.0, 3.0]}):
            for f in (fa.cgi_alloc, fa.fxp_alloc):
                got = f(B, v, LO, HI, **kw)
                want = f(B, v, LO, HI, engine="numpy", **kw)
                np.testing.assert_allclose(got.u, want.u, rtol=0, atol=1e-12)
                np.testing.assert_array_equal(got.W, want.W)
            for gamma in (None, 10.0, 1e4):
                got = fa.fxp_alloc(B, v, LO, HI, gamma=gamma, u0=LO, **kw)
                want = fa.fxp_alloc(B, v, LO, HI, gamma=gamma, u0=LO, engine="numpy", **kw)
                np.testing.assert_allclose(got.u, want.u, rtol=0, atol=1e-12)
                assert got.info["gamma"] == want.info["gamma"]
        B[0, step] *= -1.5


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_a_new_ud_derives_the_pack_bit_for_bit(method):
    """The pack of a new ud, derived from the pack of ud = 0 (``solvers._with_ud``), holds the
    numbers of a pack built with that ud from scratch (``solvers._pack``), for random B,
    diagonal and full weights (MLS: diagonal) and k = 0; the answers are the NumPy engine's."""
    rng = np.random.default_rng(11)
    for k, m in ((3, 8), (2, 5), (0, 4)):
        B = rng.standard_normal((k, m))
        for Wu in (rng.random(m) + 0.5, None if method == "mls" else
                   np.eye(m) + 0.1 * np.ones((m, m))):
            ud = rng.standard_normal(m)
            base = solvers._pack(method, B, None, Wu, None, None, 100.0, None)
            want = solvers._pack(method, B, None, Wu, ud, None, 100.0, None)
            got = solvers._with_ud(base, ud)
            np.testing.assert_array_equal(got.F0, want.F0)
            np.testing.assert_array_equal(got.I0, want.I0)
            np.testing.assert_array_equal(got.prob.ud, want.prob.ud)
            f = getattr(fa, f"{method}_alloc")
            v, lo, hi = rng.standard_normal(k), -np.ones(m), np.ones(m)
            r, ref = f(B, v, lo, hi, Wu=Wu, ud=ud), f(B, v, lo, hi, Wu=Wu, ud=ud, engine="numpy")
            np.testing.assert_allclose(r.u, ref.u, rtol=0, atol=1e-10)
            assert r.status is ref.status
            if k:  # (k = 0: the kernels' projection counts no phase-1 iteration)
                assert r.iterations == ref.iterations


def test_a_bad_ud_is_named_as_before():
    base_args = (F18.B, np.zeros(3), LO, HI)
    for ud, error, match in (([np.nan] * 8, InvalidValueError, "ud contains NaN or inf"),
                             (np.zeros(7), DimensionError, "ud must have length 8"),
                             (np.zeros(8, complex), ArgumentTypeError, "ud must be real"),
                             (np.full(8, 1e70), InvalidValueError, "\\|\\|Wu ud\\|\\|")):
        for f in (fa.wls_alloc, fa.sls_alloc, fa.mls_alloc):
            with pytest.raises(error, match=match):
                f(*base_args, ud=ud)
        with pytest.raises(error, match=match):
            AllocationProblem(*base_args, ud=ud)


def test_object_arrays_are_never_served_from_the_cache():
    """B given as Python objects whose value changes in place (one array, the same objects at
    the same addresses): each call sees the new value (a key of the objects' addresses would
    return the answer of the old B)."""

    class Number:
        def __init__(self, x):
            self.x = x

        def __float__(self):
            return self.x

    B = np.array([[Number(float(x)) for x in row] for row in F18.B], dtype=object)
    v = np.ascontiguousarray(F18.v[:, 40])
    first = fa.wls_alloc(B, v, LO, HI)
    np.testing.assert_array_equal(first.u, fa.wls_alloc(F18.B, v, LO, HI).u)
    for row in B:
        for n in row:
            n.x *= 2.0
    np.testing.assert_array_equal(fa.wls_alloc(B, v, LO, HI).u, fa.wls_alloc(2 * F18.B, v, LO, HI).u)
    np.testing.assert_array_equal(fa.cgi_alloc(B, v, LO, HI).u, fa.cgi_alloc(2 * F18.B, v, LO, HI).u)


def test_dynamic_allocate_equals_the_numpy_engine_and_follows_changed_weights():
    rng = np.random.default_rng(5)
    m = 8
    W1, W2 = np.diag(rng.random(m) + 0.2), np.diag(rng.random(m))
    v = np.ascontiguousarray(F18.v[:, 40])
    for step in range(3):
        for method in ("sls", "wls", "mls", "cgi"):
            u_s, u_prev = rng.uniform(LO, HI) * 0.5, rng.uniform(LO, HI) * 0.5
            got = fa.dynamic_allocate(F18.B, v, LO, HI, W1, W2, u_s, u_prev, method=method)
            want = fa.dynamic_allocate(F18.B, v, LO, HI, W1, W2, u_s, u_prev, method=method,
                                       engine="numpy")
            np.testing.assert_allclose(got.u, want.u, rtol=0, atol=1e-10)
            merged = fa.merged_objective(W1, W2, u_s, u_prev)
            ref = fa.allocate(AllocationProblem(F18.B, v, LO, HI, None, merged.W, merged.ud),
                              method, u0=None, W0=None) if method != "cgi" else None
            if ref is not None:
                np.testing.assert_array_equal(got.u, ref.u)
        W1[step, step] *= 3.0  # (in place: the weights cache compares content)
        W2 = W2.copy()
        W2[step + 1, step + 1] += 0.5


def test_the_compiled_demand_check_refuses_what_the_constructor_refuses():
    """Random v and boxes over 140 decades, with NaN, inf and crossed bounds mixed in: the
    heuristics raise exactly when ``AllocationProblem`` does, with its message."""
    rng = np.random.default_rng(8)
    for _ in range(300):
        v = rng.standard_normal(3) * 10.0 ** rng.uniform(-70, 70)
        lo = -rng.random(8) * 10.0 ** rng.uniform(-70, 70)
        hi = rng.random(8) * 10.0 ** rng.uniform(-70, 70)
        if rng.random() < 0.1:
            (v, lo, hi)[rng.integers(3)][rng.integers(3)] = [np.nan, np.inf, 5.0][rng.integers(3)]
        try:
            AllocationProblem(F18.B, v, lo, hi)
        except InvalidValueError as exc:
            for f in (fa.cgi_alloc, fa.fxp_alloc):
                with pytest.raises(InvalidValueError, match=re.escape(str(exc))):
                    f(F18.B, v, lo, hi)
        else:
            for f in (fa.cgi_alloc, fa.fxp_alloc):
                u = f(F18.B, v, lo, hi).u
                assert np.all((u >= lo) & (u <= hi))


def test_heuristics_take_every_layout_without_compiling_again():
    """Read-only, strided, unaligned and big-endian v and box: the answers of contiguous arrays,
    and no new signature of the kernels (each would be a compile at run time)."""
    from flightopt.allocation.compiled import heuristics

    v = np.ascontiguousarray(F18.v[:, 40])
    want = {f: f(F18.B, v, LO, HI).u for f in (fa.cgi_alloc, fa.fxp_alloc)}
    kernels = (heuristics._cgi_loop, heuristics._fxp_loop, heuristics._demand_code)
    before = [len(k.signatures) for k in kernels]
    ro = v.copy()
    ro.flags.writeable = False
    unaligned = np.zeros(8 * 3 + 1, np.uint8)[1:].view(np.float64)
    unaligned[:] = v
    for x in (ro, np.repeat(v, 2)[::2], unaligned, v.astype(">f8")):
        for f in want:
            np.testing.assert_array_equal(f(F18.B, x, LO[::-1][::-1], HI.astype(">f8")).u, want[f])
    assert [len(k.signatures) for k in kernels] == before
