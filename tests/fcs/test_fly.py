"""The FCS step and fly(): compiled parts against independent references, errors, results."""

import importlib

import numpy as np
import pytest

from flightopt.aircraft import Failure, control_effectiveness, trim
from flightopt.aircraft.admire import NOMINAL
from flightopt.allocation import steady_state_distribution, wls_alloc
from flightopt.allocation.problem import default_gamma
from flightopt.exceptions import ArgumentTypeError, InvalidValueError
from flightopt.fcs import Controller, ManoeuvreGains, fcs_config, fly
from flightopt.fcs import _kernels as K
from flightopt.fcs.allocate import Allocator
from flightopt.units import deg2rad

fly_module = importlib.import_module("flightopt.fcs.fly")


@pytest.fixture(scope="module")
def design_trim():
    return trim(0.5, 1000.0)


def test_effectiveness_matches_full_model_differences(design_trim):
    """B of the compiled kernel = control_effectiveness (central ±1° of the full model)."""
    t = design_trim
    B = np.empty((3, 7))
    cm = np.empty(3)
    K.effectiveness_kernel(t.x, t.u[:7].copy(), t.u[7], t.outputs["cai"], NOMINAL.geometry(),
                           NOMINAL.vector(), deg2rad(1.0), True, B, cm)
    ref = control_effectiveness(t)
    np.testing.assert_allclose(B, ref.B, rtol=1e-9, atol=1e-12)
    # C_M: static model (n_z = 1, rates of α, β, q zero) vs the full model at trim
    np.testing.assert_allclose(cm, ref.moment, atol=2e-4)
    fwd = np.empty((3, 7))
    K.effectiveness_kernel(t.x, t.u[:7].copy(), t.u[7], t.outputs["cai"], NOMINAL.geometry(),
                           NOMINAL.vector(), deg2rad(1.0), False, fwd, cm)
    ref_f = control_effectiveness(t, method="forward")
    np.testing.assert_allclose(fwd, ref_f.B, rtol=1e-9, atol=1e-12)


def _torque_reference(x, a, inertia, coupling=True):
    """(11.2) written with numpy matrices: T = I T_bw a + ω × I ω."""
    al, be = x[1], x[2]
    ca, sa, cb, sb = np.cos(al), np.sin(al), np.cos(be), np.sin(be)
    Twb = np.array([[ca * cb, sb, sa * cb], [-ca * sb, cb, -sa * sb], [-sa, 0, ca]])
    w = x[3:6]
    gyro = np.cross(w, inertia @ w)
    if not coupling:
        gyro[1] = 0.0
    return inertia @ Twb.T @ a + gyro


@pytest.mark.parametrize("coupling", [True, False])
def test_manoeuvre_law_against_closed_form(coupling):
    rng = np.random.default_rng(3)
    x = np.zeros(12)
    x[0], x[1], x[2] = 150.0, 0.2, 0.05
    x[3:6] = rng.normal(0, 0.5, 3)
    x[7], x[8], x[11] = 0.1, 0.3, -1000.0
    rbar = np.array([0.3, 0.25, 0.01])
    gains = np.array([2.5, 5.7, 1.3, 3.9, 2.0])
    cl, qbar = 0.8, 12000.0
    v = np.empty(3)
    a1, a2, a3 = K.manoeuvre_law(x, rbar, gains, cl, qbar, NOMINAL.geometry(), NOMINAL.vector(),
                                 coupling, v)
    # (4.41), (4.42), (4.46) by hand
    p, q, r = x[3:6]
    al, be, th, ph, V = x[1], x[2], x[7], x[8], x[0]
    pw = np.cos(al) * np.cos(be) * p + np.sin(be) * q + np.sin(al) * np.cos(be) * r
    qw = -np.cos(al) * np.sin(be) * p + np.cos(be) * q - np.sin(al) * np.sin(be) * r
    rw = -np.sin(al) * p + np.cos(al) * r
    m, S = NOMINAL.mass, NOMINAL.S
    g3 = 9.81 * (np.sin(rbar[1]) * np.sin(th) + np.cos(rbar[1]) * np.cos(ph) * np.cos(th))
    e1 = 2.5 * (rbar[0] - pw)
    e2 = -5.7 * (qw + 1.3 * np.cos(be) * (al - rbar[1]) + (-qbar * S * cl + m * g3) / (m * V))
    e3 = 3.9 * (-rw + 2.0 * (be - rbar[2]) + 9.81 * np.cos(th) * np.sin(ph) / V)
    np.testing.assert_allclose([a1, a2, a3], [e1, e2, e3], rtol=1e-13)
    T = _torque_reference(x, np.array([e1, e2, e3]), NOMINAL.inertia(), coupling)
    scale = qbar * S * np.array([NOMINAL.b, NOMINAL.cbar, NOMINAL.b])
    np.testing.assert_allclose(v, T / scale, rtol=1e-12)


