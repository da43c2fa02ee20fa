"""Invariants of CGI, FXP, IP, direct, l1 and daisy-chain allocation (hypothesis)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flightopt.allocation import (
    AllocationProblem,
    Status,
    allocate,
    cgi_alloc,
    dir_alloc,
    fxp_alloc,
    ip_alloc,
    l1_alloc,
    rate_limited_bounds,
    simulate_allocation,
    wls_alloc,
)
from flightopt.allocation.attainable import attainable_set
from flightopt.data import load_admire, load_f18

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def problems(draw, max_k=4, origin=False):
    k = draw(st.integers(1, max_k))
    m = draw(st.integers(k, 8))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    B = rng.standard_normal((k, m))
    if origin:
        lo, hi = -rng.uniform(0.1, 1, m), rng.uniform(0.1, 1, m)
    else:
        c = rng.uniform(-0.5, 0.5, m)
        lo, hi = c - rng.uniform(0.05, 1, m), c + rng.uniform(0.05, 1, m)
    v = B @ rng.uniform(lo, hi) * draw(st.sampled_from([0.5, 1.0, 3.0]))
    Wu = np.diag(rng.uniform(0.5, 2, m)) if draw(st.booleans()) else None
    return AllocationProblem(B, v, lo, hi, None, Wu, None)


def _inside(p, u):
    return bool(np.all(u >= p.umin) and np.all(u <= p.umax))


@SETTINGS
@given(problems())
def test_cgi_fxp_ip_stay_in_the_box(p):
    for r in (cgi_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud),
              fxp_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, imax=30),
              ip_alloc(p.B, p.v, p.umin, p.umax, p.ud, Wv=p.Wv, Wu=p.Wu)):
        assert _inside(p, r.u), r.method
        assert np.all(np.isfinite(r.u))


@SETTINGS
@given(problems(origin=True))
def test_direct_stays_in_box_and_keeps_direction(p):
    r = dir_alloc(p.B, p.v, p.umin, p.umax)
    assert _inside(p, r.u)
    Bu, v = p.B @ r.u, p.v
    scale = 1.0 + np.abs(v).max()
    a = r.info["scale"]
    # B u = min(a, 1) v: parallel to v, never reversed, exact when attainable.
    np.testing.assert_allclose(Bu, min(a, 1.0) * v, atol=1e-8 * scale)
    if p.k <= 3 and 0 < a < np.inf and np.linalg.matrix_rank(p.B) == p.k:
        # a is the largest scaling of v inside the attainable set (independent polytope).
        S = attainable_set(p.B, p.umin, p.umax)
        assert S.contains(a * v, tol=1e-7)
        assert not S.contains((a * (1 + 1e-4) + 1e-6) * v, tol=0.0)


@SETTINGS
@given(problems())
def test_ip_converges_to_the_wls_optimum_and_says_how_well(p):
    # The interior point's status is the scale-free check's: `optimal` only within the
    # accepted relative gap of the WLS optimum (by the active-set solver), `inaccurate`
    # otherwise, and then its kkt_residual bounds the true relative gap from above.
    g = 100.0
    exact = wls_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, gamma=g).u
    b2 = g * np.sum((p.Wv @ p.v) ** 2) + np.sum((p.Wu @ p.ud) ** 2)

    def cost(u):
        return g * np.sum((p.Wv @ (p.B @ u - p.v)) ** 2) + np.sum((p.Wu @ (u - p.ud)) ** 2)

    errors = []
    for tol in (1e-2, 1e-10, 1e-30):
        r = ip_alloc(p.B, p.v, p.umin, p.umax, p.ud, gamma=g, tol=tol, imax=300, Wv=p.Wv,
                     Wu=p.Wu)
        gap = (cost(r.u) - cost(exact)) / (cost(r.u) + b2)
        assert r.status in (Status.OPTIMAL, Status.INACCURATE)
        assert gap <= r.info["kkt_residual"] * (1 + 1e-6) + 1e-14
        if r.optimal:
            assert gap <= 1e-9
        else:
            assert r.info["kkt_residual"] > 5e-10
        errors.append(np.abs(r.u - exact).max())
    assert errors[-1] < 1e-6
    assert errors[-1] <= errors[0] + 1e-12


def test_ip_reports_a_loose_answer_as_inaccurate():
    # tol = 1e-2 on the barrier parameter stops far from the optimum: not `optimal`.
    d = load_f18()
    r = ip_alloc(d.B, d.v[:, 60], d.plim[:, 0], d.plim[:, 1], tol=1e-2)
    w = wls_alloc(d.B, d.v[:, 60], d.plim[:, 0], d.plim[:, 1], gamma=r.info["gamma"])
    assert np.abs(r.u - w.u).max() > 1e-4
    assert r.status is Status.INACCURATE and r.info["kkt_residual"] > 1e-4


@SETTINGS
@given(problems(max_k=3))
def test_fxp_converges_to_the_wls_optimum(p):
    # With a small gamma the fixed-point map contracts quickly; its limit is the WLS optimum.
    g = 1.0
    exact = wls_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, gamma=g).u
    r = fxp_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, gamma=g, imax=20000)
    np.testing.assert_allclose(r.u, exact, atol=1e-7)


@SETTINGS
@given(problems(max_k=3))
def test_l1_weighted_with_large_gamma_equals_sequential(p):
    seq = l1_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud)
    wtd = l1_alloc(p.B, p.v, p.umin, p.umax, p.Wv, p.Wu, p.ud, weighted=True, gamma=1e5)
    assert _inside(p, seq.u) and _inside(p, wtd.u)
    tol = 1e-7 * (1.0 + np.abs(p.v).sum())
    assert wtd.info["error_l1"] == pytest.approx(seq.info["error_l1"], abs=tol)
    # the weighted optimum costs no more than the sequential point in its own objective
    # gamma*e + c (an error within tol may buy up to gamma*tol of control, so no closer match)
    c_seq, c_wtd = (1e5 * r.info["error_l1"] + r.info["control_l1"] for r in (seq, wtd))
    assert c_wtd <= c_seq + 1e-6 * (1.0 + c_seq)


def test_l1_against_cvxpy():
    import cvxpy as cp
    rng = np.random.default_rng(11)
    for _ in range(4):
        B = rng.standard_normal((3, 6))
        lo, hi = -np.ones(6), np.ones(6)
        v = B @ rng.uniform(lo, hi) * 2.0
        Wu = np.diag(rng.uniform(0.5, 2, 6))
        u = cp.Variable(6)
        cons = [u >= lo, u <= hi]
        e1 = cp.Problem(cp.Minimize(cp.norm1(B @ u - v)), cons)
        e1.solve(solver=cp.CLARABEL)
        e2 = cp.Problem(cp.Minimize(cp.norm1(Wu @ u)),
                        cons + [cp.norm1(B @ u - v) <= e1.value + 1e-9])
        e2.solve(solver=cp.CLARABEL)
        r = l1_alloc(B, v, lo, hi, Wu=Wu)
        assert r.info["error_l1"] == pytest.approx(e1.value, abs=1e-6)
        assert r.info["control_l1"] == pytest.approx(e2.value, abs=1e-5)


@pytest.mark.parametrize("method, options", [
    ("pinv", {}), ("cgi", {}), ("fxp", {"imax": 20}), ("ip", {}), ("l1", {}),
    ("l1", {"weighted": True}), ("daisy", {"groups": [[0, 1, 2, 3], [4, 5, 6, 7]]}),
])
def test_every_method_runs_in_simulate_allocation(method, options):
    d = load_f18()
    tr = simulate_allocation(d.B, d.v[:, :12], d.plim, d.rlim, d.T["T2"], method=method,
                             **options)
    assert np.all(tr.u >= tr.umin) and np.all(tr.u <= tr.umax)
    np.testing.assert_allclose(tr.err, np.linalg.norm(d.B @ tr.u - d.v[:, :12], axis=0))


def test_direct_under_rate_limits_follows_dir_sim():
    # QCAT's dir_sim: allocate against the position box, then clip into the rate box.
    d = load_f18()
    V = d.v[:, :15]
    pmin, pmax = d.plim[:, 0], d.plim[:, 1]
    tr = simulate_allocation(d.B, V, d.plim, d.rlim, d.T["T2"], method="dir")
    u_prev = dir_alloc(d.B, V[:, 0], pmin, pmax).u
    np.testing.assert_allclose(tr.u_init, u_prev)
    for n in range(V.shape[1]):
        lo, hi = rate_limited_bounds(pmin, pmax, u_prev, d.rlim[:, 0], d.rlim[:, 1], d.T["T2"])
        raw = dir_alloc(d.B, V[:, n], pmin, pmax).u
        u_prev = np.clip(raw, lo, hi)
        np.testing.assert_allclose(tr.u[:, n], u_prev, atol=1e-12)
        assert tr.optimal[n] == np.array_equal(raw, u_prev)  # clipped: no LP optimality
    assert np.any(np.abs(tr.saturation) == 2)  # the rate limits did bite


def test_allocate_dispatches_to_the_same_solvers():
    p = AllocationProblem([[2.0, 1.0]], 3.5, [0.0, 0.0], [1.0, 2.0])
    np.testing.assert_allclose(allocate(p, "cgi").u, [1.0, 1.5])
    np.testing.assert_allclose(allocate(p, "dir").u, [0.875, 1.75])
    np.testing.assert_allclose(allocate(p, "l1").u, [1.0, 1.5])
    np.testing.assert_allclose(allocate(p, "pinv").u, [1.0, 0.7])
    np.testing.assert_allclose(allocate(p, "fxp", gamma=1e3, imax=100).u,
                               fxp_alloc([[2.0, 1.0]], 3.5, [0, 0], [1, 2], gamma=1e3).u)
    np.testing.assert_allclose(allocate(p, "ip", gamma=1e4, tol=1e-4).u,
                               ip_alloc([[2.0, 1.0]], 3.5, [0, 0], [1, 2], gamma=1e4,
                                        tol=1e-4).u)


@pytest.mark.parametrize("size", [1e-12, 1e-6, 1.0, 1e6])
def test_dir_alloc_is_scale_free_in_v(size):
    """Direct allocation of a tiny (or huge) demand: B u parallel to v and, when attainable,
    equal to it; the same direction at every size (an LP in v's units was unbounded for tiny v)."""
    d = load_admire()
    B, lo, hi = d.B, d.plim[:, 0], d.plim[:, 1]
    direction = np.array([0.3, -0.2, 0.1])
    r = dir_alloc(B, size * direction, lo, hi)
    Bu = B @ r.u
    assert np.all(r.u >= lo) and np.all(r.u <= hi)
    cosine = Bu @ direction / (np.linalg.norm(Bu) * np.linalg.norm(direction))
    assert cosine == pytest.approx(1.0, abs=1e-9)
    if r.info["scale"] >= 1.0:
        np.testing.assert_allclose(Bu, size * direction, rtol=1e-7)
