"""Thm. 5.1 rigid-body backstepping: φ = dω_des/dt against finite differences, V̇ closed form,
steady state (§5.2), the §5.4 example and bad inputs."""

import casadi as ca
import numpy as np
import pytest

from flightopt import thesis
from flightopt.backstepping.rigid_body import (
    flight_variables,
    references,
    rigid_body_design,
    steady_state,
)
from flightopt.exceptions import DimensionError, InvalidValueError
from flightopt.thesis.ch5 import example_design, simulate_scenario

RNG = np.random.default_rng(5)
INERTIA = np.array([[1.0, 0.1, 0.0], [0.1, 2.0, 0.2], [0.0, 0.2, 3.0]])
drag = lambda V: ca.vertcat(-0.1 * V[0] * ca.norm_2(V), 0.2 * V[1], -0.3 * V[2] * V[0])


def _states(n):
    X = RNG.uniform(-2, 2, (n, 6))
    X[:, 0] += 4.0
    return X


@pytest.mark.parametrize("force", [None, drag])
def test_phi_is_the_time_derivative_of_omega_des(force):
    d = rigid_body_design(1.0, 0.2, 0.2, 1.0, inertia=INERTIA, force=force)
    p = references(4.0, 0.4, 0.1, 0.5)
    for x in _states(5):
        xdot = np.asarray(d.closed_loop(x, p)).ravel()
        h = 1e-6
        fd = (np.asarray(d.omega_des(x + h * xdot, p)).ravel()
              - np.asarray(d.omega_des(x - h * xdot, p)).ravel()) / (2 * h)
        np.testing.assert_allclose(np.asarray(d.phi(x, p)).ravel(), fd, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("force", [None, drag])
def test_law_and_vdot_as_printed(force):
    m, k1, k2, k3, k4 = 2.0, 1.0, 0.3, 0.2, 1.5
    d = rigid_body_design(k1, k2, k3, k4, inertia=INERTIA, force=force, mass=m)
    p = references(4.0, 0.4, 0.1, 0.5)
    Vo, lam = p[:3], p[3]
    Ff = None if force is None else ca.Function("F", [s := ca.SX.sym("s", 3)], [force(s)])
    for x in _states(20):
        V, w = x[:3], x[3:]
        Fa = np.zeros(3) if Ff is None else np.asarray(Ff(V)).ravel() / m
        nV = np.linalg.norm(V)
        Vh = V / nV
        # Thm. 5.1: u_V along V̂, ω_des with the V̂ × F_a term, W₂ of (5.4)
        uV = k1 * (Vo - V) @ Vh - Vh @ Fa
        wd = k2 * np.cross(Vo, V) + np.cross(Vh, Fa) / nV + lam * Vo / np.linalg.norm(Vo)
        np.testing.assert_allclose(np.asarray(d.omega_des(x, p)).ravel(), wd, atol=1e-12)
        u = np.asarray(d.control(x, p)).ravel()
        assert u[0] == pytest.approx(m * uV, rel=1e-12, abs=1e-12)
        uT = k3 * np.cross(Vo, V) + k4 * (wd - w) + np.asarray(d.phi(x, p)).ravel()
        np.testing.assert_allclose(u[1:], INERTIA @ uT + np.cross(w, INERTIA @ w), atol=1e-10)
        U = k1 * ((Vo - V) @ Vh) ** 2 + k2 * np.sum(np.cross(Vo, V) ** 2)
        ref = -k3 * U - k4 * np.sum((w - wd) ** 2)
        assert float(d.lyapunov_rate(x, p)) == pytest.approx(ref, rel=1e-9, abs=1e-9)


def test_phi_closed_form_of_section_5_4():
    # F_a = 0: φ = k₂ V_o × (−ω × V + (k₁(V_o − V)ᵀV̂)V̂)
    d = example_design()
    p = references(4.0, np.deg2rad(30), 0.0, 0.5)
    Vo = p[:3]
    for x in _states(10):
        V, w = x[:3], x[3:]
        Vh = V / np.linalg.norm(V)
        phi = 0.2 * np.cross(Vo, -np.cross(w, V) + ((Vo - V) @ Vh) * Vh)
        np.testing.assert_allclose(np.asarray(d.phi(x, p)).ravel(), phi, atol=1e-12)


def test_steady_state_is_an_equilibrium_with_roll_about_velocity():
    d = rigid_body_design(1.0, 0.2, 0.2, 1.0, inertia=INERTIA, force=drag)
    p = references(4.0, np.deg2rad(30), 0.0, 0.5)
    ss = steady_state(d, p)
    np.testing.assert_allclose(np.asarray(d.closed_loop(ss.x, p)).ravel(), 0, atol=1e-12)
    VT, alpha, beta, pw = flight_variables(ss.x)
    assert (VT, alpha, beta) == pytest.approx((4.0, np.deg2rad(30), 0.0), abs=1e-12)
    w = ss.x[3:]
    np.testing.assert_allclose(ss.moment, np.cross(w, INERTIA @ w), atol=1e-12)
    # (5.3): the thrust along V̂ balances F_a along the velocity, u_V = −V̂_oᵀF_a(V_o)
    Fa = np.asarray(ca.Function("F", [s := ca.SX.sym("s", 3)], [drag(s)])(ss.x[:3])).ravel()
    assert ss.thrust == pytest.approx(-(ss.x[:3] / 4.0) @ Fa, abs=1e-12)
    # ω_o = (1/|V_o|) V̂_o × F_a(V_o) + λ V̂_o
    np.testing.assert_allclose(w, np.cross(ss.x[:3] / 4.0, Fa) / 4.0 + 0.5 * ss.x[:3] / 4.0,
                               atol=1e-12)
    # without F_a the roll is exactly about the velocity vector: λ = p_w
    ss0 = steady_state(example_design(), p)
    assert flight_variables(ss0.x)[3] == pytest.approx(0.5)


def test_no_singularity_at_zero_forward_speed():
    # V_o,x = 0 and V_x = 0 are regular points of the printed law (only V = 0 is singular)
    d = rigid_body_design(1.0, 0.2, 0.2, 1.0, force=drag)
    p = np.array([0.0, 0.0, 4.0, 0.5])
    ss = steady_state(d, p)
    np.testing.assert_allclose(np.asarray(d.closed_loop(ss.x, p)).ravel(), 0, atol=1e-12)
    x = np.array([0.0, 1.0, 3.0, 0.1, -0.2, 0.3])
    assert np.all(np.isfinite(np.asarray(d.control(x, p)).ravel()))
    assert float(d.lyapunov_rate(x, p)) < 0


def test_lyapunov_decreases_along_section_5_4_runs():
    d = example_design()
    for name in ("sequential", "simultaneous"):
        res, fv, p = simulate_scenario(name, samples=401)
        V = np.array([float(d.lyapunov(x, p(t))) for t, x in zip(res.t, res.x, strict=True)])
        Vd = np.array([float(d.lyapunov_rate(x, p(t))) for t, x in zip(res.t, res.x,
                                                                         strict=True)])
        assert np.all(Vd <= 1e-12)
        # V only jumps up at command times
        jumps = np.flatnonzero(np.diff(V) > 1e-9)
        assert len(jumps) <= 3
        np.testing.assert_allclose(fv[-1, :3], [4.0, np.deg2rad(30), 0.0], atol=2e-3)


def test_rigid_body_reproduction_keys():
    data = thesis.reproduce("rigid-body")
    assert set(data) == {"sequential", "simultaneous"}
    for run in data.values():
        assert set(run) == {"VT_min_during_alpha", "beta_peak", "beta_min", "beta_max",
                            "final_error"}
        assert run["final_error"] < 1e-2
        assert run["beta_peak"] == pytest.approx(max(-run["beta_min"], run["beta_max"]))
    # the α command is flown by rotating V at constant thrust direction: V_T dips below 4 m/s
    assert 3.0 < data["sequential"]["VT_min_during_alpha"] < 4.0
    # §5.4: the sequential roll leaves β untouched; the simultaneous run's worst sideslip is
    # negative (−5° in the thesis; here the roll rate command is calibrated to it, see ch5)
    assert data["sequential"]["beta_peak"] < 1e-3
    assert data["simultaneous"]["beta_min"] < -1.0 < data["simultaneous"]["beta_max"] < 1.0


def test_bad_inputs():
    for i in range(4):
        k = [1.0, 0.2, 0.2, 1.0]
        k[i] = 0.0
        with pytest.raises(InvalidValueError, match=f"k{i + 1} must be > 0"):
            rigid_body_design(*k)
    with pytest.raises(InvalidValueError, match="inertia symmetric positive definite"):
        rigid_body_design(1.0, 0.2, 0.2, 1.0, inertia=np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(DimensionError, match="3-vector"):
        rigid_body_design(1.0, 0.2, 0.2, 1.0, force=lambda V: V[:2])
    with pytest.raises(InvalidValueError, match="V_T must be > 0"):
        references(0.0, 0.0, 0.0, 0.0)
    assert not rigid_body_design(1.0, 0.2, 0.2, 1.0, inertia=-np.eye(3), strict=False).satisfied
