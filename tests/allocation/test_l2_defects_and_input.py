"""Regression tests for QCAT's known defects (each must be absent) and input validation."""

import numpy as np
import pytest

from flightopt.allocation import (
    AllocationProblem,
    allocate,
    mls_alloc,
    rate_limited_bounds,
    sls_alloc,
    wls_alloc,
)
from flightopt.allocation.reference import reference_sls
from flightopt.data import load_f18
from flightopt.exceptions import DimensionError, FlightoptError, InvalidValueError

SOLVERS = [wls_alloc, sls_alloc, mls_alloc]
B = [[2.0, 1.0]]


@pytest.mark.parametrize("solver", SOLVERS)
def test_u0_inconsistent_with_W0_still_optimal(solver):
    # (1) W0 says u1 sits at its upper bound while u0 is elsewhere: ours snaps u0 to W0 first.
    rng = np.random.default_rng(1)
    for _ in range(20):
        Bm = rng.standard_normal((3, 8))
        lo, hi = -np.ones(8), np.ones(8)
        v = Bm @ rng.uniform(-1.5, 1.5, 8)
        W0 = rng.integers(-1, 2, 8)
        u0 = rng.uniform(-1, 1, 8)
        cold = solver(Bm, v, lo, hi)
        warm = solver(Bm, v, lo, hi, u0=u0, W0=W0)
        assert warm.optimal
        np.testing.assert_allclose(warm.u, cold.u, atol=1e-9)


@pytest.mark.parametrize("solver", SOLVERS)
def test_hot_start_just_outside_box(solver):
    # (2) QCAT's SLS burnt imax when the hot start was an ulp outside the rate box.
    lo, hi = np.array([0.0, 1.0]), np.array([1.0, 2.0])
    u0 = np.nextafter(hi, np.inf)
    r = solver(B, 3.5, lo, hi, u0=u0, W0=[0, 0])
    assert r.optimal and r.iterations <= 5
    np.testing.assert_allclose(r.u[0], 1.0)


@pytest.mark.parametrize("solver", SOLVERS)
def test_nan_demand_is_an_error(solver):
    # (4) NaN in v ran QCAT to imax; ours refuses at once.
    with pytest.raises(InvalidValueError, match="v contains NaN"):
        solver(B, np.nan, [0, 0], [1, 1])


@pytest.mark.parametrize("solver", SOLVERS)
def test_crossed_bounds_are_an_error(solver):
    # (5) umin > umax returned a bound-violating u in QCAT.
    with pytest.raises(InvalidValueError, match="umin > umax for actuator 1"):
        solver(B, 1.0, [0, 2], [1, 1])


@pytest.mark.parametrize("solver", SOLVERS)
def test_active_bounds_are_exact(solver):
    # (7) actuators in the working set sit exactly on their bound, never 1e-8 off it.
    rng = np.random.default_rng(7)
    for _ in range(30):
        Bm = rng.standard_normal((3, 7))
        lo, hi = -rng.uniform(0.1, 1, 7), rng.uniform(0.1, 1, 7)
        r = solver(Bm, Bm @ rng.uniform(-2, 2, 7), lo, hi)
        assert np.all(r.u[r.W == 1] == hi[r.W == 1])
        assert np.all(r.u[r.W == -1] == lo[r.W == -1])
        assert np.all(r.u >= lo) and np.all(r.u <= hi)
        assert np.all(np.isfinite(r.u)) and np.all(r.multipliers[r.W != 0] >= -1e-9)


