"""The §4.3 laws as CasADi functions (item 1): the compiled run-time laws against them, the SX
lift and side-force curves against the full ADMIRE model, gain conditions against the printed
gains, and the tuning of §11.2.1 against the thesis's printed gains and target modes
(of the design loop §11.2.1 tunes, and of the flown loop)."""

import numpy as np
import pytest

from flightopt.aircraft import trim
from flightopt.aircraft.admire import NOMINAL, coefficients_at, lift_drag
from flightopt.exceptions import ArgumentTypeError, InvalidValueError
from flightopt.fcs import (
    THESIS_GAINS,
    THESIS_TARGETS,
    ManoeuvreGains,
    design_loop,
    fcs_config,
    laws,
    model_slopes,
    tune,
)
from flightopt.fcs import _kernels as K
from flightopt.fcs.flown_loop import flown_loop
from flightopt.fcs.lift_curve import lift_curve, side_force_curve
from flightopt.thesis import reproduce

RNG = np.random.default_rng(11)


@pytest.fixture(scope="module")
def curves():
    return lift_curve(0.5, 1000.0), side_force_curve(0.5, 1000.0)


@pytest.mark.parametrize("coupling", [True, False])
def test_compiled_manoeuvre_law_equals_the_casadi_laws(coupling):
    """The numba law (a1, a2, a3) = the CasADi (4.41)/(4.42)/(4.46) of flightopt.fcs.laws."""
    f = laws.manoeuvre_law()
    for _ in range(20):
        x = np.zeros(12)
        x[0], x[1], x[2] = RNG.uniform(80, 250), RNG.uniform(-0.3, 1.2), RNG.uniform(-0.3, 0.3)
        x[3:6] = RNG.normal(0, 0.7, 3)
        x[7], x[8], x[11] = RNG.uniform(-1, 1), RNG.uniform(-1.5, 1.5), -1000.0
        rbar = np.array([RNG.normal(0, 1), RNG.uniform(0, 0.6), RNG.normal(0, 0.05)])
        cl, qbar = RNG.uniform(-0.5, 1.5), RNG.uniform(3e3, 3e4)
        v = np.empty(3)
        got = K.manoeuvre_law(x, rbar, np.array([2.5, 5.7, 1.3, 3.9, 2.0]), cl, qbar,
                              NOMINAL.geometry(), NOMINAL.vector(), coupling, v)
        ref = f(alpha=x[1], beta=x[2], p=x[3], q=x[4], r=x[5], theta=x[7], phi=x[8], V=x[0],
                lift=qbar * NOMINAL.S * cl, mass=NOMINAL.mass, p_w_ref=rbar[0],
                alpha_ref=rbar[1], beta_ref=rbar[2], k_p=2.5, k_q=5.7, k_alpha=1.3, k_r=3.9,
                k_beta=2.0)
        np.testing.assert_allclose(got, np.asarray(ref["omega_w_dot"]).ravel(), rtol=1e-12,
                                   atol=1e-12)
        np.testing.assert_allclose(K.wind_rates(x), np.asarray(ref["omega_w"]).ravel(),
                                   rtol=1e-12, atol=1e-14)


def test_compiled_path_law_equals_the_casadi_law():
    f, m = laws.flight_path_law(), laws.pitching_moment()
    for _ in range(20):
        x = np.zeros(12)
        x[0], x[1], x[2], x[4] = RNG.uniform(80, 250), RNG.uniform(-0.2, 0.8), 0.0, RNG.normal()
        x[7], x[11] = RNG.uniform(-0.5, 1.0), -1000.0
        gbar, a0, qbar = RNG.uniform(-0.5, 0.6), RNG.uniform(0, 0.2), RNG.uniform(3e3, 3e4)
        v = np.empty(3)
        a = K.path_law(x, gbar, a0, 1.0, 1.3, 5.7, qbar, NOMINAL.geometry(), NOMINAL.vector(), v)
        gam = x[7] - x[1]  # wings level, beta = 0: gamma = theta - alpha
        ref = float(f(q=x[4], alpha=x[1], gamma=gam, gamma_ref=gbar, alpha_0=a0, k1=1.0, k2=1.3,
                      k3=5.7)["a"])
        assert a == pytest.approx(ref, rel=1e-12, abs=1e-12)
        M = float(m(a=ref, I_y=NOMINAL.Iy, thrust=0.0, z_tp=0.0)["M"])
        assert v[1] == pytest.approx(M / (qbar * NOMINAL.S * NOMINAL.cbar), rel=1e-12)