def test_uncompensated_drops_exactly_the_pitch_coupling_term():
    x = np.zeros(12)
    x[0], x[1], x[11] = 150.0, 0.1, -1000.0
    x[3], x[5] = 1.5, 0.4
    args = (np.array([0.0, 0.1, 0.0]), np.array([2.5, 5.7, 1.3, 3.9, 2.0]), 0.5, 1e4,
            NOMINAL.geometry(), NOMINAL.vector())
    v1, v0 = np.empty(3), np.empty(3)
    K.manoeuvre_law(x, *args, True, v1)
    K.manoeuvre_law(x, *args, False, v0)
    p, r = x[3], x[5]
    term = (NOMINAL.Ix - NOMINAL.Iz) * p * r + NOMINAL.Ixz * (p * p - r * r)
    assert (v1[1] - v0[1]) * 1e4 * NOMINAL.S * NOMINAL.cbar == pytest.approx(term, rel=1e-12)
    assert v1[0] == v0[0] and v1[2] == v0[2]


def test_steady_state_and_gamma_match_the_allocation_library(design_trim):
    B = control_effectiveness(design_trim).B
    v = np.array([0.002, -0.01, 0.001])
    us = np.empty(7)
    K.steady_state_kernel(B, np.ones(7), np.array([1, 1, 0, 0, 0, 0, 0], bool), np.zeros(7), v,
                          us)
    ref = steady_state_distribution(B, fixed=[0, 1])
    np.testing.assert_allclose(us, ref(v), rtol=1e-8, atol=1e-12)
    W = np.sqrt(np.array([29, 29, 104, 104, 104, 104, 104.0]))
    Wv = np.array([1.0, 10.0, 100.0])
    alloc = Allocator("wls", Wv, W, 100.0, 100)
    u, _, optimal, _, g = alloc(B, v, -np.ones(7), np.ones(7), np.zeros(7), np.zeros(7),
                                np.zeros(7, np.int8))
    assert g == pytest.approx(default_gamma(B, np.diag(Wv), np.diag(W), 100.0), rel=1e-9)
    ref = wls_alloc(B, v, -np.ones(7), np.ones(7), Wv=np.diag(Wv), Wu=np.diag(W),
                    gamma=default_gamma(B, np.diag(Wv), np.diag(W), 100.0), engine="numpy")
    assert optimal
    np.testing.assert_allclose(u, ref.u, atol=1e-10)


def test_reference_model_follows_the_second_order_step():
    """y_nom of α: forward Euler of ω²/(s² + 2ζωs + ω²) at T vs the exact step response."""
    t0 = trim(0.5, 1000.0)
    a0 = t0.alpha
    da = deg2rad(5.0)
    res = fly(0.5, 1000.0, {"alpha": [(0, a0 + da)]}, 3.0)
    t = res.t
    z, w = 0.9, 4.0
    wd = w * np.sqrt(1 - z * z)
    exact = a0 + da * (1 - np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t)))
    assert np.max(np.abs(res.reference_model["alpha"] - exact)) < 0.03 * da
    # and the aircraft follows its reference model closely (the point of integral control)
    assert np.max(np.abs(res["alpha"] - res.reference_model["alpha"])) < 0.15 * da


