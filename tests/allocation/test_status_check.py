"""An honest status (issue 14, goal 2): ``optimal`` only when the independent scale-free check
of the returned point passes, in both engines; INACCURATE otherwise, with the measured gap."""

import numpy as np
import numpy_spec as ref
import pytest

from flightopt.allocation import Status, compiled, kkt
from flightopt.allocation.fuzz import (
    gap,
    make_case,
    references,
    stage_one_tie,
    stages,
    wrong_threshold,
)
from flightopt.allocation.problem import AllocationProblem
from flightopt.allocation.reference import reference_wls

ENGINES = {"numpy": {"wls": ref.wls_alloc, "sls": ref.sls_alloc, "mls": ref.mls_alloc},
           "compiled": {"wls": compiled.wls_alloc, "sls": compiled.sls_alloc,
                        "mls": compiled.mls_alloc}}
CASES = [(e, m) for e in ENGINES for m in ("wls", "sls", "mls")]


def test_the_gap_bound_of_a_wrong_point_is_large_and_of_the_optimum_small():
    # independent optimum by BVLS; a point moved off it has a gap bound at least its true gap
    rng = np.random.default_rng(0)
    B = rng.standard_normal((3, 7))
    lo, hi = -np.ones(7), np.ones(7)
    v = B @ rng.uniform(-2, 2, 7)
    A = np.vstack([10.0 * B, np.eye(7)])
    b = np.concatenate([10.0 * v, np.zeros(7)])
    u = reference_wls(AllocationProblem(B, v, lo, hi), 100.0, "bvls").u
    assert kkt.wls_residual(A, b, u, lo, hi, 1.0) < 1e-12
    w = np.clip(u + 0.01 * rng.standard_normal(7), lo, hi)
    f = lambda x: 0.5 * np.sum((A @ x - b) ** 2)  # noqa: E731
    true_gap = (f(w) - f(u)) / (f(w) + 0.5 * b @ b)
    assert kkt.wls_residual(A, b, w, lo, hi, 1.0) >= true_gap > 1e-6


def test_accurate_residual_beats_plain_arithmetic():
    # 1e16 + 1 - 1e16 cancels in floating point; the compensated residual keeps the 1
    A = np.array([[1e16, 1.0, -1e16]])
    r = kkt.accurate_residual(A, np.ones(3), np.zeros(1))
    assert r[0] == 1.0 and (A @ np.ones(3))[0] == 0.0


@pytest.mark.parametrize("engine,method", CASES)
def test_optimal_results_carry_a_small_measured_gap(engine, method):
    rng = np.random.default_rng(5)
    f = ENGINES[engine][method]
    for _ in range(10):
        B = rng.standard_normal((3, 8))
        v = B @ rng.uniform(-1.5, 1.5, 8)
        r = f(B, v, -np.ones(8), np.ones(8))
        assert r.status is Status.OPTIMAL
        assert 0.0 <= r.info["kkt_residual"] <= kkt.kkt_tolerance(1.0)
        assert np.all(r.multipliers >= 0.0)


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_engines_measure_the_same_gap(method):
    rng = np.random.default_rng(8)
    for _ in range(10):
        B = rng.standard_normal((3, 9))
        v = B @ rng.uniform(-3, 3, 9)
        a = ENGINES["numpy"][method](B, v, -np.ones(9), np.ones(9))
        b = ENGINES["compiled"][method](B, v, -np.ones(9), np.ones(9))
        assert a.status is b.status
        assert abs(a.info["kkt_residual"] - b.info["kkt_residual"]) <= 1e-13


@pytest.mark.parametrize("method", [  # (WLS: BVLS on gamma ~ 1e7 takes ~20 s)
    pytest.param(m, marks=pytest.mark.slow) if m == "wls" else m for m in ("wls", "sls", "mls")])
def test_large_gamma_and_near_singular_never_wrong_at_optimal(method):
    # the failure modes: large explicit gamma, (8.5) on near-singular B, u ~ 1e-6; both
    # engines judged against the same references (computed once per case)
    wrong = dict.fromkeys(ENGINES, 0)
    judged = 0
    for i in range(12):
        case = make_case("near-singular", 14, i)
        if case.cond > 1e8:
            continue
        kw = dict(Wv=case.Wv, Wu=case.Wu, ud=case.ud)
        if method == "wls":
            kw["gamma"] = 1e7 * np.linalg.norm(case.Wu) ** 2 / np.linalg.norm(case.B) ** 2
        refs = references(case, method, kw.get("gamma"))  # normalised; the best one counts
        judged += bool(refs)  # (no reference solves some: counted apart, as by the fuzz)
        for engine, solvers in ENGINES.items():
            r = solvers[method](case.B, case.v, case.umin, case.umax, **kw)
            if refs and r.optimal and max(gap(case, method, r.u, ref, kw.get("gamma"))
                                 for ref in refs.values()) > wrong_threshold(case.cond):
                wrong[engine] += 1
            if r.status is Status.INACCURATE:
                assert r.info["kkt_residual"] > kkt.kkt_tolerance(case.cond)
                assert r.info["condition"] == pytest.approx(case.cond)
    assert not any(wrong.values()) and judged >= 4, (wrong, judged)


