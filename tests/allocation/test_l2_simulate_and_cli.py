"""Trajectories, data sets, cross-validation and the CLI around the l2 core."""

import json
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from flightopt.allocation import rate_limited_bounds, simulate_allocation, sls_alloc
from flightopt.allocation.crossval import run_crossval
from flightopt.allocation.reference import reference_wls
from flightopt.cli import app
from flightopt.data import load_admire, load_f18, qcat_license
from flightopt.exceptions import InvalidValueError, MissingDependencyError


def test_data_sets_match_shared_copy(refdata):
    for loader, fname in ((load_f18, "f18data.npz"), (load_admire, "admiredata.npz")):
        d = loader()
        z = np.load(refdata / "data/qcat" / fname)
        np.testing.assert_array_equal(d.B, z["B"])
        np.testing.assert_array_equal(d.v, z["v"])
        np.testing.assert_array_equal(d.plim, z["plim"])
    assert load_f18().T == {"T1": 0.25, "T2": 0.04}
    assert "Härkegård" in qcat_license() or "Harkegard" in qcat_license() or "Ola" in qcat_license()


def test_trajectory_respects_rate_and_position_limits():
    d = load_f18()
    tr = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T2"], method="sls")
    u = np.column_stack([tr.u_init, tr.u])
    assert np.all(tr.u >= d.plim[:, :1]) and np.all(tr.u <= d.plim[:, 1:])
    rate = np.diff(u, axis=1) / d.T["T2"]
    assert np.all(rate >= d.rlim[:, :1] - 1e-9) and np.all(rate <= d.rlim[:, 1:] + 1e-9)
    # the box at each sample is eq. (7.7) around the previous solution
    for n in (1, 40, 84):
        lo, hi = rate_limited_bounds(d.plim[:, 0], d.plim[:, 1], tr.u[:, n - 1], d.rlim[:, 0],
                                     d.rlim[:, 1], d.T["T2"])
        np.testing.assert_array_equal(tr.umin[:, n], lo)
        np.testing.assert_array_equal(tr.umax[:, n], hi)
    # saturation codes agree with where u sits
    at_rate = np.abs(tr.saturation) == 2
    assert at_rate.any()
    assert np.all((tr.u == tr.umax)[tr.saturation == 2]) and np.all((tr.u == tr.umin)[tr.saturation == -2])
    assert np.all((tr.u == d.plim[:, 1:])[tr.saturation == 1] if (tr.saturation == 1).any() else True)
    s = tr.summary()
    assert s["max_err"] == pytest.approx(tr.err.max()) and s["max_iter"] == tr.iterations.max()


def test_default_u_init_is_first_sample_against_position_limits():
    d = load_f18()
    tr = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T1"], method="sls")
    first = sls_alloc(d.B, d.v[:, 0], d.plim[:, 0], d.plim[:, 1])
    np.testing.assert_array_equal(tr.u_init, first.u)


def test_cold_and_hot_start_agree_on_the_optimum():
    d = load_f18()
    hot = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T1"], method="wls")
    cold = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T1"], method="wls", hot_start=False)
    np.testing.assert_allclose(hot.u, cold.u, atol=1e-9)
    assert hot.iterations.mean() < cold.iterations.mean()


def test_simulate_bad_input():
    d = load_f18()
    with pytest.raises(InvalidValueError, match="T .* is required with rlim"):
        simulate_allocation(d.B, d.v, d.plim, d.rlim)
    with pytest.raises(ValueError, match="v must have shape"):
        simulate_allocation(d.B, d.v.T, d.plim)
    with pytest.raises(ValueError, match="plim must have shape"):
        simulate_allocation(d.B, d.v, d.plim.T)


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_crossval_small_run_passes(engine):
    rep = run_crossval(random=10, seed=3, data=False, backends=["daqp", "bvls", "cvxpy"],
                       engine=engine)
    assert rep.passed and rep.rows
    assert {r.backend for r in rep.rows} == {"daqp", "bvls", "cvxpy"}
    md = rep.to_markdown()
    assert "| wls | daqp |" in md and "Versions:" in md and f"engine = {engine}" in md
    with pytest.raises(InvalidValueError, match="engine"):
        run_crossval(random=1, data=False, backends=["daqp"], engine="fortran")


def test_missing_backend_names_the_extra(monkeypatch):
    import importlib.util

    from flightopt.allocation import AllocationProblem

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "osqp" else real(name, *a))
    with pytest.raises(MissingDependencyError, match=r"flightopt\[crossval\]"):
        reference_wls(AllocationProblem([[1.0]], [0.0], [-1], [1]), 1.0, "osqp")


def test_cli_reproduce_ex81_json():
    res = CliRunner().invoke(app, ["reproduce", "ex8.1", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["iterates"][0] == [0.7, 1.7]
    np.testing.assert_allclose(data["u"], [1.0, 1.5])
    assert data["multipliers"][0] == pytest.approx(2.0)
    assert data["iterations"] == len(data["iterates"]) - 1


def test_python_dash_m_runs_the_cli():
    out = subprocess.run([sys.executable, "-m", "flightopt", "reproduce", "ex8.1", "--json"],
                         capture_output=True, text=True, check=True).stdout
    np.testing.assert_allclose(json.loads(out)["u"], [1.0, 1.5])


def test_cli_reproduce_unknown_item():
    res = CliRunner().invoke(app, ["reproduce", "no-such-item"])
    assert res.exit_code == 2 and "unknown thesis item" in res.output


def test_cli_f18_traj_summary_consistent():
    res = CliRunner().invoke(app, ["reproduce", "f18-traj", "--json"])
    data = json.loads(res.output)
    d = load_f18()
    for meth in ("sls", "wls", "mls"):
        u = np.array(data[meth]["u"])
        err = np.linalg.norm(d.B @ u - d.v, axis=0)
        assert data[meth]["summary"]["max_err"] == pytest.approx(err.max(), abs=1e-12)
    # the feasible F-18 trajectory is attained exactly by SLS/MLS and to O(1/gamma) by WLS
    assert data["sls"]["summary"]["max_err"] < 1e-12
    np.testing.assert_allclose(data["sls"]["u"], data["mls"]["u"], atol=1e-9)


def test_cli_crossval_command(tmp_path):
    out = tmp_path / "r.md"
    res = CliRunner().invoke(app, ["crossval", "--random", "5", "--no-data", "--backend", "daqp",
                                   "--report", str(out)])
    assert res.exit_code == 0, res.output
    assert "PASS" in res.output and out.read_text().startswith("# flightopt cross-validation")


def test_summary_text_gives_every_entry_with_its_unit():
    d = load_f18()
    tr = simulate_allocation(d.B, d.v[:, :20], d.plim, d.rlim, d.T["T1"])
    lines = tr.summary_text().splitlines()
    assert [line.split()[0] for line in lines] == list(tr.summary())
    assert lines[-1].endswith(" s") and "iterations" in lines[3]