def test_step_is_a_pure_function(design_trim):
    ctl = Controller(fcs_config(design_trim))
    x, d = design_trim.x, design_trim.u[:8]
    r = np.array([0.2, design_trim.alpha + 0.05, 0.0])
    s0 = ctl.initial_state(x, d, r)
    z_before = s0.z.copy()
    s1, u1, tss1, _ = ctl.step(s0, x, d, r)
    s2, u2, tss2, _ = ctl.step(s0, x, d, r)
    np.testing.assert_array_equal(s0.z, z_before)
    np.testing.assert_array_equal(u1, u2)
    np.testing.assert_array_equal(s1.z, s2.z)
    assert s1.k == 1 and tss1 == tss2
    np.testing.assert_array_equal(s1.z[15:22], u1)  # the previous command is stored
    # the box (7.7): no surface moves more than T times its rate limit
    from flightopt.aircraft.actuators import RATE_LIMITS
    assert np.all(np.abs(u1 - d[:7]) <= 0.02 * RATE_LIMITS[:7] + 1e-12)


def test_frozen_step_reproduces_the_converged_step(design_trim):
    """With the working set of a converged sample, one frozen iteration gives the same u."""
    ctl = Controller(fcs_config(design_trim))
    x, d = design_trim.x, design_trim.u[:8]
    r = np.array([0.0, design_trim.alpha, 0.0])
    s = ctl.initial_state(x, d, r)
    for _ in range(3):
        s, u, _, info = ctl.step(s, x, d, r)
        assert info.optimal
    _, u_free, _, _ = ctl.step(s, x, d, r)
    _, u_frozen, _, _ = ctl.step(s, x, d, r, frozen=True)
    np.testing.assert_allclose(u_frozen, u_free, atol=1e-12)


def test_trim_is_held_without_commands():
    res = fly(0.5, 1000.0, {}, 2.0)
    assert res.completed and res.t.size == 100
    assert np.max(np.abs(res["alpha"] - res.trim.alpha)) < deg2rad(0.2)
    assert np.max(np.abs(res["p_w"])) < deg2rad(0.1)
    for s in ("drc", "dlc"):  # thesis ganging: canards together
        np.testing.assert_array_equal(res.surface_command["drc"], res.surface_command[s])
    np.testing.assert_array_equal(res.surface_command["droe"], res.surface_command["drie"])
    np.testing.assert_array_equal(res.surface_command["dlie"], res.surface_command["dloe"])
    assert res.nonoptimal == 0


@pytest.mark.parametrize("commands, options, message", [
    ({"theta": [(0, 0.1)]}, {}, "unknown signal"),
    ({"alpha": [(0, 0.1)], "gamma": [(0, 0.1)]}, {}, "cannot be mixed"),
    ({"alpha": [(0, float("nan"))]}, {}, "NaN"),
    ({"alpha": lambda t: float("nan")}, {}, "NaN"),
    ({"alpha": [(0, 0.1), (1, deg2rad(35.0))]}, {}, "outside the envelope"),
    ({"beta": [(0, deg2rad(20.0))]}, {}, "outside the envelope"),
    ({"alpha": "up"}, {}, "breakpoint table"),
    ({}, {"allocaton": "dynamic"}, "unknown option"),
    ({}, {"allocation": "pinv"}, "allocation must be one of"),
    ({}, {"solver": "mls"}, "solver must be one of"),
    ({}, {"model_efficiency": -1.0}, "model_efficiency"),
    ({}, {"gains": ManoeuvreGains(1, 2, 3, 4, 5), "integral": 1}, "integral"),
    ({}, {"ganging": "pairs"}, "ganging"),
    ({}, {"failures": ["droe"]}, "Failure"),
])
def test_bad_input_raises_before_any_simulation(monkeypatch, commands, options, message):
    def no_sim(*a, **k):
        raise AssertionError("simulated before checking the input")

    monkeypatch.setattr(fly_module, "simulate", no_sim)
    with pytest.raises((InvalidValueError, ArgumentTypeError), match=message):
        fly(0.8, 1000.0, commands, 1.0, **options)


