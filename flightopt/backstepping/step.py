"""The backstepping step (Thm. 3.3) and its recursion for strict-feedback systems (3.15)–(3.16).

One step: for the cascade

    ẋ = f(x, ξ),    ξ̇ = a(x, ξ) + b(x, ξ) u,                              (3.7)

with a control Lyapunov function W(x) and a virtual law ξ_des(x) that makes
Ẇ|_{ξ = ξ_des} = W_x f(x, ξ_des) negative definite, write
f(x, ξ) = f(x, ξ_des) + Δ(x, ξ)(ξ − ξ_des) with the divided difference
Δ = ∫₀¹ ∂f/∂ξ(x, ξ_des + s(ξ − ξ_des)) ds (Δ = g when f = f₀(x) + g(x)ξ). The law

    u = (−a + ξ̇_des − W_x Δ − k (ξ − ξ_des)) / b,   ξ̇_des = ∂ξ_des/∂x · ẋ,   (3.10)

and the Lyapunov function

    V = W + ½ (ξ − ξ_des)²                                               (3.9)

give V̇ = W_x f(x, ξ_des) − k (ξ − ξ_des)², negative definite for k > 0. The thesis states the
step with a = 0, b = 1 (3.7b); the general a, b follows by solving ξ̇ = a + b u for u (the input
nonlinearities of §3.3.2). For f = a(x) + b(x)ξ, (3.10) reduces to (3.16). All derivatives
(∂ξ_des/∂x, W_x, ∂f/∂ξ) are taken by CasADi's automatic differentiation; for f not affine in ξ,
Δ is either given in closed form by the caller or computed by Gauss–Legendre quadrature.

Applied recursively to the strict-feedback form

    ẋ_i = f_i(x_1..x_i) + g_i(x_1..x_i) x_{i+1},   i < n,
    ẋ_n = f_n(x) + g_n(x) u,                                              (3.15)

each step's control is the next step's virtual law, and the Lyapunov function grows by (3.9) to
V_n = W_1 + Σ ½ (x_{i+1} − α_i)².
"""

import numbers

import casadi as ca
import numpy as np

from .._validate import positive_float
from ..exceptions import ArgumentTypeError, DimensionError, InvalidValueError
from ._antiderivative import NODES
from .design import GainCondition, make_design

__all__ = ["backstep", "step_design", "strict_feedback_design"]


def _sx(expr, name):
    if isinstance(expr, numbers.Real) and not isinstance(expr, bool):
        return ca.SX(float(expr))
    if not isinstance(expr, ca.SX):
        raise ArgumentTypeError(f"{name} must be a casadi SX expression, got {type(expr).__name__}")
    return expr


def backstep(x, xi, f, W, xi_des, k, a=0.0, b=1.0, delta=None):
    """One backstepping step (Thm. 3.3) on SX expressions.

    Parameters
    ----------
    x : casadi.SX, (n, 1)
        State of the subsystem.
    xi : casadi.SX, (1, 1)
        The state that acts as the subsystem's (virtual) control.
    f : casadi.SX, (n, 1)
        ẋ as an expression in x and ξ.
    W : casadi.SX, scalar
        Control Lyapunov function of the subsystem.
    xi_des : casadi.SX, scalar
        Stabilising virtual law ξ_des(x).
    k : float
        Gain, > 0.
    a, b : casadi.SX or float
        ξ̇ = a + b u; b must not vanish.
    delta : casadi.SX, (n, 1), optional
        The divided difference (f(x, ξ) − f(x, ξ_des))/(ξ − ξ_des) in closed form; only used
        (and then required to be correct) when f is not affine in ξ. By default it is computed
        by quadrature of ∂f/∂ξ.

    Returns
    -------
    u : casadi.SX
        The law (3.10).
    V : casadi.SX
        The Lyapunov function (3.9).
    """
    x, xi, f, W, xi_des = (_sx(v, n) for v, n in
                           ((x, "x"), (xi, "xi"), (f, "f"), (W, "W"), (xi_des, "xi_des")))
    a, b = _sx(a, "a"), _sx(b, "b")
    if xi.numel() != 1 or not xi.is_symbolic():
        raise DimensionError(f"xi must be one scalar symbol, got shape {xi.shape}")
    if f.shape != (x.numel(), 1):
        raise DimensionError(f"f must have shape ({x.numel()}, 1), got {f.shape}")
    if W.numel() != 1 or xi_des.numel() != 1:
        raise DimensionError("W and xi_des must be scalars")
    if ca.depends_on(W, xi) or ca.depends_on(xi_des, xi):
        raise InvalidValueError("W and xi_des must depend on x only, not on xi")
    g = ca.jacobian(f, xi)
    if not ca.depends_on(g, xi):
        delta = g
    elif delta is None:
        delta = _divided_difference(g, xi, xi_des)
    else:
        delta = _sx(delta, "delta")
        if delta.shape != f.shape:
            raise DimensionError(f"delta must have shape {f.shape}, got {delta.shape}")
    if b.is_zero():
        raise InvalidValueError("b must not be zero: u does not act on xi")
    k = positive_float(k, "k")
    dxi_des = ca.jtimes(xi_des, x, f)
    Wx_g = ca.jtimes(W, x, delta)
    z = xi - xi_des
    u = (-a + dxi_des - Wx_g - k * z) / b
    V = W + 0.5 * z**2
    return u, V


