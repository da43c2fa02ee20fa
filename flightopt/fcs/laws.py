"""The backstepping laws of thesis §4.3 as CasADi functions, with the Lyapunov functions of
their proofs.

Run-time laws (physical variables, SI; every input and output named)
---------------------------------------------------------------------
* :func:`roll_rate_law` — ṗ_w,des = k_p (p_w^ref − p_w)                                   (4.41)
* :func:`alpha_law` — q̇_w,des = −k_q (q_w + k_α cos β (α − α^ref) + f_α)                 (4.42)
  with f_α = (−L + m g₃)/(m V_T) evaluated at α^ref (or at α: the linearising law (4.45)),
  L the lift [N] supplied by the caller (§11.1.1: ADMIRE's lift at α^ref with the current β,
  rates and surfaces), g₃ from (2.8), thrust neglected.
* :func:`sideslip_law` — ṙ_w,des = k_r (−r_w + k_β (β − β^ref) + g cos θ sin φ / V_T)       (4.46)
* :func:`manoeuvre_law` — the three together from body rates (ω_w = T_wb ω, eq. (2.2)): the
  wind-axes angular acceleration of step 1 of §11.1.1, eq. (11.1).
* :func:`flight_path_law` — q̇_des = −k₃ (q + k₂ (α − α₀ + (1 + k₁)(γ − γ^ref)))           (4.48)
  and :func:`pitching_moment` — M = I_y q̇_des − F_T z_TP                                   (4.49)

Designs (the SISO systems of Table 4.1 at a flight case, with their Lyapunov functions)
---------------------------------------------------------------------------------------
Each returns a :class:`flightopt.backstepping.Design` whose state is the shifted error state of
the corollary used (equilibrium at 0), built on the SX lift/side-force curve of
:mod:`flightopt.fcs.lift_curve`, so :mod:`flightopt.verify` can certify it:

* :func:`roll_rate_design` — x = p_w − p_w^ref, V = ½x².
* :func:`alpha_design` — Cor. 4.3 + Cor. 4.1 (or Cor. 4.2 for (4.45)) on (4.37b)–(4.37c) with
  β = 0: x = (α − α^ref, q_w + f_α(α^ref)), ẋ₁ = φ̃(x₁) + x₂, ẋ₂ = u = q̇_w,
  φ̃(e) = f_α(α^ref + e) − f_α(α^ref), V = F(x₁) + ½(x₂ + k_α x₁)², F′ = k_α(k_α e − φ̃(e)).
* :func:`sideslip_design` — Thm. 4.1/Cor. 4.1 on (4.37d)–(4.37e): x = (β, −r_w + f_β(0)),
  u = −ṙ_w, φ̃(β) = f_β(β) − f_β(0), V = F(β) + ½(x₂ + k_β β)², F′ = k_β(k_β β − φ̃).
* :func:`flight_path_design` — Cor. 4.4 / Thm. 4.3 on (4.47): x = (γ − γ^ref,
  θ − γ^ref − α₀, q), φ̃(ξ) = q̄S (C_L(α₀ + ξ) − C_L(α₀))/(m V_T), V₃ of the proof of Thm. 4.3.

The frozen variables of the design (§4.3.1: V_T, θ, φ and the other angle) are those of the
curve's trim (wings level, θ = θ_trim) unless given. The antiderivatives in F are closed forms
(the curve is piecewise linear in its body coefficients), exact to rounding.

Gain conditions
---------------
* :func:`alpha_gain_condition` — (4.43): k_α > max{0, κ_α}, k_q > 2k_α, κ_α = max f′_α (4.44)
  (global stability and inverse optimality, via Cor. 4.1 and Thm. 4.2).
* :func:`sideslip_gain_condition` — the unnumbered condition after (4.46): k_β > max{0, κ_β},
  k_r > 2k_β, κ_β = sup (f_β(β) − f_β(0))/β.
* :func:`sideslip_stability_condition` — k_β > max{0, κ_β}, k_r > k_β (Cor. 4.1 without the
  optimality margin; the §11.2.1 condition k_r > k_β).
* :func:`flight_path_gain_condition` — (4.24) and Assumption 4.4 for the ADMIRE lift.
"""

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from .._validate import positive_float
from ..aircraft.atmosphere import G
from ..backstepping.design import GainCondition, enforce, make_design
from ..backstepping.second_order import kappa
from ..backstepping.third_order import feasible_c2
from ..exceptions import ArgumentTypeError, InvalidValueError
from .gains import ManoeuvreGains, PathGains
from .lift_curve import ForceCurve

