"""Ch. 6 input-disturbance designs (Thm. 6.1, Thm. 6.2, Cor. 6.1, integral control) on the
water tanks and the levitator, against the printed closed forms and linear error dynamics."""

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import expm

from flightopt import thesis
from flightopt.backstepping.disturbance import (
    InputDisturbanceSystem,
    adaptive_design,
    certainty_equivalence_design,
    integral_design,
    inverse_optimal_weights,
    observer_design,
)
from flightopt.backstepping.examples import (
    MAGLEV,
    maglev_acceleration,
    maglev_lq_gains,
    maglev_system,
    water_tank_system,
)
from flightopt.backstepping.simulate import simulate
from flightopt.exceptions import DimensionError, InvalidValueError
from flightopt.thesis.ch6 import MAGLEV_RUN

RNG = np.random.default_rng(6)
R_REF = 4.0
BOX = ((0.25, 20.0), (0.25, 20.0))


def _levels(n):
    return RNG.uniform(0.25, 20.0, (n, 2))


def _w1(x1, x2, a=1.0, r=R_REF):
    return (x1 - r) * (np.sqrt(x1) - np.sqrt(r)) + a * (x2 - r) * (np.sqrt(x2) - np.sqrt(r))


def test_tank_nominal_law_is_6_16():
    s = water_tank_system(a=1.0, b=0.5)
    x1, x2 = _levels(200).T
    u = np.sqrt(R_REF) + 0.5 * (R_REF - x1) + (R_REF - x2) / (np.sqrt(x1) + np.sqrt(R_REF))
    f = ca.Function("f", [s.x, s.p], [s.k, s.nominal_rate, s.V])
    k, vd, V = (np.asarray(v).ravel() for v in f(np.vstack([x1, x2]), R_REF))
    np.testing.assert_allclose(k, u, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(V, 0.5 * (x1 - R_REF) ** 2 + 0.5 * (x2 - R_REF) ** 2, rtol=1e-12)
    # the thesis's derivation: V̇ = −W₁(x) − b(x₁ − r)²
    np.testing.assert_allclose(vd, -_w1(x1, x2) - 0.5 * (x1 - R_REF) ** 2, rtol=1e-10,
                               atol=1e-10)


def test_thm_6_1_adaptive_vdot_and_update_6_17():
    s = water_tank_system()
    d = adaptive_design(s, 0.3)
    X = _levels(100)
    th_hat, theta = RNG.uniform(-3, 3, 100), RNG.uniform(-3, 3, 100)
    vdot = np.asarray(d.lyapunov_rate(X.T, th_hat[None], R_REF, theta[None])).ravel()
    nom = np.asarray(ca.Function("n", [s.x, s.p], [s.nominal_rate])(X.T, R_REF)).ravel()
    np.testing.assert_allclose(vdot, nom, rtol=1e-9, atol=1e-10)
    # (6.17): θ̂̇ = γₐ(x₁ − r)
    assert float(d.controller_rate([2.0, 5.0], [0.0], R_REF)) == pytest.approx(0.3 * (2.0 - 4.0))


def test_reduced_observer_error_obeys_linear_error_matrix():
    d = observer_design(water_tank_system(b=0.0), 1.0, 0.5, 0.5, observed=[0])
    theta = -3.0
    x0 = np.array([2.0, 3.0])
    z0 = np.array([x0[0] + 0.3, 0.5])

    def rhs(t, y):
        xd, zd = d.closed_loop(y[:2], y[2:], R_REF, theta, np.zeros(2))
        return np.r_[np.asarray(xd).ravel(), np.asarray(zd).ravel()]

    res = simulate(rhs, np.r_[x0, z0], 5.0, samples=51)
    A = np.array([[-1.0, 1.0], [-0.5, 0.0]])  # (6.10), poles −0.5 ± 0.5i
    np.testing.assert_allclose(np.linalg.eigvals(A), [-0.5 + 0.5j, -0.5 - 0.5j])
    e0 = np.r_[x0[0] - z0[0], theta - z0[1]]
    e = np.array([expm(A * t) @ e0 for t in res.t])
    np.testing.assert_allclose(np.c_[res.x[:, 0] - res.x[:, 2], theta - res.x[:, 3]], e,
                               atol=1e-7)
    # with Γ = b the control is the b = 0.5 law (6.16) minus θ̂
    s5 = water_tank_system(b=0.5)
    k = ca.Function("k", [s5.x, s5.p], [s5.k])
    assert float(d.control([2.0, 5.0], [1.0, 0.7], R_REF)) == pytest.approx(
        float(k([2.0, 5.0], R_REF)) - 0.7, rel=1e-12)


def test_thm_6_2_completion_of_squares_with_matrix_gamma():
    # ẋ = −x + (u + θ), x ∈ ℝ², V = ½|x|², k = 0: W = |x|²; Γ a full SPD matrix
    x = ca.SX.sym("x", 2)
    s = InputDisturbanceSystem(x=x, p=ca.SX.sym("p", 0), f=-x, B=ca.SX.eye(2),
                               k=ca.SX.zeros(2, 1), V=0.5 * ca.sumsqr(x))
    G = np.array([[2.0, 0.5], [0.5, 1.0]])
    d = observer_design(s, 1.5, 0.7, G)
    Gi = np.linalg.inv(G)
    for _ in range(50):
        xv, z, theta = RNG.normal(0, 2, 2), RNG.normal(0, 2, 4), RNG.normal(0, 2, 2)
        xt, tht = xv - z[:2], theta - z[2:]
        w = xv - 0.5 * Gi @ tht  # (V_xB)ᵀ − ½Γ⁻¹θ̃
        closed = -xv @ xv - xt @ xt - 0.75 * tht @ Gi @ tht - w @ G @ w
        assert float(d.lyapunov_rate(xv, z, [], theta)) == pytest.approx(closed, rel=1e-9,
                                                                        abs=1e-9)
        assert float(d.control(xv, z, [])[0]) == pytest.approx(-(G @ xv)[0] - z[2], rel=1e-12)


def test_cor_6_1_maglev_hypothesis_and_completion_of_squares():
    s = maglev_system()
    q, R = inverse_optimal_weights(s)
    KP, KD, P = maglev_lq_gains()
    assert (KP, KD) == pytest.approx((14.0, 100.0), rel=1e-10)
    Q = np.diag([196.0, 9972.0])
    f = ca.Function("qR", [s.x, s.p], [q, R])
    d = certainty_equivalence_design(s, 1.4, 1.0, 1.0, MAGLEV_RUN["box"], [0.0], observed=[1])
    for _ in range(50):
        xb, z, theta = RNG.normal(0, 1, 2), RNG.normal(0, 1, 2), RNG.normal(0, 2)
        qv, Rv = (float(v) for v in f(xb, 0.0))
        assert qv == pytest.approx(xb @ Q @ xb, rel=1e-9)  # (3.26): q = x̄ᵀQx̄
        assert Rv == pytest.approx(1.0, rel=1e-9)          # (3.27): R = R₀ = 1
        vxb = 2 * (P @ xb)[1]
        xt, tht = xb[1] - z[0], theta - z[1]
        closed = -qv - xt**2 - (0.5 * vxb - tht) ** 2
        assert float(d.lyapunov_rate(xb, z, 0.0, theta)) == pytest.approx(closed, rel=1e-8,
                                                                          abs=1e-8)
    with pytest.raises(InvalidValueError, match="R0"):
        certainty_equivalence_design(s, 1.4, 1.0, 0.5, MAGLEV_RUN["box"], [0.0], observed=[1])


def test_hurwitz_test_and_bad_inputs():
    s = water_tank_system()
    with pytest.raises(InvalidValueError, match="Hurwitz"):
        observer_design(s, np.diag([-1.0, 1.0]), 0.5, 0.1)
    with pytest.raises(InvalidValueError, match="Hurwitz"):
        observer_design(s, 1.0, [[-0.5, 0.0]], 0.1)
    with pytest.raises(InvalidValueError, match="unobserved rows"):
        observer_design(s, 1.0, 0.5, 0.1, observed=[1])
    with pytest.raises(InvalidValueError, match="Gamma positive definite"):
        observer_design(s, 1.0, 0.5, [[-1.0]])
    x = ca.SX.sym("x", 2)
    bad = InputDisturbanceSystem(x=x, p=ca.SX.sym("p", 0), f=-x, B=ca.vertcat(1 + x[0] ** 2, 0),
                                 k=-x[:1], V=ca.sumsqr(x))
    with pytest.raises(InvalidValueError, match="B must be constant"):
        observer_design(bad, 1.0, 0.5, 0.1)
    with pytest.raises(DimensionError, match="B must have 2 rows"):
        InputDisturbanceSystem(x=x, p=ca.SX.sym("p", 0), f=-x, B=ca.SX.ones(3, 1), k=-x[:1],
                               V=ca.sumsqr(x))
    with pytest.raises(InvalidValueError, match="gamma must be > 0"):
        adaptive_design(s, -0.3)
    with pytest.raises(InvalidValueError, match="b must be >= 0"):
        water_tank_system(b=-0.5)
    with pytest.raises(InvalidValueError, match="Hurwitz"):
        integral_design(s, 5.0, s.x[1] - s.p, equilibrium=[R_REF, R_REF], p_value=[R_REF])


def test_second_ball_acceleration():
    # at the single-ball hover force, s = 0 adds the full g, s = 1 nothing
    u = 1.0
    f1 = MAGLEV["g"] - maglev_acceleration(0.3, u)
    assert maglev_acceleration(0.3, u, second_ball_share=0.0) == pytest.approx(MAGLEV["g"] - f1 / 2)
    assert maglev_acceleration(0.3, u, second_ball_share=1.0) == pytest.approx(MAGLEV["g"] - f1)


def test_water_tank_and_maglev_reproductions():
    tanks = thesis.reproduce("water-tanks")
    assert set(tanks) == {"observer", "adaptive", "integral"}
    for run in tanks.values():
        assert set(run) == {"err_after_leak", "err_after_inflow", "t90_theta", "x1_final"}
    # input disturbance (leak) rejected by the observer; the unmodelled inflow is not
    assert abs(tanks["observer"]["err_after_leak"]) < 0.05
    assert tanks["observer"]["err_after_inflow"] > 1.0
    assert 0 < tanks["observer"]["t90_theta"] < tanks["adaptive"]["t90_theta"]
    # §6.4.1: (6.18) "forces the upper tank to maintain its nominal level x₁ = 4"
    assert tanks["adaptive"]["x1_final"] == pytest.approx(R_REF, abs=0.02)
    # only integral control regulates x₂ despite the inflow
    assert abs(tanks["integral"]["err_after_inflow"]) < 0.1
    mag = thesis.reproduce("maglev")
    c, g = MAGLEV_RUN["force_ratio"], MAGLEV["g"]
    theta = -g * (1 - 1 / c)
    # without adaptation the PD law settles where K_P e = θ: e = θ / K_P
    assert mag["steady_error_without"] == pytest.approx(theta / mag["K_P"], rel=0.05)
    assert abs(mag["steady_error_with_adaptation"]) < 0.1 * abs(mag["steady_error_without"])
    assert mag["theta_hat_square_end"] == pytest.approx(theta, rel=0.01)
    s = MAGLEV_RUN["second_ball_share"]
    assert mag["theta_hat_rise_second_ball"] == pytest.approx(g / c * (1 - s) / (1 + s), rel=0.01)


def test_lyapunov_solution_is_exact_and_agrees_with_scipy():
    from scipy.linalg import solve_continuous_lyapunov

    from flightopt.backstepping.disturbance import lyapunov_solution

    # §6.4.1 reduced observer (k1 = 1, k2 = 0.5, Gamma = b = 0.5): solved by hand, Q is integer
    A = np.array([[-1.0, 1.0], [-0.5, 0.0]])
    Q = lyapunov_solution(A, np.diag([1.0, 2.0]))
    assert Q.tolist() == [[1.0, -1.0], [-1.0, 4.0]]
    rng = np.random.default_rng(3)
    for n in (2, 3, 4):
        A = rng.standard_normal((n, n)) - (n + 2) * np.eye(n)
        M = np.diag(rng.uniform(0.5, 2.0, n))
        Q = lyapunov_solution(A, M)
        np.testing.assert_allclose(Q, solve_continuous_lyapunov(A.T, -M), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(Q @ A + A.T @ Q, -M, atol=1e-12)