def test_lift_curve_matches_the_full_model_within_its_bound(curves):
    """C_L of the SX curve (numeric and as an SX expression) against ADMIRE's build-up."""
    import casadi as ca

    cl, _ = curves
    t = trim(0.5, 1000.0)
    alpha = RNG.uniform(*cl.domain, 400)
    full = lift_drag(coefficients_at(0.5, 1000.0, alpha, 0.0, surfaces=t.u[:8],
                                     cai=t.outputs["cai"]), alpha)[0]
    assert np.max(np.abs(cl(alpha) - full)) <= cl.error_bound + 1e-12
    x = ca.SX.sym("a")
    sx = ca.Function("c", [x], [cl.expression(x)])
    np.testing.assert_allclose(np.asarray(sx(alpha[None, :])).ravel(), cl(alpha), atol=1e-12)
    assert cl.error_bound < 1e-8


def test_shifted_forms_vanish_exactly_at_the_reference(curves):
    import casadi as ca

    cl, cy = curves
    s = ca.SX.sym("s")
    for curve, ref in ((cl, cl.alpha), (cy, 0.0)):
        val, integ = curve.shifted(s, ref)
        f = ca.Function("f", [s], [val, integ])
        v0, i0 = f(0.0)
        assert float(v0) == 0.0 and float(i0) == 0.0
        # the integral's derivative is the value (the antiderivative is a closed form)
        h = 1e-6
        for e in (-0.3, 0.2, 0.5):
            d = (float(f(e + h)[1]) - float(f(e - h)[1])) / (2 * h)
            assert d == pytest.approx(float(f(e)[0]), abs=1e-8)


def test_gain_conditions_of_the_printed_gains(curves):
    """(4.43) holds for k_q = 5.7, k_alpha = 1.3 (kappa_alpha ≈ 0.70 at alpha = 90 deg, post
    stall); the sideslip condition after (4.46) fails (k_r = 3.9 < 2 k_beta = 4.0) while
    k_r > k_beta (§11.2.1) holds."""
    cl, cy = curves
    assert all(c.satisfied for c in laws.alpha_gain_condition(cl, THESIS_GAINS))
    kap = laws.alpha_growth(cl)[0]
    assert 0 < kap < 1.3
    opt = laws.sideslip_gain_condition(cy, THESIS_GAINS)
    assert opt[0].satisfied and not opt[1].satisfied
    assert opt[1].margin == pytest.approx(3.9 - 4.0)
    assert all(c.satisfied for c in laws.sideslip_stability_condition(cy, THESIS_GAINS))
    with pytest.raises(InvalidValueError, match="fails"):
        laws.sideslip_design(cy, ManoeuvreGains(k_p=2.5, k_q=5.7, k_alpha=1.3, k_r=1.9,
                                                k_beta=2.0), strict=True)


def test_designs_are_lyapunov_pairs_on_samples(curves):
    """V > 0 and V̇ < 0 of the α and β designs on random states (the claims in verification/
    prove it; this samples the Design functions independently of the engine)."""
    cl, cy = curves
    g = THESIS_GAINS
    for d, dom, k1, k2 in ((laws.alpha_design(cl, g),
                            (cl.domain[0] - cl.alpha, cl.domain[1] - cl.alpha), g.k_alpha, g.k_q),
                           (laws.sideslip_design(cy, g), cy.domain, g.k_beta, g.k_r)):
        x = np.column_stack([RNG.uniform(*dom, 3000), RNG.uniform(-3, 3, 3000)])
        assert np.all(d.V(x) > 0) and np.all(d.Vdot(x) < 0)
        assert d.u(np.zeros(2)) == 0.0
        # V̇ of the proof of Thm. 4.1: −k₁(φ̃ − k₁e)² − (k₂ − k₁)(z₂ + k₁e)² (φ̃ = ė − z₂)
        phit = np.asarray(d.closed_loop(x.T))[0] - x[:, 1]
        e, z = x[:, 0], x[:, 1] + k1 * x[:, 0]
        np.testing.assert_allclose(d.Vdot(x), -k1 * (phit - k1 * e) ** 2 - (k2 - k1) * z**2,
                                   rtol=1e-9, atol=1e-12)


