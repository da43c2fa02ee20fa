"""Compiled fixed-point allocation: the iterates of the readable ``fxp_alloc``."""

import numpy as np
import numpy_spec as ref
import pytest

from flightopt.allocation import compiled
from flightopt.data import load_admire, load_f18
from flightopt.exceptions import DimensionError, InvalidValueError


def _problems():
    for d in (load_f18(), load_admire()):
        m = d.B.shape[1]
        for Wu in (None, np.diag(np.r_[10.0, 10.0, np.ones(m - 2)])):
            for n in range(0, d.v.shape[1], 7):
                yield (d.B, d.v[:, n], d.plim[:, 0], d.plim[:, 1]), dict(Wu=Wu)
    rng = np.random.default_rng(8)
    for t in range(40):
        k, m = int(rng.integers(1, 5)), int(rng.integers(1, 9))
        lo, hi = -rng.uniform(0.1, 1, m), rng.uniform(0.1, 1, m)
        L = np.eye(m) + 0.3 * np.tril(rng.normal(size=(m, m)), -1)
        yield (rng.normal(size=(k, m)), 2 * rng.normal(size=k), lo, hi), dict(
            Wu=L @ L.T, ud=rng.uniform(lo, hi), gamma=float(rng.uniform(1, 1e4)),
            u0=rng.uniform(lo, hi) if t % 2 else None)


@pytest.mark.parametrize("imax", [1, 2, 7, 100])
def test_fxp_iterates_equal_reference(imax):
    for args, kw in _problems():
        r, c = ref.fxp_alloc(*args, imax=imax, **kw), compiled.fxp_alloc(*args, imax=imax, **kw)
        np.testing.assert_allclose(c.u, r.u, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(c.W, r.W)
        assert c.iterations == r.iterations == imax and c.status == r.status
        assert c.info["gamma"] == r.info["gamma"] and c.method == "fxp"


def test_fxp_rejects_bad_input():
    d = load_f18()
    with pytest.raises(DimensionError, match="u0"):
        compiled.fxp_alloc(d.B, d.v[:, 0], d.plim[:, 0], d.plim[:, 1], u0=[0.0])
    with pytest.raises(InvalidValueError, match="gamma"):
        compiled.fxp_alloc(d.B, d.v[:, 0], d.plim[:, 0], d.plim[:, 1], gamma=-1.0)
