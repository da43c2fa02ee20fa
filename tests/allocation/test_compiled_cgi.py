"""Compiled cascaded generalized inverse: the passes of the readable ``cgi_alloc``."""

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
            for n in range(0, d.v.shape[1], 3):
                yield (d.B, d.v[:, n], d.plim[:, 0], d.plim[:, 1]), dict(Wu=Wu)
    rng = np.random.default_rng(4)
    for t in range(80):
        k, m = int(rng.integers(1, 5)), int(rng.integers(1, 9))
        B = rng.normal(size=(k, m))
        if t % 3 == 0 and m >= 3:
            B[:, 2] = B[:, 0] + B[:, 1]
        lo, hi = -rng.uniform(0.1, 1, m), rng.uniform(0.1, 1, m)
        if t % 4 == 0:
            lo[0] = hi[0] = 0.05
        L = np.eye(m) + 0.3 * np.tril(rng.normal(size=(m, m)), -1)
        Wu = np.diag(rng.uniform(0.5, 3, m)) if t % 2 else L @ L.T  # diagonal or SPD
        yield (B, 2 * rng.normal(size=k), lo, hi), dict(Wu=Wu, ud=rng.uniform(lo, hi),
                                                        imax=int(rng.integers(1, 6)))


def test_cgi_passes_equal_reference():
    for args, kw in _problems():
        r, c = ref.cgi_alloc(*args, **kw), compiled.cgi_alloc(*args, **kw)
        np.testing.assert_allclose(c.u, r.u, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(c.W, r.W)
        assert c.iterations == r.iterations and c.status == r.status and c.method == "cgi"
        np.testing.assert_allclose(c.residual, r.residual, rtol=0, atol=1e-12)


def test_cgi_rejects_bad_input():
    d = load_f18()
    with pytest.raises(DimensionError, match="v"):
        compiled.cgi_alloc(d.B, [1.0], d.plim[:, 0], d.plim[:, 1])
    with pytest.raises(InvalidValueError, match="imax"):
        compiled.cgi_alloc(d.B, d.v[:, 0], d.plim[:, 0], d.plim[:, 1], imax=0)
