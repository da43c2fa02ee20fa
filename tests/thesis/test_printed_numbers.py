"""Every printed thesis number that flightopt recomputes, pinned at its printed precision.

The numbers live once in :mod:`flightopt.thesis.printed`; slips and numbers shown to be
irreproducible are strict xfails with their reason (docs/thesis-errata.md lists them).
"""

from functools import cache

import pytest

from flightopt import thesis
from flightopt.report.build import recomputed
from flightopt.thesis.printed import PRINTED, lookup, printed

#: Items with recomputed numbers (ch11-gains: the flight control system's gains of §11.2.1, tuned
#: by ``flightopt reproduce ch11-gains`` from the handling-quality targets).
ITEMS = ("table8", "examples7", "ex8.1", "rigid-body", "water-tanks", "maglev", "admire-checks",
         "ch9", "ch10", "table9.1", "ch11-gains")


@cache
def _output(item):
    return thesis.reproduce(item)


def _cases():
    for p in PRINTED:
        if p.item not in ITEMS:
            continue
        marks = [] if p.status == "ok" else [pytest.mark.xfail(strict=True,
                                                               reason=f"{p.status}: {p.reason}")]
        slow = [pytest.mark.slow] if p.item in ("table8", "rigid-body", "maglev", "admire-checks", "ch10",
                                                  "table9.1") else []
        yield pytest.param(p, id=f"{p.item}:{p.key}", marks=marks + slow)


@pytest.mark.parametrize("p", list(_cases()))
def test_printed_number(p, request):
    # table8: the comparison shared with test_comparison (one run per row, conftest.py)
    out = (request.getfixturevalue("f18_comparison").as_dict() if p.item == "table8"
           else _output(p.item))
    value = recomputed(p.item, p.key, out)
    assert value is not None, f"{p.item} has no number at {p.key}"
    assert p.matches(value), f"{p.location}: printed {p.text}, recomputed {value:.6g}"


def test_table_is_consistent():
    keys = [(p.item, p.key) for p in PRINTED]
    assert len(keys) == len(set(keys))
    for p in PRINTED:
        assert p.status in ("ok", "slip", "irreproducible")
        assert (p.status == "ok") == (not p.reason)
    assert lookup("table8", "case1.SLS.mean_iter").tolerance == pytest.approx(0.05)
    assert lookup("table8", "case1.WLS.mean_err").tolerance == pytest.approx(0.005e-4)
    assert lookup("ex8.1", "u.0").tolerance == pytest.approx(0.5)
    assert lookup("examples7", "direct.0").matches(1 / 3)
    assert not lookup("examples7", "direct.0").matches(0.333)
    assert lookup("table8", "case1.SLS.mean_err").matches(1e-16)
    assert not lookup("table8", "case1.SLS.mean_err").matches(1e-6)
    # the flight control system's numbers are recorded for issue 16's tests
    assert {p.key for p in printed("ch11-gains")} == {"k_p", "k_q", "k_r", "k_alpha", "k_beta"}
    with pytest.raises(KeyError):
        lookup("table8", "nope")
