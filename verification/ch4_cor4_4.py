"""Cor. 4.4 (set point of the third-order system) with a lift-like φ that has a zero crossing.

φ(α) = 1.5(α − x₀) − sin(α − x₀) with zero-lift angle x₀ = −0.1 (φ(x₀) = 0, φ′ ≥ 0.5). For a
reference r the equilibrium is x₁ = r, x₂ = r + x₀, x₃ = 0; in the errors e = x − x* the system
is ė₁ = φ̃(e₂ − e₁), φ̃(a) = φ(x₀ + a), and Thm. 4.3 applies to φ̃ with u = −k₃(e₃ + k₂(e₂ + k₁e₁)),
i.e. u = −k₃(x₃ + k₂(x₂ − r − x₀ + k₁(x₁ − r))). Gains k = (1, 0.4, 1.2), c₂ = 2.6 (> k₁/k₂).
Cor. 4.4's condition: (4.24) for φ̃ (Assumption 4.4); the corollary has no equation number of
its own ((4.43) is the angle-of-attack gain condition of §4.3.1).
"""

import casadi as ca
from _thm4_3 import thm4_3_design

from flightopt.verify import GainConditionClaim, LyapunovClaim

X0 = -0.1
K = (1.0, 0.4, 1.2)
# φ̃(a) = φ(x₀ + a) = 1.5a − sin a, antiderivative 0.75a² + cos a − 1
plant, u, V, x = thm4_3_design(lambda a: 1.5 * a - ca.sin(a),
                               lambda a: 0.75 * a**2 + ca.cos(a) - 1, *K, c2=2.6)
alpha = ca.SX.sym("alpha")
BOX = [(-10.0, 10.0)] * 3

CLAIMS = [
    GainConditionClaim("Cor. 4.4: (4.24) for φ̃ with x₀ = −0.1", "cor4.4",
                       1.5 * (alpha - X0) - ca.sin(alpha - X0), alpha, (-20.0, 20.0),
                       {"x0": X0, "k1": K[0], "k2": K[1], "k3": K[2]},
                       reference="Cor. 4.4, eq. (4.24)"),
    LyapunovClaim("Cor. 4.4: V > 0, V̇ < 0 around the set point", plant, u, V, BOX,
                  expect="certified", reference="Cor. 4.4"),
]
