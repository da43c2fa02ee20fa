"""The conventions every command shares: --version, -h, exit 2 with one line on stderr for user
errors (found before any work), --json with a schema field, tables that fit 80 columns."""

import json
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_version_matches_pyproject(cli):
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    code, out, err = cli("--version")
    assert code == 0 and out.strip() == f"flightopt {version}" and not err


@pytest.mark.parametrize("args", [["-h"], ["verify", "-h"], ["crossval", "--help"]])
def test_short_and_long_help(cli, args):
    code, out, _ = cli(*args)
    assert code == 0 and "Usage: flightopt" in out


@pytest.mark.parametrize("args, needle", [
    (["crossval", "--engine", "fortran"], "--engine 'fortran'"),
    (["crossval", "--backend", "gurobi"], "--backend 'gurobi'"),
    (["crossval", "--random", "x"], "--random"),
    (["crossval", "--random", "-3"], "--random -3"),
    (["crossval", "--bogus"], "--bogus"),
    (["verify", "--seed", "-1"], "--seed -1"),
    (["verify", "no/such/folder"], "no such file"),
    (["reproduce", "ex99"], "unknown thesis item 'ex99'"),
    (["simulate", "fig99"], "simulate: error: unknown scenario 'fig99'"),
    (["simulate", "fig11.3", "--plot", "a.pdf"], "must end in .png"),
    (["simulate", "fig11.3", "--json", "no/such/dir/x.json"], "does not exist"),
    (["nosuchcommand"], "nosuchcommand"),
])
def test_usage_errors_are_one_line_and_exit_2(cli, args, needle):
    code, out, err = cli(*args)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and needle in err, err
    assert "Traceback" not in err + out


def test_claim_file_must_be_python(cli, tmp_path):
    txt = tmp_path / "claims.txt"
    txt.write_text("not a claim module")
    code, _, err = cli("verify", txt)
    assert code == 2 and "claims.txt" in err and len(err.splitlines()) == 1


def test_unwritable_outputs_refused_before_any_work(cli, tmp_path):
    """A module that leaves a mark when imported proves nothing ran before the refusal."""
    mark = tmp_path / "imported"
    (tmp_path / "c.py").write_text(f"open({str(mark)!r}, 'w').close()\nCLAIMS = []\n")
    for option, target in (("--json", tmp_path / "no" / "r.json"), ("--report", tmp_path)):
        code, _, err = cli("verify", tmp_path / "c.py", option, target)
        assert code == 2 and option in err and len(err.splitlines()) == 1
    assert not mark.exists()
    code, _, err = cli("crossval", "--json", tmp_path / "missing" / "x.json")
    assert code == 2 and "does not exist" in err


def test_verify_list_and_k(cli, claim_dir):
    code, out, _ = cli("verify", claim_dir, "--list")
    assert code == 0
    assert sorted(out.splitlines()) == ["Cubic: u = -x is stable | claims/stable_cubic.py | certified",
                                        "x^2 - 1 is positive (false) | claims/parabola.py | falsified"]
    # case-insensitive, name or module stem, repeatable and OR'd
    code, out, _ = cli("verify", claim_dir, "--list", "-k", "CUBIC")
    assert code == 0 and out.splitlines() == ["Cubic: u = -x is stable | claims/stable_cubic.py | certified"]
    code, out, _ = cli("verify", claim_dir, "--list", "-k", "parab", "-k", "stable_c")
    assert code == 0 and len(out.splitlines()) == 2
    code, _, err = cli("verify", claim_dir, "-k", "nothing-like-this")
    assert code == 2 and "no claim matches" in err


def test_verify_k_runs_only_the_selection_and_json_to_stdout(cli, claim_dir):
    code, out, err = cli("verify", claim_dir, "-k", "parabola", "--json", "-")
    assert code == 0
    data = json.loads(out)  # stdout holds only the JSON; the table went to stderr
    assert data["schema"] == 1 and data["command"] == "verify"
    assert [c["name"] for c in data["claims"]] == ["x^2 - 1 is positive (false)"]
    assert data["claims"][0]["evidence"] == "falsified" and data["passed"] is True
    assert "1/1 claims" in err


