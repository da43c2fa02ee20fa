"""The angle-of-attack law (4.42) on ADMIRE at M0.5/1000 m with the printed gains k_q = 5.7,
k_α = 1.3 (§11.4.1): condition (4.43) with κ_α from (4.44), and the Lyapunov function of
Cor. 4.3 + Cor. 4.1.

The design (:func:`flightopt.fcs.laws.alpha_design`) is (4.37b)–(4.37c) at β = 0 with the
frozen variables of the trim (V_T, θ, wings level), the lift an SX expression of ADMIRE's C_L(α)
at the trim surfaces and zero rates (:func:`flightopt.fcs.lift_curve.lift_curve`, piecewise
linear over the tables' breakpoints, certified error < 1e-9), thrust neglected. State
x = (α − α^ref, q_w + f_α(α^ref)), α^ref = the trim α (2.53°), over the whole envelope
α ∈ [−30°, 90°] and |x₂| <= 3 rad/s.

* (4.44): κ_α = max f′_α ≈ 0.703 (post stall, at α = 90°), certified; (4.43) k_α = 1.3 > κ_α
  and k_q = 5.7 > 2k_α (Thm. 4.2 with ψ = k_α e: inverse optimality).
* Cor. 4.1's own condition (the secant slopes of Assumption 4.2) is implied by (4.44) through
  the mean-value theorem; V > 0 and V̇ < 0 are proved directly (see ``_admire_laws.py``).
"""

from _admire_laws import lyapunov_claims

MACH, ALTITUDE = 0.5, 1000.0


def claims():
    import casadi as ca

    from flightopt.aircraft.atmosphere import G
    from flightopt.fcs import THESIS_GAINS as K
    from flightopt.fcs import laws
    from flightopt.fcs.lift_curve import lift_curve
    from flightopt.verify import BoundClaim, GainConditionClaim

    c = lift_curve(MACH, ALTITUDE)
    a = ca.SX.sym("alpha")
    f_alpha = -c.scale * c.expression(a) + G / c.speed * (ca.sin(a) * ca.sin(c.theta)
                                                           + ca.cos(a) * ca.cos(c.theta))
    e = ca.SX.sym("e")
    box = [(c.domain[0] - c.alpha, c.domain[1] - c.alpha), (-3.0, 3.0)]
    label = "(4.42) at M0.5/1000 m"
    return [
        BoundClaim(f"{label}, (4.43)/(4.44): κ_α = max f′_α over the envelope < k_α = 1.3",
                   ca.jacobian(f_alpha, a), a, c.domain, kind="max", upper=K.k_alpha,
                   reference="eqs. (4.43), (4.44)"),
        GainConditionClaim(f"{label}, (4.43): k_q = 5.7 > 2k_α (Thm. 4.2, ψ = k_α e)", "thm4.2",
                           K.k_alpha * e, e, box[0], {"k": K.k_q}, reference="eq. (4.43)"),
        *lyapunov_claims(label, laws.alpha_design(c, K),
                         laws.alpha_design(c, K, local=True), c.local_radius(c.alpha),
                         K.k_alpha, K.k_q, box, "Cor. 4.3, Cor. 4.1"),
    ]