__all__ = [
    "roll_rate_law", "alpha_law", "sideslip_law", "manoeuvre_law", "flight_path_law",
    "pitching_moment", "roll_rate_design", "alpha_design", "sideslip_design",
    "flight_path_design", "alpha_growth", "sideslip_growth", "alpha_gain_condition",
    "sideslip_gain_condition", "sideslip_stability_condition", "flight_path_gain_condition",
    "trim_angle_of_attack",
]


def _syms(names):
    return [ca.SX.sym(n) for n in names]


def _function(name, names, inputs, outputs, out_names):
    return ca.Function(name, inputs, outputs, list(names), list(out_names))


# ------------------------------------------------------------------------------------------
# Run-time laws
# ------------------------------------------------------------------------------------------

def _g3(alpha, theta, phi):
    """g₃/g of (2.8): sin α sin θ + cos α cos φ cos θ."""
    return ca.sin(alpha) * ca.sin(theta) + ca.cos(alpha) * ca.cos(phi) * ca.cos(theta)


def _a1(p_w, p_w_ref, k_p):
    return k_p * (p_w_ref - p_w)


def _a2(alpha, beta, q_w, alpha_ref, lift, theta, phi, V, mass, k_q, k_alpha, linearising):
    at = alpha if linearising else alpha_ref
    f_alpha = (-lift + mass * G * _g3(at, theta, phi)) / (mass * V)
    return -k_q * (q_w + k_alpha * ca.cos(beta) * (alpha - alpha_ref) + f_alpha)


def _a3(r_w, beta, beta_ref, theta, phi, V, k_r, k_beta):
    return k_r * (-r_w + k_beta * (beta - beta_ref) + G * ca.cos(theta) * ca.sin(phi) / V)


def roll_rate_law():
    """(4.41) as a CasADi Function ``(p_w, p_w_ref, k_p) -> a1`` [rad/s²]."""
    names = ("p_w", "p_w_ref", "k_p")
    s = _syms(names)
    return _function("roll_rate_law", names, s, [_a1(*s)], ["a1"])


_ALPHA_INPUTS = ("alpha", "beta", "q_w", "alpha_ref", "lift", "theta", "phi", "V", "mass",
                 "k_q", "k_alpha")


def alpha_law(linearising=False):
    """(4.42) (or (4.45) with ``linearising=True``) as a CasADi Function.

    Inputs ``alpha, beta, q_w, alpha_ref`` [rad, rad/s], ``lift`` L [N] (at α^ref for (4.42),
    at α for (4.45)), ``theta, phi`` [rad], ``V`` [m/s], ``mass`` [kg], ``k_q, k_alpha`` [1/s];
    output ``a2`` = q̇_w,des [rad/s²]. Thrust is neglected in f_α (§11.1.1).
    """
    s = _syms(_ALPHA_INPUTS)
    name = "alpha_law_linearising" if linearising else "alpha_law"
    return _function(name, _ALPHA_INPUTS, s, [_a2(*s, linearising)], ["a2"])


_BETA_INPUTS = ("r_w", "beta", "beta_ref", "theta", "phi", "V", "k_r", "k_beta")


def sideslip_law():
    """(4.46) as a CasADi Function ``(r_w, beta, beta_ref, theta, phi, V, k_r, k_beta) -> a3``.

    ``beta_ref`` is the modified reference r̄_β of the integral control (0 without it; the thesis
    regulates β to 0 and does not say how r̄_β enters — replacing β by β − r̄_β is our reading).
    """
    s = _syms(_BETA_INPUTS)
    return _function("sideslip_law", _BETA_INPUTS, s, [_a3(*s)], ["a3"])


_MANOEUVRE_INPUTS = ("alpha", "beta", "p", "q", "r", "theta", "phi", "V", "lift", "mass",
                     "p_w_ref", "alpha_ref", "beta_ref", "k_p", "k_q", "k_alpha", "k_r",
                     "k_beta")


