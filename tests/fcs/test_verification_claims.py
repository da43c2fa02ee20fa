"""The claim modules of item 1 (verification/ch11_admire_*.py) meet their expectations: (4.43)
with κ_α of (4.44) certified for the printed gains, the sideslip stability certified, and the
inverse-optimality condition after (4.46) falsified with a counterexample."""

from pathlib import Path

import pytest

from flightopt.verify.suite import run_suite

SUITE = Path(__file__).resolve().parents[2] / "verification"
pytestmark = pytest.mark.slow


@pytest.mark.parametrize("module", ["ch11_admire_alpha.py", "ch11_admire_sideslip.py"])
def test_claims_meet_their_expectations(module):
    suite = run_suite([SUITE / module])
    assert not suite.errors
    bad = [(e.result.name, e.result.grade, e.result.details) for e in suite.entries
           if not e.passed()]
    assert not bad
    falsified = [e.result for e in suite.entries if e.result.expect == "falsified"]
    if module == "ch11_admire_sideslip.py":
        assert len(falsified) == 2
        q = next(r for r in falsified if "q > 0" in r.name)
        ce = q.counterexample
        # q = k_beta (phi~ - k_beta b)^2 + (k_r/2 - k_beta) z^2 < 0 needs the z-term to win
        assert abs(ce["x_1"] + 2.0 * ce["x_0"]) > 0
    else:
        assert not falsified
        kappa = next(e.result for e in suite.entries if "(4.44)" in e.result.name)
        assert kappa.evidence == "certified"
