"""Scale-free solvers (issue 14, goal 1): the same problem in other units gives the same
solution in both engines, and magnitudes beyond the supported range are refused by name."""

import numpy as np
import numpy_spec as ref
import pytest

from flightopt.allocation import compiled
from flightopt.allocation.problem import SCALE_RANGE, AllocationProblem
from flightopt.allocation.reference import reference_sls, reference_wls
from flightopt.exceptions import InvalidValueError

ENGINES = {"numpy": {"wls": ref.wls_alloc, "sls": ref.sls_alloc, "mls": ref.mls_alloc},
           "compiled": {"wls": compiled.wls_alloc, "sls": compiled.sls_alloc,
                        "mls": compiled.mls_alloc}}
CASES = [(e, m) for e in ENGINES for m in ("wls", "sls", "mls")]


def _problems(n=6, seed=3):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        k, m = int(rng.integers(1, 5)), int(rng.integers(4, 12))
        B = rng.standard_normal((k, m))
        lo, hi = -rng.uniform(0.2, 1, m), rng.uniform(0.2, 1, m)
        v = B @ rng.uniform(lo, hi) * rng.uniform(0.5, 3)
        Wu = np.diag(rng.uniform(0.5, 2, m))
        ud = rng.uniform(lo, hi) * 0.3
        yield B, v, lo, hi, Wu, ud


def _reference(method, B, v, lo, hi, Wu, ud, gamma):
    prob = AllocationProblem(B, v, lo, hi, None, Wu, ud)
    return (reference_wls(prob, gamma, "bvls") if method == "wls" else
            reference_sls(prob, "daqp")).u


@pytest.mark.parametrize("engine,method", CASES)
@pytest.mark.parametrize("sv,su", [(1e-20, 1.0), (1e20, 1.0), (1.0, 1e-6), (1.0, 1e6),
                                   (1e-20, 1e6)])
def test_same_solution_in_other_units(engine, method, sv, su):
    f = ENGINES[engine][method]
    for B, v, lo, hi, Wu, ud in _problems():
        base = f(B, v, lo, hi, Wu=Wu, ud=ud, gamma=1e3) if method == "wls" else \
            f(B, v, lo, hi, Wu=Wu, ud=ud)
        # v and B in units sv times larger, u in units su times larger; gamma transforms
        args = (B * sv / su, v * sv, lo * su, hi * su)
        kw = dict(Wu=Wu / su, ud=ud * su)
        other = f(*args, gamma=1e3 / sv ** 2, **kw) if method == "wls" else f(*args, **kw)
        ref = _reference(method, B, v, lo, hi, Wu, ud, 1e3)
        assert base.optimal and other.optimal
        np.testing.assert_allclose(base.u, ref, atol=1e-7)
        np.testing.assert_allclose(other.u / su, base.u, atol=1e-9)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("method", ["sls", "mls"])
def test_tiny_effectiveness_is_still_allocated(engine, method):
    # the example: sls_alloc(B * 1e-20, v * 1e-20, -1, 1) returned 0 (u = ud)
    f = ENGINES[engine][method]
    B = np.array([[1.0, 0.5, -0.3], [0.2, 1.0, 0.4]])
    v = np.array([0.3, -0.2])
    ref = reference_sls(AllocationProblem(B, v, -np.ones(3), np.ones(3)), "daqp").u
    r = f(B * 1e-20, v * 1e-20, -np.ones(3), np.ones(3))
    assert r.optimal
    np.testing.assert_allclose(r.u, ref, atol=1e-9)


@pytest.mark.parametrize("engine,method", CASES)
@pytest.mark.parametrize("s", [1e200, 1e-170])
def test_out_of_range_is_refused_by_name(engine, method, s):
    f = ENGINES[engine][method]
    B = np.array([[1.0, 0.5, -0.3]]) * s
    with pytest.raises(InvalidValueError, match=r"\|\|Wv B\|\|_F = .* outside the supported "
                                                f"range \\[{SCALE_RANGE[0]:g}"):
        f(B, [0.1 * s], -np.ones(3), np.ones(3))


@pytest.mark.parametrize("engine", ENGINES)
def test_mls_with_a_tiny_valid_weight(engine):
    # MLS returned a wrong stage 1 as optimal with Wu = diag(1, 1e-11, 1, 1): in its variables
    # z = Wu (u - ud) the tiny weight makes ||Wv B Wu^-1|| huge, which hid the error from the
    # check (now measured in the problem's own units) and made the rank tolerance 1e-10 ||A||_F
    # see rank 1 (u = (0, 0.397, 0, 0)). The check rejects that point and the second run, with
    # the graded rank tolerance and a refined step, reaches DAQP's optimum; SLS solves it too.
    B = np.array([[1.0, 0.4, -0.5, 0.2], [0.3, -1.0, 0.6, 0.8]])
    v = np.array([0.4, -0.3])
    Wu = np.diag([1.0, 1e-11, 1.0, 1.0])
    lo, hi = -0.5 * np.ones(4), 0.5 * np.ones(4)
    ref = reference_sls(AllocationProblem(B, v, lo, hi, None, Wu), "daqp").u
    for method in ("mls", "sls"):
        r = ENGINES[engine][method](B, v, lo, hi, Wu=Wu)
        assert r.optimal, method
        np.testing.assert_allclose(B @ r.u, B @ ref, atol=1e-9)
        assert np.linalg.norm(Wu @ r.u) <= np.linalg.norm(Wu @ ref) * (1 + 1e-8) + 1e-12


@pytest.mark.parametrize("engine,method", CASES)
def test_fixed_actuators_stay_put(engine, method):
    # fault notification: umin == umax for some actuators
    f = ENGINES[engine][method]
    for B, v, lo, hi, Wu, ud in _problems(4, seed=9):
        lo, hi = lo.copy(), hi.copy()
        lo[1] = hi[1] = 0.3 * hi[1]
        r = f(B, v, lo, hi, Wu=Wu, ud=ud)
        assert r.u[1] == lo[1] and r.optimal
        gamma = r.info.get("gamma")
        np.testing.assert_allclose(r.u, _reference(method, B, v, lo, hi, Wu, ud, gamma),
                                   atol=1e-7)
