"""Thm. 5.1 (rigid-body backstepping) on the §5.4 example: W₂ > 0 and Ẇ₂ < 0 (5.4).

Example data: F_a = 0, m = 1, I = identity, k₁ = k₄ = 1, k₂ = k₃ = 0.2; references
V_T = 4 m/s, α = 30°, β = 0, p_w = 0.5 rad/s. The state is shifted to the steady state of
§5.2, x = (V, ω) − (V_o, ω_o). The law is Thm. 5.1 as printed
(:func:`flightopt.backstepping.rigid_body.rigid_body_design`: thrust along V̂, singular only at
V = 0, which the box |V − V_o| ≤ 2 per axis keeps away since |V_o| = 4); φ = dω_des/dt is taken
by automatic differentiation inside the design.

``build()`` gives the expressions as plain data; ``claims()`` wraps them for ``flightopt verify``.
"""

import casadi as ca
import numpy as np

BOX = [(-2.0, 2.0)] * 3 + [(-1.0, 1.0)] * 3
#: Branch-and-bound budget: a 6-state proof is out of reach, the claim is graded by sampling.
MAX_BOXES = 5_000


def build():
    """Shifted state, drift, input matrix, law and Lyapunov function of the §5.4 example."""
    from flightopt.backstepping.rigid_body import references, steady_state
    from flightopt.thesis.ch5 import example_design

    d = example_design()
    p = references(4.0, np.deg2rad(30.0), 0.0, 0.5)
    x_o = steady_state(d, p).x
    e = ca.SX.sym("e", 6)
    xs = e + x_o
    u = d.control(xs, p)
    f = d.dynamics(xs, ca.DM.zeros(4))
    uu = ca.SX.sym("u", 4)
    g = ca.jacobian(d.dynamics(xs, uu), uu)
    return {"x": e, "f": f, "g": g, "u": u, "V": d.lyapunov(xs, p), "box": BOX}


def claims():
    from flightopt.verify import ControlAffineSystem, LyapunovClaim

    b = build()
    plant = ControlAffineSystem(b["x"], b["f"], b["g"], input_names=["F_V", "L", "M", "N"])
    return [LyapunovClaim("Thm. 5.1 (§5.4): W₂ > 0, Ẇ₂ < 0 away from V = 0", plant, b["u"],
                          b["V"], b["box"], expect="sampled", reference="thesis Thm. 5.1, §5.4",
                          max_boxes=MAX_BOXES)]
