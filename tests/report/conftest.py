import json

import pytest

from flightopt.cli import main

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
    three random problems) plus a JSON object of a shape the report has never seen."""
    root = tmp_path_factory.mktemp("results")
    (root / "claims").mkdir()
    (root / "claims" / "cubic.py").write_text(CLAIMS)
    out = root / "json"
    out.mkdir()
    assert _run("verify", root / "claims", "--json", out / "verify.json") == 0
    assert _run("crossval", "--random", "3", "--no-data", "--backend", "daqp",
                "--json", out / "crossval.json") == 0
    (out / "bench.json").write_text(json.dumps({
        "schema": 1, "command": "bench", "passed": True,
        "rows": [{"case": "f18-case1", "solver": "wls", "median_us": 1.25, "ratio_to_daqp": 3.4},
                 {"case": "f18-case1", "solver": "sls", "median_us": 1.9, "ratio_to_daqp": 2.2}],
        "machine": {"cpus": 2, "note": "made up for the renderer"}}))
    (out / "broken.json").write_text("{not json")
    return out
