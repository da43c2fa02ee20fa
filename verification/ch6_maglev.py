"""Cor. 6.1 for the §6.4.2 magnetic-levitation PD law, with its hypothesis as printed.

After feedback linearisation the levitator is ẍ₁ = v + θ; the PD law v = K_P(r − x₁) − K_D x₂
with K = (14, 100) is the LQ-optimal law for Q = diag(196, 9972), R = 1 (the thesis's design;
:func:`flightopt.backstepping.examples.maglev_lq_gains`), V = x̄ᵀPx̄, x̄ = (x₁ − r, x₂).

Cor. 6.1's hypothesis: k is optimal for ∫ q + uᵀR(x)u dt with uᵀR(x)u ≤ uᵀR₀u. From (3.26) and
(3.27): R(x) = −V_xB/(2k) ≡ 1 = R₀ (exact identity) and q(x) = x̄ᵀQx̄ > 0 (sampled: the
Riccati solver's P carries rounding; exactly, P = [[1400, 14], [14, 100]]). With Γ = R₀⁻¹ in
(6.11) and the reduced observer of x₂ (k₁ = 1.4, k₂ = 1.0), V_o = V + εᵀQ_εε, ε = (x̃₂, θ̃),
and the proof's completion of squares is the exact identity (SymPy)
V̇_o = −q − x̃₂² − θ̃(R₀ − R)θ̃ − (½V_xB − Rθ̃)²/R. (θ = 0 without loss: the error loop is θ-free.)

``build()`` gives the expressions as plain data; ``claims()`` wraps them for ``flightopt verify``.
"""

import casadi as ca

BOX = [(-1.0, 1.0), (-2.0, 2.0)]
R0 = 1.0


def build():
    """q, R, the composite Lyapunov rate and its closed form, shifted (r = 0)."""
    from flightopt.backstepping.disturbance import (
        certainty_equivalence_design,
        inverse_optimal_weights,
    )
    from flightopt.backstepping.examples import maglev_system

    s = maglev_system()
    xb = ca.SX.sym("xb", 2)
    sub = lambda e: ca.substitute(ca.substitute(e, s.x, xb), s.p, ca.DM(0.0))
    q, R = (sub(e) for e in inverse_optimal_weights(s))
    d = certainty_equivalence_design(s, 1.4, 1.0, R0, BOX, [0.0], observed=[1])
    xt2, th_t = ca.SX.sym("x2_tilde"), ca.SX.sym("theta_tilde")
    z = ca.vertcat(xb[1] - xt2, -th_t)
    vxb = sub(s.VxB)[0]
    closed = -q - xt2**2 - th_t * (R0 - 1.0) * th_t - (0.5 * vxb - th_t) ** 2
    return {"xb": xb, "q": q, "q_closed": 196.0 * xb[0] ** 2 + 9972.0 * xb[1] ** 2, "R": R,
            "state": ca.vertcat(xb, xt2, th_t), "V": d.lyapunov(xb, z, 0.0, 0.0),
            "vdot": d.lyapunov_rate(xb, z, 0.0, 0.0), "vdot_closed": closed,
            "box": BOX + [(-2.0, 2.0), (-2.0, 2.0)]}


def claims():
    from flightopt.verify import IdentityClaim, SignClaim

    b = build()
    return [
        IdentityClaim("Cor. 6.1 (maglev): q = x̄ᵀQx̄, Q = diag(196, 9972) (3.26)", b["q"],
                      b["q_closed"], b["xb"], BOX, expect="sampled",
                      reference="thesis §6.4.2, (3.26)"),
        IdentityClaim("Cor. 6.1 (maglev): R(x) = 1 = R₀ (3.27)", b["R"], ca.SX(R0), b["xb"],
                      [(0.1, 1.0), (0.1, 2.0)], expect="exact",
                      reference="thesis Cor. 6.1, (3.27)"),
        SignClaim("Cor. 6.1 (maglev): V_o > 0", b["V"], b["state"], b["box"], sign="positive",
                  expect="certified", reference="thesis Cor. 6.1, (6.11)"),
        IdentityClaim("Cor. 6.1 (maglev): V̇_o completion of squares", b["vdot"],
                      b["vdot_closed"], b["state"], b["box"], expect="exact",
                      reference="thesis Cor. 6.1, proof"),
    ]
