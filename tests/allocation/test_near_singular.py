"""SLS and MLS on near-singular and coplanar B (issue 14, goal 3): no iteration cap, status
optimal, and the answer of a reference solver (DAQP on the problem normalised to unit scale,
stage 1 by BVLS) within the issue's scale-free tolerance max(1e-9, 10 cond eps) -- in both
engines and through the function, Solver, batch and trajectory entry points."""

import numpy as np
import numpy_spec as ref
import pytest

from flightopt.allocation import Status, compiled
from flightopt.allocation.fuzz import Case, gap, make_case, solve, wrong_threshold
from flightopt.allocation.problem import AllocationProblem
from flightopt.allocation.reference import reference_sls

ENTRIES = [("numpy", "function"), ("compiled", "function"), ("compiled", "solver"),
           ("compiled", "batch"), ("compiled", "trajectory")]


def near_singular(seed, index, cond, attain=None):
    """A random problem with cond(Wv B) = ``cond`` exactly (singular values logspaced from 1
    to 1 / cond), k = 2...6, m = k...40, box, weights and ud as the fuzz family's."""
    rng = np.random.default_rng([seed, index, int(np.log10(cond))])
    k = int(rng.integers(2, 7))
    m = int(rng.integers(k, 41))
    U = np.linalg.qr(rng.standard_normal((k, k)))[0]
    V = np.linalg.qr(rng.standard_normal((m, k)))[0]
    lo, hi = -rng.uniform(0.1, 1.0, m), rng.uniform(0.1, 1.0, m)
    Wv, Wu = np.diag(rng.uniform(0.5, 2.0, k)), np.diag(rng.uniform(0.5, 2.0, m))
    B = np.linalg.solve(Wv, U @ np.diag(np.logspace(0, -np.log10(cond), k)) @ V.T)
    ud = np.where(rng.random(m) < 0.5, 0.0, rng.uniform(lo, hi) * 0.5)
    attain = rng.random() < 0.6 if attain is None else attain
    ut = rng.uniform(lo, hi) * (1.0 if attain else rng.uniform(2.0, 10.0))
    return Case("near-singular", seed, index, B, B @ ut, lo, hi, Wv, Wu, ud)  # default imax


def reference(case):
    """DAQP's two-stage optimum of the problem normalised to unit scale (u / s_u, the first
    stage / (||Wv B||_F s_u + ||Wv v||), Wu / ||Wu||_F), in the case's units."""
    p = case.problem
    su = np.max(np.maximum(np.abs(p.umin), np.abs(p.umax)))
    c1 = np.linalg.norm(p.Wv @ p.B) * su + np.linalg.norm(p.Wv @ p.v)
    q = AllocationProblem(p.Wv @ p.B * su / c1, p.Wv @ p.v / c1, p.umin / su, p.umax / su,
                          None, p.Wu / np.linalg.norm(p.Wu), p.ud / su)
    return np.clip(reference_sls(q, "daqp").u * su, p.umin, p.umax)


def assert_converges_to_the_reference(cases, method):
    """Every run converges (no cap), every ``optimal`` answer is the reference's within the
    issue's threshold, and all but at most one case per family are ``optimal`` (a residual
    the check cannot certify is reported ``inaccurate``: 1 to 2 % of the problems with cond
    1e6 ... 1e8, docs/allocation-correctness.md)."""
    inaccurate = set()
    for case in cases:
        uref, thr = reference(case), wrong_threshold(case.cond)
        for engine, entry in ENTRIES:
            u, status, it = solve(case, method, engine, entry)
            where = (case.index, engine, entry, it)
            assert status in (Status.OPTIMAL, Status.INACCURATE) and it < case.cap, where
            if status is Status.OPTIMAL:
                assert gap(case, method, u, uref, None) <= thr, where
            else:
                inaccurate.add(case.index)
    assert len(inaccurate) <= 1, inaccurate


@pytest.mark.parametrize("method", ["sls", "mls"])
@pytest.mark.parametrize("cond", [1e6, 1e7])
def test_near_singular_converge_to_the_optimum(method, cond):
    # the stall of issue 14 (SLS/MLS cycled or stopped short at cond(B) >~ 1e6; MLS hit the cap
    # on 3 of 40 problems at imax = 1000): both a zero-length cycle (a bound freed by its
    # second-stage multiplier, pushed straight out by the step) and a first run that stops
    # at a multiplier below the release level of the whole problem
    assert_converges_to_the_reference([near_singular(5, i, cond) for i in range(6)], method)


@pytest.mark.parametrize("method", ["sls", "mls"])
def test_near_singular_1e8_attainable(method):
    # at cond 1e8 an unattainable demand leaves stage-1 residuals that agree to 1e-9 between
    # solvers while their stage 2 differ by 10 %: only attainable demands (stage 1 exact)
    # have a reference to judge stage 2 by
    cases = [near_singular(6, i, 1e8, attain=True) for i in range(6)]
    assert_converges_to_the_reference(cases, method)


@pytest.mark.parametrize("method", ["sls", "mls"])
def test_coplanar_converge_to_the_optimum(method):
    assert_converges_to_the_reference([make_case("coplanar", 5, i) for i in range(6)], method)


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
@pytest.mark.parametrize("method", ["sls", "mls"])
def test_the_cycle_that_hit_the_cap(engine, method):
    # cond 1e6, 3 x 19: MLS freed a bound whose first-stage multiplier (2.4e-12) was taken for
    # zero and cycled to imax; now the bound is held and the run converges
    case = near_singular(7, 1, 1e6)
    f = {"numpy": ref, "compiled": compiled}[engine]
    r = getattr(f, f"{method}_alloc")(case.B, case.v, case.umin, case.umax, case.Wv, case.Wu,
                                      case.ud, imax=1000)
    assert r.status is Status.OPTIMAL and r.iterations < 200
    assert gap(case, method, r.u, reference(case), None) <= wrong_threshold(case.cond)
    assert np.all(r.multipliers >= 0.0)


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_mls_multipliers_are_never_negative_at_optimal(engine):
    # MLS returned optimal with multipliers down to -6.8e-6 (its second-stage multipliers were
    # compared with the level of the first stage's); now a run that ends with a multiplier below
    # its rounding level continues, and those within it are reported as 0
    f = {"numpy": ref, "compiled": compiled}[engine].mls_alloc
    optimal = 0
    for family in ("well-conditioned", "near-singular", "coplanar", "unattainable", "fcs"):
        for i in range(8):
            c = make_case(family, 11, i)
            r = f(c.B, c.v, c.umin, c.umax, c.Wv, c.Wu, c.ud, c.u0, c.W0)
            if r.status is Status.OPTIMAL:
                optimal += 1
                assert np.all(r.multipliers >= 0.0), (family, i, r.multipliers.min())
    assert optimal >= 36
