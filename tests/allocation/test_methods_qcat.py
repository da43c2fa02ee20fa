"""The non-l2 methods against QCAT 1.2.1's visible outputs (tests/data/data/qcat, copied from ../refdata)."""

from pathlib import Path

import numpy as np
import pytest

from flightopt.allocation import cgi_alloc, dir_alloc, fxp_alloc, ip_alloc, simulate_allocation
from flightopt.data import load_admire
from flightopt.exceptions import InvalidValueError

REF = Path(__file__).resolve().parents[1] / "data" / "data" / "qcat" / "qcat_reference_visible.npz"


@pytest.fixture(scope="module")
def qcat():
    with np.load(REF) as z:
        return {k: z[k] for k in z.files}


def _toy(qcat, prefix):
    return (qcat["toy_B"], qcat["toy_v"].ravel(), qcat[f"{prefix}_umin"].ravel(),
            qcat[f"{prefix}_umax"].ravel())


@pytest.mark.parametrize("prefix", ["toy", "ex75"])
def test_cgi_matches_qcat(qcat, prefix):
    r = cgi_alloc(*_toy(qcat, prefix))
    np.testing.assert_allclose(r.u, qcat[f"{prefix}_cgi_u"].ravel(), atol=1e-14)
    assert r.iterations == qcat[f"{prefix}_cgi_iter"].item()


@pytest.mark.parametrize("prefix", ["toy", "ex75"])
def test_fxp_matches_qcat_at_qcat_settings(qcat, prefix):
    # QCAT's defaults: gamma = 1e3, start at the box midpoint, 100 iterations.
    B, v, lo, hi = _toy(qcat, prefix)
    r = fxp_alloc(B, v, lo, hi, gamma=1e3, u0=0.5 * (lo + hi), imax=100)
    np.testing.assert_allclose(r.u, qcat[f"{prefix}_fxp_u"].ravel(), atol=1e-12)
    assert r.iterations == qcat[f"{prefix}_fxp_iter"].item()


@pytest.mark.parametrize("prefix", ["toy", "ex75"])
def test_ip_close_to_qcat_at_qcat_settings(qcat, prefix):
    # QCAT's defaults: gamma = 1e4, tol = 1e-4, imax = 100; it stops early, far from the
    # optimum, so this checks that the same path is followed.
    r = ip_alloc(*_toy(qcat, prefix), gamma=1e4, tol=1e-4, imax=100)
    np.testing.assert_allclose(r.u, qcat[f"{prefix}_ip_u"].ravel(), atol=1e-8)
    assert r.iterations == qcat[f"{prefix}_ip_iter"].item()


def test_dir_matches_qcat_ex75(qcat):
    r = dir_alloc(*_toy(qcat, "ex75"))
    np.testing.assert_allclose(r.u, qcat["ex75_dir_u"].ravel(), atol=1e-12)
    assert r.info["scale"] == pytest.approx(qcat["ex75_dir_a"].item(), rel=1e-12)


def test_dir_rejects_qcat_toy_box_without_origin(qcat):
    # QCAT returns (0.875, 1.75) here; the box [0,1] x [1,2] excludes u = 0, which §7.3.2
    # requires (u*/a can leave such a box), so flightopt refuses instead.
    with pytest.raises(InvalidValueError, match="actuator 1"):
        dir_alloc(*_toy(qcat, "toy"))


def test_cgi_admire_trajectory_matches_qcat(qcat):
    d = load_admire()
    tr = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T"], method="cgi", Wv=np.eye(3),
                             Wu=np.eye(4), ud=np.zeros(4),
                             u_init=qcat["admire_cgi_u_init"].ravel())
    np.testing.assert_allclose(tr.umin, qcat["admire_cgi_umin"], atol=1e-12)
    np.testing.assert_allclose(tr.u, qcat["admire_cgi_u"], atol=1e-12)
    np.testing.assert_array_equal(tr.iterations, qcat["admire_cgi_iter"].ravel())
    np.testing.assert_array_equal(tr.saturation, qcat["admire_cgi_W"])
    np.testing.assert_allclose(tr.err, qcat["admire_cgi_err"].ravel(), atol=1e-12)