def wind_rates(alpha, beta, omega):
    """ω_w = T_wb(α, β) ω (eq. (2.2)) for SX or float arguments; ``omega`` = (p, q, r)."""
    ca_, sa, cb, sb = ca.cos(alpha), ca.sin(alpha), ca.cos(beta), ca.sin(beta)
    T = ca.vertcat(ca.horzcat(ca_ * cb, sb, sa * cb), ca.horzcat(-ca_ * sb, cb, -sa * sb),
                   ca.horzcat(-sa, 0, ca_))
    return ca.mtimes(T, ca.vertcat(*omega))


def manoeuvre_law(linearising=False):
    """Step 1 of §11.1.1, eq. (11.1): ω̇_w,des = (a1, a2, a3) from the body state.

    Inputs (named): ``alpha, beta, p, q, r, theta, phi, V, lift, mass, p_w_ref, alpha_ref,
    beta_ref, k_p, k_q, k_alpha, k_r, k_beta`` (rad, rad/s, m/s, N, kg, 1/s); ``lift`` is
    L(α^ref, β, p, q, r, δ) [N]. Outputs ``omega_w_dot`` (3,) [rad/s²] and ``omega_w`` (3,)
    = (p_w, q_w, r_w) [rad/s].
    """
    s = dict(zip(_MANOEUVRE_INPUTS, _syms(_MANOEUVRE_INPUTS), strict=True))
    w = wind_rates(s["alpha"], s["beta"], (s["p"], s["q"], s["r"]))
    a = ca.vertcat(
        _a1(w[0], s["p_w_ref"], s["k_p"]),
        _a2(s["alpha"], s["beta"], w[1], s["alpha_ref"], s["lift"], s["theta"], s["phi"],
            s["V"], s["mass"], s["k_q"], s["k_alpha"], linearising),
        _a3(w[2], s["beta"], s["beta_ref"], s["theta"], s["phi"], s["V"], s["k_r"],
            s["k_beta"]),
    )
    return _function("manoeuvre_law", _MANOEUVRE_INPUTS, list(s.values()), [a, w],
                     ["omega_w_dot", "omega_w"])


_PATH_INPUTS = ("q", "alpha", "gamma", "gamma_ref", "alpha_0", "k1", "k2", "k3")


def flight_path_law():
    """(4.48) as a CasADi Function ``(q, alpha, gamma, gamma_ref, alpha_0, k1, k2, k3) -> a``.

    ``a`` = q̇_des [rad/s²]; α₀ is the steady angle of attack (fixed at the trim value in the
    simulations of §4.3.3).
    """
    q, alpha, gamma, gamma_ref, alpha_0, k1, k2, k3 = s = _syms(_PATH_INPUTS)
    a = -k3 * (q + k2 * (alpha - alpha_0 + (1 + k1) * (gamma - gamma_ref)))
    return _function("flight_path_law", _PATH_INPUTS, s, [a], ["a"])


def pitching_moment():
    """(4.49) as a CasADi Function ``(a, I_y, thrust, z_tp) -> M`` [N·m] (ch. 11: thrust 0)."""
    names = ("a", "I_y", "thrust", "z_tp")
    a, iy, ft, z = s = _syms(names)
    return _function("pitching_moment", names, s, [iy * a - ft * z], ["M"])


# ------------------------------------------------------------------------------------------
# The design nonlinearities of Table 4.1 at a flight case
# ------------------------------------------------------------------------------------------

def _check_curve(curve, coefficient):
    if not isinstance(curve, ForceCurve):
        raise ArgumentTypeError(f"curve must be a ForceCurve, got {type(curve).__name__}")
    if curve.coefficient != coefficient:
        raise InvalidValueError(f"curve must be a {coefficient} curve, got {curve.coefficient}")


def _attitude(curve, theta, phi):
    theta = curve.theta if theta is None else float(theta)
    return theta, float(phi)


def _alpha_nonlinearity(curve, alpha_ref, theta, phi, e, local):
    """φ̃(e) = f_α(α^ref + e) − f_α(α^ref) and Φ(e) = ∫₀ᵉ φ̃ as SX (both exactly 0 at e = 0)."""
    dcl, icl = curve.shifted(e, alpha_ref, local=local)
    st, cpct = np.sin(theta), np.cos(phi) * np.cos(theta)
    half = ca.sin(e / 2)
    dsin = 2 * ca.cos(alpha_ref + e / 2) * half     # sin(α_r + e) − sin α_r
    dcos = -2 * ca.sin(alpha_ref + e / 2) * half    # cos(α_r + e) − cos α_r
    g = G / curve.speed
    value = -curve.scale * dcl + g * (st * dsin + cpct * dcos)
    integral = (-curve.scale * icl
                + g * (st * (-dcos - e * np.sin(alpha_ref)) + cpct * (dsin - e * np.cos(alpha_ref))))
    return value, integral