def test_tune_gives_the_printed_gains_at_the_design_point():
    """§11.4.1 prints k_p 2.5, k_q 5.7, k_r 3.9, k_alpha 1.3, k_beta 2.0 (one decimal)."""
    g = tune(0.5, 1000.0, THESIS_TARGETS)
    for name in ("k_p", "k_q", "k_alpha", "k_r", "k_beta"):
        assert getattr(g, name) == pytest.approx(getattr(THESIS_GAINS, name), abs=0.05), name
    s = model_slopes(0.5, 1000.0)
    # a = −q̄S C_Lα/(mV) by an independent central difference of the full model
    t = trim(0.5, 1000.0)
    h = 1e-4
    al = t.alpha + np.array([h, -h])
    c = lift_drag(coefficients_at(0.5, 1000.0, al, 0.0, surfaces=t.u[:8], cai=t.outputs["cai"]),
                  al)[0]
    ref = -t.outputs["qbar"] * NOMINAL.S * (c[0] - c[1]) / (2 * h) / (NOMINAL.mass * t.x[0])
    assert s.a == pytest.approx(ref, rel=1e-4)
    assert s.b == pytest.approx(-0.3, abs=0.05)


def test_tune_rejects_bad_targets():
    with pytest.raises(ArgumentTypeError, match="targets"):
        tune(0.5, 1000.0, {"tau_roll": 0.4})
    with pytest.raises(InvalidValueError, match="omega_sp"):
        tune(0.5, 1000.0, {**THESIS_TARGETS, "omega_sp": float("nan")})


def test_reproduce_ch11_gains_keys():
    out = reproduce("ch11-gains")
    assert set(out) == {"flight_case", "a", "b", "k_p", "k_q", "k_r", "k_alpha", "k_beta"}
    assert out["flight_case"] == "M0.5_1000m"
    assert out["k_q"] == pytest.approx(5.7, abs=0.05)


def _target(mode):
    """Target eigenvalue of (11.3) from the §11.4.1 requirements (independent of the code)."""
    t = THESIS_TARGETS
    if mode == "roll":
        return complex(-1 / t["tau_roll"], 0)
    z, w = (t["zeta_sp"], t["omega_sp"]) if mode == "short_period" else (t["zeta_dr"],
                                                                          t["omega_dr"])
    return complex(-z * w, w * np.sqrt(1 - z * z))


MODES = ("roll", "short_period", "dutch_roll")


def test_tuning_rules_place_the_reduced_models_roots_exactly():
    """§11.2.1's reduced loops α̇ = q̃_w + aΔα, q̃̇_w = −k_q(q̃_w + k_αΔα) (and the β analogue
    with b, k_r, k_β) have characteristic polynomial s² + (k_q − a)s + k_q(k_α − a): with the
    tuned gains its roots are the targets (the rules are exact for the model they are derived
    on; checked by np.roots, not by the rules' algebra)."""
    g = tune(0.5, 1000.0, THESIS_TARGETS)
    s = model_slopes(0.5, 1000.0)
    for mode, (k2, k1, a) in (("short_period", (g.k_q, g.k_alpha, s.a)),
                              ("dutch_roll", (g.k_r, g.k_beta, s.b))):
        r = np.roots([1.0, k2 - a, k2 * (k1 - a)])
        assert np.min(np.abs(r - _target(mode))) < 1e-9, mode


@pytest.fixture(scope="module")
def design_modes():
    d = design_loop(0.5, 1000.0, tune(0.5, 1000.0, THESIS_TARGETS))
    return {"roll": d.roll, "short_period": d.short_period, "dutch_roll": d.dutch_roll}


@pytest.mark.parametrize("mode", MODES)
def test_design_loop_has_the_target_modes_within_10_percent(design_modes, mode):
    """Issue 16 item 5: "the linearised closed loop at the design point" is the loop §11.2.1
    designs for (flightopt.fcs.design_loop): the FCS's laws (4.41)/(4.42)/(4.46) and torque
    (11.2) with the torque realised exactly (ω̇ = T_bw ω̇_w^des, (4.37)'s input u = ω̇_w), on
    the full nonlinear rigid-body ADMIRE (forces with rate and unsteady terms, thrust, gravity,
    speed, attitude), surfaces at trim, continuous time, no integral action, M0.5/1000 m with
    the tuned gains. Measured: roll −2.50, short period −3.53 ± 1.74j (1.8 %), Dutch roll
    −2.10 ± 2.12j (0.7 %). The servos, allocation and sampling it neglects are the flown-loop
    test below."""
    target = _target(mode)
    assert abs(design_modes[mode] - target) <= 0.1 * abs(target), (mode, design_modes[mode])


