"""Shared builder of the ADMIRE §4.3 claim modules (ch11_admire_*.py): the second-order designs
of :mod:`flightopt.fcs.laws` as plant, law, Lyapunov function and the closed forms of the proof
of Thm. 4.1 with ψ = k₁x₁ (Cor. 4.1).

In the shifted state x = (e, z₂) of a design (ẋ₁ = φ̃(e) + z₂, ẋ₂ = u, u = −k₂(z₂ + k₁e),
V = F(e) + ½(z₂ + k₁e)², F′ = k₁(k₁e − φ̃)):

* V̇ ≡ −k₁(φ̃ − k₁e)² − (k₂ − k₁)(z₂ + k₁e)²  (< 0 for x ≠ 0 iff k₂ > k₁ and φ̃(e) ≠ k₁e);
* the inverse-optimal cost of eq. (3.26), q = −L_fV − ½L_gV·u
  ≡ k₁(φ̃ − k₁e)² + (k₂/2 − k₁)(z₂ + k₁e)², which is positive for x ≠ 0 only if k₂ > 2k₁
  (Thm. 4.2) — at e = 0, z₂ ≠ 0 it is (k₂/2 − k₁)z₂².
"""

import casadi as ca


def parts(design, k1, k2):
    """(plant, u, V, F, vdot_closed, q_closed, phi_tilde) of a second-order design."""
    from flightopt.verify import ControlAffineSystem

    x = design.x
    u_sym = ca.SX.sym("u")
    plant = ControlAffineSystem(x, design.dynamics(x, 0), ca.jacobian(design.dynamics(x, u_sym),
                                                                      u_sym))
    e, z = x[0], x[1] + k1 * x[0]
    phit = design.closed_loop(x)[0] - x[1]
    V = design.lyapunov(x)
    F = ca.substitute(V, x[1], -k1 * e)             # V at z₂ + k₁e = 0 is F(e)
    vdot = -k1 * (phit - k1 * e) ** 2 - (k2 - k1) * z**2
    q = k1 * (phit - k1 * e) ** 2 + (k2 / 2 - k1) * z**2
    return plant, design.control(x), V, F, vdot, q, phit



def lyapunov_claims(label, design, local_design, radius, k1, k2, box, reference):
    """Claims that V = F(e) + ½(z₂ + k₁e)² proves the design on ``box``.

    The AD V̇ equals the closed form (checked on the smooth one-segment expression: SymPy cannot
    digest the |·| hinges of the whole curve; tests/fcs samples the identity on the whole box);
    F > 0 and the closed form < 0 outside the ball |x|∞ <= 0.9·``radius``; on the ball
    |x|∞ <= ``radius``, where the curve is one linear segment, V̇ < 0 with the design's smooth
    local expression (``local_design``), so that together they cover the whole box.
    """
    from flightopt.verify import IdentityClaim, SignClaim

    _, _, _, F, vdot, _, _ = parts(design, k1, k2)
    plant, u, V, _, vdot_loc, _, _ = parts(local_design, k1, k2)
    e = ca.SX.sym("e")
    ball = [(-radius, radius)] * 2
    return [
        IdentityClaim(f"{label}: V̇ = −k₁(φ̃ − k₁e)² − (k₂ − k₁)(z₂ + k₁e)² (on one segment)",
                      plant.vdot(u, V), vdot_loc, local_design.x, ball, expect="sampled",
                      reference="proof of Thm. 4.1"),
        SignClaim(f"{label}: F(e) > 0, so V > 0", ca.substitute(F, design.x[0], e), e, box[:1],
                  sign="positive", exclude_radius=0.9 * radius, expect="certified-outside-ball",
                  reference="proof of Thm. 4.1"),
        SignClaim(f"{label}: V̇ < 0 outside |x|∞ <= {0.9 * radius:.3g}", vdot, design.x, box,
                  exclude_radius=0.9 * radius, expect="certified-outside-ball",
                  reference=reference),
        SignClaim(f"{label}: V̇ < 0 on |x|∞ <= {radius:.3g} (one segment of the curve)",
                  vdot_loc, local_design.x, ball, expect="certified",
                  reference=reference),
    ]
