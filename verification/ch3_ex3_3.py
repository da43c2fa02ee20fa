"""Thesis Ex. 3.3: a virtual control in terms of η = x₂⁵ + x₂ rather than x₂.

ẋ₁ = x₁³ + x₂⁵ + x₂, ẋ₂ = u. In (x₁, η): ẋ₁ = x₁³ + η, η̇ = (5x₂⁴ + 1)u ≜ ũ. With
W = ½x₁² and η_des = −2x₁³ (Ẇ = −x₁⁴), the step (3.16) gives the printed law

    u = [−6x₁²(x₁³ + x₂⁵ + x₂) − x₁ − 2x₁³ − x₂⁵ − x₂] / (5x₂⁴ + 1)

and, with V = W + ½(η − η_des)² (3.9), V̇ = −x₁⁴ − (η + 2x₁³)² (Thm. 3.3). The law is
rational (÷ (5x₂⁴ + 1)), so the proof goes through the exact identity: V > 0 and the polynomial
closed form of V̇ < 0 are then certified, the degenerate neighbourhood of the origin (−x₁⁴,
Hessian eigenvalues {−2, 0}) decided by z3 (without z3: only "certified outside the r-ball").
"""

import casadi as ca

from flightopt.verify import ControlAffineSystem, IdentityClaim, SignClaim

x1, x2 = ca.SX.sym("x1"), ca.SX.sym("x2")
x = ca.vertcat(x1, x2)
eta = x2**5 + x2
plant = ControlAffineSystem(x, ca.vertcat(x1**3 + eta, 0), ca.vertcat(0, 1))
u = (-6 * x1**2 * (x1**3 + eta) - x1 - 2 * x1**3 - eta) / (5 * x2**4 + 1)
V = 0.5 * x1**2 + 0.5 * (eta + 2 * x1**3) ** 2
vdot = -x1**4 - (eta + 2 * x1**3) ** 2
BOX = [(-2.0, 2.0), (-2.0, 2.0)]

CLAIMS = [
    IdentityClaim("Ex. 3.3: V̇ = −x₁⁴ − (η + 2x₁³)²", plant.vdot(u, V), vdot, x, BOX,
                  expect="exact", reference="thesis Ex. 3.3, (3.16)"),
    SignClaim("Ex. 3.3: V > 0", V, x, BOX, sign="positive", expect="certified",
              reference="thesis Ex. 3.3, (3.9)"),
    SignClaim("Ex. 3.3: V̇ = −x₁⁴ − (η + 2x₁³)² < 0", vdot, x, BOX,
              expect="certified", reference="thesis Ex. 3.3, Thm. 3.3"),
]
