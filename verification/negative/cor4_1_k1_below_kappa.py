"""False on purpose: Cor. 4.1 on Ex. 4.1.5 with k₁ = 0.5 below κ = 1 (k₂ = 2.5).

Both the gain condition of Cor. 4.1 (k₂ > k₁ > max(0, κ)) and the Lyapunov function of the proof fail: with k₁ < κ,
F(x₁) = k₁(k₁x₁²/2 − sin x₁ + x₁ cos x₁) is negative near x₁ = 3.3.
"""

import casadi as ca

from flightopt.verify import ControlAffineSystem, GainConditionClaim, LyapunovClaim

x1, x2 = ca.SX.sym("x1"), ca.SX.sym("x2")
x = ca.vertcat(x1, x2)
K1, K2 = 0.5, 2.5
phi = x1 * ca.sin(x1)
plant = ControlAffineSystem(x, ca.vertcat(phi + x2, 0), ca.vertcat(0, 1))
V = K1 * (K1 * x1**2 / 2 - ca.sin(x1) + x1 * ca.cos(x1)) + 0.5 * (x2 + K1 * x1) ** 2

CLAIMS = [
    GainConditionClaim("negative: Cor. 4.1 condition with k₁ = 0.5 < κ", "cor4.1", phi, x1, (-20.0, 20.0),
                       {"k1": K1, "k2": K2}, expect="falsified", reference="Cor. 4.1"),
    LyapunovClaim("negative: Cor. 4.1 Lyapunov pair with k₁ = 0.5 < κ", plant,
                  -K2 * (x2 + K1 * x1), V, [(-20.0, 20.0), (-20.0, 20.0)], expect="falsified",
                  reference="Cor. 4.1"),
]
