"""Evidence classes of the checks, against closed-form facts of the thesis examples."""

import casadi as ca
import numpy as np
import pytest

from flightopt.exceptions import DimensionError, InvalidValueError
from flightopt.verify import (
    BoundClaim,
    ControlAffineSystem,
    GainConditionClaim,
    IdentityClaim,
    certified_max,
    check_identity,
    check_lyapunov,
    check_sign,
    inverse_optimal_cost,
    ratio_bound,
    sontag,
)

x = ca.SX.sym("x")
x1, x2 = ca.SX.sym("x1"), ca.SX.sym("x2")
X = ca.vertcat(x1, x2)
PLANT_31 = ControlAffineSystem(x, -0.9 * x**3 + x, ca.SX(1))
PLANT_32 = ControlAffineSystem(X, ca.vertcat(x1 - x1**3 + x2, 0), ca.vertcat(0, 1))
V_32 = x1**4 / 4 + (x1 + x2) ** 2 / 2
BOX2 = [(-20.0, 20.0), (-20.0, 20.0)]


def test_lie_derivatives_match_hand_computation():
    rng = np.random.default_rng(0)
    u = -3 * (x1 + x2)
    f = ca.Function("f", [X], [PLANT_32.vdot(u, V_32), PLANT_32.lie_f(V_32),
                               PLANT_32.lie_g(V_32)])
    for a, b in rng.uniform(-3, 3, size=(20, 2)):
        vdot, lf, lg = (float(v) for v in f([a, b]))
        z = a + b
        assert vdot == pytest.approx(-a**6 - 2 * z**2, rel=1e-12, abs=1e-12)
        assert lf == pytest.approx(a**3 * (a - a**3 + b) + z * (a - a**3 + b), rel=1e-12)
        assert lg == pytest.approx(z, rel=1e-12)


def test_sontag_formula_gives_closed_form_vdot():
    # eq. (3.5) as printed gives (3.6): V̇ = −sqrt(a² + b²) with a = L_fV, b = L_gV
    V = 0.5 * x**2
    f = ca.Function("f", [x], [PLANT_31.vdot(sontag(PLANT_31, V), V)])
    for v in (-3.0, -0.2, 0.7, 5.0):
        a, b = v * (-0.9 * v**3 + v), v
        assert float(f(v)) == pytest.approx(-np.sqrt(a**2 + b**2), rel=1e-12)
    assert float(f(0.0)) == 0.0


def test_inverse_optimal_cost_of_ex_3_4():
    q, R = inverse_optimal_cost(PLANT_32, -3 * (x1 + x2), V_32)
    f = ca.Function("f", [X], [q, R])
    for a, b in [(0.3, -1.0), (2.0, 0.5), (-1.5, -2.0)]:
        qq, rr = (float(v) for v in f([a, b]))
        assert qq == pytest.approx(a**6 + 0.5 * (a + b) ** 2, rel=1e-12)
        assert rr == pytest.approx(1 / 6, rel=1e-12)
    with pytest.raises(DimensionError, match="single input"):
        two = ControlAffineSystem(X, ca.vertcat(0, 0), ca.SX.eye(2))
        inverse_optimal_cost(two, ca.vertcat(-x1, -x2), V_32)


def test_certified_lyapunov_pair():
    res = check_lyapunov(PLANT_31, -2 * x, 0.5 * x**2, [(-50.0, 50.0)])
    assert res.holds and res.evidence == "certified" and res.grade == "certified"
    assert res.counterexample is None
    assert "rational Hessian" in res.parts[1].scope.neighbourhood
    assert res.scope.n_rechecked > 0
    assert "certified" in res.report()


def test_feedback_linearisation_diverges_from_counterexample():
    res = check_lyapunov(PLANT_31, x**3 - 2 * x, 0.5 * x**2, [(-50.0, 50.0)],
                         check_divergence=True)
    assert not res.holds and res.evidence == "falsified"
    x0 = res.counterexample["x"]
    # closed loop ẋ = 0.1x³ − x: V̇ = 0.1x⁴ − x² > 0 and escape iff |x0| > √10
    assert abs(x0) > np.sqrt(10)
    assert 0.1 * x0**4 - x0**2 > 0
    assert res.counterexample["diverges_at_t"] > 0


def test_degenerate_claim_is_closed_by_z3_or_reported():
    res = check_sign(-(x1**6) - 2 * (x1 + x2) ** 2, X, BOX2)
    assert res.evidence == "certified"
    assert "eigenvalues" in res.scope.neighbourhood
    if "z3" in res.scope.neighbourhood:
        assert res.grade == "certified"
    else:
        assert res.grade == "certified-outside-ball"


def test_non_smooth_neighbourhood_is_certified_outside_ball_only():
    res = check_lyapunov(PLANT_31, sontag(PLANT_31, 0.5 * x**2), 0.5 * x**2, [(-10.0, 10.0)])
    assert res.holds and res.evidence == "certified"
    assert res.grade == "certified-outside-ball"
    assert res.parts[1].scope.excluded_radius > 0


