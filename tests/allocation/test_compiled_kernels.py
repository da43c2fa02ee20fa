"""The compiled kernels take the readable implementation's iterates, step by step.

Every problem is solved by the reference (:mod:`flightopt.allocation` wls/sls/mls, trace=True)
and by :mod:`flightopt.allocation.compiled`; the iterate sequences, iteration counts, working
sets, statuses and multipliers must agree. Both break ties that are exact up to rounding
(symmetric actuator pairs) by the lowest index, so there is no exception to this.
"""

import numpy as np
import numpy_spec as ref
import pytest

from flightopt.allocation import compiled, rate_limited_bounds
from flightopt.data import load_admire, load_f18


def assert_same_run(method, args, kw, atol=1e-12, lam_atol=1e-8):
    """Reference and compiled runs agree, iterate by iterate (multipliers to ``lam_atol``
    relative)."""
    r = getattr(ref, f"{method}_alloc")(*args, trace=True, **kw)
    c = getattr(compiled, f"{method}_alloc")(*args, trace=True, **kw)
    tol = atol * (1.0 + np.abs(r.u).max())
    assert c.status == r.status
    assert c.iterations == r.iterations
    assert len(c.trace) == len(r.trace)
    for a, b in zip(c.trace, r.trace):
        np.testing.assert_allclose(a, b, rtol=0, atol=tol)
    np.testing.assert_array_equal(c.W, r.W)
    np.testing.assert_array_equal(c.u, np.clip(c.u, args[2], args[3]))
    scale = 1.0 + np.abs(r.multipliers).max()
    np.testing.assert_allclose(c.multipliers, r.multipliers, rtol=0, atol=lam_atol * scale)
    assert set(c.info) == set(r.info)
    if method == "sls":
        assert c.info["phase_iterations"] == r.info["phase_iterations"]
    if method == "wls":
        assert c.info["gamma"] == pytest.approx(r.info["gamma"], rel=1e-14)


F18 = load_f18()
ADMIRE = load_admire()
WU_CASE2 = np.diag([10.0, 10, 1, 1, 1, 1, 1, 1])
METHODS = ("wls", "sls", "mls")


def f18_rate_limited_problems(Wu):
    """The boxes and hot starts of the thesis's rate-limited F-18 case (T2 = 0.04 s), as the
    reference WLS trajectory visits them."""
    lo, hi = F18.plim[:, 0], F18.plim[:, 1]
    u, W, u_prev = None, None, np.zeros(8)
    for n in range(F18.v.shape[1]):
        a, b = rate_limited_bounds(lo, hi, u_prev, F18.rlim[:, 0], F18.rlim[:, 1], F18.T["T2"])
        yield (F18.B, F18.v[:, n], a, b), dict(Wu=Wu, u0=u, W0=W)
        r = ref.wls_alloc(F18.B, F18.v[:, n], a, b, Wu=Wu, u0=u, W0=W)
        u, W, u_prev = r.u, r.W, r.u


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("Wu", [None, WU_CASE2], ids=["Wu=I", "Wu=case2"])
def test_f18_cold_and_rate_limited_hot_starts(method, Wu):
    lo, hi = F18.plim[:, 0], F18.plim[:, 1]
    problems = [((F18.B, F18.v[:, n], lo, hi), dict(Wu=Wu)) for n in range(F18.v.shape[1])]
    problems += list(f18_rate_limited_problems(Wu))
    for a, kw in problems:
        assert_same_run(method, a, kw)


@pytest.mark.parametrize("method", METHODS)
def test_admire_coplanar(method):
    # B is coplanar: rank-deficient free sets go through the SVD fallback of the kernels
    lo, hi = ADMIRE.plim[:, 0], ADMIRE.plim[:, 1]
    for n in range(0, ADMIRE.v.shape[1], 4):
        assert_same_run(method, (ADMIRE.B, ADMIRE.v[:, n], lo, hi), {})


