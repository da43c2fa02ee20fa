"""The HTML report: built from the commands' JSON, offline, readable formulas, and checked in a
real browser (headless Chromium through the DevTools protocol)."""

import json
import operator
import re
import xml.etree.ElementTree as ET

import casadi as ca
import numpy as np
import pytest
from _chromium import INSTALL_HINT, check_page, chromium_binary, is_blank

from flightopt.report import build_report
from flightopt.report.formula import parse, simplify, statement_mathml, statement_text

FIGS = ["allocation-trajectory", "attainable-set"]


@pytest.fixture(scope="module")
def report(results, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    index = build_report(out, results, figures=FIGS)
    return index, index.read_text(encoding="utf-8")


def test_sources_shown_or_not_run(report):
    _, html = report
    summary = html.split('<section id="summary">')[1].split("</section>")[0]
    for title in ("Machine-checked claims", "Cross-validation", "Benchmarks", "Fuzzing"):
        assert re.search(rf"{title}</td><td><span class=\"ok\">passed", summary), title
    for title in ("Reproduced thesis results", "Clearance"):
        assert re.search(rf"{title}</td><td><span class=\"none\">not run", summary), title
    assert "broken.json: not readable as JSON" in summary


def test_claims_counterexample_and_unknown_json_as_tables(report):
    _, html = report
    claims = html.split('<section id="verify">')[1].split("</section>")[0]
    assert "2/2</b> claims met" in claims and "Cubic: u = -x is stable" in claims
    assert "counterexample: x1 = " in claims and "interval branch and bound" in claims
    bench = html.split('<section id="bench">')[1].split("</section>")[0]
    assert "<th>ratio to daqp</th>" in bench and "<td>3.4x</td>" in bench and "a made-up CPU" in bench
    fuzz = html.split('<section id="fuzz">')[1].split("</section>")[0]
    # an unknown layout: a list of records becomes one table with a column per key
    assert "<th>worst_residual</th>" in fuzz and ">1.500e-12<" in fuzz
    assert ">made up for the renderer<" in fuzz


def test_stored_flight_is_tabled_and_plotted(report):
    index, html = report
    sim = html.split('<section id="simulate">')[1].split("</section>")[0]
    assert "<td>manoeuvre</td><td>completed</td>" in sim
    assert (index.parent / "assets" / "flight-scenario.png").stat().st_size > 10_000


def test_page_is_offline(report):
    index, html = report
    assert "<script" not in html
    refs = re.findall(r'(?:src|href)="([^"]+)"', html)
    assert refs and all(r.startswith(("#", "assets/")) for r in refs), refs
    for r in refs:
        if r.startswith("assets/"):
            assert (index.parent / r).is_file()


def test_formulas_are_mathml_not_casadi_dumps(report):
    _, html = report
    maths = re.findall(r"<math.*?</math>", html, flags=re.S)
    assert maths
    for m in maths:
        ET.fromstring(m.replace("&#x2062;", "").replace("&#x2061;", ""))  # well-formed
    assert "@1=" not in html and "sq(" not in html


@pytest.mark.parametrize("build", [
    lambda x, y: 0.5 * x**2 + 0.5 * (y + 4 - (0.5 * ca.sqrt(x + 4) + 1) ** 2) ** 2,
    lambda x, y: -(1.2 * (0.6 * 2 * x * (x * ca.sin(x) + y) - ca.cos(x) * y) + 0.5 * (y + 1.2 * x) / (2 - x)),
    lambda x, y: ca.exp(-x) * ca.tanh(y) - 3 * (x - (-2 * (y + x))),
    lambda x, y: 0.5 * (2 * x * (x * x**2 + y)) + x / (y / (x**2 + 1)) - (x**2) ** 2 * 3 * (y * x),
    lambda x, y: ca.if_else(x**2 > 0.2, x * (y + 2) ** 2.5, -y) + ca.fmax(x, y),
])
def test_parsed_expression_evaluates_like_casadi(build):
    """The tree read from CasADi's printed text, and its simplified form (x·x² → x³, numbers
    folded), equal CasADi's own value at random points."""
    x, y = ca.SX.sym("x1"), ca.SX.sym("xb_0")
    expr = build(x, y)
    raw = parse(str(expr))
    short = simplify(raw)
    f = ca.Function("f", [x, y], [expr])
    fns = {"sq": np.square, "sqrt": np.sqrt, "sin": np.sin, "cos": np.cos, "exp": np.exp,
           "tanh": np.tanh, "fmax": np.maximum}

    def ev(n, env):
        if n.kind == "num":
            return float(n.value)
        if n.kind == "var":
            return env[n.value]
        if n.kind == "neg":
            return -ev(n.args[0], env)
        if n.kind == "not":
            return not ev(n.args[0], env)
        if n.kind == "if":
            return ev(n.args[1], env) if ev(n.args[0], env) else ev(n.args[2], env)
        if n.kind == "pow":
            return ev(n.args[0], env) ** float(n.value)
        if n.kind == "call":
            return fns[n.value](*(ev(a, env) for a in n.args))
        a, b = (ev(arg, env) for arg in n.args)
        if n.kind == "cmp":
            return {"<": operator.lt, "<=": operator.le}[n.value](a, b)
        return {"+": operator.add, "-": operator.sub, "*": operator.mul,
                "/": operator.truediv}[n.kind](a, b)

    rng = np.random.default_rng(1)
    for a, b in rng.uniform(0.1, 1.5, (20, 2)) * rng.choice([-1, 1], (20, 2)):
        want = float(f(a, b))
        if not np.isfinite(want):
            continue
        for tree in (raw, short):
            got = ev(tree, {"x1": a, "xb_0": b})
            assert got == pytest.approx(want, rel=1e-6, abs=1e-9)


def test_statement_text_is_short_and_in_the_thesis_symbols():
    x1, x2 = ca.SX.sym("x1"), ca.SX.sym("x2")
    vdot = 0.5 * (2 * x1 * (x1 - x1 * x1**2 + x2))
    assert statement_text(f"{vdot} ≡ {-(x1**2) ** 2}") == "x₁·(x₁ − x₁³ + x₂) ≡ −x₁⁴"
    assert statement_text(f"{2 * x1 * ca.cos(x1)} > 0 for x ≠ 0") == "2x₁·cos(x₁) > 0 for x ≠ 0"
    assert statement_text("gain condition (4.8)") == "gain condition (4.8)"


def test_statement_forms():
    x = ca.SX.sym("theta_tilde")
    html = statement_mathml(f"{ca.sin(x) * x} ≡ {x * ca.sin(x)}")
    assert html.count("<math>") == 2 and "≡" in html and "θ" in html
    assert statement_mathml(f"max ({2 * ca.cos(x)}) over [-20, 20] = 2 ± 1e-06").startswith("max of <math>")
    assert statement_mathml("V > 0 and V̇ < 0 on the box") == "V &gt; 0 and V̇ &lt; 0 on the box"


browser = pytest.mark.skipif(chromium_binary() is None, reason=INSTALL_HINT)


@browser
def test_report_in_headless_chromium(report):
    index, _ = report
    page = check_page(index)
    assert page.errors == [], page.errors
    assert page.n_images == len(FIGS) + 1 and page.broken_images == []  # + the stored flight
    assert all(u.startswith("file://") for u in page.resources), page.resources
    assert not is_blank(page.screenshot)


@browser
def test_browser_check_catches_errors_and_broken_images(tmp_path):
    """The check can fail: a console error and a missing image are both reported; an empty page
    is blank."""
    bad = tmp_path / "bad.html"
    bad.write_text('<!DOCTYPE html><html><body><p>x</p><img src="assets/missing.png">'
                   "<script>console.error('deliberate')</script></body></html>")
    page = check_page(bad)
    assert any("deliberate" in e for e in page.errors)
    assert page.broken_images == ["assets/missing.png"]
    empty = tmp_path / "empty.html"
    empty.write_text("<!DOCTYPE html><html><body></body></html>")
    assert is_blank(check_page(empty).screenshot)


def test_report_command_refuses_before_work_and_writes_with_force(results, tmp_path, capsys):
    from flightopt.cli import main

    def run(*args):
        with pytest.raises(SystemExit) as exc:
            main([str(a) for a in args])
        return exc.value.code, capsys.readouterr()

    taken = tmp_path / "taken"
    taken.mkdir()
    (taken / "keep.txt").write_text("x")
    code, (out, err) = run("report", "--out", taken, "--from", results)
    assert code == 2 and err.count("\n") == 1 and "--force" in err
    code, (_, err) = run("report", "--out", tmp_path / "new", "--from", tmp_path / "missing")
    assert code == 2 and "no such folder" in err and not (tmp_path / "new").exists()
    code, (out, _) = run("report", "--out", taken, "--from", results, "--force", "--no-figures",
                         "--json", tmp_path / "summary.json")
    assert code == 0 and (taken / "index.html").is_file()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["schema"] >= 1 and summary["sources"]["clearance"] == "not run"
    assert summary["problems"] == ["broken.json: not readable as JSON (JSONDecodeError)"]


def test_printed_thesis_numbers_beside_the_recomputed_ones(tmp_path):
    """Examples 7.1-7.6 recomputed by flightopt match every printed number; a wrong value
    (K_P = 15 instead of the printed 14) shows as a difference; items not in the results are
    'not run'."""
    from flightopt import thesis

    res = tmp_path / "res"
    res.mkdir()
    (res / "reproduce.json").write_text(json.dumps({"schema": 1, "command": "reproduce", "items": {
        "examples7": thesis.reproduce("examples7"), "maglev": {"K_P": 15.0, "K_D": 100.0}}}))
    html = build_report(tmp_path / "out", res, figures=()).read_text(encoding="utf-8")
    sec = html.split('<section id="printed">')[1].split("</section>")[0]
    rows = re.findall(r"<tr><td>(\w[\w.-]*)</td><td>([^<]*)</td>.*?</tr>", sec)
    by_item = {}
    for row, (item, _) in zip(re.findall(r"<tr><td>\w.*?</tr>", sec), rows, strict=True):
        by_item.setdefault(item, []).append(row)
    from flightopt.thesis.printed import printed

    wanted = printed("examples7")
    assert len(by_item["examples7"]) == len(wanted) >= 10
    for p, row in zip(wanted, by_item["examples7"], strict=True):  # slips differ, with reason
        assert ("matches" in row) == (p.status == "ok"), (p.key, row)
        assert p.status == "ok" or f"{p.status}: " in row
    kp, kd = by_item["maglev"][:2]  # printed K_P = 14, K_D = 100 come first
    assert "differs" in kp and ">1<" in kp and "matches" in kd  # difference 15 - 14 = 1
    assert all("not run" in r for r in by_item["table8"])
