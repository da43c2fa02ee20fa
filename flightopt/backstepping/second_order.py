"""Backstepping for the second-order system of thesis §4.1.

    ẋ₁ = φ(x₁) + x₂,   ẋ₂ = u,   φ(0) = 0.                               (4.3)

**Thm. 4.1.** With z = x₂ + ψ(x₁) the law

    u = −k (x₂ + ψ(x₁))                                                  (4.5)

makes the origin globally asymptotically stable if, on the domain considered,

    (4.6)  (φ(x₁) − ψ(x₁)) x₁ < 0 for x₁ ≠ 0   (x₂ = −ψ stabilises x₁),
    (4.7)  ψ′(x₁) > 0,
    (4.8)  k > ψ′(x₁).

*Lyapunov function of the proof.* V = F(x₁) + ½ z² with F′ = −ψ′ (φ − ψ), F(0) = 0. Along the
closed loop ẋ₁ = φ − ψ + z, ż = −k z + ψ′(φ − ψ + z), so

    V̇ = F′(φ − ψ) + z (F′ + ψ′(φ − ψ)) − (k − ψ′) z² = −ψ′(φ − ψ)² − (k − ψ′) z²,

negative definite under (4.6)–(4.8); (4.6)–(4.7) make F′ x₁ > 0, so F (and V) is positive definite.

**Cor. 4.1** (linear law): ψ = k₁x₁ gives u = −k₂(x₂ + k₁x₁), stabilising for
k₂ > k₁ > max(0, κ), κ = sup_{x₁≠0} φ(x₁)/x₁ (4.4); the corollary's condition is unnumbered.

**Cor. 4.2** (linearising virtual law): ψ = φ + k₁x₁ makes ẋ₁ = −k₁x₁ + z linear; u =
−k₂(x₂ + φ(x₁) + k₁x₁), stabilising for

    k₁ > max(0, −min φ′),   k₂ > k₁ + max φ′                              (4.17)

(these are (4.7)–(4.8) for this ψ; (4.6) holds for any k₁ > 0 as φ − ψ = −k₁x₁).

**Cor. 4.3** (set point, Assumption 4.2): the equilibrium x₁ = r needs x₂ = −φ(r), u = 0; in
the shifted coordinates x̃₁ = x₁ − r, x̃₂ = x₂ + φ(r) the system has φ̃(x̃₁) = φ(x̃₁ + r) − φ(r)
and Cor. 4.1 applies with κ(r) = sup (φ(x₁) − φ(r))/(x₁ − r): u = −k₂(x₂ + φ(r) + k₁(x₁ − r)).

**Thm. 4.2** (inverse optimality): the law of Thm. 4.1 minimises

    J = ∫ ψ′(φ − ψ)² + (k/2 − ψ′) z² + u²/(2k) dt,

with the V above as optimal value function, provided k > 2 max ψ′ (4.14). (HJB with R = 1/(2k):
u = −½R⁻¹ ∂V/∂x₂ = −k z; q = −L_fV + k z²/2.) For Ex. 4.1.5 (ψ = 1.2x₁, k = 2.5) this is
1.2(1.2 − sin x₁)²x₁² + 0.05z² + 0.2u². The x₁ term is necessarily squared: R = 0.2 and u = −2.5z
force ∂V/∂x₂ = z, so V = G(x₁) + ½z², and a q without x₁z cross term then forces G′ = −ψ′(φ − ψ);
the unsquared 1.2(1.2 − sin x₁)x₁² printed in §4.1.5 is a slip (Cor. 4.1's own cost
k₁(φ − k₁x₁)² is squared; see docs/thesis-errata.md).

The gain conditions are checked numerically on ``domain`` (grid plus local refinement, see
:mod:`flightopt.backstepping._bounds`); :mod:`flightopt.verify` certifies them.
"""

from dataclasses import replace

import casadi as ca

from .._validate import positive_float
from ..exceptions import ArgumentTypeError, DimensionError
from ._antiderivative import antiderivative, derivative_error
from ._bounds import bound, check_interval, maximum, ratio, scalar_function
from .design import GainCondition, enforce, make_design
from .step import _sx

__all__ = ["general_design", "linear_design", "linearizing_design", "set_point_design",
           "inverse_optimal_cost", "kappa"]

#: Largest accepted |F′ − (−ψ′(φ − ψ))| of the quadrature antiderivative, relative to max |F′|.
ANTIDERIVATIVE_TOL = 1e-8


