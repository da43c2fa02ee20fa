"""Thm. 9.1 (the optimal dynamic allocation filter), Cor. 9.1 and Thm. 9.2."""

import numpy as np
import pytest
import scipy.optimize
from hypothesis import given, settings
from hypothesis import strategies as st

from flightopt.allocation import dynamic_allocation_filter, filter_eigenvalue_check
from flightopt.exceptions import DimensionError, InvalidValueError


def _random_spd(rng, m, singular=False):
    M = rng.standard_normal((m, m))
    if singular:
        M[:, 0] = 0.0
    return M @ M.T + (0.0 if singular else 0.1 * np.eye(m))


def _direct_solve(B, W1, W2, u_s, u_prev, v):
    """Minimise (9.2) with scipy's SLSQP, an independent reference."""
    def cost(u):
        return np.sum((W1 @ (u - u_s)) ** 2) + np.sum((W2 @ (u - u_prev)) ** 2)

    def grad(u):
        return 2 * W1.T @ W1 @ (u - u_s) + 2 * W2.T @ W2 @ (u - u_prev)

    res = scipy.optimize.minimize(cost, np.linalg.pinv(B) @ v, jac=grad, method="SLSQP",
                                  constraints=[{"type": "eq", "fun": lambda u: B @ u - v,
                                                "jac": lambda u: B}],
                                  options={"ftol": 1e-15, "maxiter": 500})
    assert res.success
    return res.x


@pytest.mark.parametrize("seed", range(5))
def test_theorem_9_1_matches_direct_solution(seed):
    rng = np.random.default_rng(seed)
    k, m = 2 + seed % 2, 5
    B = rng.standard_normal((k, m))
    W1 = _random_spd(rng, m, singular=seed % 2 == 1)  # Assumption 9.1 only needs W1^2 + W2^2 > 0
    W2 = _random_spd(rng, m)
    u_s, u_prev, v = rng.standard_normal(m), rng.standard_normal(m), rng.standard_normal(k)
    f = dynamic_allocation_filter(B, W1, W2, 0.1)
    u = f.E @ u_s + f.F @ u_prev + f.G @ v
    np.testing.assert_allclose(u, _direct_solve(B, W1, W2, u_s, u_prev, v), atol=1e-6)
    np.testing.assert_allclose(B @ u, v, atol=1e-12)


def test_state_space_form_reproduces_the_recursion():
    rng = np.random.default_rng(7)
    B = rng.standard_normal((2, 4))
    S = np.linalg.pinv(B)
    f = dynamic_allocation_filter(B, np.eye(4), np.diag([3.0, 1.0, 0.0, 2.0]), 0.05, S)
    A, Bs, C, D = f.state_space()
    V = rng.standard_normal((2, 30))
    u_prev, x = np.zeros(4), np.zeros(4)
    for v in V.T:
        u_rec = f.E @ (S @ v) + f.F @ u_prev + f.G @ v
        u_ss = C @ x + D @ v
        np.testing.assert_allclose(u_ss, u_rec, atol=1e-12)
        x = A @ x + Bs @ v
        u_prev = u_rec


def test_frequency_response_shares_and_dc_gain():
    rng = np.random.default_rng(3)
    B = rng.standard_normal((3, 6))
    S = np.linalg.pinv(B)
    f = dynamic_allocation_filter(B, 2 * np.eye(6), np.diag(np.arange(1.0, 7.0)), 0.02, S)
    w = np.array([0.0, 1.0, 10.0, np.pi / 0.02])
    H = f.frequency_response(w)
    # at omega = 0 the filter's gain is (I - F)^-1 G_tot, which must equal S (u -> u_s)
    np.testing.assert_allclose(H[0], S, atol=1e-10)
    # at Nyquist z = -1: H = -(-I - F)^-1 G_tot
    np.testing.assert_allclose(H[-1], np.linalg.solve(np.eye(6) + f.F, f.G_tot), atol=1e-10)
    np.testing.assert_allclose(f.virtual_control_shares(w).sum(axis=2), 1.0, atol=1e-10)


def test_static_design_is_the_pseudo_inverse():
    rng = np.random.default_rng(4)
    B = rng.standard_normal((3, 7))
    f = dynamic_allocation_filter(B, 2 * np.eye(7), np.zeros((7, 7)), 0.02)
    np.testing.assert_allclose(f.G_tot, np.linalg.pinv(B), atol=1e-12)
    np.testing.assert_allclose(f.F, 0.0, atol=1e-14)


