"""The HTML report: built from the commands' JSON, offline, readable formulas, and checked in a
real browser (headless Chromium through the DevTools protocol)."""

import re
import xml.etree.ElementTree as ET

import casadi as ca
import numpy as np
import pytest

from flightopt.report import build_report
from flightopt.report.formula import parse, statement_mathml

from _chromium import INSTALL_HINT, check_page, chromium_binary, is_blank

FIGS = ["allocation-trajectory", "attainable-set"]


@pytest.fixture(scope="module")
def report(results, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    index = build_report(out, results, figures=FIGS)
    return index, index.read_text(encoding="utf-8")


def test_sources_shown_or_not_run(report):
    _, html = report
    summary = html.split('<section id="summary">')[1].split("</section>")[0]
    for title in ("Machine-checked claims", "Cross-validation", "Benchmarks"):
        assert re.search(rf"{title}</td><td><span class=\"ok\">passed", summary), title
    for title in ("Flight control scenarios", "Fuzzing", "Clearance"):
        assert re.search(rf"{title}</td><td><span class=\"none\">not run", summary), title
    assert "broken.json: not readable as JSON" in summary


def test_claims_counterexample_and_unknown_json_as_tables(report):
    _, html = report
    claims = html.split('<section id="verify">')[1].split("</section>")[0]
    assert "2/2</b> claims met" in claims and "Cubic: u = -x is stable" in claims
    assert "counterexample: x1 = " in claims and "interval branch and bound" in claims
    bench = html.split('<section id="bench">')[1].split("</section>")[0]
    # the unknown layout: a list of records becomes one table with a column per key
    assert "<th>ratio_to_daqp</th>" in bench and ">3.4<" in bench and ">made up for the renderer<" in bench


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
])
def test_parsed_expression_evaluates_like_casadi(build):
    """The tree read from CasADi's printed text equals CasADi's own value at random points."""
    x, y = ca.SX.sym("x1"), ca.SX.sym("xb_0")
    expr = build(x, y)
    tree = parse(str(expr))
    f = ca.Function("f", [x, y], [expr])
    fns = {"sq": np.square, "sqrt": np.sqrt, "sin": np.sin, "cos": np.cos, "exp": np.exp,
           "tanh": np.tanh}

    def ev(n, env):
        if n.kind == "num":
            return float(n.value)
        if n.kind == "var":
            return env[n.value]
        if n.kind == "neg":
            return -ev(n.args[0], env)
        if n.kind == "call":
            return fns[n.value](ev(n.args[0], env))
        a, b = (ev(arg, env) for arg in n.args)
        return {"+": a + b, "-": a - b, "*": a * b, "/": a / b}[n.kind]

    rng = np.random.default_rng(1)
    for a, b in rng.uniform(-1.5, 1.5, (20, 2)):
        assert ev(tree, {"x1": a, "xb_0": b}) == pytest.approx(float(f(a, b)), rel=1e-5, abs=1e-9)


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
    assert page.n_images == len(FIGS) and page.broken_images == []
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
