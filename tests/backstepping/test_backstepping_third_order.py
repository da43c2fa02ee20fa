"""§4.2 design (Thm. 4.3, Cor. 4.4) and the (4.36) comparator; Ex. 4.2.4 (φ = x − 0.5 sin x)."""

import casadi as ca
import numpy as np
import pytest

from flightopt import thesis
from flightopt.backstepping.feedback_linearization import (
    singular_points,
    third_order_linearization,
)
from flightopt.backstepping.simulate import simulate
from flightopt.backstepping.third_order import (
    feasible_c2,
    flight_path_design,
    flight_path_set_point,
)
from flightopt.exceptions import InvalidValueError

PHI = lambda x: x - 0.5 * ca.sin(x)
phi_np = lambda x: x - 0.5 * np.sin(x)
RNG = np.random.default_rng(2)
X = RNG.uniform(-20, 20, (2000, 3))


def test_thm_4_3_law_and_proof_lyapunov():
    d = flight_path_design(PHI, [0.5, 0.5, 1.0])
    x1, x2, x3 = X.T
    np.testing.assert_allclose(d.u(X), -(x3 + 0.5 * (x2 + 0.5 * x1)), atol=1e-12)
    lo, hi = feasible_c2(0.5, 0.5, 1.0)
    c2 = 0.5 * (lo + hi)
    k1 = k2 = 0.5
    c1 = -(1 + k1) * (k1 - k2 * c2)
    xi = x2 - x1
    F = c2 * (xi**2 / 2 + 0.5 * (np.cos(xi) - 1))
    x2t, x3t = x2 + k1 * x1, x3 + k2 * (x2 + k1 * x1)
    V = k2**2 * (0.5 * c1 * x1**2 + 0.5 * x2t**2 + F) + 0.5 * x3t**2
    np.testing.assert_allclose(d.V(X), V, rtol=1e-9, atol=1e-9)
    p = phi_np(xi)
    vdot = (k2**2 * ((k1 - k2 * c2) * xi * p - k2 * x2t**2 - c2 * p**2)
            + k2 * (k2 * c2 + k1) * p * x3t - (1.0 - k2) * x3t**2)
    np.testing.assert_allclose(d.Vdot(X), vdot, rtol=1e-8, atol=1e-8)
    assert np.all(d.Vdot(X) < 0) and np.all(d.V(X) > 0)


def test_c2_interval_closes_at_the_gain_bound():
    assert feasible_c2(0.5, 0.5, 0.75) is None
    lo, _ = feasible_c2(0.5, 0.5, 0.76)
    assert lo == pytest.approx(1.0)


@pytest.mark.parametrize("k, ok", [
    ([-0.5, 0.5, 0.51], True),    # k1 <= 0: k3 > k2 suffices (4.24)
    ([0.0, 0.5, 0.51], True),
    ([-0.5, 0.5, 0.49], False),
    ([0.5, 0.5, 0.76], True),     # k1 > 0: k3 > k2 (1 + k1) = 0.75
    ([0.5, 0.5, 0.74], False),
    ([-1.0, 0.5, 1.0], False),    # k1 > -1 is required
])
def test_whole_printed_gain_set_4_24(k, ok):
    if not ok:
        with pytest.raises(InvalidValueError, match=r"4\.24"):
            flight_path_design(PHI, k)
        return
    d = flight_path_design(PHI, k)
    assert d.satisfied
    # the proof's V3 is a Lyapunov function for the accepted gains (independent sampling)
    pts = RNG.uniform(-5, 5, (20000, 3))
    assert np.all(d.V(pts) > 0) and np.all(d.Vdot(pts) < 0)


def test_c2_interval_for_nonpositive_k1():
    # k1 = 0: 4 c2 (k3 - k2) > k2^2 c2^2  <=>  0 < c2 < 4 (k3 - k2) / k2^2
    lo, hi = feasible_c2(0.0, 0.5, 1.0)
    assert lo == 0.0 and hi == pytest.approx(4 * 0.5 / 0.25)


