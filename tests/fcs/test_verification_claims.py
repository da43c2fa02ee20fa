"""The claim modules of item 1 (verification/ch11_admire_*.py) meet their expectations: (4.43)
with κ_α of (4.44) certified for the printed gains, the sideslip stability certified, and the
inverse-optimality condition after (4.46) falsified with a counterexample.

A cheaper run than ``flightopt verify`` (≈ 50–110 s for both modules, which stays the full
check): the sideslip module and the α module's κ_α bound (4.44), gain condition (4.43) and
V̇ < 0 on the one-segment ball are certified here; the α module's F > 0 and V̇ < 0 outside the
ball (≈ 20 s to certify) are falsification-searched only (they still fail on a counterexample);
its V̇ identity (≈ 15 s, SymPy) is left to ``flightopt verify`` — tests/fcs/test_laws.py
samples the same identity on the whole box.
"""

from pathlib import Path

import pytest

from flightopt.verify.suite import run_suite

SUITE = Path(__file__).resolve().parents[2] / "verification"
pytestmark = pytest.mark.slow

_ALPHA_CERTIFIED = ("(4.44)", "k_q = 5.7 > 2k_α", "one segment of the curve")
_ALPHA_SAMPLED = ("F(e) > 0", "V̇ < 0 outside")


def _run(module, keys, certify):
    suite = run_suite([SUITE / module], certify=certify,
                      select=None if keys is None else lambda _, c: any(k in c.name for k in keys))
    assert not suite.errors
    if keys is not None:  # each key names exactly one claim
        assert len(suite.entries) == len(keys)
    return suite


def _failures(suite, certify=True):
    if certify:
        return [(e.result.name, e.result.grade, e.result.details) for e in suite.entries
                if not e.passed()]
    # falsification only: a claim passes when no counterexample was found
    return [(e.result.name, e.result.evidence, e.result.details) for e in suite.entries
            if e.result.evidence == "falsified"]


def test_alpha_claims():
    suite = _run("ch11_admire_alpha.py", _ALPHA_CERTIFIED, True)
    assert not _failures(suite)
    kappa = next(e.result for e in suite.entries if "(4.44)" in e.result.name)
    assert kappa.evidence == "certified"
    sampled = _run("ch11_admire_alpha.py", _ALPHA_SAMPLED, False)
    assert not _failures(sampled, certify=False)
    assert all(e.result.evidence == "sampled" for e in sampled.entries)


def test_sideslip_claims():
    suite = _run("ch11_admire_sideslip.py", None, True)
    assert not _failures(suite)
    falsified = [e.result for e in suite.entries if e.result.expect == "falsified"]
    assert len(falsified) == 2
    q = next(r for r in falsified if "q > 0" in r.name)
    ce = q.counterexample
    # q = k_beta (phi~ - k_beta b)^2 + (k_r/2 - k_beta) z^2 < 0 needs the z-term to win
    assert abs(ce["x_1"] + 2.0 * ce["x_0"]) > 0
