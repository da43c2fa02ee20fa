"""Bad input with one answer each (issue 14, goal 4)."""

import numpy as np
import numpy_spec as ref
import pytest

from flightopt.allocation import (
    compiled,
    fxp_alloc,
    ip_alloc,
    l1_alloc,
    rate_limited_bounds,
    simulate_allocation,
    sls_alloc,
    wls_alloc,
)
from flightopt.exceptions import InvalidValueError

B = np.array([[1.0, 0.5, -0.3], [0.2, 1.0, 0.4]])
LO, HI = -np.ones(3), np.ones(3)


@pytest.mark.parametrize("f", [ref.wls_alloc, ref.sls_alloc, wls_alloc, compiled.mls_alloc])
@pytest.mark.parametrize("arg", ["B", "v", "umin"])
def test_complex_input_is_rejected(f, arg):
    kw = dict(B=B, v=np.array([0.1, 0.2]), umin=LO, umax=HI)
    kw[arg] = kw[arg] * (1 + 1e-3j)
    with pytest.raises(TypeError, match=f"{arg} must be real"):
        f(**kw)


@pytest.mark.parametrize("f", [ref.wls_alloc, ref.sls_alloc, sls_alloc])
@pytest.mark.parametrize("kw", [dict(Wu=[1.0, -1.0, 1.0]), dict(Wv=np.diag([1.0, -2.0]))])
def test_negative_weights_are_rejected(f, kw):
    with pytest.raises(InvalidValueError, match="nonnegative weights"):
        f(B, [0.1, 0.2], LO, HI, **kw)


@pytest.mark.parametrize("rlim", [[-2.0, -1.0], [1.0, 1.0]])
def test_rate_limits_must_allow_standing_still(rlim):
    # both negative (controls drifted to -37 rad) or magnitudes [r, r] (forced upward)
    with pytest.raises(InvalidValueError, match="rate_min <= 0 <= rate_max"):
        rate_limited_bounds(LO, HI, np.zeros(3), [rlim[0]] * 3, [rlim[1]] * 3, 0.1)
    V = np.tile([[0.1], [0.2]], (1, 4))
    with pytest.raises(InvalidValueError, match=r"rlim\[:, [01]\] must satisfy"):
        simulate_allocation(B, V, np.column_stack([LO, HI]), np.tile(rlim, (3, 1)), 0.1)


@pytest.mark.parametrize("s", [1e-40, 1e40])
def test_heuristics_never_raise_raw_numeric_errors(s):
    # extreme (but supported) scales: a result inside the box, or a flightopt error
    rng = np.random.default_rng(2)
    for _ in range(5):
        Bm = rng.standard_normal((3, 6)) * s
        v = Bm @ rng.uniform(-2, 2, 6)
        for f in (ip_alloc, fxp_alloc, l1_alloc):
            r = f(Bm, v, -np.ones(6), np.ones(6))
            assert np.all(np.isfinite(r.u)) and np.all(np.abs(r.u) <= 1.0)


def test_l1_on_tight_boxes():
    # l1 reported "infeasible" on tight boxes: now it keeps the stage-1 error level and solves
    rng = np.random.default_rng(4)
    for _ in range(10):
        Bm = rng.standard_normal((3, 7))
        c = rng.uniform(-0.5, 0.5, 7)
        w = 10.0 ** rng.uniform(-9, -6, 7)
        r = l1_alloc(Bm, Bm @ rng.uniform(-1, 1, 7), c - w, c + w)
        assert np.all(r.u >= c - w) and np.all(r.u <= c + w)


@pytest.mark.parametrize("method", ["wls", "sls", "mls"])
def test_batches_do_not_depend_on_the_worker_count(method):
    # m >= 24: updated Gram factors used to carry one solve's history into the next (4.8e-8)
    rng = np.random.default_rng(6)
    m, N = 30, 600
    Bm = rng.standard_normal((3, m))
    V = Bm @ rng.uniform(-1.5, 1.5, (m, N))
    Wu = np.diag(rng.uniform(0.5, 2, m))
    f = getattr(compiled, f"{method}_alloc_batch")
    runs = [f(Bm, V, -np.ones(m), np.ones(m), Wu=Wu, workers=w) for w in (1, 2, 3)]
    for r in runs[1:]:
        np.testing.assert_array_equal(r.u, runs[0].u)
        np.testing.assert_array_equal(r.iterations, runs[0].iterations)
    one = getattr(compiled, f"{method}_alloc")(Bm, V[:, 7], -np.ones(m), np.ones(m), Wu=Wu)
    np.testing.assert_allclose(runs[0].u[:, 7], one.u, atol=1e-12)


def test_complex_input_is_rejected_by_every_compiled_entry():
    v, c = np.array([0.1, 0.2]), 1 + 1e-3j
    s = compiled.Solver("sls", B)
    for call, name in ((lambda: s.solve(v * c, LO, HI), "v"),
                       (lambda: s.update(B * c), "B"),
                       (lambda: compiled.Solver("wls", B * c), "B"),
                       (lambda: compiled.wls_alloc_batch(B, (v * c)[:, None], LO, HI), "V"),
                       (lambda: compiled.sls_alloc_batch(B, v[:, None], LO * c, HI), "umin"),
                       (lambda: s.solve([0.1, 0.2 * c], LO, HI), "v"),  # lists: one conversion
                       (lambda: sls_alloc(B, v, (-1.0, -1.0, -c), HI), "umin"),
                       (lambda: s.solve_next(v, LO, list(HI * c)), "umax")):
        with pytest.raises(TypeError, match=f"{name} must be real"):
            call()


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
@pytest.mark.parametrize("bad", [[0.0, 2.0, 0.0], [0.0, 0.5, 0.0], [np.nan, 0.0, 0.0]])
def test_working_sets_other_than_minus_one_zero_one_are_rejected(engine, bad):
    """W0 of a solve and W_init of a trajectory: entries -1, 0, +1 only, naming the argument."""
    with pytest.raises(InvalidValueError, match="W0 (entries must be -1, 0 or|contains NaN)"):
        wls_alloc(B, [0.1, 0.2], LO, HI, W0=bad, engine=engine)
    with pytest.raises(InvalidValueError, match="W_init (entries must be -1, 0 or|contains NaN)"):
        simulate_allocation(B, np.zeros((2, 3)), np.column_stack([LO, HI]), u_init=np.zeros(3),
                            W_init=bad, engine=engine)


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
@pytest.mark.parametrize("bad", [-128, 2, -2])
def test_int8_initial_working_sets_outside_minus_one_to_one_are_rejected(engine, bad):
    """The compiled trajectory takes an int8 W_init as it is once its entries are checked
    (-128 is its own absolute value in int8, so the check must not use abs)."""
    W = np.array([0, bad, 0], np.int8)
    with pytest.raises(InvalidValueError, match="W_init entries must be -1, 0 or"):
        simulate_allocation(B, np.zeros((2, 3)), np.column_stack([LO, HI]), u_init=np.zeros(3),
                            W_init=W, engine=engine)
