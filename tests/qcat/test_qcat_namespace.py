"""flightopt.qcat against QCAT 1.2.1's own outputs (tests/data/data/qcat, made by unmodified
QCAT in GNU Octave): same calls, same defaults, same returns."""

import inspect
import warnings

import numpy as np
import pytest

from flightopt import qcat
from flightopt.data import load_admire

PREFIXES = ["toy", "ex75"]


@pytest.fixture(scope="module")
def ref(refdata):
    with np.load(refdata / "data" / "qcat" / "qcat_reference_visible.npz") as z:
        return {k: z[k] for k in z.files}


def _toy(ref, p):
    return ref["toy_B"], ref["toy_v"].ravel(), ref[f"{p}_umin"].ravel(), ref[f"{p}_umax"].ravel()


@pytest.mark.parametrize("p", PREFIXES)
@pytest.mark.parametrize("name", ["wls", "sls", "mls"])
def test_active_set_solvers_at_qcat_defaults(ref, p, name):
    # [u,W,iter] = xls_alloc(B,v,umin,umax,Wv,Wu,ud): every other argument at its default
    u, W, it = getattr(qcat, f"{name}_alloc")(*_toy(ref, p), 1.0, np.eye(2), np.zeros(2))
    np.testing.assert_allclose(u, ref[f"{p}_{name}_u"].ravel(), rtol=0, atol=1e-12)
    assert W.dtype == np.float64 and W.shape == (2,)
    np.testing.assert_array_equal(W, ref[f"{p}_{name}_W"].ravel())
    if name != "mls":  # flightopt's MLS is Lötstedt's one-phase method: its own count
        assert it == ref[f"{p}_{name}_iter"].item()


def test_wls_default_is_qcats_gamma_not_the_thesis_rule(ref):
    """u2 = 1.4999985 is the fingerprint of gamma = 1e6 (eq. (8.5) gives another answer)."""
    u, _, _ = qcat.wls_alloc(*_toy(ref, "toy"))
    assert u[1] == pytest.approx(ref["toy_wls_u"].ravel()[1], abs=1e-12)
    from flightopt.allocation import wls_alloc

    assert abs(wls_alloc(*_toy(ref, "toy")).u[1] - u[1]) > 1e-6


