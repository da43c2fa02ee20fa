"""Thm. 6.1 and Thm. 6.2 for the §6.4.1 water tanks, the thesis's way.

Nominal law (6.16), u = √r + b(r − x₁) + a(r − x₂)/(√x₁ + √r), a = 1, b = 0.5, r = 4 m, with
V = ½(x₁ − r)² + (a/2)(x₂ − r)² (:func:`flightopt.backstepping.examples.water_tank_system`).
Levels x₁, x₂ ∈ [ε, X] = [0.05, 25] m (the square roots need x > 0), shifted to the
equilibrium x = (r, r).

* (6.16): V̇ = −W₁(x) − b(x₁ − r)², W₁ = (x₁ − r)(√x₁ − √r) + a(x₂ − r)(√x₂ − √r) (exact
  identity), and W₁ > 0 on [ε, X]² except at the equilibrium (certified): Assumption 6.1 holds
  for b = 0.5 and — W₁ alone — for the b = 0 law k₀ too.
* Thm. 6.1 (γₐ = 0.3): with θ̃ = θ − θ̂ the adaptive closed loop has V̇_a ≡ V̇ (identity in
  (x, θ̃)).
* Thm. 6.2 with Γ = b (the −Γ(V_xB)ᵀ = b(r − x₁) term of (6.6) is the b-term of (6.16), so
  u = k − θ̂): the reduced observer of x₁ (k₁ = 1, k₂ = 0.5), ε = (x̃₁, θ̃), Q from (6.11) with
  M = diag(1, 1/b) — exactly Q = [[1, −1], [−1, 4]] — V_o = V + εᵀQε. The completion of
  squares is the exact identity (SymPy)
  V̇_o = −W₁ − x̃₁² − (3/(4b))θ̃² − b((x₁ − r) − θ̃/(2b))², so V̇_o < 0 away from the
  equilibrium follows from W₁ > 0 on [ε, X]² (the other terms are squares with negative
  weights). The error loop is θ-free, so θ = 0 is taken in the error coordinates.

``build()`` gives the expressions as plain data; ``claims()`` wraps them for ``flightopt verify``.
"""

import casadi as ca

R = 4.0
A, B = 1.0, 0.5
LEVELS = (0.05, 25.0)
BOX_X = [(LEVELS[0] - R, LEVELS[1] - R)] * 2


def build():
    """Expressions of both theorems in shifted coordinates."""
    from flightopt.backstepping.disturbance import adaptive_design, observer_design
    from flightopt.backstepping.examples import water_tank_dissipation, water_tank_system

    s = water_tank_system(a=A, b=B)
    xb = ca.SX.sym("xb", 2)
    x = xb + R
    sub = lambda e, sys=s: ca.substitute(ca.substitute(e, sys.x, x), sys.p, ca.DM(R))
    W1 = sub(water_tank_dissipation(s, A))
    vdot_nom, V_nom = sub(s.nominal_rate), sub(s.V)

    ad = adaptive_design(s, 0.3)
    th_t = ca.SX.sym("theta_tilde")
    theta = ca.SX.sym("theta")
    # θ̂ = θ − θ̃; the rate of V_a along the closed loop must not depend on θ
    vdot_a = ca.substitute(ad.lyapunov_rate(x, theta - th_t, R, theta), theta, ca.DM(1.3))

    ob = observer_design(water_tank_system(a=A, b=0.0), 1.0, 0.5, B, observed=[0])
    xt1 = ca.SX.sym("x1_tilde")
    z = ca.vertcat(x[0] - xt1, -th_t)  # θ = 0 ⇒ θ̂ = −θ̃
    state = ca.vertcat(xb, xt1, th_t)
    vdot_o = ob.lyapunov_rate(x, z, R, 0.0)
    squares = (-W1 - xt1**2 - 3 / (4 * B) * th_t**2
               - B * (xb[0] - th_t / (2 * B)) ** 2)
    return {"xb": xb, "theta_tilde": th_t, "V_nom": V_nom, "vdot_nom": vdot_nom, "W1": W1,
            "vdot_nom_closed": -W1 - B * xb[0] ** 2, "vdot_adaptive": vdot_a,
            "state_observer": state, "V_observer": ob.lyapunov(x, z, R, 0.0),
            "vdot_observer": vdot_o, "vdot_observer_closed": squares,
            "box_observer": BOX_X + [(-2.0, 2.0), (-3.0, 3.0)]}


def claims():
    from flightopt.verify import IdentityClaim, SignClaim

    b = build()
    xt = ca.vertcat(b["xb"], b["theta_tilde"])
    return [
        SignClaim("(6.16) tanks: V > 0", b["V_nom"], b["xb"], BOX_X, sign="positive",
                  expect="certified", reference="thesis §6.4.1"),
        IdentityClaim("(6.16) tanks: V̇ = −W₁ − b(x₁ − r)²", b["vdot_nom"], b["vdot_nom_closed"],
                      b["xb"], BOX_X, expect="exact", reference="thesis §6.4.1, (6.16)"),
        SignClaim("(6.16) tanks: W₁ > 0 on [ε, X]² (Assumption 6.1)", b["W1"], b["xb"], BOX_X,
                  sign="positive", expect="certified", reference="thesis §6.4.1, Ass. 6.1"),
        IdentityClaim("Thm. 6.1 (tanks): V̇_a = V̇ for every θ̃", b["vdot_adaptive"],
                      b["vdot_nom"], xt, BOX_X + [(-3.0, 3.0)], expect="exact",
                      reference="thesis Thm. 6.1, (6.17)"),
        IdentityClaim("Thm. 6.2 (tanks, Γ = b): V̇_o completion of squares", b["vdot_observer"],
                      b["vdot_observer_closed"], b["state_observer"], b["box_observer"],
                      expect="exact", reference="thesis Thm. 6.2, proof"),
    ]
