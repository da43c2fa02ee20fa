"""The fixed-seed slice of the fuzz campaign (issue 14, goal 5): every family through WLS, SLS
and MLS in both engines and the function/Solver/batch entry points, judged against BVLS, DAQP
and ProxSuite on the normalised problem."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from flightopt.allocation import fuzz
from flightopt.allocation.reference import reference_sls
from flightopt.cli import app


@pytest.mark.slow
def test_fixed_seed_slice_has_no_failure():
    res = fuzz.run_campaign(2 * len(fuzz.FAMILIES), seed=2026)
    assert res.failures == 0, res.markdown()
    families = {key[0] for key in res.counts}
    assert families == set(fuzz.FAMILIES)
    assert {key[3] for key in res.counts} == {"function", "solver", "batch", "trajectory"}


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
    out = tmp_path / "f.json"
    ok = runner.invoke(app, ["fuzz", "--n", "2", "--method", "wls", "--engine", "numpy",
                             "--json", str(out), "--report", str(tmp_path / "f.md")])
    assert ok.exit_code == 0, ok.output
    data = json.loads(out.read_text())
    assert data["schema"] == 1 and data["failures"] == 0 and data["table"]
    assert "Fuzz campaign" in (tmp_path / "f.md").read_text()