def random_problems(seed, count):
    """Well-conditioned random problems (cond(B) <= 20) with coplanar columns, fixed actuators
    (umin == umax), more or fewer actuators than k, weights and warm starts."""
    rng = np.random.default_rng(seed)
    made = 0
    while made < count:
        k, m = int(rng.integers(1, 5)), int(rng.integers(1, 10))
        B = rng.normal(size=(k, m))
        if made % 3 == 0 and m >= 3:
            B[:, 2] = B[:, 0] - 0.5 * B[:, 1]  # coplanar columns
        s = np.linalg.svd(B, compute_uv=False)
        if s[-1] < s[0] / 20:
            continue
        lo, hi = -rng.uniform(0.1, 1, m), rng.uniform(0.1, 1, m)
        if made % 4 == 0:
            lo[-1] = hi[-1] = rng.uniform(-0.1, 0.1)  # fixed actuator
        kw = {}
        if made % 2:
            kw["Wu"] = np.diag(rng.uniform(0.5, 3, m))
        if made % 5 == 1:
            kw["Wv"] = np.diag(rng.uniform(0.5, 2, k))
        if made % 6 == 5:
            kw["u0"] = rng.uniform(lo, hi)
            kw["W0"] = rng.integers(-1, 2, m)
        if made % 7 == 3:
            kw["ud"] = rng.uniform(lo, hi)
        made += 1
        yield (B, 2 * rng.normal(size=k), lo, hi), kw


@pytest.mark.parametrize("method", METHODS)
def test_random_problems(method):
    for a, kw in random_problems(7, 150):
        assert_same_run(method, a, kw)


@pytest.mark.parametrize("method", ["wls", "sls"])
def test_non_diagonal_Wu_uses_the_generic_path(method):
    rng = np.random.default_rng(3)
    for a, kw in random_problems(11, 40):
        m = a[0].shape[1]
        kw["Wu"] = np.eye(m) + 0.2 * rng.normal(size=(m, m)) / np.sqrt(m)
        assert_same_run(method, a, kw)


def test_sls_non_diagonal_Wu_null_steps_from_the_qr():
    """SLS with a general (nonsymmetric or symmetric) nonsingular Wu: the null-space steps of
    phase 2 come from the cached QR of C_F (Z = the last columns of its Q) instead of the
    reference's SVD, on small problems (coplanar columns, fixed actuators, warm starts), on
    20-60 actuators (long cold-start runs through the four-slot cache; a coplanar and a nearly
    coplanar B, whose uncertain ranks take the SVD step) and along the rate-limited F-18
    trajectory; the iterates stay the reference's."""
    rng = np.random.default_rng(12)
    for n, (a, kw) in enumerate(random_problems(13, 60)):
        m = a[0].shape[1]
        P = rng.normal(size=(m, m)) / np.sqrt(m)
        kw["Wu"] = np.eye(m) + (0.3 * P if n % 2 else 0.15 * (P + P.T))
        assert_same_run("sls", a, kw)
    for n in range(10):
        k, m = (3, 6)[n % 2] if n < 8 else 3, int(rng.integers(20, 61))
        B = rng.normal(size=(k, m)) / np.sqrt(m)
        if n >= 8:
            B[2] = 0.5 * B[0] - B[1] + (n - 8) * 1e-3 * B[2]
        y = rng.normal(size=k)
        v = B @ (B.T @ (0.6 * np.sqrt(m) * y / np.linalg.norm(y)))
        P = rng.normal(size=(m, m)) / np.sqrt(m)
        Wu = np.diag(rng.uniform(0.5, 2, m)) + (0.3 * P if n % 2 else 0.15 * (P + P.T))
        # (QR null-space steps against the reference's SVD over up to 10 m iterations on 20-60
        # actuators: they agree to rounding times the conditioning, 2.1e-12 seen on one AMD
        # CPU; a wrong step differs by orders of magnitude more)
        assert_same_run("sls", (B, v, -np.ones(m), np.ones(m)), dict(Wu=Wu, imax=10 * m),
                        atol=1e-11)
    P = rng.normal(size=(8, 8))
    Wu = np.diag([2.0, 2, 1, 1, 1, 1, 1, 1]) + 0.1 * (P + P.T)
    kw = dict(method="sls", Wu=Wu)
    a = ref.simulate_allocation(F18.B, F18.v, F18.plim, F18.rlim, F18.T["T2"], **kw)
    b = ref.simulate_allocation(F18.B, F18.v, F18.plim, F18.rlim, F18.T["T2"],
                                engine="compiled", **kw)
    np.testing.assert_allclose(b.u, a.u, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.W, a.W)
    np.testing.assert_array_equal(b.iterations, a.iterations)
    assert np.mean(a.W == 0) < 0.9  # bounds are hit


@pytest.mark.parametrize("method", METHODS)
def test_iteration_limit_stops_where_the_reference_stops(method):
    lo, hi = F18.plim[:, 0], F18.plim[:, 1]
    for n in (20, 40, 60):
        for imax in (1, 2):
            assert_same_run(method, (F18.B, F18.v[:, n], lo, hi), dict(imax=imax))


