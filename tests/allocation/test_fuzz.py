"""The fixed-seed slice of the fuzz campaign (issue 14, goal 5): every family through WLS, SLS
and MLS in both engines and the function/Solver/batch entry points, judged against BVLS, DAQP
and ProxSuite on the normalised problem."""

import dataclasses
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from flightopt.allocation import AllocationProblem, allocate, fuzz
from flightopt.allocation.reference import reference_sls
from flightopt.allocation.result import Status
from flightopt.cli import app

VERDICTS = ("problems", "wrong_optimal", "bound_violations", "nan", "unreported_caps",
            "exceptions", "optimal", "inaccurate", "iteration_limit")


@pytest.mark.slow
def test_fixed_seed_slice_has_no_failure():
    # every reference on every problem, and ProxSuite as the tie-breaker only: the same verdicts
    res = fuzz.run_campaign(2 * len(fuzz.FAMILIES), seed=2026, all_references=True)
    assert res.failures == 0, res.markdown()
    families = {key[0] for key in res.counts}
    assert families == set(fuzz.FAMILIES)
    assert {key[3] for key in res.counts} == {"function", "solver", "batch", "trajectory"}
    lazy = fuzz.run_campaign(2 * len(fuzz.FAMILIES), seed=2026)
    assert {k: [c[h] for h in VERDICTS] for k, c in lazy.counts.items()} == \
        {k: [c[h] for h in VERDICTS] for k, c in res.counts.items()}


@pytest.mark.slow
def test_worker_processes_give_the_same_table():
    kw = dict(families=["fcs", "near-singular", "small-cap"], methods=("wls", "mls"))
    one = fuzz.run_campaign(7, seed=3, **kw)
    two = fuzz.run_campaign(7, seed=3, jobs=2, **kw)
    assert two.counts == one.counts and two.worst == one.worst and two.jobs == 2


def test_tie_breaker_is_consulted_on_a_wrong_looking_result():
    # a result reported optimal but off the cheap references needs ProxSuite's word
    case = fuzz.make_case("well-conditioned", 0, 3)
    refs = fuzz.references(case, "sls", None, fuzz.CHEAP_REFERENCES["two-stage"])
    verdict = fuzz._verdict(case, "sls", None, fuzz.wrong_threshold(case.cond), refs)
    good = verdict[0]
    moved = good.copy()
    moved[0] = np.clip(moved[0] + 1e-4, case.umin[0], case.umax[0])
    thr = fuzz.wrong_threshold(case.cond)
    runs = {"sls": [("numpy", "function", (good, Status.OPTIMAL, 3))]}
    assert not fuzz._needs_tiebreak(case, ["sls"], runs, None, thr, refs, verdict)
    runs["sls"].append(("compiled", "function", (moved, Status.OPTIMAL, 3)))
    assert fuzz._needs_tiebreak(case, ["sls"], runs, None, thr, refs, verdict)
    runs["sls"][1] = ("compiled", "function", (moved, Status.INACCURATE, 3))
    assert not fuzz._needs_tiebreak(case, ["sls"], runs, None, thr, refs, verdict)


def test_the_wrongness_measure_sees_a_wrong_answer():
    # a point off the two-stage optimum by 1e-4 in one actuator is wrong; the optimum is not
    case = fuzz.make_case("well-conditioned", 0, 3)
    ref = reference_sls(case.problem, "daqp").u
    assert abs(fuzz.gap(case, "sls", ref, ref, None)) == 0.0
    moved = ref.copy()
    moved[0] = np.clip(moved[0] + 1e-4, case.umin[0], case.umax[0])
    assert fuzz.gap(case, "sls", moved, ref, None) > fuzz.wrong_threshold(case.cond)


def test_cases_are_reproducible():
    a, b = fuzz.make_case("fcs", 5, 17), fuzz.make_case("fcs", 5, 17)
    np.testing.assert_array_equal(a.B, b.B)
    assert a.umin[np.argmax(a.umin == a.umax)] == a.umax[np.argmax(a.umin == a.umax)]


