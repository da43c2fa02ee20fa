"""Thesis Ex. 3.4: the backstepping law of Ex. 3.2 is inverse optimal (§3.6).

With V = ¼x₁⁴ + ½(x₁+x₂)² and u = −3(x₁+x₂), eqs. (3.27) and (3.26) give R = 1/6 and
q = x₁⁶ + ½(x₁+x₂)² (computed here from V and u by AD, then compared exactly with SymPy).
q > 0 and R > 0 make u optimal for ∫ q + Ru² dt, hence the gain margin of §3.6.3: V̇ < 0 for
every input gain Γ ≥ ½ (checked for Γ ∈ [0.5, 10]). As in Ex. 3.2, z3 decides the polynomial
sign conditions on 0 < |x|∞ <= 1 (``exclude_radius``) and branch and bound the rest of the box
(the gain-margin claim: about 0.4 s instead of 1.1 s).
"""

import casadi as ca

from flightopt.verify import ControlAffineSystem, IdentityClaim, LyapunovClaim, SignClaim, inverse_optimal_cost

x1, x2 = ca.SX.sym("x1"), ca.SX.sym("x2")
x = ca.vertcat(x1, x2)
plant = ControlAffineSystem(x, ca.vertcat(x1 - x1**3 + x2, 0), ca.vertcat(0, 1))
V = x1**4 / 4 + (x1 + x2) ** 2 / 2
u = -3 * (x1 + x2)
q, R = inverse_optimal_cost(plant, u, V)
BOX = [(-20.0, 20.0), (-20.0, 20.0)]
R_Z3 = 1.0

CLAIMS = [
    IdentityClaim("Ex. 3.4: q = x₁⁶ + ½(x₁+x₂)² (3.26)", q, x1**6 + 0.5 * (x1 + x2) ** 2, x,
                  BOX, expect="exact", reference="thesis Ex. 3.4, eq. (3.26)"),
    IdentityClaim("Ex. 3.4: R = 1/6 (3.27)", R, ca.SX(1) / 6, x, BOX, expect="exact",
                  reference="thesis Ex. 3.4, eq. (3.27)"),
    SignClaim("Ex. 3.4: q > 0", q, x, BOX, sign="positive", expect="certified",
              reference="§3.6.2", exclude_radius=R_Z3),
    LyapunovClaim("Ex. 3.4: gain margin, V̇ < 0 for Γ ∈ [½, 10]", plant, u, V, BOX,
                  gain_margin=(0.5, 10.0), expect="certified", reference="§3.6.3",
                  exclude_radius=R_Z3),
]
