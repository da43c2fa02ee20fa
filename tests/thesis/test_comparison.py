"""The F-18 comparison of §8.5 (Tables 8.2-8.4): structure, cross-checks between rows, and the
rows' solvers (Alg. 8.2 as printed, Lötstedt's MLS, the LSQLIN row) against independent
references."""

import numpy as np
import pytest

from flightopt.allocation import AllocationProblem, allocate, mls_lotstedt_alloc, sls_alloc
from flightopt.allocation import comparison as cmp
from flightopt.allocation.reference import reference_sls
from flightopt.exceptions import InvalidValueError
from flightopt.thesis import _REGISTRY, items

COLUMNS = {"mean_time_us", "max_time_us", "mean_err", "max_err", "mean_sat", "mean_iter"}


@pytest.fixture(scope="module")
def table(f18_comparison):
    return f18_comparison


def test_table_has_every_case_method_and_column(table):
    d = table.as_dict()
    assert list(d) == ["case1", "case2", "case3"] == list(cmp.F18_CASES)
    for case, rows in d.items():
        expected = [m for m in cmp.F18_METHODS if m not in cmp.F18_SKIP.get(case, ())]
        assert list(rows) == expected
        for r in rows.values():
            assert set(r) == COLUMNS
            assert 0 < r["mean_time_us"] <= r["max_time_us"]
            assert 0 <= r["mean_err"] <= r["max_err"]


def test_rows_agree_with_independent_checks(table):
    d = table.as_dict()
    # Table 8.4 (the infeasible trajectory) has no LSQLIN row.
    assert list(d["case3"]) == ["SLS", "MLS", "WLS", "WLS2", "CGI", "FXP"]
    for case in ("case1", "case2"):
        # The QP row (LSQLIN) solves the sequential problem (8.1), as SLS and MLS do.
        sls, qp = table.traces[case]["SLS"], table.traces[case]["QP"]
        np.testing.assert_allclose(qp.u, sls.u, atol=1e-7)
        assert d[case]["QP"]["mean_iter"] is None
    for rows in d.values():
        assert rows["FXP"]["mean_iter"] == 50
        assert rows["WLS2"]["mean_iter"] <= 2
        # SLS and MLS solve the same sequential problem (8.1).
        assert rows["SLS"]["mean_err"] == pytest.approx(rows["MLS"]["mean_err"], abs=1e-9)
    # Cases 1 and 2 are feasible trajectories (T1): SLS/MLS attain every sample.
    for case in ("case1", "case2"):
        assert d[case]["SLS"]["max_err"] < 1e-12
        assert d[case]["MLS"]["max_err"] < 1e-12
    # The rate-limited case cannot be attained.
    assert d["case3"]["SLS"]["max_err"] > 1e-3


def test_errors_are_recomputed_from_the_trajectory(table):
    from flightopt.data import load_f18

    B = load_f18().B
    for case, traces in table.traces.items():
        for label, tr in traces.items():
            err = np.linalg.norm(B @ tr.u - table.v, axis=0)
            assert table.rows[case][label].mean_err == pytest.approx(err.mean(), abs=1e-15)
            sat = np.count_nonzero(tr.W, axis=0).mean()
            assert table.rows[case][label].mean_sat == pytest.approx(sat)
            if label != "WLS2":  # every other row converges: its working set is its saturation
                np.testing.assert_array_equal(tr.W != 0, tr.saturation != 0)


def test_markdown_renders_three_tables(table):
    text = cmp.comparison_markdown(table)
    assert text.count("| method |") == 3
    assert sum(line.startswith("| QP |") for line in text.splitlines()) == 2
    assert cmp.comparison_markdown(table.as_dict()) == text
    items()
    assert _REGISTRY["table8"].render(table.as_dict()) == text


_B = [[2.0, 1.0]]


@pytest.mark.parametrize("prefix", ["toy", "ex75"])
def test_lotstedt_mls_matches_qcat_on_the_toy_problems(refdata, prefix):
    ref = np.load(refdata / "data" / "qcat" / "qcat_reference_visible.npz")
    lo, hi = ref[f"{prefix}_umin"].ravel(), ref[f"{prefix}_umax"].ravel()
    r = mls_lotstedt_alloc(_B, [3.5], lo, hi)
    np.testing.assert_allclose(r.u, ref[f"{prefix}_mls_u"].ravel(), atol=1e-12)
    assert r.iterations == int(ref[f"{prefix}_mls_iter"].item()) == 3
    assert sum(r.info["phase_iterations"]) == r.iterations


def _random_problem(rng, infeasible):
    k, m = 3, 6
    B = rng.standard_normal((k, m))
    lo, hi = -rng.uniform(0.2, 1.0, m), rng.uniform(0.2, 1.0, m)
    u = rng.uniform(lo, hi)
    v = B @ u * (4.0 if infeasible else 1.0)
    return B, v, lo, hi, np.diag(rng.uniform(0.5, 3.0, m)), rng.uniform(lo, hi) * 0.3


@pytest.mark.parametrize("seed", range(12))
def test_lotstedt_mls_solves_the_sequential_problem(seed):
    rng = np.random.default_rng(seed)
    B, v, lo, hi, Wu, ud = _random_problem(rng, infeasible=seed % 2 == 1)
    ref = reference_sls(AllocationProblem(B, v, lo, hi, Wu=Wu, ud=ud)).u
    r = mls_lotstedt_alloc(B, v, lo, hi, Wu=Wu, ud=ud)
    assert r.optimal
    assert np.all((r.u >= lo) & (r.u <= hi))
    np.testing.assert_allclose(r.u, ref, atol=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_alg82_as_printed_stops_after_phase_1_when_infeasible(seed):
    rng = np.random.default_rng(seed)
    B, v, lo, hi, Wu, ud = _random_problem(rng, infeasible=True)
    p = AllocationProblem(B, v, lo, hi, Wu=Wu, ud=ud)
    for r in (allocate(p, "sls-alg8.2"), mls_lotstedt_alloc(B, v, lo, hi, Wu=Wu, ud=ud,
                                                           stop_if_infeasible=True)):
        assert r.info["phase_iterations"][1] == 0
        # phase 1 alone still minimises ||B u - v|| over the box
        err = np.linalg.norm(B @ r.u - v)
        assert err == pytest.approx(np.linalg.norm(B @ reference_sls(p).u - v), abs=1e-7)


@pytest.mark.parametrize("seed", range(6))
def test_alg82_as_printed_equals_sls_on_attained_demands(seed):
    rng = np.random.default_rng(seed)
    B, v, lo, hi, Wu, ud = _random_problem(rng, infeasible=False)
    r = allocate(AllocationProblem(B, v, lo, hi, Wu=Wu, ud=ud), "sls-alg8.2")
    np.testing.assert_allclose(r.u, sls_alloc(B, v, lo, hi, Wu=Wu, ud=ud).u, atol=1e-9)
    assert r.info["phase_iterations"][1] >= 0


def test_lotstedt_mls_needs_a_diagonal_wu():
    with pytest.raises(InvalidValueError, match="diagonal Wu"):
        mls_lotstedt_alloc(_B, [1.0], [-1.0, -1.0], [1.0, 1.0], Wu=[[1.0, 0.5], [0.5, 1.0]])
