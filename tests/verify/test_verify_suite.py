"""The claim suite: discovery, negative claims, reports and the ``flightopt verify`` command."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from flightopt.cli import app
from flightopt.verify.suite import discover, load_claims, run_suite

ROOT = Path(__file__).resolve().parents[2]
SUITE = ROOT / "verification"

GOOD = '''
import casadi as ca
from flightopt.verify import ControlAffineSystem, LyapunovClaim
x = ca.SX.sym("x")
CLAIMS = [LyapunovClaim("tmp: stable", ControlAffineSystem(x, -x**3, ca.SX(1)), -x,
                        0.5 * x**2, [(-5.0, 5.0)], expect="certified")]
'''
FALSE = '''
import casadi as ca
from flightopt.verify import SignClaim
x = ca.SX.sym("x")
CLAIMS = [SignClaim("tmp: false", x**2 - 1, x, [(-2.0, 2.0)], definite=False,
                    expect="{expect}")]
'''


def test_negative_claims_are_all_falsified():
    """Every deliberately false claim of verification/negative/ must be falsified."""
    suite = run_suite([SUITE / "negative"])
    assert not suite.errors
    assert len(suite.entries) >= 8
    for e in suite.entries:
        r = e.result
        assert r.expect == "falsified"
        assert r.evidence == "falsified", f"negative claim passed: {r.name}"
        assert r.counterexample, r.name
    assert suite.passed


# modules whose certification takes more than ~5 s alone (docs/develop.md, the slow policy)
_SLOW_MODULES = {"ch4_cor4_3.py", "ch4_cor4_4.py", "ch4_ex4_1_5.py", "ch4_ex4_2_4.py", "ch4_thm4_2.py"}


@pytest.mark.parametrize("module", [
    pytest.param(name, marks=pytest.mark.slow) if name in _SLOW_MODULES else name
    for name in sorted(p.name for p in SUITE.glob("ch[34]_*.py"))])
def test_engine_suite_modules_meet_their_expectations(module):
    suite = run_suite([SUITE / module])
    assert not suite.errors
    failed = [(e.result.name, e.result.grade, e.result.details) for e in suite.entries
              if not e.passed()]
    assert not failed


def test_discovery_skips_helpers_and_finds_nested_modules(tmp_path):
    (tmp_path / "negative").mkdir()
    (tmp_path / "_helper.py").write_text("X = 1\n")
    (tmp_path / "a.py").write_text(GOOD)
    (tmp_path / "negative" / "b.py").write_text(FALSE.format(expect="falsified"))
    found = [p.relative_to(tmp_path).as_posix() for p in discover([tmp_path])]
    assert found == ["a.py", "negative/b.py"]


def test_negative_folder_rejects_claims_expected_to_hold(tmp_path):
    (tmp_path / "negative").mkdir()
    bad = tmp_path / "negative" / "b.py"
    bad.write_text(FALSE.format(expect="certified"))
    with pytest.raises(ValueError, match="must expect 'falsified'"):
        load_claims(bad)
    suite = run_suite([tmp_path])
    assert suite.errors and not suite.passed


def test_broken_module_is_reported_not_fatal(tmp_path):
    (tmp_path / "broken.py").write_text("raise RuntimeError('boom')\n")
    (tmp_path / "good.py").write_text(GOOD)
    suite = run_suite([tmp_path])
    assert len(suite.entries) == 1 and suite.entries[0].passed()
    assert any("boom" in m for _, m in suite.errors)
    assert not suite.passed


def test_cli_exit_codes_and_reports(tmp_path):
    runner = CliRunner()
    (tmp_path / "good.py").write_text(GOOD)
    (tmp_path / "neg.py").write_text(FALSE.format(expect="falsified"))
    report, out = tmp_path / "r.md", tmp_path / "r.json"
    res = runner.invoke(app, ["verify", str(tmp_path), "--report", str(report), "--json",
                              str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["passed"] and {c["evidence"] for c in data["claims"]} == {"certified", "falsified"}
    text = report.read_text()
    assert "casadi" in text and "## Environment" in text and "tmp: stable" in text
    # a false claim expected to hold makes the command fail
    (tmp_path / "wrong.py").write_text(FALSE.format(expect="certified").replace("tmp: false",
                                                                                 "tmp: wrong"))
    res = runner.invoke(app, ["verify", str(tmp_path)])
    assert res.exit_code == 1
    # without certification a certified expectation is judged by the verdict only
    res = runner.invoke(app, ["verify", str(tmp_path / "good.py"), "--no-certify"])
    assert res.exit_code == 0
    res = runner.invoke(app, ["verify", str(tmp_path / "missing")])
    assert res.exit_code == 2