def test_leaving_the_envelope_gives_a_status_and_no_nan():
    """Above M0.5 the envelope ends at α = 30°: a step to 29.5° with the allocator's model
    twice too effective (a sluggish, overshooting loop) leaves it."""
    a0 = trim(0.75, 1000.0).alpha
    res = fly(0.75, 1000.0, {"alpha": [(0, a0), (0.5, a0), (0.5, deg2rad(29.5))]}, 4.0,
              model_efficiency=2.0)
    assert res.status == "left the flight envelope"
    assert res.t[-1] < 4.0
    for name, s in res.series.items():
        assert np.all(np.isfinite(s)), name
    d = res.to_dict()
    assert len(d["t"]) == len(d["alpha"]) == len(d["surface_command"]["drc"])


def test_failure_notification_holds_the_surface_and_counts_nonoptimal():
    fail = Failure("droe", "hardover", time=0.2, position=float(deg2rad(-30.0)))
    res = fly(0.5, 1000.0, {}, 1.0, failures=[fail], notify_at=0.5, imax=1)
    k = res.t >= 0.5
    np.testing.assert_allclose(res.surface_command["droe"][k], deg2rad(-30.0))
    assert np.all(res.surface_command["droe"][~k] > deg2rad(-29.0))
    assert res.nonoptimal > 0  # one iteration is not enough after the hardover
    assert res.options.ganging == "canards"


def test_to_dict_units():
    res = fly(0.5, 1000.0, {"p_w": [(0, 0.0), (0.2, 0.0), (0.2, 0.5)]}, 0.6)
    d = res.to_dict()
    si = res.to_dict(units="si")
    assert set(d) == {"status", "options", "t", "alpha", "beta", "p_w", "q", "r", "gamma",
                      "nz_pilot", "mach", "h", "CD", "command", "modified_reference",
                      "reference_model", "surface_command", "surface_position"}
    np.testing.assert_allclose(d["p_w"], np.rad2deg(si["p_w"]), atol=1e-8)
    assert set(d["command"]) == {"p_w", "alpha", "beta"}
    assert d["command"]["p_w"][-1] == pytest.approx(np.rad2deg(0.5))
    assert list(d["surface_command"]) == ["drc", "dlc", "droe", "drie", "dlie", "dloe", "dr"]
    fig = res.plot()
    assert len(fig.axes) == 10


def test_allocation_error_is_zero_when_attainable_and_the_unmet_acceleration_otherwise(
        design_trim):
    """allocation_error = ‖I⁻¹ q̄ S diag(b, c̄, b)(B u − ṽ)‖: 0 while trim is held (ṽ attainable);
    for a step to 300°/s roll rate the rate limits (7.7) leave ṽ unmet, and the error is the
    unmet angular acceleration recomputed here from the step's B, u and ṽ."""
    res = fly(0.5, 1000.0, {}, 1.0)
    assert np.max(res["allocation_error"]) < 1e-6
    cfg = fcs_config(design_trim)
    ctl = Controller(cfg)
    x, d = design_trim.x, design_trim.u[:8]
    r = np.array([deg2rad(300.0), design_trim.alpha, 0.0])
    s = ctl.initial_state(x, d, r)
    s, u, _, info = ctl.step(s, x, d, r)
    assert info["allocation_error"] > 1.0
    # independent: B = ∂C_M/∂δ of the aircraft package at δ0 = δ, ṽ from (7.15) and the law's v
    eff = control_effectiveness(design_trim)
    v = np.array([info["v_l"], info["v_m"], info["v_n"]])
    e = eff.B @ (u - d[:7]) - (v - eff.moment)
    qs = info["qbar"] * NOMINAL.S
    I = np.array([[NOMINAL.Ix, 0, -NOMINAL.Ixz], [0, NOMINAL.Iy, 0],
                  [-NOMINAL.Ixz, 0, NOMINAL.Iz]])
    acc = np.linalg.solve(I, qs * np.array([NOMINAL.b, NOMINAL.cbar, NOMINAL.b]) * e)
    assert info["allocation_error"] == pytest.approx(np.linalg.norm(acc), rel=0.02)
