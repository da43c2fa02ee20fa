"""Generic backstepping step (Thm. 3.3) and strict-feedback recursion (3.15), against hand
derivations of thesis Ex. 3.2 / 3.3 / 3.4 and of a triple integrator."""

import casadi as ca
import numpy as np
import pytest

from flightopt.backstepping.inverse_optimal import inverse_optimal_cost
from flightopt.backstepping.simulate import simulate
from flightopt.backstepping.step import backstep, step_design, strict_feedback_design
from flightopt.exceptions import ArgumentTypeError, DimensionError, InvalidValueError

RNG = np.random.default_rng(0)


def ex3_2():
    # ẋ₁ = x₁ − x₁³ + x₂, ẋ₂ = u; W = x₁⁴/4, x₂,des = −x₁, k = 2.
    return step_design(lambda x, xi: x[0] - x[0] ** 3 + xi, lambda x: x[0] ** 4 / 4,
                       lambda x: -x[0], 2.0, 1)


def test_ex3_2_law_and_vdot_closed_form():
    design, virtual_rate = ex3_2()
    X = RNG.uniform(-5, 5, (200, 2))
    x1, x2 = X.T
    # Thesis: u = −3(x₁ + x₂), V̇ = −x₁⁶ − 2(x₁ + x₂)².
    np.testing.assert_allclose(design.u(X), -3 * (x1 + x2), atol=1e-10)
    np.testing.assert_allclose(design.Vdot(X), -x1**6 - 2 * (x1 + x2) ** 2, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(design.V(X), x1**4 / 4 + (x1 + x2) ** 2 / 2, rtol=1e-12)
    rate = np.asarray(virtual_rate(X.T)).ravel()
    np.testing.assert_allclose(rate, -x1**6, rtol=1e-10, atol=1e-12)


def test_ex3_3_virtual_control_eta():
    # Thesis Ex. 3.3: ẋ₁ = x₁³ + η, η = x₂⁵ + x₂, η̇ = ũ; W = x₁²/2, η_des = −2x₁³, (3.16):
    # ũ = −6x₁²(x₁³ + η) − x₁ − 2x₁³ − η (the printed u times 5x₂⁴ + 1), V̇ = −x₁⁴ − (η + 2x₁³)².
    design, _ = step_design(lambda x, xi: x[0] ** 3 + xi, lambda x: x[0] ** 2 / 2,
                            lambda x: -2 * x[0] ** 3, 1.0, 1)
    x1, x2 = RNG.uniform(-2, 2, (2, 200))
    eta = x2**5 + x2
    X = np.column_stack([x1, eta])
    printed_u = (-6 * x1**2 * (x1**3 + x2**5 + x2) - x1 - 2 * x1**3 - x2**5 - x2) / (5 * x2**4 + 1)
    np.testing.assert_allclose(design.u(X) / (5 * x2**4 + 1), printed_u, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(design.Vdot(X), -x1**4 - (eta + 2 * x1**3) ** 2, rtol=1e-10,
                               atol=1e-8)


def test_ex3_4_inverse_optimal_cost():
    design, _ = ex3_2()
    x = design.x
    f = ca.vertcat(x[0] - x[0] ** 3 + x[1], 0)
    g = ca.vertcat(0, 1)
    q, u_opt = inverse_optimal_cost(x, f, g, design.lyapunov(x), [[1 / 6]])
    X = RNG.uniform(-5, 5, (200, 2))
    x1, x2 = X.T
    qf = ca.Function("q", [x], [q, u_opt])
    qv, uv = (np.asarray(v).ravel() for v in qf(X.T))
    np.testing.assert_allclose(qv, x1**6 + 0.5 * (x1 + x2) ** 2, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(uv, design.u(X), atol=1e-10)


def test_vdot_matches_finite_differences_along_trajectory():
    design, _ = ex3_2()
    rhs = lambda t, x: np.asarray(design.closed_loop(x)).ravel()
    res = simulate(rhs, [1.5, -3.0], 5.0, samples=4001)
    V = design.V(res.x)
    assert np.all(np.diff(V) < 0)
    dV = np.gradient(V, res.t)
    np.testing.assert_allclose(dV[5:-5], design.Vdot(res.x)[5:-5], rtol=1e-3, atol=1e-4)


def test_step_with_input_gain():
    # ξ̇ = a + b u with a = ξ², b = 2: the law must give the same V̇ as with a = 0, b = 1.
    design, _ = step_design(lambda x, xi: x[0] - x[0] ** 3 + xi, lambda x: x[0] ** 4 / 4,
                            lambda x: -x[0], 2.0, 1, a=lambda x, xi: xi**2, b=2.0)
    X = RNG.uniform(-3, 3, (50, 2))
    x1, x2 = X.T
    np.testing.assert_allclose(design.u(X), (-3 * (x1 + x2) - x2**2) / 2, atol=1e-10)
    np.testing.assert_allclose(design.Vdot(X), -x1**6 - 2 * (x1 + x2) ** 2, rtol=1e-10, atol=1e-9)


def test_step_for_f_not_affine_in_xi():
    # ẋ = ξ + ξ³ (not affine in ξ), W = x²/2, ξ_des = −x: Ẇ|des = −x² − x⁴, so
    # V̇ = −x² − x⁴ − k(ξ + x)² whether Δ comes from quadrature or from the closed form
    # Δ = (ξ³ − ξ_des³)/(ξ − ξ_des) + 1 = ξ² + ξ ξ_des + ξ_des² + 1.
    X = RNG.uniform(-3, 3, (100, 2))
    ref = -X[:, 0] ** 2 - X[:, 0] ** 4 - 1.5 * X.sum(axis=1) ** 2
    x, xi = ca.SX.sym("x"), ca.SX.sym("xi")
    for delta in (None, xi**2 - xi * x + x**2 + 1):
        u, V = backstep(x, xi, xi + xi**3, x**2 / 2, -x, 1.5, delta=delta)
        vdot = ca.jtimes(V, ca.vertcat(x, xi), ca.vertcat(xi + xi**3, u))
        got = np.asarray(ca.Function("v", [ca.vertcat(x, xi)], [vdot])(X.T)).ravel()
        np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9)


def test_strict_feedback_triple_integrator_hand_derivation():
    # ẋ₁ = x₂, ẋ₂ = x₃, ẋ₃ = u, W₁ = x₁²/2, α₁ = −x₁, k₂ = k₃ = 1:
    # α₂ = −2x₁ − 2x₂, u = −3x₁ − 5x₂ − 3x₃ (derived by hand).
    d = strict_feedback_design(lambda x: [0, 0, 0], lambda x: [1, 1, 1], lambda x1: x1**2 / 2,
                               lambda x1: -x1, [1.0, 1.0])
    X = RNG.normal(size=(20, 3))
    np.testing.assert_allclose(d.u(X), X @ [-3.0, -5.0, -3.0], atol=1e-12)
    z2 = X[:, 1] + X[:, 0]
    z3 = X[:, 2] + 2 * X[:, 0] + 2 * X[:, 1]
    np.testing.assert_allclose(d.V(X), 0.5 * (X[:, 0] ** 2 + z2**2 + z3**2), atol=1e-12)
    np.testing.assert_allclose(d.Vdot(X), -(X[:, 0] ** 2 + z2**2 + z3**2), atol=1e-10)


def test_bad_inputs():
    x, xi = ca.SX.sym("x"), ca.SX.sym("xi")
    with pytest.raises(DimensionError, match="delta must have shape"):
        backstep(x, xi, x + xi**3, x**2 / 2, -x, 1.0, delta=ca.vertcat(xi, xi))
    with pytest.raises(InvalidValueError, match="depend on x only"):
        backstep(x, xi, x + xi, x**2 / 2 + xi, -x, 1.0)
    with pytest.raises(InvalidValueError, match="k must be > 0"):
        backstep(x, xi, x + xi, x**2 / 2, -x, 0.0)
    with pytest.raises(ArgumentTypeError, match="f must be a casadi SX"):
        backstep(x, xi, "x + xi", x**2 / 2, -x, 1.0)
    with pytest.raises(InvalidValueError, match="b must not be zero"):
        backstep(x, xi, x + xi, x**2 / 2, -x, 1.0, b=0.0)
    with pytest.raises(InvalidValueError, match="later states"):
        strict_feedback_design(lambda x: [x[1], 0], lambda x: [1, 1], lambda x1: x1**2,
                               lambda x1: -x1, [1.0])