def test_mls_degenerate_coplanar_case_matches_reference():
    # (6) coplanar B with a zero row: several k x k submatrices are singular
    Bm = np.array([[0.0, 0.0, 1.0, -1.0], [1.0, 1.0, 0.5, 0.5], [1.0, 1.0, -0.2, 0.2]])
    for v in ([0.5, 3.0, 2.5], [0.0, 0.5, 0.1], [2.5, -3.0, 1.0]):
        p = AllocationProblem(Bm, v, -np.ones(4), np.ones(4))
        ref = reference_sls(p, "daqp").u
        for solver in (sls_alloc, mls_alloc):
            r = solver(Bm, v, -np.ones(4), np.ones(4))
            np.testing.assert_allclose(r.u, ref, atol=1e-9)


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(B=np.ones((2, 3)), v=[1.0], umin=np.zeros(3), umax=np.ones(3)), DimensionError, "v must have length 2"),
        (dict(B=np.ones((2, 3)), v=[1.0, 1.0], umin=np.zeros(2), umax=np.ones(3)), DimensionError, "umin must have length 3"),
        (dict(B=[[1.0, np.inf]], v=[1.0], umin=[0, 0], umax=[1, 1]), InvalidValueError, "B contains NaN or inf"),
        (dict(B=[[1.0, 1.0]], v=[1.0], umin=[0, np.nan], umax=[1, 1]), InvalidValueError, "umin contains NaN"),
        (dict(B=[[1.0, 1.0]], v=[1.0], umin=[0, 0], umax=[1, 1], Wu=[[1, 1], [1, 1]]), InvalidValueError, "Wu is singular"),
        (dict(B=[[1.0, 1.0]], v=[1.0], umin=[0, 0], umax=[1, 1], Wv=[[0.0]]), InvalidValueError, "Wv is singular"),
        (dict(B=[[1.0, 1.0]], v=[1.0], umin=[0, 0], umax=[1, 1], Wu=np.eye(3)), DimensionError, "Wu must have shape"),
        (dict(B=[[1.0, 1.0]], v=[1.0], umin=[0, 0], umax=[1, 1], ud=[0, 0, 0]), DimensionError, "ud must have length 2"),
        (dict(B="abc", v=[1.0], umin=[0, 0], umax=[1, 1]), TypeError, "B must be a numeric array"),
    ],
)
def test_bad_problem_input(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        AllocationProblem(**kwargs)
    for solver in SOLVERS:
        with pytest.raises(exc, match=match):
            solver(**kwargs)


def test_bad_solver_options():
    with pytest.raises(InvalidValueError, match="imax must be >= 1"):
        sls_alloc(B, 1.0, [0, 0], [1, 1], imax=0)
    with pytest.raises(TypeError, match="imax must be an integer"):
        wls_alloc(B, 1.0, [0, 0], [1, 1], imax=2.5)
    with pytest.raises(InvalidValueError, match="gamma must be > 0"):
        wls_alloc(B, 1.0, [0, 0], [1, 1], gamma=-1.0)
    with pytest.raises(InvalidValueError, match="W0 entries must be -1, 0 or"):
        wls_alloc(B, 1.0, [0, 0], [1, 1], W0=[2, 0])
    with pytest.raises(InvalidValueError, match="requires a diagonal Wu"):
        mls_alloc(B, 1.0, [0, 0], [1, 1], Wu=[[2, 1], [0, 1]])
    with pytest.raises(ValueError, match="unknown allocation method 'nope'"):
        allocate(AllocationProblem(B, 1.0, [0, 0], [1, 1]), method="nope")
    assert issubclass(InvalidValueError, FlightoptError)


def test_rank_deficient_B_is_solved_exactly():
    # rank(B) = 1 < k = 2: SLS/MLS minimise the residual first and WLS uses the smallest
    # nonzero singular value in eq. (8.5).
    Bm = np.array([[1.0, 2.0, 0.5], [2.0, 4.0, 1.0]])
    p = AllocationProblem(Bm, [1.0, 0.0], -np.ones(3), np.ones(3))
    ref = reference_sls(p, "daqp").u
    for solver in (sls_alloc, mls_alloc):
        np.testing.assert_allclose(solver(p.B, p.v, p.umin, p.umax).u, ref, atol=1e-10)
    with pytest.raises(InvalidValueError, match="B is zero"):
        wls_alloc(np.zeros((1, 2)), 1.0, [0, 0], [1, 1])


def test_rate_limited_bounds_eq_7_7():
    lo, hi = rate_limited_bounds([-1, -1], [1, 1], [0.95, 0.0], [-2, -0.5], [2, 0.5], 0.1)
    np.testing.assert_allclose(lo, [0.75, -0.05])
    np.testing.assert_allclose(hi, [1.0, 0.05])
    # previous position outside the position box by more than a rate step: collapse to the
    # reachable side, never crossed bounds
    lo, hi = rate_limited_bounds([-1], [1], [1.5], [-1], [1], 0.1)
    assert lo[0] == hi[0] == pytest.approx(1.4)
    with pytest.raises(InvalidValueError, match="T must be > 0"):
        rate_limited_bounds([-1], [1], [0], [-1], [1], 0.0)
    with pytest.raises(InvalidValueError, match="rate_min > rate_max"):
        rate_limited_bounds([-1], [1], [0], [1], [-1], 0.1)


@pytest.mark.parametrize("solver", SOLVERS)
def test_exact_ties_are_broken_by_the_lowest_index(solver):
    # Two actuators whose effectiveness differs in the last bit reach their bounds at steps
    # equal up to rounding: the first one is taken (plain argmin would take the second), so the
    # path does not depend on rounding and the compiled kernels can follow it.
    r = solver([[1.0, 1.0 + 2.0**-52, 0.5]], 2.6, [-1, -1, -1], [1, 1, 1], trace=True)
    assert r.optimal
    first_block = next(i for i, u in enumerate(r.trace[1:], 1) if np.any(np.abs(u[:2]) == 1))
    u = r.trace[first_block]
    assert u[0] == 1.0


def near_rank_cutoff_f18():
    """F-18 with B's third row nearly dependent (sigma3/sigma1 = 7e-11, just below the rank
    cut-off), demand 66: the point where SLS and MLS used to cycle to imax."""
    F = load_f18()
    Bm = F.B.copy()
    Bm[2] = 0.5 * Bm[0] - Bm[1] + 1e-9 * Bm[2]
    return Bm, F.v[:, 66], F.plim[:, 0], F.plim[:, 1]


@pytest.mark.parametrize("solver", [sls_alloc, mls_alloc])
def test_no_cycling_at_the_rank_cutoff(solver):
    # The null-space step (SLS) or minimum-norm step (MLS) kept sigma3 of C_F (relative
    # cut-off) while the multipliers treated C_F as rank 2 (absolute cut-off): a bound was
    # released with a spurious negative multiplier, blocked the next step at length 0, re-added.
    Bm, v, lo, hi = near_rank_cutoff_f18()
    r = solver(Bm, v, lo, hi, imax=1000)
    assert r.optimal and r.iterations <= 20
    assert np.all((lo <= r.u) & (r.u <= hi))
    U, s, Vt = np.linalg.svd(Bm)
    C = (U[:, :2] * s[:2]) @ Vt[:2]  # the rank-2 equality the solvers see
    free = r.W == 0
    assert np.linalg.matrix_rank(C[:, free]) == 2
    nu = np.linalg.lstsq(C[:, free].T, -r.u[free], rcond=None)[0]
    grad = r.u + C.T @ nu  # KKT of min ||u|| s.t. C u = C u*, u in the box
    np.testing.assert_allclose(grad[free], 0.0, atol=1e-12)
    np.testing.assert_allclose(-r.W * grad, r.multipliers, atol=1e-10)
    assert r.multipliers.min() >= 0.0
    np.testing.assert_allclose(r.u, (mls_alloc if solver is sls_alloc else sls_alloc)(
        Bm, v, lo, hi).u, atol=1e-10)


@pytest.mark.parametrize("eps", [1e-4, 1e-3])
def test_mls_on_an_ill_conditioned_B_agrees_with_sls(eps):
    # sigma3/sigma1 = 7e-6 and 7e-5: far above the rank cut-off, so the first-stage multipliers
    # are genuine however small (6e-11 x scale); counted as zero they freed bounds that the next
    # step pushed straight out again, and MLS cycled to imax on 8 and 1 of the 85 demands.
    F = load_f18()
    Bm = F.B.copy()
    Bm[2] = 0.5 * Bm[0] - Bm[1] + eps * Bm[2]
    lo, hi = F.plim[:, 0], F.plim[:, 1]
    for n in range(F.v.shape[1]):
        r = mls_alloc(Bm, F.v[:, n], lo, hi, imax=200)
        s = sls_alloc(Bm, F.v[:, n], lo, hi, imax=200)
        assert r.optimal and s.optimal
        np.testing.assert_allclose(r.u, s.u, rtol=0, atol=1e-9)  # the same two-stage problem