@pytest.mark.parametrize("p", PREFIXES)
def test_complex_b_is_qcats_coplanar_flag(ref, p):
    B, v, lo, hi = _toy(ref, p)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        u, W, _ = qcat.sls_alloc(B + 1j, v, lo, hi)
    assert [w.category for w in seen] == [qcat.QcatCompatibilityWarning]
    np.testing.assert_allclose(u, ref[f"{p}_slscopl_u"].ravel(), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(W, ref[f"{p}_slscopl_W"].ravel())


@pytest.mark.parametrize("p", PREFIXES)
@pytest.mark.parametrize("name", ["cgi", "fxp"])
def test_cgi_and_fxp_at_qcat_defaults(ref, p, name):
    u, it = getattr(qcat, f"{name}_alloc")(*_toy(ref, p))
    np.testing.assert_allclose(u, ref[f"{p}_{name}_u"].ravel(), rtol=0, atol=1e-12)
    assert it == ref[f"{p}_{name}_iter"].item()


@pytest.mark.parametrize("p", PREFIXES)
def test_ip_at_qcat_defaults(ref, p):
    u, it = qcat.ip_alloc(*_toy(ref, p))  # gam = 1e4, tol = 1e-4: stops early, as QCAT does
    np.testing.assert_allclose(u, ref[f"{p}_ip_u"].ravel(), rtol=0, atol=1e-8)
    assert it == ref[f"{p}_ip_iter"].item()


@pytest.mark.parametrize("p", PREFIXES)
def test_dir_alloc_returns_u_and_a_also_without_the_origin_in_the_box(ref, p):
    u, a = qcat.dir_alloc(*_toy(ref, p))
    np.testing.assert_allclose(u, ref[f"{p}_dir_u"].ravel(), rtol=0, atol=1e-9)
    assert a == pytest.approx(ref[f"{p}_dir_a"].item(), rel=1e-9)


@pytest.mark.parametrize("alg", ["wls", "sls", "cgi"])
def test_qp_sim_admire_as_qcat(ref, alg):
    # [u,W,time,iter] = qp_sim(B,v,plim,rlim,T,eye(3),eye(4),zeros(4,1),'alg',alg)
    d = load_admire()
    u, W, time, it = qcat.qp_sim(d.B, d.v, d.plim, d.rlim, d.T["T"], np.eye(3), np.eye(4),
                                 np.zeros(4), alg=alg)
    np.testing.assert_allclose(u, ref[f"admire_{alg}_u"], rtol=0, atol=1e-6)
    differ = W != ref[f"admire_{alg}_W"]
    if alg == "sls":  # codes come from exact equality: where they differ, u is within 1e-6
        lo, hi = ref["admire_sls_umin"], ref["admire_sls_umax"]  # of the limit QCAT hit
        gap = np.minimum(np.abs(u - lo), np.abs(u - hi))
        assert differ.sum() <= 2 and np.all(gap[differ] < 1e-6)
    else:
        assert not differ.any()
    assert time.shape == (d.v.shape[1],) and np.all(time >= 0)
    want = ref[f"admire_{alg}_iter_qpsim"].ravel()
    if alg == "sls":
        # QCAT's SLS stalls at imax = 100 on samples 176 and 356 (1-based); flightopt's SLS,
        # exact for ADMIRE's coplanar B without QCAT's complex-B mode, counts its own steps
        assert list(np.flatnonzero(want == 100) + 1) == [176, 356] and it.max() < 20
    else:  # wls: QCAT's counts; cgi: zeros, as QCAT's qp_sim returns
        np.testing.assert_array_equal(it, want)


def test_dir_sim_stays_in_the_rate_box_and_parallel_where_not_clipped():
    d = load_admire()
    u, W, time = qcat.dir_sim(d.B, d.v[:, :60], d.plim, d.rlim, d.T["T"])
    assert u.shape == (4, 60) and W.shape == (4, 60) and time.shape == (60,)
    du = np.diff(np.c_[u[:, :1], u], axis=1) / d.T["T"]
    assert np.all(du >= d.rlim[:, :1] - 1e-9) and np.all(du <= d.rlim[:, 1:] + 1e-9)
    free = np.all(np.abs(W) != 2, axis=0)  # no rate limit hit: B u is parallel to v
    Bu, v = d.B @ u[:, free], d.v[:, :60][:, free]
    cross = np.linalg.norm(np.cross(Bu.T, v.T), axis=1)
    assert np.all(cross <= 1e-9 * (1 + np.linalg.norm(v, axis=0) ** 2))


def test_vview_is_the_volume_ratio_of_the_pseudoinverse():
    """B = [1 1], box [-1, 1]^2: the attainable set is [-2, 2]; u = pinv(B) v = (v/2, v/2)
    stays in the box for |v| <= 2, so the ratio is 1; with B = [2 1] the pseudoinverse
    (0.4, 0.2) v saturates at |v| = 2.5 out of 3: ratio 5/6."""
    plt = pytest.importorskip("matplotlib.pyplot")
    assert qcat.vview([[1.0, 1.0]], [[0.5], [0.5]], [-1, -1], [1, 1]) == pytest.approx(1.0)
    assert qcat.vview([[2.0, 1.0]], [[0.4], [0.2]], [-1, -1], [1, 1]) == pytest.approx(5 / 6)
    assert len(plt.get_fignums()) == 2  # QCAT's vview draws; so does this one
    plt.close("all")


def test_signatures_are_qcats():
    want = {
        "wls_alloc": "B v umin umax Wv Wu ud gam u W imax",
        "sls_alloc": "B v umin umax Wv Wu ud u W imax",
        "mls_alloc": "B v umin umax Wv Wu ud u W imax",
        "ip_alloc": "B v umin umax ud gam tol imax",
        "cgi_alloc": "B v umin umax Wv Wu ud imax",
        "fxp_alloc": "B v umin umax Wv Wu ud gam u imax",
        "dir_alloc": "B v umin umax",
    }
    for name, params in want.items():
        assert " ".join(inspect.signature(getattr(qcat, name)).parameters) == params, name
    defaults = {name: p.default for name, p in inspect.signature(qcat.wls_alloc).parameters.items()}
    assert defaults["gam"] == 1e6 and defaults["imax"] == 100
    assert inspect.signature(qcat.ip_alloc).parameters["gam"].default == 1e4
    assert inspect.signature(qcat.ip_alloc).parameters["tol"].default == 1e-4
