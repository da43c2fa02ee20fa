"""Sontag's formula as printed, eq. (3.5), for the Ex. 3.1 plant and the clf V = ½x².

u = −(a + √(a² + b²))/b with a = L_fV, b = L_gV (u = 0 where b = 0) makes
V̇ = −√(a² + b²) (3.6). For this plant a = x² − 0.9x⁴, b = x, so u → ∓1 as x → ±0: the printed
form (b², not the b⁴ of Sontag's smooth version) is discontinuous at the origin. Its tape has a
branch and its interval extension is unbounded there, so the claim is — honestly — only
"certified outside the r-ball"; the identity (3.6) is exact away from x = 0.
"""

import casadi as ca

from flightopt.verify import ControlAffineSystem, IdentityClaim, LyapunovClaim, sontag

x = ca.SX.sym("x")
plant = ControlAffineSystem(x, -0.9 * x**3 + x, ca.SX(1))
V = 0.5 * x**2
u = sontag(plant, V)
a = x**2 - 0.9 * x**4

CLAIMS = [
    IdentityClaim("Eq. (3.6): V̇ = −√(a² + b²) under (3.5)", plant.vdot(u, V),
                  -ca.sqrt(a**2 + x**2), x, [(0.1, 10.0)], expect="sampled",
                  reference="eq. (3.6)"),
    LyapunovClaim("Eq. (3.5): Sontag's formula stabilises the Ex. 3.1 plant", plant, u, V,
                  [(-10.0, 10.0)], expect="certified-outside-ball", reference="eq. (3.5)"),
]
