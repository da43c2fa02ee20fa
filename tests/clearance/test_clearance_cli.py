"""``flightopt clearance`` usage errors: exit 2 with one line on stderr, before any work."""

import pytest
from typer.testing import CliRunner

from flightopt.cli import app

STUDY = "tests/clearance/data/small.toml"


@pytest.mark.parametrize("args, match", [
    ([], "exactly one"),
    ([STUDY, "--quick"], "exactly one"),
    ([STUDY, "--workers", "2", "--address", "tcp://127.0.0.1:1"], "mutually exclusive"),
    ([STUDY, "--workers", "0"], ">= 1"),
    (["no-such-study.toml"], "cannot read"),
])
def test_usage_errors_exit_2(args, match, tmp_path):
    res = CliRunner().invoke(app, ["clearance", *args, "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert match in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_invalid_study_and_busy_out_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('evaluation = "airframe"\n[envelope]\nmach = [2.0]\naltitude = [1000.0]\n')
    res = CliRunner().invoke(app, ["clearance", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "outside ADMIRE's envelope" in res.stderr
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    res = CliRunner().invoke(app, ["clearance", STUDY, "--out", str(busy)])
    assert res.exit_code == 2 and "not empty" in res.stderr
    res = CliRunner().invoke(app, ["clearance", STUDY, "--out", str(tmp_path / "o"), "--json",
                                   str(tmp_path / "missing" / "x.json")])
    assert res.exit_code == 2 and "does not exist" in res.stderr