def _sideslip_nonlinearity(curve, theta, phi, b, local):
    """φ̃(β) = f_β(β) − f_β(0) and its integral (thrust neglected), SX, exactly 0 at β = 0."""
    dcy, icy = curve.shifted(b, 0.0, local=local)
    a0 = curve.alpha
    k1 = np.cos(a0) * np.sin(theta) - np.sin(a0) * np.cos(phi) * np.cos(theta)
    k2 = np.sin(phi) * np.cos(theta)
    half = ca.sin(b / 2)
    g = G / curve.speed
    # g₂(β) − g₂(0) = k1 sin β + k2 (cos β − 1)
    value = curve.scale * dcy + g * (k1 * ca.sin(b) - 2 * k2 * half**2)
    integral = curve.scale * icy + g * (2 * k1 * half**2 - k2 * (b - ca.sin(b)))
    return value, integral


def _grid(curve, n=64):
    """Points strictly inside every segment between the curve's knots (one-sided slopes)."""
    k = np.union1d(curve.A.knots, curve.B.knots)
    t = (np.arange(n) + 0.5) / n
    return (k[:-1, None] + np.diff(k)[:, None] * t[None, :]).ravel()


def alpha_growth(curve, *, theta=None, phi=0.0, certified=False):
    """κ_α = max over the domain of f′_α(α) (Assumption 4.2 for (4.37b), eq. (4.44)).

    f′_α = −q̄S C_L′(α)/(m V_T) + g (cos α sin θ − sin α cos φ cos θ)/V_T at the frozen attitude
    (θ, φ) (default: the trim's, wings level). Without ``certified`` the maximum is taken on 64
    points inside every segment of the piecewise-linear curve (where f′_α is smooth); with it,
    the proved upper bound of :func:`flightopt.verify.certified_max`.

    Returns
    -------
    (value, argument, detail)
    """
    _check_curve(curve, "C_L")
    theta, phi = _attitude(curve, theta, phi)
    g = G / curve.speed
    if certified:
        from ..verify import certified_max

        x = ca.SX.sym("alpha")
        f = -curve.scale * curve.expression(x) + g * _g3(x, theta, phi)
        b = certified_max(ca.jacobian(f, x), x, curve.domain, kind="max")
        return b.upper, b.argument, f"certified max in [{b.lower:.8g}, {b.upper:.8g}]"
    a = _grid(curve)
    d = (-curve.scale * curve.slope(a)
         + g * (np.cos(a) * np.sin(theta) - np.sin(a) * np.cos(phi) * np.cos(theta)))
    i = int(np.argmax(d))
    return float(d[i]), float(a[i]), "numeric max inside every segment"


def sideslip_growth(curve, *, theta=None, phi=0.0, certified=False):
    """κ_β = sup_{β≠0} (f_β(β) − f_β(0))/β over the domain (the κ_β after (4.46)).

    Returns (value, argument, detail); ``certified`` as in :func:`alpha_growth`.
    """
    _check_curve(curve, "C_Y")
    theta, phi = _attitude(curve, theta, phi)
    value = kappa(lambda b: _sideslip_nonlinearity(curve, theta, phi, b, False)[0],
                  curve.domain, certified=certified)
    return value, float("nan"), "certified sup ratio" if certified else "numeric sup ratio"


def _gains(gains, cls):
    if not isinstance(gains, cls):
        raise ArgumentTypeError(f"gains must be a {cls.__name__}, got {type(gains).__name__}")
    return gains