def test_bad_gains_and_phi_rejected():
    with pytest.raises(InvalidValueError, match=r"\(4.24\)"):
        flight_path_design(PHI, [0.5, 0.5, 0.7])
    with pytest.raises(InvalidValueError, match=r"xi phi\(xi\) > 0"):
        flight_path_design(lambda x: x - 2 * ca.sin(x), [0.5, 0.5, 1.0])
    with pytest.raises(InvalidValueError, match="phi\\(0\\) must be 0"):
        flight_path_design(lambda x: x + 1, [0.5, 0.5, 1.0])
    with pytest.raises(InvalidValueError, match="c2"):
        flight_path_design(PHI, [0.5, 0.5, 1.0], c2=0.9)
    # well below k1/k2 the proof's V fails: sampling near the origin finds V̇ > 0
    d = flight_path_design(PHI, [0.5, 0.5, 1.0], c2=0.5, strict=False)
    assert not d.satisfied
    assert np.max(d.Vdot(RNG.uniform(-1, 1, (20000, 3)))) > 0


def test_feedback_linearisation_4_36_solves_linear_ode():
    d = third_order_linearization(PHI, 0.75, 1.5, 2.0)
    x0 = np.array([2.0, 0.0, 0.0])
    res = simulate(lambda t, x: np.asarray(d.closed_loop(x)).ravel(), x0, 10.0, samples=201)
    # y = x₁ obeys y‴ + 2ÿ + 1.5ẏ + 0.75y = 0 with y(0) = 2, ẏ = φ(−2), ÿ = φ′(−2)(0 − φ(−2))
    A = np.array([[0, 1, 0], [0, 0, 1], [-0.75, -1.5, -2.0]])
    y0 = np.array([2.0, phi_np(-2.0), (1 - 0.5 * np.cos(-2.0)) * (-phi_np(-2.0))])
    from scipy.linalg import expm

    y = np.array([(expm(A * t) @ y0)[0] for t in res.t])
    np.testing.assert_allclose(res.x[:, 0], y, atol=1e-6)


def test_singularity_of_4_36_detected():
    lift = lambda a: ca.sin(2 * a)  # φ′ = 0 at ±π/4 (a stall-like maximum)
    np.testing.assert_allclose(singular_points(lift, (-1, 1)), [-np.pi / 4, np.pi / 4], atol=1e-10)
    with pytest.raises(InvalidValueError, match="singular at alpha"):
        third_order_linearization(lift, 0.75, 1.5, 2.0, domain=(-1, 1))
    d = third_order_linearization(lift, 0.75, 1.5, 2.0, domain=(-0.5, 0.5))
    assert d.satisfied
    with pytest.raises(InvalidValueError, match="Hurwitz"):
        third_order_linearization(PHI, 4.0, 1.5, 2.0)


def test_cor_4_4_set_point_with_zero_crossing():
    lift = lambda a: a + 0.1 - 0.5 * ca.sin(a)
    r = 0.3
    d, x0 = flight_path_set_point(lift, [0.5, 0.5, 1.0], r)
    assert abs(x0 + 0.1 - 0.5 * np.sin(x0)) < 1e-12
    shift = np.array([r, r + x0, 0.0])
    res = simulate(lambda t, x: np.asarray(d.closed_loop(x)).ravel(), -shift, 60.0, samples=301)
    np.testing.assert_allclose(res.x[-1] + shift, shift, atol=1e-4)
    # in the original coordinates the closed loop is the lift model with the law (Cor. 4.4)
    xo = res.x[100] + shift
    u = -(xo[2] + 0.5 * (xo[1] - r - x0 + 0.5 * (xo[0] - r)))
    assert d.u(res.x[100]) == pytest.approx(u, abs=1e-12)


def test_ex4_2_4_reproduction_keys():
    data = thesis.reproduce("ex4.2.4")
    for law in ("backstepping", "feedback_linearization"):
        for s in ("+20", "-20"):
            run = data[law][s]
            assert set(run) == {"int_u2", "max_abs_u", "x2_sign_changes", "x1_final"}
            assert abs(run["x1_final"]) < 1e-3
    # the linear backstepping law starts at u(0) = −k₃k₂k₁x₁(0) = ∓5 and |u| never exceeds it
    assert data["backstepping"]["+20"]["max_abs_u"] == pytest.approx(5.0, rel=1e-9)