def test_cli_usage_errors_and_json(tmp_path):
    runner = CliRunner()
    bad = runner.invoke(app, ["fuzz", "--family", "nope"])
    assert bad.exit_code == 2 and "unknown" in bad.output
    bad = runner.invoke(app, ["fuzz", "--jobs", "0"])
    assert bad.exit_code == 2 and "--jobs" in bad.output
    out = tmp_path / "f.json"
    ok = runner.invoke(app, ["fuzz", "--n", "2", "--method", "wls", "--engine", "numpy",
                             "--json", str(out), "--report", str(tmp_path / "f.md")])
    assert ok.exit_code == 0, ok.output
    data = json.loads(out.read_text())
    assert data["schema"] == 1 and data["failures"] == 0 and data["table"] and data["jobs"] == 1
    assert "Fuzz campaign" in (tmp_path / "f.md").read_text()


def test_stage_two_references_agree_on_near_singular_b():
    # stage 2 posed with orthonormal equality rows: with the rows Wv B themselves, DAQP failed
    # or disagreed with ProxSuite on about one near-singular problem in eight
    for i in range(24):
        case = fuzz.make_case("near-singular", 11, i)
        if case.cond > 1e8:
            continue
        refs = fuzz.references(case, "sls", None)
        assert set(refs) == {"daqp", "proxqp"}, i
        thr = fuzz.wrong_threshold(case.cond)
        assert abs(fuzz.gap(case, "sls", refs["proxqp"], refs["daqp"], None)) <= thr, i


def test_other_methods_are_run_and_their_failures_counted(monkeypatch):
    # every other registered method runs on each case (direct allocation only with 0 in the
    # box); an exception, a NaN or a u outside the box is a failure
    res = fuzz.run_campaign(len(fuzz.FAMILIES), seed=5, methods=fuzz.OTHER_METHODS)
    assert res.failures == 0, res.markdown()
    assert {key[1] for key in res.counts} == set(fuzz.OTHER_METHODS)
    case = fuzz.make_case("well-conditioned", 0, 1)
    counts, cases = {}, []
    monkeypatch.setattr(fuzz, "solve_other", lambda case, method: 1 / 0)
    fuzz._judge_other(case, "cgi", counts, cases)
    assert counts[("well-conditioned", "cgi", "default", "function")]["exceptions"] == 1
    assert "ZeroDivisionError" in cases[0]["status"]


def test_the_other_methods_of_8_1_are_judged_against_the_references(monkeypatch):
    # qp and mls-lotstedt solve (8.1) and claim optimality by its check: an `optimal` answer
    # off the references is a wrong optimum, as for SLS and MLS
    res = fuzz.run_campaign(8, seed=3, families=["well-conditioned"],
                            methods=fuzz.SEQUENTIAL_OTHERS)
    assert res.failures == 0, res.markdown()
    for m in fuzz.SEQUENTIAL_OTHERS:
        c = res.counts[("well-conditioned", m, "default", "function")]
        assert c["problems"] == 8 and c["wrong_optimal"] == 0 and c["optimal"] == 8
    real = fuzz.solve_other

    def off(case, method):
        r = real(case, method)
        u = np.clip(np.asarray(r.u) * 0.9 + 0.05 * (case.umax - case.umin), case.umin,
                    case.umax)
        return dataclasses.replace(r, u=u)

    monkeypatch.setattr(fuzz, "solve_other", off)
    bad = fuzz.run_campaign(8, seed=3, families=["well-conditioned"], methods=("qp",))
    assert bad.counts[("well-conditioned", "qp", "default", "function")]["wrong_optimal"] > 0


@pytest.mark.parametrize("method", ["dir", "qp"])
def test_direct_and_qp_allocation_in_any_units(method):
    # B ~ 1e22 made HiGHS (direct allocation's LP) and DAQP (the "qp" reference) fail; the
    # same problem with B and v scaled by 1e-21 has the same solution
    case = fuzz.make_case("extreme-scale", 0, 139)
    p = case.problem
    assert np.abs(p.B).max() > 1e20
    big = allocate(p, method)
    small = allocate(AllocationProblem(p.B * 1e-21, p.v * 1e-21, p.umin, p.umax, p.Wv, p.Wu,
                                       p.ud), method)
    assert np.all(big.u >= p.umin) and np.all(big.u <= p.umax)
    np.testing.assert_allclose(big.u, small.u, rtol=0, atol=1e-7 * np.max(p.umax - p.umin))