@pytest.mark.parametrize("method", METHODS)
def test_many_actuators(method):
    """m = 30..90 actuators (the problems the scaling benchmark times): long cold-start runs in
    which bounds enter and leave the working set one at a time, through the factor cache of
    large problems (four slots)."""
    rng = np.random.default_rng(21)
    for n in range(12):
        k, m = (3, 6)[n % 2], int(rng.integers(30, 91))
        B = rng.normal(size=(k, m)) / np.sqrt(m)
        y = rng.normal(size=k)
        v = B @ (B.T @ (0.6 * np.sqrt(m) * y / np.linalg.norm(y)))
        kw = {"Wu": np.diag(rng.uniform(0.5, 2, m))} if n % 3 == 1 else {}
        if n % 4 == 3 and method == "wls":
            kw["gamma"] = 1e6
        assert_same_run(method, (B, v, -np.ones(m), np.ones(m)), dict(kw, imax=10 * m))


@pytest.mark.parametrize("method", ["sls", "mls"])
@pytest.mark.parametrize("eps", [0.0, 1e-3, 3e-2, 0.3])
def test_many_actuators_degenerate(method, eps):
    """SLS and MLS with a uniform Wu on 40-70 actuators whose B is (nearly) coplanar: the
    updated Gram factor is refused (singular or badly conditioned C_F) and the QR path decides,
    as before."""
    rng = np.random.default_rng(8)
    for _ in range(4):
        k, m = 3, int(rng.integers(40, 71))
        B = rng.normal(size=(k, m)) / np.sqrt(m)
        B[2] = 0.5 * B[0] - B[1] + eps * B[2]
        v = B @ (B.T @ rng.normal(size=k)) * 2.0
        assert_same_run(method, (B, v, -np.ones(m), np.ones(m)), {"imax": 10 * m})


@pytest.mark.parametrize("method, seed, weighted", [("wls", 4, False), ("sls", 5, False),
                                                    ("sls", 6, True), ("mls", 7, False),
                                                    ("mls", 9, True)])
def test_many_actuators_hot_started_trajectory(method, seed, weighted):
    """A long rate-limited trajectory with 40 actuators: the updated factors (WLS: of the dual
    step; SLS and MLS: the Gram factor of the free columns, and for SLS with a non-uniform Wu
    that of C_F Wu_F^-1 for the null step) are carried from sample to sample and refreshed;
    the answers stay the reference's."""
    rng = np.random.default_rng(seed)
    k, m, N = 3, 40, 400
    B = rng.normal(size=(k, m)) / np.sqrt(m)
    Wu = np.diag(rng.uniform(0.5, 2, m)) if weighted else None
    t = np.linspace(0, 8, N)
    V = np.vstack([np.sin(t * (a + 1)) for a in range(k)]) * 3.0
    plim = np.column_stack([-np.ones(m), np.ones(m)])
    rlim = np.column_stack([-np.full(m, 5.0), np.full(m, 5.0)])
    a = ref.simulate_allocation(B, V, plim, rlim, 0.02, method=method, Wu=Wu)
    b = ref.simulate_allocation(B, V, plim, rlim, 0.02, method=method, Wu=Wu, engine="compiled")
    np.testing.assert_allclose(b.u, a.u, rtol=0, atol=1e-11)
    np.testing.assert_array_equal(b.W, a.W)
    assert np.array_equal(b.iterations, a.iterations)
    assert a.iterations.max() > 5 and np.mean(a.W != 0) > 0.1  # bounds do enter and leave


@pytest.mark.parametrize("method, Wu", [("sls", None), ("sls", WU_CASE2), ("sls", "general"),
                                        ("mls", None), ("mls", WU_CASE2)],
                         ids=["sls-I", "sls-case2", "sls-general", "mls-I", "mls-case2"])
def test_near_the_rank_cutoff(method, Wu):
    """F-18 with sigma3 of C = Wv B (MLS: Wv B / w) just below the rank cut-off (1e-10 ||C||_F,
    relative since issue 14: sigma3 / ||C||_F = 0.22 eps / 1e-10 for Wu = case2): the steps and
    the multipliers decide the rank of C_F at the same tolerance, in the kernels as in the
    reference (the cycle of demand 66 at 7e-11 is gone, test_l2_defects_and_input)."""
    if isinstance(Wu, str):
        P = np.random.default_rng(14).normal(size=(8, 8))
        Wu = np.diag([2.0, 2, 1, 1, 1, 1, 1, 1]) + 0.1 * (P + P.T)
    lo, hi = F18.plim[:, 0], F18.plim[:, 1]
    for eps in (1e-10, 2e-10, 4e-10):
        B = F18.B.copy()
        B[2] = 0.5 * B[0] - B[1] + eps * B[2]
        for n in range(0, F18.v.shape[1], 3):
            assert_same_run(method, (B, F18.v[:, n], lo, hi), dict(Wu=Wu, imax=1000))
            assert getattr(ref, f"{method}_alloc")(B, F18.v[:, n], lo, hi, Wu=Wu).optimal