def test_design_loop_test_can_fail():
    """The slopes a, b matter: gains from the rules with a = b = 0 put the design loop's short
    period 30 % away from its target (the 10 % test above would fail)."""
    t = THESIS_TARGETS
    k_q, k_r = 2 * t["zeta_sp"] * t["omega_sp"], 2 * t["zeta_dr"] * t["omega_dr"]
    d = design_loop(0.5, 1000.0, ManoeuvreGains(1 / t["tau_roll"], k_q, t["omega_sp"] ** 2 / k_q,
                                                k_r, t["omega_dr"] ** 2 / k_r))
    assert abs(d.short_period - _target("short_period")) > 0.25 * abs(_target("short_period"))


@pytest.mark.parametrize("case", [(0.22, 200.0), (0.8, 5000.0)])
def test_scheduled_gains_place_the_design_loop_at_other_flight_cases(case):
    """§11.2.1: a and b depend on the flight case, and gains tuned there ("scheduling the
    feedback gains with the flight case using the analytical expressions") place the design
    loop's modes within 10 % (measured ≤ 1.7 %), while the design-point gains at M0.22/200 m
    put the short period 20 % away."""
    d = design_loop(*case, tune(*case, THESIS_TARGETS))
    for mode in MODES:
        target = _target(mode)
        assert abs(getattr(d, mode) - target) <= 0.1 * abs(target), (case, mode)
    if case[0] < 0.3:
        fixed = design_loop(*case, THESIS_GAINS).short_period
        assert abs(fixed - _target("short_period")) > 0.15 * abs(_target("short_period"))


def test_design_loop_rejects_bad_gains():
    with pytest.raises(ArgumentTypeError, match="gains"):
        design_loop(0.5, 1000.0, (2.5, 5.7, 1.3, 3.9, 2.0))


@pytest.fixture(scope="module")
def flown_modes():
    """Modes (log(λ)/T, told apart by eigenvector) of the *flown* sampled closed loop at
    M0.5/1000 m with the tuned gains, integral action off, linearised about trim (plant
    sampled by RK4 with servos; FCS step with the working set frozen); the reference models and
    integrators, which do not act on the loop without integral action, are left out."""
    loop = flown_loop(trim(0.5, 1000.0), tune(0.5, 1000.0, THESIS_TARGETS))
    return {"roll": loop.roll, "short_period": loop.short_period, "dutch_roll": loop.dutch_roll}


_NEGLECTED = ("§11.2.1 tunes the loop with the torque realised exactly; the flown loop adds "
              "the servos, the surfaces' forces and the unsteady moments the FCS model leaves "
              "out, the 50 Hz hold and the dynamic allocation's canard/elevon split "
              "(docs/fcs.md, table of loops): ")


@pytest.mark.parametrize("mode", [
    "roll",
    pytest.param("short_period", marks=pytest.mark.xfail(strict=True, reason=(
        _NEGLECTED + "the short period is -4.71 ± 1.26j against -3.60 ± 1.74j (30 % away)"))),
    pytest.param("dutch_roll", marks=pytest.mark.xfail(strict=True, reason=(
        _NEGLECTED + "the Dutch roll is -2.70 ± 2.17j against -2.10 ± 2.14j (20 % away)"))),
])
def test_flown_loop_has_the_target_modes_within_10_percent(flown_modes, mode):
    target = _target(mode)
    assert abs(flown_modes[mode] - target) <= 0.1 * abs(target), (mode, flown_modes[mode])


def test_fly_tunes_when_targets_are_given_without_gains():
    tp = trim(0.5, 1000.0)
    faster = {**THESIS_TARGETS, "omega_sp": 5.0, "tau_roll": 0.3}
    cfg = fcs_config(tp, targets=faster)
    g = tune(0.5, 1000.0, faster)
    np.testing.assert_allclose(cfg.gains, [g.k_p, g.k_q, g.k_alpha, g.k_r, g.k_beta])
    assert cfg.gains[0] == pytest.approx(1 / 0.3)
    # the printed gains stay the default with the thesis's targets
    np.testing.assert_allclose(fcs_config(tp).gains, [2.5, 5.7, 1.3, 3.9, 2.0])


@pytest.mark.parametrize("case, expected", [
    ((0.22, 200.0), (6.51, 1.76, 4.04, 2.07)),
    ((0.8, 5000.0), (5.65, 1.28, 3.87, 2.00)),
])
def test_tune_at_other_flight_cases(case, expected):
    """Against the scheduled gains of the project's ch. 11 notes (fcs-ch11 §4, computed there
    with a ≈ −q̄S C_Lα/(mV), b ≈ q̄S C_Yβ/(mV)), to 1 %."""
    g = tune(*case, THESIS_TARGETS)
    np.testing.assert_allclose([g.k_q, g.k_alpha, g.k_r, g.k_beta], expected, rtol=0.01)
