"""The compiled packing of lists and tuples (:mod:`flightopt.allocation.compiled._sequences`):
the values NumPy gives for what it accepts, -1 (the readable per-vector conversion) for
everything else, and the same answers and messages through the public entries."""

import warnings
from fractions import Fraction

import numpy as np
import pytest

import flightopt.allocation as fa
from flightopt.allocation import compiled
from flightopt.allocation.compiled import _entry, _sequences, solvers
from flightopt.data import load_f18
from flightopt.exceptions import ArgumentTypeError, DimensionError, InvalidValueError

F18 = load_f18()
LO, HI = np.ascontiguousarray(F18.plim[:, 0]), np.ascontiguousarray(F18.plim[:, 1])


def _pack():
    """The compiled entry point of ``_sequences.pack`` (its only calling path)."""
    return solvers._entry_points(_sequences.signatures())[_sequences.pack][0]


def _expected_start(k, u0, W0):
    return _entry.PACKED | k << _entry.LENGTH_SHIFT | (u0 is not None) | (6 if W0 is not None else 0)


def test_random_lists_and_tuples_are_numpys_values():
    """Random vectors of random lengths, each a list or a tuple of Python floats, ints, bools
    and float subclasses (np.float64), with and without u0 and W0: the numbers of np.array of
    their concatenation, bit for bit (signed zeros, subnormals, huge ints, NaN and inf
    included: the entry kernel checks the values), and the start bits of the entry."""
    rng = np.random.default_rng(7)
    pack = _pack()
    specials = [0.0, -0.0, 5e-324, -1.7e308, np.inf, np.nan, 2**63 + 1, -(2**80), True, False]
    for _ in range(300):
        k, m = rng.integers(0, 6), rng.integers(0, 12)
        parts = []
        for n in (k, m, m, m, m):
            items = []
            for x in rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n):
                kind = rng.integers(5)
                items.append([float(x), np.float64(x), int(x) if abs(x) < 1e300 else float(x),
                              bool(x > 0), specials[rng.integers(len(specials))]][kind])
            parts.append(items if rng.integers(2) else tuple(items))
        u0 = parts[3] if rng.integers(2) else None
        W0 = parts[4] if rng.integers(2) else None
        given = [p for p in (parts[0], parts[1], parts[2], u0, W0) if p is not None]
        want = np.array([float(x) for p in given for x in p], dtype=np.float64)
        out = np.full(want.size, 123.0)
        start = pack(parts[0], parts[1], parts[2], u0, W0, out)
        assert start == _expected_start(k, u0, W0)
        np.testing.assert_array_equal(out, want)
        assert np.array_equal(np.signbit(out), np.signbit(want))


@pytest.mark.parametrize("bad", [np.complex128(1 + 1j), np.complex64(1), 1j, "1", None, [1.0],
                                 (1.0,), np.int64(1), np.float32(1), np.bool_(True),
                                 Fraction(1, 2), 10**400, np.array(1.0)],
                         ids=repr)
def test_every_other_item_is_left_to_numpy(bad):
    """An item that is not a float (or float subclass), int or bool -- numpy scalars other than
    float64, complex of any kind, strings, nested sequences, 0-d arrays, an int beyond float
    range -- gives -1 without a warning or a pending exception, in any of the five places."""
    pack = _pack()
    for place in range(5):
        vectors = [[0.5] * 3] + [[0.25] * 4 for _ in range(4)]
        vectors[place][1] = bad
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert pack(*vectors, np.empty(19)) == -1
        assert pack([0.5] * 3, [0.25] * 4, [0.5] * 4, None, None, np.empty(11)) > 0


def test_wrong_kinds_and_lengths_give_minus_one():
    pack = _pack()
    v, b = [1.0, 2.0], [0.0, 1.0, 2.0]

    class Sub(list):
        pass

    for args in ((np.array(v), b, b, None, None, 8), (v, np.array(b), b, None, None, 8),
                 (v, b, Sub(b), None, None, 8), (v, b, b[:2], None, None, 7),
                 (v, b, b, b[:2], None, 10), (v, b, b, None, b + [0], 12),
                 (v, b, b, None, None, 9), (v, b, b, b, None, 8), (v, b, b, 1.0, None, 11)):
        assert pack(*args[:5], np.empty(args[5])) == -1


def test_solver_and_public_lists_equal_arrays_and_keep_their_messages():
    """Lists of np.float64 (``list(x)``), of Python floats and of numpy ints (the per-vector
    path) give the answers of the arrays; NaN, a crossed bound, a wrong length and a numpy
    complex scalar are named as for arrays."""
    n = 40
    v, u0 = np.ascontiguousarray(F18.v[:, n]), (LO + HI) / 2
    W = np.array([0, 1, -1, 0, 0, 0, 0, 1], np.int8)
    for method in ("wls", "sls", "mls"):
        solver, f = compiled.Solver(method, F18.B), getattr(fa, f"{method}_alloc")
        want = solver.solve(v, LO, HI, u0, W)
        for conv in (list, lambda x: x.tolist(), lambda x: tuple(x.astype(np.int64).tolist())
                     if x.dtype == np.int8 else tuple(x.tolist())):
            args = [conv(x) for x in (v, LO, HI, u0, W)]
            np.testing.assert_array_equal(solver.solve(*args).u, want.u)
            np.testing.assert_array_equal(f(F18.B, *args[:3], u0=args[3], W0=args[4]).u, want.u)
        np.testing.assert_array_equal(solver.solve(list(v), list(LO), list(HI), list(u0),
                                                   [np.int64(w) for w in W]).u, want.u)
    solver = compiled.MlsSolver(F18.B)
    lists = [v.tolist(), LO.tolist(), HI.tolist(), u0.tolist(), W.tolist()]
    nan = [np.nan, *lists[0][1:]]
    with pytest.raises(InvalidValueError, match="v contains NaN or inf"):
        solver.solve(nan, *lists[1:])
    with pytest.raises(InvalidValueError, match="umin > umax"):
        solver.solve(lists[0], lists[2], lists[1])
    with pytest.raises(DimensionError, match="u0 must have length 8"):
        solver.solve(*lists[:3], lists[3][:-1], lists[4])
    with pytest.raises(ArgumentTypeError, match="u0 must be real"):
        solver.solve(*lists[:3], [np.complex128(x) for x in lists[3]], lists[4])


def test_solve_next_takes_lists_as_arrays():
    """``solve_next`` with lists or tuples (packed) follows the same hot-started iterates as
    with arrays over a stretch of the F-18 trajectory; a wrong length is named."""
    a, b = compiled.SlsSolver(F18.B), compiled.SlsSolver(F18.B)
    for n in range(20, 60):
        v = np.ascontiguousarray(F18.v[:, n])
        want = a.solve_next(v, LO, HI)
        got = b.solve_next(list(v), tuple(LO.tolist()), HI.tolist())
        np.testing.assert_array_equal(got.u, want.u)
        np.testing.assert_array_equal(got.W, want.W)
        assert got.iterations == want.iterations
    with pytest.raises(DimensionError, match="v must have length 3, got 4"):
        b.solve_next([0.0] * 4, LO.tolist(), HI.tolist())
    with pytest.raises(DimensionError, match="umax"):
        b.solve_next([0.0] * 3, LO.tolist(), HI.tolist()[:-1])