weights = st.lists(st.floats(0.0, 10.0), min_size=5, max_size=5)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), w1=weights, w2=weights, full=st.booleans())
def test_theorem_9_2_eigenvalues(seed, w1, w2, full):
    rng = np.random.default_rng(seed)
    w1 = np.array(w1) + (0.5 if full else 0.0)
    w2 = np.array(w2)
    if np.min(w1**2 + w2**2) < 1e-3:
        w2 = w2 + 1.0
    B = rng.standard_normal((2, 5))
    if full:  # non-diagonal W1, nonsingular
        Q = np.linalg.qr(rng.standard_normal((5, 5)))[0]
        W1 = Q @ np.diag(w1) @ Q.T
    else:
        W1 = np.diag(w1)
    f = dynamic_allocation_filter(B, W1, np.diag(w2), 0.1)
    lam = np.linalg.eigvals(f.F)  # independent of the check's own computation
    assert np.abs(lam.imag).max() < 1e-7
    assert lam.real.min() > -1e-9 and lam.real.max() < 1 + 1e-9
    check = filter_eigenvalue_check(f)
    assert check.holds
    assert 1 - lam.real.max() >= check.gap_bound - 1e-12  # the theorem's bound on the gap
    if full:
        assert lam.real.max() < 1 - 1e-9
        assert check.stable


def test_a_nearly_singular_W1_is_not_asked_for_a_gap_below_the_tolerance():
    """W1 = diag(1, 1, 6e-5, 6e-5, 1e-10) is nonsingular, but F's largest eigenvalue is within
    1e-9 of 1 (8.4e-10 below it), closer than the check's tolerance: the check holds with
    ``stable`` False, since the theorem's gap sigma_min(W1)^2 / lambda_max(W1^2 + W2^2) =
    1e-20 / 4 is below that tolerance (the case hypothesis found, seed 0)."""
    w1 = np.array([1.0, 1.0, 6.103515625e-05, 6.103515625e-05, 1e-10])
    w2 = np.array([1.0, 1.0, 1.0, 1.0, 2.0])
    B = np.random.default_rng(0).standard_normal((2, 5))
    f = dynamic_allocation_filter(B, np.diag(w1), np.diag(w2), 0.1)
    check = filter_eigenvalue_check(f)
    assert check.w1_nonsingular and not check.stable and check.holds
    assert check.gap_bound == pytest.approx(1e-20 / np.max(w1**2 + w2**2), rel=1e-12)
    gap = 1 - np.linalg.eigvals(f.F).real.max()
    assert check.gap_bound <= gap < 1e-9


def test_eigenvalue_one_when_w1_singular():
    # an actuator that does not act on v, with a rate weight but no position weight, keeps its
    # previous value: F has the eigenvalue 1 and the filter is only marginally stable
    B = np.array([[1.0, 1.0, 0.0]])
    f = dynamic_allocation_filter(B, np.diag([1.0, 1.0, 0.0]), np.diag([0.0, 0.0, 1.0]), 1.0)
    check = filter_eigenvalue_check(f)
    assert not check.w1_nonsingular and not check.stable and check.holds
    assert check.eigenvalues.max() == pytest.approx(1.0)


def test_bad_inputs():
    B = np.ones((2, 3)) + np.eye(2, 3)
    with pytest.raises(InvalidValueError, match="Assumption 9.1"):
        dynamic_allocation_filter(B, np.diag([1.0, 0.0, 1.0]), np.diag([1.0, 0.0, 0.0]), 0.1)
    with pytest.raises(InvalidValueError, match="symmetric"):
        dynamic_allocation_filter(B, np.triu(np.ones((3, 3))), np.eye(3), 0.1)
    with pytest.raises(InvalidValueError, match="full row rank"):
        dynamic_allocation_filter(np.ones((2, 3)), np.eye(3), np.eye(3), 0.1)
    with pytest.raises(DimensionError, match="W2"):
        dynamic_allocation_filter(B, np.eye(3), np.eye(4), 0.1)
    with pytest.raises(DimensionError, match="S"):
        dynamic_allocation_filter(B, np.eye(3), np.eye(3), 0.1, S=np.ones((2, 3)))
    with pytest.raises(InvalidValueError, match="T"):
        dynamic_allocation_filter(B, np.eye(3), np.eye(3), 0.0)
    f = dynamic_allocation_filter(B, np.eye(3), np.eye(3), 0.1)
    with pytest.raises(InvalidValueError, match="omega"):
        f.frequency_response([100.0])
    with pytest.raises(TypeError, match="filt"):
        filter_eigenvalue_check(np.eye(3))