def scalar_map(fun, s, name="phi"):
    """Apply the user's callable ``fun`` to the SX scalar ``s`` and check it gives a scalar."""
    if not callable(fun):
        raise ArgumentTypeError(f"{name} must be a callable mapping an SX scalar to an SX scalar")
    out = _sx(fun(s), f"{name}(x)")
    if out.numel() != 1:
        raise DimensionError(f"{name} must return a scalar expression, got shape {out.shape}")
    return out


def kappa(phi, domain=(-20.0, 20.0), certified=False):
    """κ = sup_{x≠0} φ(x)/x on ``domain`` (Assumption 4.1, eq. (4.4); used by Cor. 4.1).

    With ``certified`` the value is the proved upper bound from :mod:`flightopt.verify`.
    """
    s = ca.SX.sym("s")
    return ratio(scalar_map(phi, s), s, check_interval(domain), "max", certified)[0]


def general_design(phi, psi, k, *, domain=(-20.0, 20.0), strict=True, certified=False,
                   name="Thm. 4.1 backstepping"):
    """Thm. 4.1: u = −k(x₂ + ψ(x₁)) and V = F(x₁) + ½(x₂ + ψ(x₁))².

    Parameters
    ----------
    phi, psi : callable
        SX scalar -> SX scalar; φ(0) = ψ(0) = 0.
    k : float
        Gain, > 0.
    domain : (float, float)
        Interval of x₁ on which (4.6)–(4.8) are checked.
    strict : bool
        Raise :class:`~flightopt.exceptions.InvalidValueError` if a condition fails.
    certified : bool
        Decide the conditions with proved bounds (:mod:`flightopt.verify`) instead of numeric
        estimates.

    Returns
    -------
    Design
        State x = (x₁, x₂).
    """
    k = positive_float(k, "k")
    dom = check_interval(domain)
    s = ca.SX.sym("s")
    ph, ps = scalar_map(phi, s), scalar_map(psi, s, "psi")
    dps = ca.jacobian(ps, s)
    # (4.6) as a ratio: sup (φ − ψ)/x₁ < 0 ; the value at 0 is the slope φ′(0) − ψ′(0).
    r46, at46, how46 = ratio(ph - ps, s, dom, "max", certified)
    min_dpsi, at47, how47 = bound(dps, s, dom, "min", certified)
    max_dpsi, at48, how48 = bound(dps, s, dom, "max", certified)
    conds = [
        GainCondition("(4.6) (phi - psi) x1 < 0", r46 < 0, -r46,
                      f"sup (phi-psi)/x1 = {r46:.6g} at x1 = {at46:.4g} ({how46})"),
        GainCondition("(4.7) psi' > 0", min_dpsi > 0, min_dpsi,
                      f"min psi' = {min_dpsi:.6g} at x1 = {at47:.4g} ({how47})"),
        GainCondition("(4.8) k > max psi'", k > max_dpsi, k - max_dpsi,
                      f"max psi' = {max_dpsi:.6g} at x1 = {at48:.4g} ({how48})"),
    ]
    enforce(conds, strict, name)
    dF = -dps * (ph - ps)
    F_s = antiderivative(dF, s, s)
    err = derivative_error(F_s, dF, s, dom)
    scale = max(1.0, float(maximum(scalar_function(ca.fabs(dF), s), dom)[0]))
    conds.append(GainCondition("F' = -psi'(phi - psi) (quadrature)", err <= ANTIDERIVATIVE_TOL
                               * scale, ANTIDERIVATIVE_TOL * scale - err,
                               f"max |F' - target| = {err:.3g} on {dom}"))
    x = ca.SX.sym("x", 2)
    u = ca.SX.sym("u")
    sub = lambda e: ca.substitute(e, s, x[0])
    z = x[1] + sub(ps)
    u_expr = -k * z
    V_expr = sub(F_s) + 0.5 * z**2
    f = ca.vertcat(sub(ph) + x[1], u)
    return make_design(name, x, u, f, u_expr, V_expr, conds)


