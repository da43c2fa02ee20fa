"""The public allocators run the compiled kernels by default and give the readable NumPy
iteration's answers (``engine="numpy"``, the specification) iterate for iterate."""

import subprocess
import sys

import numpy as np
import numpy_spec as spec
import pytest

import flightopt.allocation as fa
from flightopt.data import load_admire, load_f18
from flightopt.exceptions import DimensionError, InvalidValueError

F18 = load_f18()
ADMIRE = load_admire()
LO, HI = F18.plim[:, 0], F18.plim[:, 1]
WU2 = np.diag([10.0, 10, 1, 1, 1, 1, 1, 1])


def _same_result(a, b, atol=1e-12):
    assert a.method == b.method and a.status is b.status and a.iterations == b.iterations
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=atol)
    np.testing.assert_array_equal(a.W, b.W)
    np.testing.assert_allclose(a.residual, b.residual, rtol=0, atol=atol)
    np.testing.assert_allclose(a.multipliers, b.multipliers, rtol=1e-8, atol=1e-9)
    assert a.attained == b.attained
    assert set(a.info) == set(b.info)
    if a.trace is not None:
        assert len(a.trace) == len(b.trace)
        np.testing.assert_allclose(np.array(a.trace), np.array(b.trace), rtol=0, atol=atol)


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
@pytest.mark.parametrize("Wu", [None, WU2], ids=["I", "diag"])
def test_default_engine_follows_the_numpy_iterates(method, Wu):
    fast, slow = getattr(fa, f"{method}_alloc"), getattr(spec, f"{method}_alloc")
    u = W = None
    for n in range(0, F18.v.shape[1], 7):
        a = fast(F18.B, F18.v[:, n], LO, HI, Wu=Wu, u0=u, W0=W, trace=True)
        b = slow(F18.B, F18.v[:, n], LO, HI, Wu=Wu, u0=u, W0=W, trace=True)
        _same_result(a, b)
        assert a.info.get("gamma") == pytest.approx(b.info.get("gamma"), rel=1e-14)
        assert a.info.get("phase_iterations") == b.info.get("phase_iterations")
        u, W = a.u, a.W


@pytest.mark.parametrize("method", ["wls", "sls", "mls", "cgi", "fxp"])
def test_allocate_and_the_coplanar_admire_case(method):
    lo, hi = ADMIRE.plim[:, 0], ADMIRE.plim[:, 1]
    for n in (40, 100, 160):
        prob = fa.AllocationProblem(ADMIRE.B, ADMIRE.v[:, n], lo, hi)
        a = fa.allocate(prob, method)
        b = fa.allocate(prob, method, engine="numpy")
        _same_result(a, b, atol=1e-11)


def test_heuristics_follow_their_numpy_versions():
    for n in (10, 60):
        _same_result(fa.cgi_alloc(F18.B, F18.v[:, n], LO, HI, Wu=WU2),
                     spec.cgi_alloc(F18.B, F18.v[:, n], LO, HI, Wu=WU2))
        _same_result(fa.fxp_alloc(F18.B, F18.v[:, n], LO, HI, imax=50),
                     spec.fxp_alloc(F18.B, F18.v[:, n], LO, HI, imax=50))


@pytest.mark.parametrize("method", ["wls", "sls", "cgi"])
def test_simulate_allocation_defaults_to_the_compiled_engine(method):
    a = fa.simulate_allocation(F18.B, F18.v, F18.plim, F18.rlim, F18.T["T2"], method=method)
    b = spec.simulate_allocation(F18.B, F18.v, F18.plim, F18.rlim, F18.T["T2"], method=method)
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(a.W, b.W)
    np.testing.assert_array_equal(a.optimal, b.optimal)


@pytest.mark.parametrize("method", ["sls", "wls", "mls"])
def test_dynamic_allocation_takes_each_sample_s_ud_by_update(method):
    W1, W2 = np.diag([1.0, 1, 2, 2, 1, 1, 1, 1]), np.diag([3.0, 3, 1, 1, 1, 1, 1, 1])
    kw = dict(rlim=F18.rlim, T=F18.T["T2"], method=method)
    a = fa.simulate_dynamic_allocation(F18.B, F18.v[:, :60], F18.plim, W1, W2, **kw)
    b = spec.simulate_dynamic_allocation(F18.B, F18.v[:, :60], F18.plim, W1, W2, **kw)
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(a.W, b.W)
    one = fa.dynamic_allocate(F18.B, F18.v[:, 5], LO, HI, W1, W2, np.zeros(8), a.u[:, 4],
                              method=method)
    ref = fa.dynamic_allocate(F18.B, F18.v[:, 5], LO, HI, W1, W2, np.zeros(8), a.u[:, 4],
                              method=method, engine="numpy")
    _same_result(one, ref, atol=1e-11)


def test_the_pack_cache_compares_by_content():
    B = F18.B.copy()
    first = fa.wls_alloc(B, F18.v[:, 30], LO, HI)
    B[0] *= 2.0  # the same array object, other values
    again = fa.wls_alloc(B, F18.v[:, 30], LO, HI)
    _same_result(again, spec.wls_alloc(B, F18.v[:, 30], LO, HI))
    assert not np.allclose(first.u, again.u)


def test_engine_and_validation_errors():
    with pytest.raises(InvalidValueError, match="engine must be"):
        fa.wls_alloc(F18.B, F18.v[:, 0], LO, HI, engine="fortran")
    with pytest.raises(InvalidValueError, match="engine must be"):
        fa.simulate_allocation(F18.B, F18.v, F18.plim, engine="C")
    with pytest.raises(DimensionError, match="v must have length 3"):
        fa.wls_alloc(F18.B, [1.0, 2.0], LO, HI)
    with pytest.raises(InvalidValueError, match="umin > umax for actuator 0"):
        fa.sls_alloc(F18.B, F18.v[:, 0], HI, LO)
    with pytest.raises(InvalidValueError, match="Wv is singular"):
        fa.wls_alloc(F18.B, F18.v[:, 0], LO, HI, Wv=np.zeros((3, 3)))
    with pytest.raises(InvalidValueError, match="gamma must be"):
        fa.wls_alloc(F18.B, F18.v[:, 0], LO, HI, gamma=-1.0)
    with pytest.raises(InvalidValueError, match="diagonal Wu"):
        fa.mls_alloc(F18.B, F18.v[:, 0], LO, HI, Wu=np.ones((8, 8)) + np.eye(8))
    with pytest.raises(InvalidValueError, match="imax must be"):
        fa.wls_alloc(F18.B, F18.v[:, 0], LO, HI, imax=0)


def test_importing_the_package_compiles_nothing():
    code = ("import sys, flightopt.allocation, flightopt.cli; "
            "print('numba' in sys.modules, 'flightopt.allocation.compiled' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
