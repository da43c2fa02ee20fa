import json

import pytest

from flightopt.cli import main
from flightopt.cli.bench import markdown_tables

CLAIMS = (
    "import casadi as ca\n"
    "from flightopt.verify import ControlAffineSystem, LyapunovClaim, SignClaim\n"
    "x = ca.SX.sym('x1')\n"
    "CLAIMS = [LyapunovClaim('Cubic: u = -x is stable', ControlAffineSystem(x, -x**3, ca.SX(1)),"
    " -x, 0.5 * x**2, [(-5.0, 5.0)], expect='certified', reference='a closed form'),\n"
    "          SignClaim('x^2 - 1 is positive (false)', x**2 - 1, x, [(-2.0, 2.0)],"
    " definite=False, expect='falsified')]\n")


def _run(*args):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in args])
    return exc.value.code


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """A results folder written by the real commands (verify on a two-claim suite, crossval on
    three random problems), a benchmark result in ``bench --json``'s layout, and a JSON object of
    a shape the report has never seen."""
    root = tmp_path_factory.mktemp("results")
    (root / "claims").mkdir()
    (root / "claims" / "cubic.py").write_text(CLAIMS)
    out = root / "json"
    out.mkdir()
    assert _run("verify", root / "claims", "--json", out / "verify.json") == 0
    assert _run("crossval", "--random", "3", "--no-data", "--backend", "daqp",
                "--json", out / "crossval.json") == 0
    section = ("## allocation\n\n| solver | median µs | ratio to daqp |\n|---|---:|---:|\n"
               "| wls | 1.25 | 3.4x |\n| sls | 1.9 | 2.2x |\n")
    (out / "bench.json").write_text(json.dumps({
        "schema": 1, "command": "bench", "passed": True, "settings": {"mode": "quick"},
        "machine": {"cpu": "a made-up CPU", "cpus": 2, "python": "3.11"},
        "benchmarks": [{"name": "allocation", "seconds": 3.0, "passed": True,
                        "markdown": section, "tables": markdown_tables(section)}]}))
    (out / "fuzz.json").write_text(json.dumps({
        "schema": 1, "command": "fuzz", "passed": True,
        "rows": [{"target": "wls", "cases": 100, "worst_residual": 1.5e-12},
                 {"target": "sls", "cases": 80, "worst_residual": 2e-13}],
        "machine": {"cpus": 2, "note": "made up for the renderer"}}))
    t = [0.01 * i for i in range(101)]
    (out / "simulate.json").write_text(json.dumps({  # simulate's layout, made-up series
        "schema": 1, "scenario": "fig11.3", "runs": {"manoeuvre": {
            "status": "completed", "options": {"allocator": "wls"}, "t": t,
            "alpha": [5 * x for x in t], "beta": [0.0] * 101, "p_w": [10 * x for x in t],
            "surface_position": {"canard": [-x for x in t], "rudder": [0.5 * x for x in t]}}}}))
    (out / "broken.json").write_text("{not json")
    return out
