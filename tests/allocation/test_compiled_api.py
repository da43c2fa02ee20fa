"""The compiled allocators' entry points: repeated-call solvers, batches, whole trajectories
(``simulate_allocation(engine="compiled")``) and input errors -- against the readable
implementation."""

import os
import subprocess
import sys

import numpy as np
import numpy_spec as ref
import pytest

from flightopt.allocation import compiled, simulate_allocation
from flightopt.data import load_admire, load_f18
from flightopt.exceptions import ArgumentTypeError, DimensionError, InvalidValueError

F18 = load_f18()
ADMIRE = load_admire()
LO, HI = np.ascontiguousarray(F18.plim[:, 0]), np.ascontiguousarray(F18.plim[:, 1])


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_solver_hot_start_chain_equals_reference(method):
    Wu = np.diag([10.0, 10, 1, 1, 1, 1, 1, 1])
    solver = compiled.Solver(method, F18.B, Wu=Wu)
    alloc = getattr(ref, f"{method}_alloc")
    u = W = None
    for n in range(0, F18.v.shape[1], 2):
        r = alloc(F18.B, F18.v[:, n], LO, HI, Wu=Wu, u0=u, W0=W)
        s = solver.solve(F18.v[:, n], LO, HI, u, W)
        np.testing.assert_allclose(s.u, r.u, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(s.W, r.W)
        assert s.iterations == r.iterations and s.optimal == r.optimal
        u, W = r.u, r.W


@pytest.mark.parametrize("method", ["wls", "sls"])
def test_solve_next_continues_from_the_previous_solution(method):
    lo, hi = F18.plim[:, 0], F18.plim[:, 1]
    tr = simulate_allocation(F18.B, F18.v, F18.plim, F18.rlim, F18.T["T2"], method=method)
    solver = compiled.Solver(method, F18.B)
    first = solver.solve_next(F18.v[:, 0], lo, hi)  # cold start, as the trajectory's u_init
    np.testing.assert_allclose(first.u, tr.u_init, rtol=0, atol=1e-12)
    for n in range(F18.v.shape[1]):
        s = solver.solve_next(F18.v[:, n], tr.umin[:, n].copy(), tr.umax[:, n].copy())
        np.testing.assert_allclose(s.u, tr.u[:, n], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(s.W, tr.W[:, n])
    u_kept = s.u.copy()
    again = solver.solve(F18.v[:, 5], lo, hi, tr.u[:, 4], tr.W[:, 4])
    assert np.array_equal(s.u, u_kept) and not np.shares_memory(again.u, s.u)  # the caller's
    r = getattr(ref, f"{method}_alloc")(F18.B, F18.v[:, 5], lo, hi, u0=again.u, W0=again.W)
    assert solver.solve_next(F18.v[:, 5], lo, hi).iterations == r.iterations  # from `again`
    with pytest.raises(DimensionError, match="umin"):
        solver.solve_next(F18.v[:, 0], lo[:3], hi)


def test_solver_classes_and_gamma():
    g = ref.wls_alloc(F18.B, F18.v[:, 3], LO, HI).info["gamma"]
    assert compiled.WlsSolver(F18.B).gamma == pytest.approx(g, rel=1e-14)
    r = ref.wls_alloc(F18.B, F18.v[:, 3], LO, HI, gamma=1e4)
    s = compiled.WlsSolver(F18.B, gamma=1e4).solve(F18.v[:, 3], LO, HI)
    np.testing.assert_allclose(s.u, r.u, rtol=0, atol=1e-12)
    r = ref.sls_alloc(ADMIRE.B, ADMIRE.v[:, 100], ADMIRE.plim[:, 0], ADMIRE.plim[:, 1])
    s = compiled.SlsSolver(ADMIRE.B).solve(ADMIRE.v[:, 100], ADMIRE.plim[:, 0],
                                            ADMIRE.plim[:, 1])
    np.testing.assert_allclose(s.u, r.u, rtol=0, atol=1e-12)
    r = ref.mls_alloc(ADMIRE.B, ADMIRE.v[:, 100], ADMIRE.plim[:, 0], ADMIRE.plim[:, 1])
    s = compiled.MlsSolver(ADMIRE.B).solve(list(ADMIRE.v[:, 100]), ADMIRE.plim[:, 0],
                                            ADMIRE.plim[:, 1])
    np.testing.assert_allclose(s.u, r.u, rtol=0, atol=1e-12)


def test_solver_rejects_bad_input():
    solver = compiled.WlsSolver(F18.B)
    v = F18.v[:, 0].copy()
    with pytest.raises(DimensionError, match="v"):
        solver.solve(v[:2], LO, HI)
    with pytest.raises(InvalidValueError, match="v"):
        solver.solve(np.array([np.nan, 0, 0]), LO, HI)
    with pytest.raises(InvalidValueError, match="umin > umax"):
        solver.solve(v, HI, LO)
    with pytest.raises(InvalidValueError, match="u0"):
        solver.solve(v, LO, HI, u0=np.full(8, np.inf))
    with pytest.raises(InvalidValueError, match="W0"):
        solver.solve(v, LO, HI, W0=np.full(8, 2, np.int8))
    with pytest.raises(InvalidValueError, match="W0"):
        solver.solve(v, LO, HI, W0=[0.5] * 8)
    with pytest.raises(InvalidValueError, match="method"):
        compiled.Solver("pinv", F18.B)
    with pytest.raises(InvalidValueError, match="diagonal"):
        compiled.MlsSolver(F18.B, Wu=np.ones((8, 8)) + np.eye(8))
    with pytest.raises(InvalidValueError, match="imax"):
        compiled.SlsSolver(F18.B, imax=0)


def test_plain_functions_validate_like_the_reference():
    with pytest.raises(DimensionError, match="v"):
        compiled.wls_alloc(F18.B, [1.0, 2.0], LO, HI)
    with pytest.raises(InvalidValueError, match="umin"):
        compiled.sls_alloc(F18.B, F18.v[:, 0], HI, LO)
    with pytest.raises(InvalidValueError, match="W0"):
        compiled.wls_alloc(F18.B, F18.v[:, 0], LO, HI, u0=LO, W0=[3] * 8)
    with pytest.raises(InvalidValueError, match="diagonal"):
        compiled.mls_alloc(F18.B, F18.v[:, 0], LO, HI, Wu=np.ones((8, 8)) + np.eye(8))
    with pytest.raises(InvalidValueError, match="gamma"):
        compiled.wls_alloc(F18.B, F18.v[:, 0], LO, HI, gamma=-1.0)


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_batch_equals_one_by_one(method):
    rng = np.random.default_rng(5)
    N = F18.v.shape[1]
    lo = LO[:, None] * rng.uniform(0.3, 1.0, (8, N))  # per-column boxes
    hi = HI[:, None] * rng.uniform(0.3, 1.0, (8, N))
    lo[7, :5] = hi[7, :5] = 0.01  # some fixed actuators
    batch = getattr(compiled, f"{method}_alloc_batch")(F18.B, F18.v, lo, hi)
    alloc = getattr(ref, f"{method}_alloc")
    for n in range(0, N, 3):
        r = alloc(F18.B, F18.v[:, n], lo[:, n], hi[:, n])
        np.testing.assert_allclose(batch.u[:, n], r.u, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(batch.W[:, n], r.W)
        assert batch.iterations[n] == r.iterations and batch.optimal[n] == r.optimal
        np.testing.assert_allclose(batch.residual[:, n], r.residual, rtol=0, atol=1e-12)
    assert batch.u.shape == (8, N) and batch.method == method


@pytest.mark.parametrize("method", ["wls", "sls"])
def test_batch_threads_split_the_columns_without_changing_the_answers(method):
    rng = np.random.default_rng(9)
    reps = 8
    V = np.tile(F18.v, (1, reps)) * rng.uniform(0.5, 1.5, (1, reps * F18.v.shape[1]))
    N = V.shape[1]
    u0 = rng.uniform(LO, HI, (N, 8)).T
    alloc = getattr(compiled, f"{method}_alloc_batch")
    one = alloc(F18.B, V, LO, HI, u0=u0, workers=1)
    for workers in (2, 3):
        many = alloc(F18.B, V, LO, HI, u0=u0, workers=workers)
        np.testing.assert_array_equal(many.u, one.u)
        np.testing.assert_array_equal(many.W, one.W)
        np.testing.assert_array_equal(many.iterations, one.iterations)
    for n in range(0, N, 41):  # and the serial answers are the reference's
        r = getattr(ref, f"{method}_alloc")(F18.B, V[:, n], LO, HI, u0=u0[:, n])
        np.testing.assert_allclose(one.u[:, n], r.u, rtol=0, atol=1e-12)
        assert one.iterations[n] == r.iterations
    bad = V.copy()
    bad[0, [N - 3, N // 2 + 1]] = np.nan  # in both halves: the first bad column is named
    with pytest.raises(InvalidValueError, match=rf"V\[:, {N // 2 + 1}\]"):
        alloc(F18.B, bad, LO, HI, workers=2)
    with pytest.raises(InvalidValueError, match="workers"):
        alloc(F18.B, V, LO, HI, workers=0)
    assert compiled.solvers.default_workers(10) == 1


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_repeated_batches_do_not_depend_on_earlier_calls(method):
    """A batch starts from a copy of the prepared problem, not from the state earlier solves
    left in it: with 40 actuators (updated factorisations, whose last bits carry the history)
    a repeated batch, and one after drop-in calls on the same data, are bit-identical."""
    rng = np.random.default_rng(12)
    k, m, N = 3, 40, 60
    B = rng.normal(size=(k, m)) / np.sqrt(m)
    V = B @ (B.T @ rng.normal(size=(k, N))) * 2.0
    lo, hi = -np.ones(m), np.ones(m)
    alloc = getattr(compiled, f"{method}_alloc_batch")
    first = alloc(B, V, lo, hi, workers=1)
    alloc(B, V[:, ::-1], lo, hi, workers=1)  # would leave another state in a shared pack
    for n in range(N - 1, -1, -7):  # solves on the drop-in's cached pack of the same data
        getattr(compiled, f"{method}_alloc")(B, V[:, n], lo, hi)
    again = alloc(B, V, lo, hi, workers=1)
    np.testing.assert_array_equal(again.u, first.u)
    np.testing.assert_array_equal(again.iterations, first.iterations)


def test_batch_with_many_B_and_starts():
    rng = np.random.default_rng(8)
    N = 12
    Bs = F18.B[None] * rng.uniform(0.5, 1.5, (N, 3, 8))
    V = F18.v[:, :N]
    u0 = rng.uniform(LO, HI, (N, 8)).T
    W0 = rng.integers(-1, 2, (8, N))
    batch = compiled.wls_alloc_batch(Bs, V, LO, HI, u0=u0, W0=W0)
    for n in range(N):
        r = ref.wls_alloc(Bs[n], V[:, n], LO, HI, u0=u0[:, n], W0=W0[:, n])
        np.testing.assert_allclose(batch.u[:, n], r.u, rtol=0, atol=1e-12)
        assert batch.iterations[n] == r.iterations
    with pytest.raises(DimensionError, match="B"):
        compiled.wls_alloc_batch(Bs[:3], V, LO, HI)
    with pytest.raises(DimensionError, match="V"):
        compiled.wls_alloc_batch(F18.B, V[:2], LO, HI)
    with pytest.raises(InvalidValueError, match="W0"):
        compiled.wls_alloc_batch(F18.B, V, LO, HI, W0=np.full((8, N), 5))
    with pytest.raises(InvalidValueError, match="umin"):
        compiled.wls_alloc_batch(F18.B, V, HI, LO)
    with pytest.raises(DimensionError, match="at least one column"):
        compiled.wls_alloc_batch(F18.B, V[:, :0], LO, HI)
    hi = np.tile(HI[:, None], (1, N))
    hi[2, 7] = LO[2] - 0.1  # crossed in one column only: that column's bounds are named
    with pytest.raises(InvalidValueError, match="umin"):
        compiled.wls_alloc_batch(F18.B, V, LO, hi)
    with pytest.raises(InvalidValueError, match=r"V\[:, 3\]"):
        compiled.wls_alloc_batch(F18.B, np.where(np.arange(N) == 3, np.nan, V), LO, HI)
    half = np.zeros((8, N))
    half[3, 5] = 0.5  # not a working-set code (and not silently truncated to 0)
    with pytest.raises(InvalidValueError, match=r"W0\[:, 5\]"):
        compiled.wls_alloc_batch(F18.B, V, LO, HI, W0=half)
    with pytest.raises(InvalidValueError, match=r"u0\[:, 2\]"):
        compiled.wls_alloc_batch(F18.B, V, LO, HI, u0=np.where(np.arange(N) == 2, np.inf, u0))


CASES = [(F18, F18.T["T1"], None), (F18, F18.T["T2"], None), (ADMIRE, ADMIRE.T["T"], None),
         (F18, F18.T["T2"], np.diag([10.0, 10, 1, 1, 1, 1, 1, 1]))]


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
@pytest.mark.parametrize("data,T,Wu", CASES, ids=["f18-T1", "f18-T2", "admire", "f18-T2-Wu"])
def test_compiled_engine_trajectory_equals_numpy_engine(method, data, T, Wu):
    kw = dict(method=method, Wu=Wu)
    a = simulate_allocation(data.B, data.v, data.plim, data.rlim, T, engine="numpy", **kw)
    b = simulate_allocation(data.B, data.v, data.plim, data.rlim, T, **kw)  # default: compiled
    for name in ("u", "umin", "umax", "u_init"):  # boxes follow u through the rate limits
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-12)
    for name in ("W", "saturation", "optimal", "W_init"):
        np.testing.assert_array_equal(getattr(b, name), getattr(a, name), err_msg=name)
    # exactly tied multipliers (symmetric surfaces) may be released in another order
    assert np.mean(b.iterations == a.iterations) >= 0.95
    np.testing.assert_allclose(b.err, a.err, rtol=0, atol=1e-12)
    assert b.time.shape == a.time.shape and np.all(b.time > 0) and b.method == method


def test_compiled_engine_options_and_errors():
    d = F18
    a = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T2"], gamma=1e5, hot_start=False,
                            u_init=np.zeros(8), W_init=np.zeros(8), imax=3, engine="numpy")
    b = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T2"], gamma=1e5, hot_start=False,
                            u_init=np.zeros(8), W_init=np.zeros(8), imax=3, engine="compiled")
    np.testing.assert_allclose(b.u, a.u, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.iterations, a.iterations)
    np.testing.assert_array_equal(b.optimal, a.optimal)
    a = simulate_allocation(d.B, d.v, d.plim, method="sls", engine="numpy")
    b = simulate_allocation(d.B, d.v, d.plim, method="sls", engine="compiled")
    np.testing.assert_allclose(b.u, a.u, rtol=0, atol=1e-12)
    with pytest.raises(InvalidValueError, match="engine"):
        simulate_allocation(d.B, d.v, d.plim, engine="fortran")
    with pytest.raises(ArgumentTypeError, match="trace"):
        simulate_allocation(d.B, d.v, d.plim, engine="compiled", trace=True)
    with pytest.raises(InvalidValueError, match="W_init entries"):
        simulate_allocation(d.B, d.v, d.plim, engine="compiled", u_init=np.zeros(8),
                            W_init=np.full(8, 3))


def test_bench_command_discovers_and_reports(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from flightopt.cli import app

    (tmp_path / "benchmarks").mkdir()
    (tmp_path / "benchmarks" / "bench_one.py").write_text(
        "def run(quick=True):\n    return f'## one\\n\\nquick={quick}\\n'\n")
    (tmp_path / "benchmarks" / "bench_two.py").write_text(
        "def run(quick=True):\n    raise RuntimeError('broken benchmark')\n")
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    res = runner.invoke(app, ["bench", "--quick", "--only", "one", "--report", "r.md"])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "r.md").read_text()
    assert "quick=True" in text and "mode: quick" in text and "numpy" in text and "CPU" in text
    res = runner.invoke(app, ["bench", "--report", "r.md"])
    assert res.exit_code == 1  # bench_two fails, and the report says so
    text = (tmp_path / "r.md").read_text()
    assert "quick=False" in text and "bench_two: FAILED" in text and "broken benchmark" in text
    res = runner.invoke(app, ["bench", "--only", "three"])
    assert res.exit_code != 0 and "three" in res.output
    monkeypatch.chdir(tmp_path / "benchmarks")
    res = runner.invoke(app, ["bench"])
    assert res.exit_code == 2 and "checkout" in res.output


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_solver_reports_the_iteration_limit_like_the_reference(method):
    alloc = getattr(ref, f"{method}_alloc")
    v = np.ascontiguousarray(F18.v[:, 40] * 3)  # unattainable: several bounds must enter
    full = alloc(F18.B, v, LO, HI)
    assert full.iterations > 2
    solver = compiled.Solver(method, F18.B, imax=2)
    for _ in range(2):  # the second call returns the same kind of answer, not a stale one
        s = solver.solve(v, LO, HI)
        r = alloc(F18.B, v, LO, HI, imax=2)
        assert (s.iterations, s.optimal) == (r.iterations, r.optimal) == (2, False)
        np.testing.assert_allclose(s.u, r.u, rtol=0, atol=1e-12)
    s = compiled.Solver(method, F18.B).solve(v, LO, HI)
    assert (s.iterations, s.optimal) == (full.iterations, True)


def nrt_counts(tmp_path, setup, loop):
    """Run ``setup`` and then ``loop`` in a fresh interpreter under ``NUMBA_NRT_STATS=1``; the
    allocations of numba's runtime during ``loop`` and how many of them were not freed."""
    script = tmp_path / "nrt.py"
    script.write_text(
        "import numpy as np\n"
        "from numba.core.runtime import rtsys\n"
        "from flightopt.allocation import compiled\n"
        f"{setup}\n"
        "s0 = rtsys.get_allocation_stats()\n"
        f"{loop}\n"
        "s1 = rtsys.get_allocation_stats()\n"
        "print(s1.alloc - s0.alloc, (s1.alloc - s1.free) - (s0.alloc - s0.free))\n")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         env={**os.environ, "NUMBA_NRT_STATS": "1"}, check=True)
    return tuple(map(int, out.stdout.split()))


def test_kernels_free_what_the_rank_deficient_fallback_allocates(tmp_path):
    """The kernels run without numba's reference counting; only the SVD fallback for
    rank-deficient free sets allocates, and it must free everything it allocates."""
    allocated, leaked = nrt_counts(
        tmp_path,
        "B = np.array([[1.0, 1.0, 0.0, 0.0, 2.0], [0.0, 0.0, 1.0, 1.0, 0.0]])\n"
        "rng = np.random.default_rng(1)\n"
        "lo, hi = -np.ones(5), np.ones(5)\n"
        "f = (compiled.wls_alloc, compiled.sls_alloc, compiled.mls_alloc)\n"
        "for g in f:\n"
        "    g(B, np.ones(2), lo, hi)",
        "for n in range(200):\n"
        "    for g in f:\n"
        "        g(B, rng.normal(size=2) * 2, lo, hi, Wu=np.diag(rng.uniform(0.5, 2, 5)))")
    assert allocated > 0  # the fallback ran
    assert leaked == 0


def test_sls_with_a_non_diagonal_Wu_allocates_nothing(tmp_path):
    """SLS with a non-diagonal Wu takes its null-space steps (eq. (8.8)) from the cached QR of
    C_F: on the well-conditioned F-18 problem with Wu = I + a small symmetric perturbation,
    cold and hot-started solves and trajectories never reach the allocating SVD fallback."""
    allocated, leaked = nrt_counts(
        tmp_path,
        "from flightopt.data import load_f18\n"
        "d = load_f18()\n"
        "P = np.random.default_rng(2).normal(size=(8, 8))\n"
        "Wu = np.eye(8) + 0.05 * (P + P.T)\n"
        "lo, hi = d.plim[:, 0].copy(), d.plim[:, 1].copy()\n"
        "s = compiled.SlsSolver(d.B, Wu=Wu)\n"
        "s.solve(d.v[:, 0], lo, hi)\n"
        "compiled.sls_alloc(d.B, d.v[:, 0], lo, hi, Wu=Wu)\n"
        "phase2 = 0",
        "for n in range(d.v.shape[1]):\n"
        "    v = d.v[:, n].copy()\n"
        "    s.solve(v, lo, hi)\n"
        "    s.solve_next(0.9 * v, lo, hi)\n"
        "    phase2 += compiled.sls_alloc(d.B, v, lo, hi, Wu=Wu).info['phase_iterations'][1]\n"
        "assert phase2 > d.v.shape[1], phase2  # phase 2 did step")
    assert (allocated, leaked) == (0, 0)


def test_drop_in_functions_reuse_prepared_problems_by_content():
    """The drop-ins keep packed problems between calls; a changed B (even in place), gamma or
    imax must give the answer for the new data, also after more problems than are kept."""
    B = F18.B.copy()
    v = F18.v[:, 30]
    for _ in range(2):
        np.testing.assert_allclose(compiled.wls_alloc(B, v, LO, HI).u,
                                   ref.wls_alloc(B, v, LO, HI).u, rtol=0, atol=1e-12)
    B[0, 0] *= 2.0  # in place: the content changed, the object did not
    for kw in ({}, {"gamma": 10.0}, {"gamma0": 1e4}, {"imax": 1}):
        a, r = compiled.wls_alloc(B, v, LO, HI, **kw), ref.wls_alloc(B, v, LO, HI, **kw)
        np.testing.assert_allclose(a.u, r.u, rtol=0, atol=1e-12)
        assert (a.iterations, a.status) == (r.iterations, r.status)
        assert a.info.get("gamma") == r.info.get("gamma")
    rng = np.random.default_rng(3)
    for _ in range(40):  # more distinct problems than the drop-ins keep
        Bn = F18.B * rng.uniform(0.5, 1.5, F18.B.shape)
        for name in ("wls", "sls", "mls"):
            a = getattr(compiled, f"{name}_alloc")(Bn, v, LO, HI)
            r = getattr(ref, f"{name}_alloc")(Bn, v, LO, HI)
            np.testing.assert_allclose(a.u, r.u, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["wls", "mls"])
def test_compiled_trajectory_checks_name_the_argument(method):
    """The compiled trajectory checks v, plim and rlim in its kernel; the errors are those of
    the readable engine, which names the argument (and the sample for a demand out of range)."""
    d, T = F18, F18.T["T2"]
    bad = []
    V = d.v.copy()
    V[1, 7] = np.nan
    bad.append(((d.B, V, d.plim, d.rlim, T), "v contains NaN"))
    P = d.plim.copy()
    P[2] = P[2, ::-1]
    bad.append(((d.B, d.v, P, d.rlim, T), r"plim\[:, 0\] > plim\[:, 1\] for actuator 2"))
    R = d.rlim.copy()
    R[3, 0] = -R[3, 0]
    bad.append(((d.B, d.v, d.plim, R, T), r"rlim\[:, 0\] must satisfy rate_min <= 0"))
    bad.append(((d.B, d.v * 1e70, d.plim, d.rlim, T), r"\|\|Wv v\|\|"))
    bad.append(((d.B, d.v, d.plim * 1e-70, d.rlim, T), r"max\(\|umin\|, \|umax\|\)"))
    for args, message in bad:
        for engine in ("numpy", "compiled"):
            with pytest.raises(InvalidValueError, match=message):
                simulate_allocation(*args, method=method, engine=engine)
    with pytest.raises(DimensionError, match="one column per sample"):
        simulate_allocation(d.B, d.v.T, d.plim, method=method)
    a = simulate_allocation(d.B, d.v[:, :30], d.plim, d.rlim, T, method=method)
    b = simulate_allocation(d.B.tolist(), d.v[:, :30].tolist(), d.plim.tolist(),
                            np.asfortranarray(d.rlim), float(T), method=method)
    for name in ("u", "W", "saturation", "iterations", "umin", "umax", "u_init", "W_init"):
        np.testing.assert_array_equal(getattr(b, name), getattr(a, name), err_msg=name)
    assert a.u.flags.c_contiguous and a.u.shape == (8, 30)


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_compiled_trajectory_arrays_are_the_callers_own(method):
    """Every array of a compiled trace is an array of its own: no two share memory, none is
    the caller's W_init or u_init, and none changes when the trajectory is simulated again."""
    d = F18
    first = simulate_allocation(d.B, d.v[:, :20], d.plim, d.rlim, d.T["T1"], method=method)
    W0 = first.W[:, -1].copy()
    u0 = first.u[:, -1].copy()
    tr = simulate_allocation(d.B, d.v[:, 20:40], d.plim, d.rlim, d.T["T1"], method=method,
                             u_init=u0, W_init=W0)
    names = ("u", "saturation", "W", "iterations", "err", "time", "umin", "umax", "optimal",
             "u_init", "W_init")
    kept = {name: getattr(tr, name).copy() for name in names}
    for i, a in enumerate(names):
        x = getattr(tr, a)
        assert not np.shares_memory(x, W0) and not np.shares_memory(x, u0), a
        for b in names[i + 1:]:
            assert not np.shares_memory(x, getattr(tr, b)), (a, b)
    tr.W_init[:] = 0  # the caller may change them ...
    np.testing.assert_array_equal(W0, first.W[:, -1])  # ... without touching its inputs
    simulate_allocation(d.B, d.v[:, 40:60], d.plim, d.rlim, d.T["T1"], method=method,
                        u_init=u0, W_init=W0)
    for name in names[:-1]:  # ... and a later run leaves them alone
        np.testing.assert_array_equal(getattr(tr, name), kept[name], err_msg=name)


def test_no_kernel_allows_fast_math():
    """No kernel of the kernel packages is compiled with fast-math flags: with ``reassoc`` or
    ``contract`` LLVM may round a kernel differently depending on what it inlined into it,
    which depends on whether its callees were compiled in the same process or loaded from the
    disk cache -- the same source then gave different last bits (2261 of 7120 near-singular
    SLS solutions of the fuzz campaign, and one status) from a cache that ``flightopt warmup
    --jobs 2`` filled and one filled otherwise (docs/performance.md)."""
    import importlib

    from numba.core.registry import CPUDispatcher

    from flightopt import _kernel_cache

    root = _kernel_cache._ROOT
    found = 0
    for path in _kernel_cache.kernel_modules():
        name = "flightopt." + ".".join(path.relative_to(root).with_suffix("").parts)
        for obj in vars(importlib.import_module(name)).values():
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == name:
                found += 1
                assert not obj.targetoptions.get("fastmath"), f"{name}.{obj.__name__}"
    assert found > 50
