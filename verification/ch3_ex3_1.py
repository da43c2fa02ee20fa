"""Thesis Ex. 3.1: the useful nonlinearity −x³ is kept by the clf law (3.17), u = −x.

Design model ẋ = −x³ + x + u with the clf W = ½x² (3.18):

* (3.17) u = −x cancels only the destabilising linear term: Ẇ = −x⁴ (exact identity) and the
  origin is GAS (Thm. 3.1);
* on the true plant ẋ = −0.9x³ + x + u the same law gives ẋ = −0.9x³, Ẇ = −0.9x⁴: still GAS;
* the feedback-linearising law u = x³ − kx (k > 1; k = 2 here) leaves ẋ = 0.1x³ − (k − 1)x on
  the true plant, which diverges from |x| > √10: the engine must return such an initial state.

Ẇ = −x⁴ is degenerate at the origin (zero Hessian), so the smooth local certificate cannot
close the neighbourhood of 0: the exact identities state the proof, and the sign claims are
"certified" only because z3 decides the (polynomial) neighbourhood; without z3 the engine
would grade them "certified outside the r-ball".
"""

import casadi as ca

from flightopt.verify import ControlAffineSystem, IdentityClaim, LyapunovClaim

x = ca.SX.sym("x")
model = ControlAffineSystem(x, -x**3 + x, ca.SX(1))
plant = ControlAffineSystem(x, -0.9 * x**3 + x, ca.SX(1))
W = 0.5 * x**2
U = -x  # (3.17)
BOX = [(-100.0, 100.0)]

CLAIMS = [
    IdentityClaim("Ex. 3.1: (3.17) u = −x gives Ẇ = −x⁴ (3.18)", model.vdot(U, W), -x**4, x,
                  BOX, expect="exact", reference="thesis Ex. 3.1, (3.17), (3.18)"),
    LyapunovClaim("Ex. 3.1: (3.17) u = −x is GAS on the model", model, U, W, BOX,
                  expect="certified", reference="thesis Ex. 3.1, Thm. 3.1"),
    IdentityClaim("Ex. 3.1: u = −x on the true plant gives Ẇ = −0.9x⁴", plant.vdot(U, W),
                  -0.9 * x**4, x, BOX, expect="exact", reference="thesis Ex. 3.1"),
    LyapunovClaim("Ex. 3.1: u = −x is GAS on the true plant ẋ = −0.9x³ + x + u", plant, U, W,
                  BOX, expect="certified", reference="thesis Ex. 3.1"),
    LyapunovClaim("Ex. 3.1: feedback-linearising law u = x³ − 2x (false: diverges)", plant,
                  x**3 - 2 * x, W, BOX, expect="falsified", check_divergence=True,
                  reference="thesis Ex. 3.1"),
]