def test_verify_table_fits_80_columns(cli, claim_dir, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    code, out, _ = cli("verify", claim_dir)
    assert code == 0 and "2/2 claims met" in out
    assert max(len(line) for line in out.splitlines()) <= 80 and "…" not in out
    rows = [line for line in out.splitlines() if line.startswith(" yes ")]
    assert len(rows) == 2  # one line per short claim


def test_verify_runs_the_packaged_suite_from_anywhere(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no ./verification here
    code, out, _ = cli("verify", "--list", "-k", "ch3_ex3_1")
    assert code == 0
    lines = out.splitlines()
    assert lines and all(line.count(" | ") == 2 and "| verification/ch3_ex3_1.py |" in line
                         for line in lines)


def test_crossval_json_and_80_column_table(cli, tmp_path, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    target = tmp_path / "cv.json"
    code, out, _ = cli("crossval", "--random", "3", "--no-data", "--backend", "daqp",
                       "--json", target)
    assert code == 0 and "PASS" in out
    assert max(len(line) for line in out.splitlines()) <= 80 and "…" not in out
    data = json.loads(target.read_text())
    assert data["schema"] == 1 and data["passed"] is True
    assert {r["backend"] for r in data["rows"]} == {"daqp"}
    for r in data["rows"]:  # the printed numbers are the JSON's, rounded, not cut
        assert f"{r['max_du']:.1e}" in out


def test_reproduce_json_has_schema(cli):
    code, out, _ = cli("reproduce", "ex8.1", "--json")
    data = json.loads(out)
    assert code == 0 and data["schema"] == 1 and data["item"] == "ex8.1"
    assert data["u"] == pytest.approx([1.0, 1.5])  # thesis Ex. 8.1


def test_verify_markdown_report_states_claims_in_symbols(cli, claim_dir, tmp_path):
    report = tmp_path / "r.md"
    code, _, _ = cli("verify", claim_dir, "--report", report)
    text = report.read_text(encoding="utf-8")
    assert code == 0 and "- statement: x² − 1 < 0" in text
    assert "sq(" not in text and "@1=" not in text


def _develop_table():
    text = (Path(__file__).resolve().parents[2] / "docs" / "develop.md").read_text("utf-8")
    section = text.split("## Command line", 1)[1].split("\n## ", 1)[0]
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in section.splitlines()
            if line.startswith("| ") and not line.startswith("| command")]
    return {name: r for r in rows for name in r[0].split(", ")}


def test_docs_table_binds_every_command():
    import typer

    from flightopt.cli import app

    commands = typer.main.get_command(app).commands
    table = _develop_table()
    assert set(commands) <= set(table), set(commands) - set(table)
    for name, (_, json_col, report_col, out_col, other, _) in table.items():
        if name not in commands:
            continue
        opts = {o for p in commands[name].params for o in p.opts}
        for option, column in (("--json", json_col), ("--report", report_col), ("--out", out_col)):
            assert (option in opts) == (column != "–"), (name, option)
        for option in re.findall(r"`(-[-\w]+)", other):
            assert option in opts, (name, option)


def test_bench_json_holds_each_benchmarks_tables(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli("bench", "--quick")
    assert code == 2 and err.count("\n") == 1 and "benchmarks/ folder" in err
    (tmp_path / "benchmarks").mkdir()
    (tmp_path / "benchmarks" / "bench_toy.py").write_text(
        "def run(quick=True):\n"
        "    return '## toy\\n\\n| solver | median µs | ratio to daqp |\\n|---|---:|---:|\\n"
        "| wls | 1.2 | 3.5x |\\n'\n")
    (tmp_path / "benchmarks" / "bench_broken.py").write_text("def run(quick=True):\n    1 / 0\n")
    code, _, err = cli("bench", "--json", tmp_path / "no" / "b.json")
    assert code == 2 and "does not exist" in err
    code, _, _ = cli("bench", "--quick", "--json", tmp_path / "b.json")
    data = json.loads((tmp_path / "b.json").read_text())
    assert code == 1 and data["schema"] >= 1 and data["command"] == "bench"  # one benchmark raised
    assert not data["passed"] and data["settings"]["mode"] == "quick"
    by_name = {b["name"]: b for b in data["benchmarks"]}
    assert not by_name["broken"]["passed"] and "ZeroDivisionError" in by_name["broken"]["markdown"]
    assert by_name["toy"]["tables"] == [{"title": "toy", "header": ["solver", "median µs",
                                                                    "ratio to daqp"],
                                         "rows": [["wls", "1.2", "3.5x"]]}]
