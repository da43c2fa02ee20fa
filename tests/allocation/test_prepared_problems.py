"""Problems prepared once per B and weights (``AllocationProblem.with_demand``, the pack cache
of the compiled drop-ins, CGI and FXP): the same fields, answers and messages as a problem
validated from scratch, and no answer from a stale entry when the caller's arrays change."""

import numpy as np
import pytest

import flightopt.allocation as fa
from flightopt.allocation import AllocationProblem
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