def alpha_gain_condition(curve, gains, *, theta=None, phi=0.0, certified=False):
    """(4.43): k_α > max{0, κ_α} and k_q > 2k_α, κ_α = max f′_α from (4.44).

    Returns
    -------
    tuple of GainCondition
    """
    g = _gains(gains, ManoeuvreGains)
    kap, at, how = alpha_growth(curve, theta=theta, phi=phi, certified=certified)
    floor = max(0.0, kap)
    return (
        GainCondition("(4.43) k_alpha > max(0, kappa_alpha)", g.k_alpha > floor,
                      g.k_alpha - floor, f"kappa_alpha = max f_alpha' = {kap:.6g} at alpha = "
                      f"{np.degrees(at):.4g} deg ({how})"),
        GainCondition("(4.43) k_q > 2 k_alpha", g.k_q > 2 * g.k_alpha, g.k_q - 2 * g.k_alpha,
                      "exact (gains only)"),
    )


def _sideslip_floor(curve, g, theta, phi, certified):
    kap, _, how = sideslip_growth(curve, theta=theta, phi=phi, certified=certified)
    floor = max(0.0, kap)
    return GainCondition("k_beta > max(0, kappa_beta)", g.k_beta > floor, g.k_beta - floor,
                         f"kappa_beta = sup (f_beta(b) - f_beta(0))/b = {kap:.6g} ({how})")


def sideslip_gain_condition(curve, gains, *, theta=None, phi=0.0, certified=False):
    """The unnumbered condition after (4.46): k_β > max{0, κ_β} and k_r > 2k_β (global
    stability and inverse optimality). The printed k_r = 3.9, k_β = 2.0 violate k_r > 2k_β."""
    g = _gains(gains, ManoeuvreGains)
    return (_sideslip_floor(curve, g, theta, phi, certified),
            GainCondition("after (4.46): k_r > 2 k_beta", g.k_r > 2 * g.k_beta,
                          g.k_r - 2 * g.k_beta, "exact (gains only)"))


def sideslip_stability_condition(curve, gains, *, theta=None, phi=0.0, certified=False):
    """Cor. 4.1 for the sideslip loop: k_β > max{0, κ_β} and k_r > k_β (§11.2.1)."""
    g = _gains(gains, ManoeuvreGains)
    return (_sideslip_floor(curve, g, theta, phi, certified),
            GainCondition("Cor. 4.1 / §11.2.1: k_r > k_beta", g.k_r > g.k_beta,
                          g.k_r - g.k_beta, "exact (gains only)"))


def trim_angle_of_attack(curve, gamma_ref=0.0):
    """α₀ with L(α₀) = m g cos γ^ref (φ(α₀) = 0 in (4.47), thrust neglected) [rad].

    The root is taken on the rising part of the curve below its maximum.
    """
    _check_curve(curve, "C_L")
    target = curve.mass * G * np.cos(float(gamma_ref)) / (curve.qbar * curve.area)
    grid = np.linspace(curve.domain[0], curve.domain[1], 2001)
    top = grid[int(np.argmax(curve(grid)))]
    lo = grid[grid < top][int(np.argmin(curve(grid[grid < top])))]
    if not curve(lo) < target < curve(top):
        raise InvalidValueError(f"no angle of attack gives C_L = {target:.4g} at this flight "
                                f"case (C_L <= {curve(top):.4g})")
    return float(brentq(lambda a: curve(a) - target, lo, top, xtol=1e-15, rtol=4e-16))


def flight_path_gain_condition(curve, gains, *, gamma_ref=0.0, domain=None, certified=False):
    """(4.24) for the gains and Assumption 4.4 for the ADMIRE lift: (α − α₀)φ(α − α₀) > 0.

    ``domain`` is the range of ξ = α − α₀ [rad] (default: the curve's α domain shifted by α₀).
    """
    g = _gains(gains, PathGains)
    alpha0 = trim_angle_of_attack(curve, gamma_ref)
    dom = domain or (curve.domain[0] - alpha0, curve.domain[1] - alpha0)
    low = -kappa(lambda s: -curve.shifted(s, alpha0)[0], dom, certified=certified)
    bound = g.k2 * (1 + g.k1) if g.k1 > 0 else g.k2
    return (
        GainCondition("Assumption 4.4: xi phi(xi) > 0", low > 0, low,
                      f"inf (C_L(a0 + xi) - C_L(a0))/xi = {low:.6g} on xi in "
                      f"[{dom[0]:.4g}, {dom[1]:.4g}] rad, a0 = {np.degrees(alpha0):.4g} deg "
                      f"({'certified' if certified else 'numeric'})"),
        GainCondition("(4.24) k3 > k2 (1 + max(k1, 0))", g.k3 > bound, g.k3 - bound,
                      "exact (gains only)"),
    )