@pytest.mark.parametrize("engine,method", CASES)
def test_no_demand_rows_project_ud(engine, method):
    # k = 0: u is the projection of ud onto the box (diagonal Wu: the clipped ud)
    f = ENGINES[engine][method]
    ud = np.array([2.0, 0.5, -3.0, 0.0])
    r = f(np.zeros((0, 4)), np.zeros(0), -np.ones(4), np.ones(4), ud=ud, Wu=[1.0, 2.0, 3.0, 4.0])
    assert r.status is Status.OPTIMAL
    np.testing.assert_array_equal(r.u, np.clip(ud, -1, 1))


@pytest.mark.parametrize("engine", list(ENGINES))
def test_a_bound_stage_two_can_move_is_not_taken_as_decided(engine):
    # near-singular (cond 2.7e7, k = 2, m = 8): MLS reached DAQP's Wv B u (to 2e-16) with a 2 %
    # larger ||Wu (u - ud)|| and reported optimal: the check took 7 bounds as fixed by their
    # stage-1 multipliers, which at a point only near the stage-1 optimum do not fix them
    case = make_case("near-singular", 0, 2060)
    refs = references(case, "mls", None, ("daqp",))
    r = ENGINES[engine]["mls"](case.B, case.v, case.umin, case.umax, case.Wv, case.Wu, case.ud)
    assert r.status is not Status.OPTIMAL or \
        gap(case, "mls", r.u, refs["daqp"], None) <= wrong_threshold(case.cond)


def test_a_better_stage_one_is_better_lexicographically():
    # tight boxes (cond 1.4): SLS's stage 1 is below DAQP's (BVLS stage 1) by 7e-11 relative,
    # far above rounding, and its stage 2 larger by 5e-9: better by eq. (8.1), counted apart
    case = make_case("tight", 0, 1292)
    uref = references(case, "sls", None, ("daqp",))["daqp"]
    r = ref.sls_alloc(case.B, case.v, case.umin, case.umax, case.Wv, case.Wu, case.ud)
    s1, s2 = stages(case, r.u, uref)
    assert s1 < -100.0 * stage_one_tie(case) and s2 > wrong_threshold(case.cond)
    assert gap(case, "sls", r.u, uref, None) == s1


def test_a_stage_one_tie_is_judged_by_stage_two():
    # the reference moved in the null space of Wv B (free actuators): the same stage 1 up to
    # rounding, a larger stage 2, wrong
    case = make_case("well-conditioned", 0, 3)
    uref = references(case, "sls", None, ("daqp",))["daqp"]
    free = (uref > case.umin + 0.01) & (uref < case.umax - 0.01)
    N = np.linalg.svd(case.Wv @ case.B[:, free])[2][case.B.shape[0]:]
    assert N.shape[0] >= 1
    u = uref.copy()
    u[free] += 0.01 * N[0]
    s1, s2 = stages(case, u, uref)
    assert abs(s1) <= stage_one_tie(case) and s2 > wrong_threshold(case.cond)
    assert gap(case, "sls", u, uref, None) == s2


@pytest.mark.parametrize("engine", list(ENGINES))
def test_a_free_actuator_ulps_inside_its_bound_counts_as_at_it(engine):
    # coplanar B (k = 2, m = 37): the compiled SLS ended with a free actuator 3e-15 inside its
    # lower bound, the NumPy one exactly on it; taken as free, its non-coplanar column changed
    # nu and the compiled result was reported inaccurate (0.0066) at the same point
    case = make_case("coplanar", 0, 2675)
    uref = references(case, "sls", None, ("daqp",))["daqp"]
    r = ENGINES[engine]["sls"](case.B, case.v, case.umin, case.umax, case.Wv, case.Wu, case.ud)
    assert r.status is Status.OPTIMAL
    assert gap(case, "sls", r.u, uref, None) <= wrong_threshold(case.cond)


# --- the other methods with an optimality claim (ip: tests/allocation/test_methods_properties.py)


def test_the_lp_certificate_check_on_a_closed_form_lp():
    # min -x1 - x2 s.t. x1 + x2 <= 1, 0 <= x <= 1: x = (1, 0) with y = -1 is optimal; (0.9, 0)
    # is feasible with the same multipliers but leaves a duality gap of 0.1; y = +1 has the
    # wrong sign and breaks stationarity
    from flightopt.allocation._lp import LP_TOL, certificate_residual, checked_linprog

    c, A, b = np.array([-1.0, -1.0]), np.array([[1.0, 1.0]]), np.array([1.0])
    lo, hi, z = np.zeros(2), np.ones(2), np.zeros(2)
    none = (np.zeros((0, 2)), np.zeros(0), np.zeros(0))

    def residual(x, y):
        return certificate_residual(c, np.array(x), A, b, np.array([y]), *none, lo, hi, z, z)

    assert residual([1.0, 0.0], -1.0) == 0.0
    assert residual([0.9, 0.0], -1.0) == pytest.approx(0.1 / 1.9)
    assert residual([1.0, 0.0], 1.0) > 0.5
    assert residual([1.1, 0.0], -1.0) > LP_TOL  # infeasible
    x, res = checked_linprog(c, A, b, bounds=[(0.0, 1.0)] * 2)
    assert x.sum() == pytest.approx(1.0) and res <= LP_TOL