def _divided_difference(g, xi, xi_des):
    """∫₀¹ g(ξ_des + s(ξ − ξ_des)) ds by Gauss–Legendre quadrature (see _antiderivative)."""
    nodes, weights = np.polynomial.legendre.leggauss(NODES)
    total = 0
    for t, w in zip(nodes, weights, strict=True):
        total += 0.5 * w * ca.substitute(g, xi, xi_des + 0.5 * (t + 1.0) * (xi - xi_des))
    return total


def step_design(f, W, xi_des, k, n, *, a=0.0, b=1.0, name="Thm. 3.3 backstepping step"):
    """A :class:`~flightopt.backstepping.design.Design` from one backstepping step.

    Parameters
    ----------
    f : callable
        ``f(x, xi) -> ẋ`` on SX (x of shape (n, 1), xi scalar).
    W, xi_des : callable
        ``W(x)``, ``xi_des(x)`` on SX.
    k : float
        Gain of the step, > 0.
    n : int
        Dimension of x. The design's state is (x, ξ), shape (n + 1,).
    a, b : callable or float
        ``a(x, xi)``, ``b(x, xi)`` in ξ̇ = a + b u.

    Returns
    -------
    design : Design
        Law (3.10) and V (3.9) on the state (x, ξ).
    virtual_rate : casadi.Function
        ``x -> Wdot_des``, Ẇ along the subsystem with ξ = ξ_des (must be negative definite;
        V̇ = Wdot_des − k (ξ − ξ_des)²).
    """
    x = ca.SX.sym("x", n)
    xi = ca.SX.sym("xi")
    aa = a(x, xi) if callable(a) else a
    bb = b(x, xi) if callable(b) else b
    fx = f(x, xi)
    u_expr, V_expr = backstep(x, xi, fx, W(x), xi_des(x), k, aa, bb)
    Wdot_des = ca.substitute(ca.jtimes(W(x), x, fx), xi, xi_des(x))
    cond = GainCondition("Thm. 3.3: k > 0", True, float(k), "given")
    u = ca.SX.sym("u")
    full = ca.vertcat(x, xi)
    design = make_design(name, full, u, ca.vertcat(fx, aa + bb * u), u_expr, V_expr, [cond])
    return design, ca.Function("virtual_rate", [full], [Wdot_des], ["x"], ["Wdot_des"])


def strict_feedback_design(f, g, W1, alpha1, gains, *, name="Strict-feedback backstepping (3.15)"):
    """Recursive backstepping for the strict-feedback form (3.15).

    Parameters
    ----------
    f, g : callable
        ``f(x)``, ``g(x)`` return lists of n SX expressions; row i may depend on x_1..x_i only.
    W1 : callable
        ``W1(x1)``: clf for ẋ_1 = f_1 + g_1 x_2 with x_2 as control.
    alpha1 : callable
        ``alpha1(x1)``: stabilising virtual law for x_2.
    gains : sequence of float
        k_2 .. k_n, one per step (n − 1 values), each > 0.

    Returns
    -------
    Design
        With the state x of shape (n,), the law u (each step by (3.16)) and V_n (by (3.9)).
    """
    gains = [positive_float(k, f"gains[{i}]") for i, k in enumerate(gains)]
    n = len(gains) + 1
    x = ca.SX.sym("x", n)
    fx, gx = list(f(x)), list(g(x))
    if len(fx) != n or len(gx) != n:
        raise DimensionError(f"f and g must return {n} expressions (len(gains) + 1)")
    for i in range(n):
        later = x[i + 1:] if i + 1 < n else ca.SX(0, 1)
        if ca.depends_on(ca.vertcat(fx[i], gx[i]), later):
            raise InvalidValueError(f"row {i} of f or g depends on later states: not (3.15)")
    W = W1(x[0])
    alpha = alpha1(x[0])
    for i in range(1, n):
        sub = x[:i]
        dyn = ca.vertcat(*[fx[j] + gx[j] * x[j + 1] for j in range(i)])
        alpha, W = backstep(sub, x[i], dyn, W, alpha, gains[i - 1], fx[i], gx[i])
    u = ca.SX.sym("u")
    dyn = ca.vertcat(*[fx[j] + gx[j] * x[j + 1] for j in range(n - 1)], fx[n - 1] + gx[n - 1] * u)
    conds = [GainCondition(f"(3.15) step {i + 2}: k_{i + 2} > 0", True, k, "given") for i, k in enumerate(gains)]
    return make_design(name, x, u, dyn, alpha, W, conds)
