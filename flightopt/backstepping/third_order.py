"""Backstepping for the third-order system of thesis §4.2 (flight path angle control).

    ẋ₁ = φ(x₂ − x₁),   ẋ₂ = x₃,   ẋ₃ = u                                 (4.21)

with ξφ(ξ) > 0 for ξ ≠ 0 (Assumption 4.3, (4.22)).

(x₁ flight path angle, x₂ pitch angle, x₃ pitch rate, ξ = x₂ − x₁ the angle of attack, φ the
lift.)

**Thm. 4.3.** The linear law

    u = −k₃ (x₃ + k₂ (x₂ + k₁ x₁))                                        (4.23)

makes the origin globally asymptotically stable if

    k₁ > −1,   k₂ > 0,   k₃ > k₂ if k₁ ≤ 0,   k₃ > k₂ (1 + k₁) if k₁ > 0.   (4.24)

*Proof (the Lyapunov function returned).* Let x̃₂ = x₂ + k₁x₁, x̃₃ = x₃ + k₂x̃₂, so u = −k₃x̃₃,
and x₁ = (x̃₂ − ξ)/(1 + k₁). With F(ξ) = ∫₀^ξ c₂ φ and

    V₂ = (c₁/2) x₁² + ½ x̃₂² + F(ξ),   c₁ = −(1 + k₁)(k₁ − k₂c₂),

the cross terms in x̃₂φ cancel and, when x̃₃ = 0,
V̇₂ = (k₁ − k₂c₂) ξφ(ξ) − k₂ x̃₂² − c₂ φ², negative definite for c₂ > k₁/k₂ (then c₁ > 0). With

    V₃ = c₃ V₂ + ½ x̃₃²,   c₃ = k₂²,

the x̃₂x̃₃ terms cancel too and

    V̇₃ = k₂²(k₁ − k₂c₂) ξφ − k₂³ x̃₂² − [k₂²c₂ φ² − k₂(k₂c₂ + k₁) φ x̃₃ + (k₃ − k₂) x̃₃²].

The bracket is positive definite in (φ, x̃₃) iff 4c₂(k₃ − k₂) > (k₂c₂ + k₁)² (4.33), with
c₂ > 0 and k₂c₂ > k₁ (4.30). For k₁ > 0 the best c₂ is just above k₁/k₂, so a feasible c₂
exists iff k₃ > k₂(1 + k₁) (4.34); for k₁ ≤ 0, k₁ + k₂c₂ can be made arbitrarily small and a
feasible c₂ exists iff k₃ > k₂ (4.32). We take c₂ halfway between the two ends of the feasible
interval (:func:`feasible_c2`) unless the caller gives one.

**Cor. 4.4** (set point). Let x₀ be the zero crossing of φ (φ(x₀) = 0, e.g. the zero-lift angle).
The equilibrium x₁ = r is x₂ = r + x₀, x₃ = 0; in x̃ = (x₁ − r, x₂ − r − x₀, x₃) the system has
φ̃(ξ̃) = φ(ξ̃ + x₀) and Thm. 4.3 applies:
u = −k₃(x₃ + k₂(x₂ − r − x₀ + k₁(x₁ − r))).
"""

from dataclasses import replace

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from .._validate import as_vector, positive_float
from ..exceptions import InvalidValueError
from ..verify.bounds import k3_bound_4_24
from ._antiderivative import antiderivative
from ._bounds import check_interval, ratio, scalar_function
from .design import GainCondition, enforce, make_design
from .second_order import scalar_map

__all__ = ["flight_path_design", "flight_path_set_point", "feasible_c2", "zero_crossing"]


def feasible_c2(k1, k2, k3):
    """The open interval of c₂ for which V₃ of Thm. 4.3 proves stability (empty: None).

    c₂ > max(0, k₁/k₂) ((4.29)–(4.30)) and 4c₂(k₃ − k₂) > (k₁ + k₂c₂)² ((4.33)).
    """
    lo = max(k1 / k2, 0.0)
    # k2² c² + (2 k1 k2 − 4 (k3 − k2)) c + k1² < 0
    b = 2 * k1 * k2 - 4 * (k3 - k2)
    disc = b * b - 4 * k2**2 * k1**2
    if disc <= 0:
        return None
    hi = float((-b + np.sqrt(disc)) / (2 * k2**2))
    low_root = float((-b - np.sqrt(disc)) / (2 * k2**2))
    lo = max(lo, low_root)
    return (lo, hi) if hi > lo else None