def test_mls_on_an_ill_conditioned_B():
    """F-18 with sigma3/sigma1 = 7e-6: tiny but genuine first-stage multipliers decide their
    bounds in the kernel as in the reference (mls._LAM1_TOL and the rank-tolerance term). The
    iterates agree to cond(B) eps, not to 1e-12."""
    lo, hi = F18.plim[:, 0], F18.plim[:, 1]
    B = F18.B.copy()
    B[2] = 0.5 * B[0] - B[1] + 1e-4 * B[2]
    for n in range(0, F18.v.shape[1], 2):
        assert_same_run("mls", (B, F18.v[:, n], lo, hi), dict(imax=200), atol=1e-10)


def test_wls_at_large_gamma_on_a_rank_deficient_B_takes_the_reference_steps():
    """Fuzz problems (rank-deficient B, gamma 1.7e7-4.4e8) on which a kept pseudo-inverse
    R^-1 Q_1^T of the step's matrix (tried in place of the kept reflectors) left the
    reference's iterates by 5e-10 at the first step and then stalled at the optimum until the
    iteration cap, while the reference converges in 2-5 iterations. (The multipliers,
    -W A^T (A u - b) with sqrt(gamma) in A, carry rounding amplified by gamma: up to 2.9e-7
    relative seen.)"""
    from flightopt.allocation.fuzz import make_case

    for seed, index in ((0, 1057), (1, 12365), (1, 17271)):
        c = make_case("rank-deficient", seed, index)
        assert_same_run("wls", (c.B, c.v, c.umin, c.umax),
                        dict(Wv=c.Wv, Wu=c.Wu, ud=c.ud, u0=c.u0, W0=c.W0, imax=c.imax,
                             gamma=c.gamma), lam_atol=1e-6)


@pytest.mark.parametrize("gamma", [4e6, 1e8])
def test_wls_steps_from_both_kinds_of_kept_factor(gamma):
    """The structured WLS kernel keeps the pseudo-inverse of a step's matrix [G_F; I] when
    sqrt(1 + ||G_F||_F^2), a bound on its condition number, is at most ``_wls.WELL`` and the
    reflectors otherwise. On the boxes and hot starts of the rate-limited F-18 case at gamma =
    4e6 the free sets of the solutions lie on both sides of that bound (one factor cache holds
    both kinds), at 1e8 nearly all above; the iterates are the reference's either way."""
    from flightopt.allocation.compiled._wls import WELL

    bound = []
    for args, kw in f18_rate_limited_problems(None):
        kw = dict(kw, gamma=gamma)
        assert_same_run("wls", args, kw)
        free = ref.wls_alloc(*args, **kw).W == 0
        bound.append(np.sqrt(1.0 + gamma * np.sum(F18.B[:, free] ** 2)))
    bound = np.array(bound)
    assert np.sum(bound > WELL) >= 10
    if gamma < 1e7:
        assert np.sum(bound <= WELL) >= 10


@pytest.mark.parametrize("dtype", [np.float64, np.int64])
def test_vector_view_is_the_slice_it_names(dtype):
    """``_linalg.vector_view(x, start, length)``, the kernels' unchecked view, reads the entries
    of numpy's ``x[start:start + length]`` in order and writes through to ``x`` (the reference:
    numpy's own slicing)."""
    from numba import njit

    from flightopt.allocation.compiled._linalg import vector_view

    @njit
    def probe(x, start, length, mark):
        v = vector_view(x, start, length)
        seen = np.empty(v.size, x.dtype)
        for i in range(v.size):
            seen[i] = v[i]
            v[i] = mark
        return seen

    rng = np.random.default_rng(3)
    for size, start, length in [(10, 0, 10), (10, 3, 4), (10, 10, 0), (7, 6, 1), (9, 0, 0)]:
        x = (rng.standard_normal(size) * 100).astype(dtype)
        before = x.copy()
        seen = probe(x, start, length, dtype(-7))
        np.testing.assert_array_equal(seen, before[start:start + length])
        expected = before.copy()
        expected[start:start + length] = -7
        np.testing.assert_array_equal(x, expected)
