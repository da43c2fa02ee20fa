"""Thesis Ex. 3.2: integrator backstepping on ẋ₁ = −x₁³ + x₁ + x₂, ẋ₂ = u, both laws.

Virtual control x₂,des = −x₁ (3.17), x̃₂ = x₂ + x₁.

* Quadratic clf W = ½x₁² (3.18): V = ½x₁² + ½x̃₂², and the mixed terms must be cancelled:
  u = x₁³ − x₁ − 3x̃₂ = x₁³ − 4x₁ − 3x₂, giving V̇ = −x₁⁴ − 2x̃₂². (The thesis prints the
  second form with −3x̃₂; −3x₂ is meant — see docs/thesis-errata.md.)
* Non-quadratic clf W = ¼x₁⁴ (W′ = x₁³ cancels the mixed terms): V = ¼x₁⁴ + ½x̃₂² and the
  linear law u = −3x̃₂ = −3x₁ − 3x₂ give V̇ = −x₁⁶ − 2x̃₂².

Both V̇ are degenerate at the origin (x₁⁴, x₁⁶ terms; Hessian eigenvalues {0, −4} and {0, −8}):
the exact identities state the proof, and the sign claims are "certified" because z3 decides
the (polynomial) neighbourhood of the origin; without z3 they would only be "certified outside
the r-ball". Since z3 decides polynomial sign conditions exactly, the ball is taken large,
r = 1 (``exclude_radius``): branch and bound then covers only 1 <= |x|∞ <= 10, which halves
the certification time (415 boxes instead of 7999 for V̇ with W = ¼x₁⁴; `flightopt bench`).
"""

import casadi as ca

from flightopt.verify import ControlAffineSystem, IdentityClaim, LyapunovClaim

x1, x2 = ca.SX.sym("x1"), ca.SX.sym("x2")
x = ca.vertcat(x1, x2)
plant = ControlAffineSystem(x, ca.vertcat(-x1**3 + x1 + x2, 0), ca.vertcat(0, 1))
xt2 = x1 + x2
V_quadratic = x1**2 / 2 + xt2**2 / 2
u_cancelling = x1**3 - 4 * x1 - 3 * x2
V = x1**4 / 4 + xt2**2 / 2
u = -3 * xt2
BOX = [(-10.0, 10.0), (-10.0, 10.0)]
R_Z3 = 1.0

CLAIMS = [
    IdentityClaim("Ex. 3.2: cancelling law x₁³ − x₁ − 3x̃₂ = x₁³ − 4x₁ − 3x₂", u_cancelling,
                  x1**3 - x1 - 3 * xt2, x, BOX, expect="exact", reference="thesis Ex. 3.2"),
    IdentityClaim("Ex. 3.2: quadratic W, V̇ = −x₁⁴ − 2x̃₂²", plant.vdot(u_cancelling, V_quadratic),
                  -x1**4 - 2 * xt2**2, x, BOX, expect="exact", reference="thesis Ex. 3.2"),
    LyapunovClaim("Ex. 3.2: V > 0, V̇ < 0 (quadratic W, cancelling law)", plant, u_cancelling,
                  V_quadratic, BOX, expect="certified",
                  reference="thesis Ex. 3.2, Thm. 3.3", exclude_radius=R_Z3),
    IdentityClaim("Ex. 3.2: W = ¼x₁⁴, V̇ = −x₁⁶ − 2x̃₂²", plant.vdot(u, V),
                  -x1**6 - 2 * xt2**2, x, BOX, expect="exact", reference="thesis Ex. 3.2"),
    LyapunovClaim("Ex. 3.2: V > 0, V̇ < 0 (W = ¼x₁⁴, u = −3x̃₂)", plant, u, V, BOX,
                  expect="certified", reference="thesis Ex. 3.2, Thm. 3.3", exclude_radius=R_Z3),
]
