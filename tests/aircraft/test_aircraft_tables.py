"""The ragged table interpolator against the raw table rows and an independent reference."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flightopt.aircraft.tables import TABLE_NAMES, table, table_dim
from flightopt.exceptions import ArgumentTypeError, DimensionError, InvalidValueError


@pytest.fixture(scope="module")
def raw(refdata):
    out = {}
    for fname in ("aerodata.npz", "engine.npz"):
        with np.load(refdata / "admire" / fname) as z:
            out.update({k[:-5]: z[k] for k in z.files if k.endswith(".rows")})
    return out


def reference(rows, x):
    """Independent recursive evaluation of SPEC §2 directly on the sorted table rows."""
    d = rows.shape[1] - 1

    def rec(sub, k):
        if k == d:
            return sub[0, d]
        bps = np.unique(sub[:, k])
        if bps.size == 1 or x[k] <= bps[0]:
            return rec(sub[sub[:, k] == bps[0]], k + 1)
        if x[k] >= bps[-1]:
            return rec(sub[sub[:, k] == bps[-1]], k + 1)
        j = np.searchsorted(bps, x[k], side="right") - 1
        f0 = rec(sub[sub[:, k] == bps[j]], k + 1)
        f1 = rec(sub[sub[:, k] == bps[j + 1]], k + 1)
        return f0 + (x[k] - bps[j]) * (f1 - f0) / (bps[j + 1] - bps[j])

    return rec(rows, 0)


def test_all_tables_present(raw):
    assert set(TABLE_NAMES) == set(raw)
    assert len(TABLE_NAMES) == 198


def test_every_tabulated_value_is_reproduced_at_its_breakpoints(raw):
    for name, rows in raw.items():
        d = rows.shape[1] - 1
        assert table_dim(name) == d
        got = table(name, *[rows[:, i] for i in range(d)])
        np.testing.assert_array_equal(got, rows[:, d], err_msg=name)


@pytest.mark.parametrize("name", ["cndnh", "crmdeb", "cymdleb", "cpmcaidn", "thrust01", "ctal"])
def test_random_points_match_independent_reference(raw, name):
    rows = raw[name]
    d = rows.shape[1] - 1
    rng = np.random.default_rng(7)
    lo, hi = rows[:, :d].min(0), rows[:, :d].max(0)
    span = hi - lo
    pts = rng.uniform(lo - 0.2 * span, hi + 0.2 * span, size=(40, d))
    got = table(name, *pts.T)
    want = [reference(rows, p) for p in pts]
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)


@settings(max_examples=40, deadline=None)
@given(alpha=st.floats(-40, 100), mach=st.floats(-0.5, 3.0))
def test_ragged_3d_table_matches_reference(raw, alpha, mach):
    for dn in (-55.0, -3.0, 0.0, 20.0):
        x = np.array([alpha, dn, mach])
        assert table("cndnh", *x) == pytest.approx(reference(raw["cndnh"], x), abs=1e-14)


def test_clamping_uses_end_blocks_without_extrapolation(raw):
    rows = raw["ctal"]  # 1-D: alpha -> value
    assert table("ctal", rows[0, 0] - 50.0) == rows[0, 1]
    assert table("ctal", rows[-1, 0] + 50.0) == rows[-1, 1]
    mid = 0.5 * (rows[0, 0] + rows[1, 0])
    assert table("ctal", mid) == pytest.approx(0.5 * (rows[0, 1] + rows[1, 1]), abs=1e-15)


def test_one_dimensional_tables_agree_with_numpy_interp(raw):
    for name, rows in raw.items():
        if rows.shape[1] != 2:
            continue
        x = np.linspace(rows[0, 0] - 5, rows[-1, 0] + 5, 97)
        np.testing.assert_allclose(table(name, x), np.interp(x, rows[:, 0], rows[:, 1]),
                                   rtol=1e-13, atol=1e-15, err_msg=name)


def test_broadcasting_shape():
    out = table("cnmdea", 0.6, np.zeros((3, 1)), np.linspace(0, 10, 4))
    assert out.shape == (3, 4)
    for i, j in itertools.product(range(3), range(4)):
        assert out[i, j] == table("cnmdea", 0.6, 0.0, np.linspace(0, 10, 4)[j])


def test_bad_arguments():
    with pytest.raises(ArgumentTypeError, match="unknown table"):
        table("nosuch", 1.0)
    with pytest.raises(DimensionError, match="3 axes"):
        table("cndnh", 1.0, 2.0)
    with pytest.raises(InvalidValueError, match="NaN"):
        table("ctal", np.nan)
