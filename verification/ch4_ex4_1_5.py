"""Thm. 4.1 with Cor. 4.1 on thesis Ex. 4.1.5: φ(x₁) = x₁ sin x₁, k₁ = 1.2, k₂ = 2.5.

ẋ₁ = φ(x₁) + x₂, ẋ₂ = u with the linear law u = −k₂(x₂ + k₁x₁) (ψ = k₁x₁). The Lyapunov
function of the proof of Thm. 4.1 is V = F(x₁) + ½(x₂ + k₁x₁)² with F′ = −ψ′(φ − ψ), here
F(x₁) = k₁(k₁x₁²/2 − sin x₁ + x₁ cos x₁); then V̇ = −k₁x₁²(k₁ − sin x₁)² − (k₂ − k₁)(x₂ + k₁x₁)².

* κ = sup φ(x)/x = 1 (Assumption 4.1, (4.4)), so Cor. 4.1's k₂ > k₁ > max(0, κ) holds.
* "for all k₁ ∈ [1.1, 1.3], k₂ ∈ [2.5, 3]": the gains are parameters of the branch and bound.
* Thm. 4.2, (4.14): k₂ = 2.5 > 2 max ψ′ = 2.4, so the law is inverse optimal with R = 1/(2k₂) = 0.2 and
  q = k₁x₁²(k₁ − sin x₁)² + (k₂/2 − k₁)(x₂ + k₁x₁)² = 1.2(1.2 − sin x₁)²x₁² + 0.05(x₂ + 1.2x₁)².
  (Issue 3 prints the first term without the square; derived from (3.26) it is squared — the
  unsquared form is kept as a negative claim in negative/ex4_1_5_cost_unsquared.py.)
"""

import casadi as ca

from flightopt.verify import (
                              BoundClaim,
                              ControlAffineSystem,
                              GainConditionClaim,
                              IdentityClaim,
                              LyapunovClaim,
                              SignClaim,
                              inverse_optimal_cost,
)

x1, x2 = ca.SX.sym("x1"), ca.SX.sym("x2")
k1, k2 = ca.SX.sym("k1"), ca.SX.sym("k2")
x = ca.vertcat(x1, x2)
phi = x1 * ca.sin(x1)
plant = ControlAffineSystem(x, ca.vertcat(phi + x2, 0), ca.vertcat(0, 1), p=ca.vertcat(k1, k2))
u = -k2 * (x2 + k1 * x1)
V = k1 * (k1 * x1**2 / 2 - ca.sin(x1) + x1 * ca.cos(x1)) + 0.5 * (x2 + k1 * x1) ** 2
BOX = [(-20.0, 20.0), (-20.0, 20.0)]
GAINS = {"k1": 1.2, "k2": 2.5}

# the inverse-optimal cost at the thesis gains
_fixed = ca.vertcat(ca.SX(1.2), ca.SX(2.5))
plant_fixed = ControlAffineSystem(x, ca.vertcat(phi + x2, 0), ca.vertcat(0, 1))
u_fixed = ca.substitute(u, plant.p, _fixed)
V_fixed = ca.substitute(V, plant.p, _fixed)
q, R = inverse_optimal_cost(plant_fixed, u_fixed, V_fixed)

CLAIMS = [
    BoundClaim("Ex. 4.1.5: κ = sup x₁ sin x₁ / x₁ = 1", phi, x1, (-20.0, 20.0), kind="ratio-max",
               value=1.0, tol=1e-6, reference="Assumption 4.1"),
    GainConditionClaim("Ex. 4.1.5: Cor. 4.1 k₂ > k₁ > max(0, κ)", "cor4.1", phi, x1, (-20.0, 20.0),
                       GAINS, reference="Cor. 4.1"),
    GainConditionClaim("Ex. 4.1.5: (4.8) k₂ > max ψ′", "4.8", 1.2 * x1, x1, (-20.0, 20.0),
                       {"k": 2.5}, reference="Thm. 4.1, eq. (4.8)"),
    LyapunovClaim("Ex. 4.1.5: V > 0, V̇ < 0 at k = (1.2, 2.5)", plant, u, V, BOX, params=GAINS,
                  expect="certified", reference="Thm. 4.1, Cor. 4.1"),
    LyapunovClaim("Ex. 4.1.5: V > 0, V̇ < 0 for all k₁ ∈ [1.1, 1.3], k₂ ∈ [2.5, 3]", plant, u, V,
                  BOX, params={"k1": (1.1, 1.3), "k2": (2.5, 3.0)}, expect="certified",
                  reference="Cor. 4.1"),
    GainConditionClaim("Ex. 4.1.5: Thm. 4.2 (4.14) k₂ > 2 max ψ′", "thm4.2", 1.2 * x1, x1,
                       (-20.0, 20.0), {"k": 2.5}, reference="Thm. 4.2, eq. (4.14)"),
    IdentityClaim("Ex. 4.1.5: R = 1/(2k₂) = 0.2", R, ca.SX(0.2), x, BOX, expect="exact",
                  reference="eq. (3.27)"),
    IdentityClaim("Ex. 4.1.5: q = 1.2(1.2 − sin x₁)²x₁² + 0.05(x₂ + 1.2x₁)²", q,
                  1.2 * (1.2 - ca.sin(x1)) ** 2 * x1**2 + 0.05 * (x2 + 1.2 * x1) ** 2, x, BOX,
                  expect="exact", reference="eq. (3.26), Thm. 4.2"),
    SignClaim("Ex. 4.1.5: q > 0", q, x, BOX, sign="positive", expect="certified",
              reference="Thm. 4.2"),
]