def _f18_and_random():
    from flightopt.data import load_f18
    d = load_f18()
    probs = [AllocationProblem(d.B, s * d.v[:, j], d.plim[:, 0], d.plim[:, 1])
             for j in range(0, d.v.shape[1], 7) for s in (1.0, 3.0)]
    rng = np.random.default_rng(3)
    for _ in range(20):
        k = int(rng.integers(1, 5))
        m = int(rng.integers(k, 9))
        B = rng.standard_normal((k, m))
        lo, hi = -rng.uniform(0.1, 1, m), rng.uniform(0.1, 1, m)
        probs.append(AllocationProblem(B, 2 * B @ rng.uniform(lo, hi), lo, hi, None,
                                       np.diag(rng.uniform(0.5, 2, m))))
    return probs


@pytest.mark.parametrize("method", ["qp", "sls-alg8.2", "mls-lotstedt"])
def test_the_sequential_methods_report_the_checks_verdict(method):
    from flightopt.allocation import allocate
    for p in _f18_and_random():
        r = allocate(p, method)
        stage_two = method == "qp" or r.info["phase_iterations"][1] > 0
        status, _ = kkt.sequential_verdict(p, r.u, stage_two=stage_two)
        assert r.status is status is Status.OPTIMAL
        assert r.info["kkt_residual"] <= kkt.KKT_TOL


def test_the_qp_method_reports_a_wrong_reference_as_inaccurate(monkeypatch):
    from flightopt.allocation import allocate, comparison
    p = _f18_and_random()[0]
    good = allocate(p, "qp")
    solve = comparison.reference_sls

    def off(q, backend="daqp"):
        s = solve(q, backend=backend)
        return type(s)(np.clip(s.u * 0.999, q.umin, q.umax), s.backend)

    monkeypatch.setattr(comparison, "reference_sls", off)
    bad = allocate(p, "qp")
    assert good.status is Status.OPTIMAL
    assert bad.status is Status.INACCURATE and bad.info["kkt_residual"] > 1e-4


@pytest.mark.parametrize("weighted", [False, True])
def test_l1_in_any_units_is_optimal_by_its_certificate(weighted):
    # the weighted form's gamma (8.5) scales with the units (1e-15..1e22 here), which HiGHS did
    # not solve before the LP's cost was normalised; (8.5) keeps gamma ||Wv B||^2 fixed, which
    # makes the l2 problem (not the l1 one) the same in any units
    from flightopt.allocation import l1_alloc
    rng = np.random.default_rng(7)
    B = rng.standard_normal((3, 7))
    lo, hi = -rng.uniform(0.2, 1, 7), rng.uniform(0.2, 1, 7)
    v = B @ rng.uniform(lo, hi)
    unit = l1_alloc(B, v, lo, hi, weighted=weighted)
    assert unit.status is Status.OPTIMAL
    for s in (1e-8, 1e8):
        r = l1_alloc(B * s, v * s, lo, hi, weighted=weighted)
        assert r.status is Status.OPTIMAL and r.info["lp_residual"] <= 1e-7
        if not weighted:
            np.testing.assert_allclose(r.u, unit.u, atol=1e-7)


def test_direct_allocation_status_follows_its_lp_certificate(monkeypatch):
    from flightopt.allocation import dir_alloc, direct
    p = _f18_and_random()[0]
    assert dir_alloc(p.B, p.v, p.umin, p.umax).status is Status.OPTIMAL
    check = direct.checked_linprog
    monkeypatch.setattr(direct, "checked_linprog",
                        lambda *a, **kw: (check(*a, **kw)[0], 1e-3))
    r = dir_alloc(p.B, p.v, p.umin, p.umax)
    assert r.status is Status.INACCURATE and r.info["lp_residual"] == 1e-3


@pytest.mark.parametrize("method, index", [("sls", 4975), ("mls", 90896)])
@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_no_wrong_optimum_where_the_solvers_multiplier_looked_like_a_certificate(method, index,
                                                                                 engine):
    # near-singular B (cond 3e7 / 5e7): the compiled check had taken the solver's own stage-2
    # multiplier as a certificate; it bounds the gap only on C u' = C u, which at a point near
    # (not at) the stage-1 optimum is not stage 2's set, and passed answers 0.0037 (SLS) and
    # 0.094 (MLS) off DAQP's and ProxSuite's (10^5 campaign, seed 0)
    case = make_case("near-singular", 0, index)
    refs = references(case, method, None)
    r = ENGINES[engine][method](case.B, case.v, case.umin, case.umax, case.Wv, case.Wu, case.ud)
    thr = wrong_threshold(case.cond)
    if r.status is Status.OPTIMAL:
        assert min(gap(case, method, r.u, u, None) for u in refs.values()) <= thr