def test_sampled_without_certification_and_undecided_with_tiny_budget():
    h = -(x1**2) - x2**2 + 0.1 * x1 * x2
    assert check_sign(h, X, BOX2, certify=False).evidence == "sampled"
    res = check_sign(h, X, BOX2, max_boxes=3)
    assert res.holds and res.evidence == "sampled" and res.grade == "undecided"


def test_parameter_ranges_and_counterexample_parameters():
    k = ca.SX.sym("k")
    h = -k * x1**2 - x2**2
    ok = check_sign(h, X, BOX2, p=k, params={"k": (0.5, 2.0)})
    assert ok.evidence == "certified" and ok.scope.params == {"k": (0.5, 2.0)}
    bad = check_sign(h, X, BOX2, p=k, params={"k": (-1.0, 2.0)})
    assert bad.evidence == "falsified"
    ce = bad.counterexample
    assert -ce["k"] * ce["x1"] ** 2 - ce["x2"] ** 2 >= 0


def test_identity_exact_sampled_and_falsified():
    exact = check_identity(PLANT_32.vdot(-3 * (x1 + x2), V_32), -(x1**6) - 2 * (x1 + x2) ** 2,
                           X, BOX2)
    assert exact.evidence == "exact"
    # atan(x) + atan(1/x) = π/2 for x > 0: true, but not reduced by SymPy
    sampled = check_identity(ca.atan(x) + ca.atan(1 / x), ca.SX(np.pi / 2), x, [(0.5, 3.0)])
    assert sampled.holds and sampled.evidence == "sampled"
    wrong = check_identity(ca.sin(x) ** 2, 1 - ca.cos(x), x, [(-2.0, 2.0)])
    assert wrong.evidence == "falsified"
    v = wrong.counterexample["x"]
    assert abs(np.sin(v) ** 2 - (1 - np.cos(v))) > 1e-9


def test_certified_bounds_against_closed_forms():
    b = certified_max(x * ca.exp(-x), x, (0.0, 5.0))
    assert b.lower <= np.exp(-1) <= b.upper and b.upper - b.lower < 1e-6 and b.rechecked
    b = certified_max(ca.sin(x), x, (0.0, 1.0), kind="min")
    assert b.lower <= 0.0 <= b.upper
    kappa = ratio_bound(x * ca.sin(x), x, (-20.0, 20.0))
    assert kappa.lower <= 1.0 <= kappa.upper and kappa.upper - 1.0 < 1e-6
    # inf (x − 0.5 sin x)/x = 0.5 at x → 0
    sector = ratio_bound(x - 0.5 * ca.sin(x), x, (-40.0, 40.0), kind="min")
    assert sector.lower <= 0.5 <= sector.upper + 1e-12


@pytest.mark.parametrize("k1, k3, holds", [(0.5, 0.76, True), (0.5, 0.74, False),
                                           (-0.5, 0.51, True), (0.0, 0.51, True),
                                           (-0.5, 0.49, False), (-1.0, 2.0, False)])
def test_gain_condition_4_24_threshold(k1, k3, holds):
    # (4.24): k1 > -1; k3 > k2 = 0.5 if k1 <= 0, k3 > k2 (1 + k1) if k1 > 0
    a = ca.SX.sym("a")
    res = GainConditionClaim("t", "4.24", a - 0.5 * ca.sin(a), a, (-10.0, 10.0),
                             {"k1": k1, "k2": 0.5, "k3": k3}).run()
    assert res.holds is holds
    assert res.evidence == ("certified" if holds else "falsified")


@pytest.mark.parametrize("k1, expected", [(1.2, "certified"), (0.9, "falsified")])
def test_gain_condition_cor4_1_against_kappa_one(k1, expected):
    res = GainConditionClaim("t", "cor4.1", x * ca.sin(x), x, (-20.0, 20.0),
                             {"k1": k1, "k2": 2.5}).run()
    assert res.evidence == expected


def test_bound_claim_and_expectations():
    good = BoundClaim("max sin", ca.sin(x), x, (0.0, 3.0), value=1.0).run()
    assert good.meets_expectation and good.evidence == "certified"
    bad = BoundClaim("max sin", ca.sin(x), x, (0.0, 1.0), value=1.0, expect="falsified").run()
    assert bad.evidence == "falsified" and bad.meets_expectation
    ident = IdentityClaim("id", ca.sin(x) ** 2 + ca.cos(x) ** 2, ca.SX(1), x, [(-1.0, 1.0)],
                          expect="certified").run()
    assert ident.evidence == "exact" and ident.meets_expectation  # exact is stronger


def test_bad_arguments_are_named():
    with pytest.raises(InvalidValueError, match="params must give"):
        check_sign(x * ca.SX.sym("k"), x, [(-1.0, 1.0)], p=ca.SX.sym("k"))
    with pytest.raises(DimensionError, match="box"):
        check_sign(-(x**2), x, [(-1.0, 1.0), (0.0, 1.0)])
    with pytest.raises(InvalidValueError, match="expect"):
        BoundClaim("b", x, x, (0.0, 1.0), value=1.0, expect="proved")
    with pytest.raises(DimensionError, match="f must have shape"):
        ControlAffineSystem(X, ca.vertcat(x1), ca.vertcat(0, 1))
