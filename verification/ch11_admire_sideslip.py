"""The sideslip law (4.46) on ADMIRE at M0.5/1000 m with the printed gains k_r = 3.9,
k_β = 2.0 (§11.4.1): stable (k_r > k_β > max{0, κ_β}, Cor. 4.1 and §11.2.1) but not inverse
optimal — the condition printed after (4.46), k_r > 2k_β, fails.

The design (:func:`flightopt.fcs.laws.sideslip_design`) is (4.37d)–(4.37e) with x = (β,
−r_w + f_β(0)), u = −ṙ_w, the side force an SX expression of ADMIRE's C_Y(β) at the trim α and
surfaces (:func:`flightopt.fcs.lift_curve.side_force_curve`), |β| <= 30°, |x₂| <= 3 rad/s.

* Cor. 4.1: κ_β = sup (f_β(β) − f_β(0))/β ≈ −0.263 < 0 < k_β = 2.0 < k_r = 3.9, certified;
  V > 0, V̇ < 0 proved.
* Expected false: Thm. 4.2's k_r > 2 max ψ′ = 2k_β = 4.0, and the inverse-optimality
  inequality q > 0 of eq. (3.26): q = k_β(φ̃ − k_β β)² + (k_r/2 − k_β)(x₂ + k_β β)², negative
  at β = 0, x₂ ≠ 0 (the engine must return such a counterexample).
"""

from _admire_laws import lyapunov_claims, parts

MACH, ALTITUDE = 0.5, 1000.0


def claims():
    from flightopt.fcs import THESIS_GAINS as K
    from flightopt.fcs import laws
    from flightopt.fcs.lift_curve import side_force_curve
    from flightopt.verify import GainConditionClaim, IdentityClaim, SignClaim, inverse_optimal_cost

    c = side_force_curve(MACH, ALTITUDE)
    d = laws.sideslip_design(c, K)
    q, phit = parts(d, K.k_beta, K.k_r)[5:]
    d_loc = laws.sideslip_design(c, K, local=True)
    p_loc, u_loc, V_loc, _, _, q_loc, _ = parts(d_loc, K.k_beta, K.k_r)
    radius = c.local_radius(0.0)
    box = [c.domain, (-3.0, 3.0)]
    b = d.x[0]
    label = "(4.46) at M0.5/1000 m"
    return [
        GainConditionClaim(f"{label}, §11.2.1/Cor. 4.1: k_r = 3.9 > k_β = 2.0 > max(0, κ_β)",
                           "cor4.1", phit, b, c.domain, {"k1": K.k_beta, "k2": K.k_r},
                           reference="Cor. 4.1, §11.2.1"),
        *lyapunov_claims(label, d, d_loc, radius, K.k_beta, K.k_r, box, "Cor. 4.1"),
        GainConditionClaim(f"{label}: k_r = 3.9 > 2k_β (after (4.46)) is false", "thm4.2",
                           K.k_beta * b, b, c.domain, {"k": K.k_r}, expect="falsified",
                           reference="condition after (4.46), Thm. 4.2"),
        IdentityClaim(f"{label}: q of (3.26) = k_β(φ̃ − k_β β)² + (k_r/2 − k_β)(x₂ + k_β β)² "
                      "(on one segment)", inverse_optimal_cost(p_loc, u_loc, V_loc)[0], q_loc,
                      d_loc.x, [(-radius, radius)] * 2, expect="sampled",
                      reference="eq. (3.26), Thm. 4.2"),
        SignClaim(f"{label}: inverse optimality q > 0 is false (k_r < 2k_β)", q, d.x, box,
                  sign="positive", expect="falsified", reference="Thm. 4.2, after (4.46)"),
    ]
