"""``Solver.update(B, ud)``: a new B(x, delta0) and ud (Lemma 9.1) every sample, against the
readable solvers given the same data and against eq. (8.5) computed by LAPACK's SVD."""

import numpy as np
import numpy_spec as ref
import pytest

from flightopt.allocation import compiled, default_gamma
from flightopt.allocation.compiled import _kernels
from flightopt.allocation.compiled.solvers import make_pack
from flightopt.data import load_f18
from flightopt.exceptions import DimensionError, InvalidValueError

F18 = load_f18()
LO, HI = np.ascontiguousarray(F18.plim[:, 0]), np.ascontiguousarray(F18.plim[:, 1])
B7 = np.ascontiguousarray(F18.B[:, 1:])  # 3 x 7, the FCS's size
LO7, HI7 = LO[1:].copy(), HI[1:].copy()


def _samples(B, n, seed=0):
    """B(x) as a smooth family around B, ud and v per sample."""
    rng = np.random.default_rng(seed)
    m = B.shape[1]
    for i in range(n):
        Bn = B * (1.0 + 0.2 * np.sin(0.3 * i + rng.uniform(0, 0.1, B.shape)))
        yield Bn, 0.05 * rng.standard_normal(m), F18.v[:, (5 * i) % F18.v.shape[1]]


@pytest.mark.parametrize("method, Wu", [("wls", None), ("wls", np.diag([2.0, 1, 1, 3, 1, 1, 1])),
                                        ("sls", None), ("sls", np.diag(np.arange(1.0, 8))),
                                        ("mls", np.diag(np.arange(1.0, 8)))])
def test_update_then_solve_next_equals_the_reference_with_that_data(method, Wu):
    Wv = np.diag([1.0, 2.0, 0.5])
    solver = compiled.Solver(method, B7, Wv=Wv, Wu=Wu)
    alloc = getattr(ref, f"{method}_alloc")
    u = W = None
    for B, ud, v in _samples(B7, 25):
        s = solver.update(B, ud).solve_next(v, LO7, HI7)
        kw = {"gamma": default_gamma(B, Wv, np.eye(7) if Wu is None else Wu)} \
            if method == "wls" else {}
        r = alloc(B, v, LO7, HI7, Wv=Wv, Wu=Wu, ud=ud, u0=u, W0=W, **kw)
        np.testing.assert_allclose(s.u, r.u, rtol=0, atol=1e-10)
        np.testing.assert_array_equal(s.W, r.W)
        assert s.iterations == r.iterations and s.optimal == r.optimal
        if method == "wls":
            assert solver.gamma == pytest.approx(kw["gamma"], rel=1e-12)
        u, W = r.u, r.W


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_update_writes_the_pack_make_pack_builds(method):
    B, ud, _ = next(_samples(F18.B, 3, seed=4))
    Wu, Wv = np.diag(np.linspace(1.0, 3.0, 8)), np.array([[1.0, 0.2, 0], [0, 1, 0], [0, 0.1, 2]])
    solver = compiled.Solver(method, F18.B, Wv=Wv, Wu=Wu).update(B, ud)
    g = default_gamma(B, Wv, Wu) if method == "wls" else None
    F, I = make_pack(method, B, Wv, Wu, ud, g, 100)
    n = _kernels.layout(I[6], I[5], I[7], I[8], I[4], I[9], 0)[7]  # M1 ... fpar
    np.testing.assert_allclose(solver._F[:n], F[:n], rtol=1e-13, atol=1e-13 * np.abs(F).max())
    A = _kernels.ADDRESS  # (a WLS Solver carries the solves of both kernels: update may switch)
    head = np.r_[0:A, A + 2:_kernels.HEADER]
    np.testing.assert_array_equal(solver._I[head], I[head])
    used = A if I[1] > 0 or I[2] != 0 else A + 1  # (as _kernels.packed_solve)
    assert solver._I[used] == I[used] != 0


def test_update_with_a_fixed_gamma_and_a_general_wu():
    Wu = np.eye(7) + 0.1 * np.ones((7, 7))
    solver = compiled.WlsSolver(B7, Wu=Wu, gamma=1e3)
    for B, ud, v in _samples(B7, 5, seed=2):
        s = solver.update(B, ud).solve(v, LO7, HI7)
        r = ref.wls_alloc(B, v, LO7, HI7, Wu=Wu, ud=ud, gamma=1e3)
        np.testing.assert_allclose(s.u, r.u, rtol=0, atol=1e-10)
        assert solver.gamma == 1e3


def test_update_switches_between_the_structured_and_the_general_wls_kernel():
    # min |diag(Wu)| against 1e-5 ||[sqrt(gamma) B; Wu]||_F decides the structured kernel
    # (make_pack); a tiny weight with a fixed gamma crosses it as B grows
    Wu = np.diag([1e-3, 1, 1, 1, 1, 1, 1])
    solver = compiled.WlsSolver(B7, Wu=Wu, gamma=1.0)
    for scale in (1.0, 1e3, 1.0):
        B = scale * B7
        s = solver.update(B).solve(F18.v[:, 40] * scale, LO7, HI7)
        r = ref.wls_alloc(B, F18.v[:, 40] * scale, LO7, HI7, Wu=Wu, gamma=1.0)
        np.testing.assert_allclose(s.u, r.u, rtol=0, atol=1e-9)
        assert solver._I[1] == (3 if scale == 1.0 else 0) and s.optimal


def test_update_rejects_bad_input_and_leaves_the_solver_as_it_was():
    solver = compiled.WlsSolver(B7)
    v = F18.v[:, 10]
    before = solver.solve(v, LO7, HI7).u.copy()
    g = solver.gamma
    bad = B7.copy()
    bad[1, 2] = np.nan
    with pytest.raises(InvalidValueError, match="B contains NaN"):
        solver.update(bad)
    with pytest.raises(InvalidValueError, match="ud contains NaN"):
        solver.update(B7, np.full(7, np.inf))
    with pytest.raises(DimensionError, match="B must have shape"):
        solver.update(B7[:, :5])
    with pytest.raises(DimensionError, match="ud must have length"):
        solver.update(B7, np.zeros(3))
    with pytest.raises(InvalidValueError, match="B is zero"):
        solver.update(np.zeros((3, 7)))
    assert solver.gamma == g
    np.testing.assert_array_equal(solver.solve(v, LO7, HI7).u, before)
    # lists and Fortran-ordered arrays are data like any other
    s = solver.update(np.asfortranarray(2 * B7).tolist(), list(np.zeros(7))).solve(v, LO7, HI7)
    np.testing.assert_allclose(s.u, ref.wls_alloc(2 * B7, v, LO7, HI7).u, rtol=0, atol=1e-10)
