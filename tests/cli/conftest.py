import pytest

from flightopt.cli import main


@pytest.fixture
def cli(capsys):
    """Run ``flightopt ARGS`` in this process: returns (exit code, stdout, stderr)."""

    def run(*args):
        with pytest.raises(SystemExit) as exc:
            main([str(a) for a in args])
        out, err = capsys.readouterr()
        return exc.value.code, out, err

    return run


@pytest.fixture
def claim_dir(tmp_path):
    """A two-module claim suite: one claim that holds, one expected (and found) false."""
    d = tmp_path / "claims"
    d.mkdir()
    (d / "stable_cubic.py").write_text(
        "import casadi as ca\n"
        "from flightopt.verify import ControlAffineSystem, LyapunovClaim\n"
        "x = ca.SX.sym('x')\n"
        "CLAIMS = [LyapunovClaim('Cubic: u = -x is stable', ControlAffineSystem(x, -x**3, ca.SX(1)),"
        " -x, 0.5 * x**2, [(-5.0, 5.0)], expect='certified')]\n")
    (d / "parabola.py").write_text(
        "import casadi as ca\n"
        "from flightopt.verify import SignClaim\n"
        "x = ca.SX.sym('x')\n"
        "CLAIMS = [SignClaim('x^2 - 1 is positive (false)', x**2 - 1, x, [(-2.0, 2.0)],"
        " definite=False, expect='falsified')]\n")
    return d