def flight_path_design(phi, k, *, c2=None, domain=(-20.0, 20.0), strict=True, certified=False):
    """Thm. 4.3: the law (4.23) and the Lyapunov function V₃ of its proof.

    Parameters
    ----------
    phi : callable
        SX scalar -> SX scalar, φ(0) = 0 and ξφ(ξ) > 0 (checked on ``domain``).
    k : array_like, shape (3,)
        Gains k₁ > −1, k₂ > 0, k₃ (bound of (4.24)).
    c2 : float, optional
        Weight of F in V₂; must lie in :func:`feasible_c2`.
    domain : (float, float)
        Range of ξ = x₂ − x₁ on which the sign condition on φ is checked.
    strict : bool
        Raise if a condition fails.
    certified : bool
        Decide the sign condition on φ with a proved bound (:mod:`flightopt.verify`).
    """
    k1, k2, k3 = (float(v) for v in as_vector(k, "k", 3))
    if not k1 > -1:
        raise InvalidValueError(f"k[0] must be > -1 ((4.24), k1 > -1), got {k1}")
    k2 = positive_float(k2, "k[1]")
    k3 = positive_float(k3, "k[2]")
    dom = check_interval(domain)
    s = ca.SX.sym("s")
    ph = scalar_map(phi, s)
    if abs(float(ca.Function("p", [s], [ph])(0.0))) > 1e-12:
        raise InvalidValueError("phi(0) must be 0 (shift to the zero crossing, Cor. 4.4)")
    low, at, how = ratio(ph, s, dom, "min", certified)
    interval = feasible_c2(k1, k2, k3)
    conds = [
        GainCondition("(4.22) xi phi(xi) > 0", low > 0, low,
                      f"min phi(xi)/xi = {low:.6g} at xi = {at:.4g} ({how})"),
        GainCondition(f"(4.24) k3 > {'k2 (1 + k1)' if k1 > 0 else 'k2'}",
                      bool(k3 > k3_bound_4_24(k1, k2)), k3 - k3_bound_4_24(k1, k2),
                      "exact (gains only)"),
    ]
    enforce(conds, strict, "Thm. 4.3")
    if c2 is None:
        c2 = 0.5 * sum(interval) if interval else max(k1 / k2 * 1.01, 1e-3)
    c2 = positive_float(c2, "c2")
    inside = interval is not None and interval[0] < c2 < interval[1]
    conds.append(GainCondition("Thm. 4.3 proof: c2 in feasible interval", inside,
                               min(c2 - interval[0], interval[1] - c2) if interval else -1.0,
                               f"c2 = {c2:.6g}, interval = {interval}"))
    enforce(conds, strict, "Thm. 4.3")
    c1 = -(1 + k1) * (k1 - k2 * c2)
    x = ca.SX.sym("x", 3)
    u = ca.SX.sym("u")
    xi = x[1] - x[0]
    x2t = x[1] + k1 * x[0]
    x3t = x[2] + k2 * x2t
    F = ca.substitute(antiderivative(c2 * ph, s, s), s, xi)
    V2 = 0.5 * c1 * x[0] ** 2 + 0.5 * x2t**2 + F
    V3 = k2**2 * V2 + 0.5 * x3t**2
    f = ca.vertcat(ca.substitute(ph, s, xi), x[2], u)
    return make_design("Thm. 4.3 flight path angle backstepping", x, u, f, -k3 * x3t, V3, conds)


def zero_crossing(phi, bracket):
    """x₀ with φ(x₀) = 0 inside ``bracket`` (Brent's method); φ must change sign there."""
    lo, hi = check_interval(bracket, "bracket")
    s = ca.SX.sym("s")
    g = scalar_function(scalar_map(phi, s), s)
    if g(lo)[0] * g(hi)[0] > 0:
        raise InvalidValueError(f"phi has the same sign at both ends of bracket ({lo}, {hi})")
    return float(brentq(lambda t: g(t)[0], lo, hi, xtol=1e-14))


def flight_path_set_point(phi, k, r, *, x0=None, bracket=(-1.0, 1.0), c2=None,
                          domain=(-20.0, 20.0), strict=True, certified=False):
    """Cor. 4.4: regulate x₁ to ``r``; the design's state is x̃ = (x₁ − r, x₂ − r − x₀, x₃).

    ``x0`` (the zero crossing of φ) is found in ``bracket`` when not given.
    """
    r = float(r)
    x0 = zero_crossing(phi, bracket) if x0 is None else float(x0)
    d = flight_path_design(lambda v: phi(v + x0), k, c2=c2, domain=domain, strict=strict,
                           certified=certified)
    return replace(d, name=f"Cor. 4.4 set point r = {r:g}, x0 = {x0:.6g} (shifted state)"), x0