# ------------------------------------------------------------------------------------------
# Designs with Lyapunov functions
# ------------------------------------------------------------------------------------------

def roll_rate_design(k_p):
    """(4.41) on ṗ_w = u (4.37a): x = p_w − p_w^ref, u = −k_p x, V = ½x² (GAS for k_p > 0)."""
    g = positive_float(k_p, "k_p")
    x = ca.SX.sym("x", 1)
    u = ca.SX.sym("u")
    cond = GainCondition("(4.41) k_p > 0", True, g, "exact (gains only)")
    return make_design("(4.41) velocity-vector roll rate", x, u, ca.vertcat(u), -g * x[0],
                       0.5 * x[0] ** 2, [cond])


def _second_order(name, x, phi_v, phi_i, k1, k2, linearising, conds):
    """Thm. 4.1 with ψ = k₁x₁ (Cor. 4.1) or ψ = φ̃ + k₁x₁ (Cor. 4.2), closed-form F."""
    u = ca.SX.sym("u")
    e, z2 = x[0], x[1]
    if linearising:
        psi = phi_v + k1 * e
        F = k1 * (k1 * e**2 / 2 + e * phi_v - phi_i)      # F′ = (k₁ + φ̃′) k₁ e
    else:
        psi = k1 * e
        F = k1 * (k1 * e**2 / 2 - phi_i)                  # F′ = k₁(k₁e − φ̃)
    z = z2 + psi
    f = ca.vertcat(phi_v + z2, u)
    return make_design(name, x, u, f, -k2 * z, F + 0.5 * z**2, conds)


def alpha_design(curve, gains, alpha_ref=None, *, theta=None, phi=0.0, linearising=False,
                 local=False, strict=False, certified=False):
    """The α loop (4.37b)–(4.37c) at β = 0 under (4.42) (or (4.45)), with V of Thm. 4.1.

    Parameters
    ----------
    curve : ForceCurve
        A :func:`~flightopt.fcs.lift_curve.lift_curve`.
    gains : ManoeuvreGains
        k_q and k_α are used.
    alpha_ref : float, optional
        Set point [rad]; default the trim α. Must not be a knot of the curve.
    theta, phi : float
        Frozen attitude [rad] (default the trim's pitch, wings level).
    linearising : bool
        Use (4.45) (Cor. 4.2) instead of (4.42) (Cor. 4.1).
    local : bool
        Use the smooth expression of the curve's segment through α^ref (valid for
        |α − α^ref| < ``curve.local_radius(alpha_ref)``), e.g. for a local certificate.
    strict, certified : bool
        Raise if a condition fails; decide κ_α with proved bounds.

    Returns
    -------
    Design
        State x = (α − α^ref, q_w + f_α(α^ref)), input u = q̇_w; conditions: (4.43) and, for
        (4.45), (4.17).
    """
    _check_curve(curve, "C_L")
    g = _gains(gains, ManoeuvreGains)
    theta, phi = _attitude(curve, theta, phi)
    ref = curve.alpha if alpha_ref is None else float(alpha_ref)
    x = ca.SX.sym("x", 2)
    phi_v, phi_i = _alpha_nonlinearity(curve, ref, theta, phi, x[0], local)
    conds = list(alpha_gain_condition(curve, g, theta=theta, phi=phi, certified=certified))
    if linearising:
        conds += _linearising_conditions(curve, g, theta, phi)
    enforce(conds, strict, "alpha law")
    law = "(4.45) linearising" if linearising else "(4.42)"
    return _second_order(f"{law} angle-of-attack law at alpha_ref = {np.degrees(ref):.4g} deg",
                         x, phi_v, phi_i, g.k_alpha, g.k_q, linearising, conds)


def _linearising_conditions(curve, g, theta, phi):
    """(4.17) for (4.45): k_α > −min f′_α, k_q > k_α + max f′_α (numeric)."""
    a = _grid(curve)
    d = (-curve.scale * curve.slope(a) + G / curve.speed
         * (np.cos(a) * np.sin(theta) - np.sin(a) * np.cos(phi) * np.cos(theta)))
    lo, hi = float(d.min()), float(d.max())
    return [GainCondition("(4.17) k_alpha > -min f_alpha'", g.k_alpha > -lo, g.k_alpha + lo,
                          f"min f_alpha' = {lo:.6g} (numeric)"),
            GainCondition("(4.17) k_q > k_alpha + max f_alpha'", g.k_q > g.k_alpha + hi,
                          g.k_q - g.k_alpha - hi, f"max f_alpha' = {hi:.6g} (numeric)")]