def linear_design(phi, k1, k2, *, domain=(-20.0, 20.0), strict=True, certified=False):
    """Cor. 4.1: u = −k₂(x₂ + k₁x₁) (4.15), conditions k₂ > k₁ > max(0, κ), κ of (4.4).

    The conditions are also checked in the form of Thm. 4.1 with ψ = k₁x₁ (the same test).
    ``certified`` decides them with proved bounds (see :func:`general_design`).
    """
    k1 = positive_float(k1, "k1")
    k2 = positive_float(k2, "k2")
    s = ca.SX.sym("s")
    kap, _, how = ratio(scalar_map(phi, s), s, check_interval(domain), "max", certified)
    conds = [
        GainCondition("Cor. 4.1: k1 > max(0, kappa)", k1 > max(0.0, kap), k1 - max(0.0, kap),
                      f"kappa = sup phi(x1)/x1 = {kap:.6g} ({how})"),
        GainCondition("Cor. 4.1: k2 > k1", k2 > k1, k2 - k1, "given"),
    ]
    enforce(conds, strict, "Cor. 4.1")
    d = general_design(phi, lambda v: k1 * v, k2, domain=domain, strict=strict,
                       certified=certified, name="Cor. 4.1 linear backstepping law")
    return _with_conditions(d, conds + list(d.conditions))


def linearizing_design(phi, k1, k2, *, domain=(-20.0, 20.0), strict=True, certified=False):
    """Cor. 4.2: u = −k₂(x₂ + φ(x₁) + k₁x₁), bounds (4.17) k₁ > −min φ′, k₂ > k₁ + max φ′."""
    k1 = positive_float(k1, "k1")
    k2 = positive_float(k2, "k2")
    dom = check_interval(domain)
    s = ca.SX.sym("s")
    dphi = ca.jacobian(scalar_map(phi, s), s)
    lo, _, how_lo = bound(dphi, s, dom, "min", certified)
    hi, _, how_hi = bound(dphi, s, dom, "max", certified)
    conds = [
        GainCondition("(4.17) k1 > -min phi'", k1 > -lo, k1 + lo,
                      f"min phi' = {lo:.6g} ({how_lo})"),
        GainCondition("(4.17) k2 > k1 + max phi'", k2 > k1 + hi, k2 - k1 - hi,
                      f"max phi' = {hi:.6g} ({how_hi})"),
    ]
    enforce(conds, strict, "Cor. 4.2")
    d = general_design(phi, lambda v: phi(v) + k1 * v, k2, domain=domain, strict=strict,
                       certified=certified, name="Cor. 4.2 linearising backstepping law")
    return _with_conditions(d, conds + list(d.conditions))


def set_point_design(phi, k1, k2, r, *, domain=(-20.0, 20.0), strict=True, certified=False):
    """Cor. 4.3: regulate x₁ to ``r`` with u = −k₂(x₂ + φ(r) + k₁(x₁ − r)).

    The returned design works in the shifted state x̃ = (x₁ − r, x₂ + φ(r)) (equilibrium at 0),
    with φ̃(x̃₁) = φ(x̃₁ + r) − φ(r) (Assumption 4.2 is checked as Cor. 4.1's condition on φ̃, for
    x₁ − r in ``domain``).
    """
    r = float(r)
    s = ca.SX.sym("s")
    phi_r = float(ca.Function("p", [s], [scalar_map(phi, s)])(r))
    shifted = lambda v: phi(v + r) - phi_r
    d = linear_design(shifted, k1, k2, domain=domain, strict=strict, certified=certified)
    return _with_conditions(d, d.conditions, name=f"Cor. 4.3 set point r = {r:g} (shifted state)")


def inverse_optimal_cost(phi, psi, k, *, domain=(-20.0, 20.0), certified=False):
    """Thm. 4.2: the cost that the law of Thm. 4.1 minimises.

    Returns
    -------
    q : casadi.Function
        ``x -> q``, q = ψ′(φ − ψ)² + (k/2 − ψ′)(x₂ + ψ)².
    R : float
        Input weight 1/(2k).
    condition : GainCondition
        k > 2 max ψ′ (q positive definite).
    """
    k = positive_float(k, "k")
    dom = check_interval(domain)
    s = ca.SX.sym("s")
    ps = scalar_map(psi, s, "psi")
    dps = ca.jacobian(ps, s)
    hi, at, how = bound(dps, s, dom, "max", certified)
    cond = GainCondition("Thm. 4.2: k > 2 max psi'", k > 2 * hi, k - 2 * hi,
                         f"max psi' = {hi:.6g} at x1 = {at:.4g} ({how})")
    x = ca.SX.sym("x", 2)
    sub = lambda e: ca.substitute(e, s, x[0])
    z = x[1] + sub(ps)
    q = sub(dps) * (sub(scalar_map(phi, s)) - sub(ps)) ** 2 + (k / 2 - sub(dps)) * z**2
    return ca.Function("q", [x], [q], ["x"], ["q"]), 1.0 / (2.0 * k), cond


def _with_conditions(d, conds, name=None):
    return replace(d, conditions=tuple(conds), name=name or d.name)