def sideslip_design(curve, gains, *, theta=None, phi=0.0, local=False, strict=False,
                    certified=False):
    """The β loop (4.37d)–(4.37e) under (4.46), with V of Thm. 4.1 (ψ = k_β β).

    State x = (β, −r_w + f_β(0)), input u = −ṙ_w (Table 4.1); the law is u = −k_r(x₂ + k_β x₁).
    Conditions: the §11.2.1 stability condition (Cor. 4.1) and the inverse-optimality condition
    after (4.46). ``curve`` is a :func:`~flightopt.fcs.lift_curve.side_force_curve`.
    """
    _check_curve(curve, "C_Y")
    g = _gains(gains, ManoeuvreGains)
    theta, phi = _attitude(curve, theta, phi)
    x = ca.SX.sym("x", 2)
    phi_v, phi_i = _sideslip_nonlinearity(curve, theta, phi, x[0], local)
    stab = sideslip_stability_condition(curve, g, theta=theta, phi=phi, certified=certified)
    opt = sideslip_gain_condition(curve, g, theta=theta, phi=phi, certified=certified)[1]
    conds = [*stab, opt]
    enforce(stab, strict, "sideslip law")
    return _second_order("(4.46) sideslip law", x, phi_v, phi_i, g.k_beta, g.k_r, False, conds)


def flight_path_design(curve, gains, *, gamma_ref=0.0, c2=None, local=False, strict=False,
                       certified=False):
    """(4.47) under (4.48) (Cor. 4.4), with the Lyapunov function V₃ of the proof of Thm. 4.3.

    Parameters
    ----------
    curve : ForceCurve
        A lift curve (e.g. at M0.3/1000 m, §4.3.3).
    gains : PathGains
    gamma_ref : float
        Flight path angle reference [rad]; α₀ solves L(α₀) = m g cos γ^ref.
    c2 : float, optional
        Weight of F in V₂ (default: the middle of :func:`~flightopt.backstepping.third_order.
        feasible_c2`).
    local : bool
        Smooth segment expression of the curve around α₀ (see :func:`alpha_design`).

    Returns
    -------
    Design
        State x = (γ − γ^ref, θ − γ^ref − α₀, q), input u = q̇.
    """
    _check_curve(curve, "C_L")
    g = _gains(gains, PathGains)
    alpha0 = trim_angle_of_attack(curve, gamma_ref)
    conds = list(flight_path_gain_condition(curve, g, gamma_ref=gamma_ref, certified=certified))
    interval = feasible_c2(g.k1, g.k2, g.k3)
    if c2 is None:
        c2 = 0.5 * sum(interval) if interval else g.k1 / g.k2 * 1.01
    c2 = float(c2)
    inside = interval is not None and interval[0] < c2 < interval[1]
    conds.append(GainCondition("Thm. 4.3 proof: c2 in feasible interval", inside,
                               min(c2 - interval[0], interval[1] - c2) if interval else -1.0,
                               f"c2 = {c2:.6g}, interval = {interval}"))
    enforce(conds, strict, "flight path angle law")
    k1, k2, k3 = g.k1, g.k2, g.k3
    x = ca.SX.sym("x", 3)
    u = ca.SX.sym("u")
    xi = x[1] - x[0]
    dcl, icl = curve.shifted(xi, alpha0, local=local)
    phi_v, phi_i = curve.scale * dcl, curve.scale * icl
    c1 = -(1 + k1) * (k1 - k2 * c2)
    x2t = x[1] + k1 * x[0]
    x3t = x[2] + k2 * x2t
    V2 = 0.5 * c1 * x[0] ** 2 + 0.5 * x2t**2 + c2 * phi_i
    V3 = k2**2 * V2 + 0.5 * x3t**2
    f = ca.vertcat(phi_v, x[2], u)
    name = (f"(4.48) flight path angle law, gamma_ref = {np.degrees(gamma_ref):.4g} deg, "
            f"alpha_0 = {np.degrees(alpha0):.4g} deg")
    return make_design(name, x, u, f, -k3 * x3t, V3, conds)
