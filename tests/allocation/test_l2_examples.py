"""Thesis examples and QCAT's own outputs for the l2 solvers."""

import numpy as np
import pytest

from flightopt.allocation import Status, mls_alloc, simulate_allocation, sls_alloc, wls_alloc

B = [[2.0, 1.0]]


@pytest.mark.parametrize("solver", [sls_alloc, mls_alloc])
@pytest.mark.parametrize("umin", [[0.0, 1.0], [0.0, 0.0]])
def test_thesis_ex81_ex75_optimum(solver, umin):
    # Ex. 8.1 / 7.5: the optimum is (1, 1.5) with u1 at its upper bound.
    r = solver(B, 3.5, umin, [1.0, 2.0], u0=[0.7, 1.7], W0=[0, 0])
    np.testing.assert_allclose(r.u, [1.0, 1.5], atol=1e-14)
    assert r.status is Status.OPTIMAL and r.attained
    assert list(r.W) == [1, 0]


def test_ex81_multiplier_and_iterates():
    r = sls_alloc(B, 3.5, [0, 1], [1, 2], u0=[0.7, 1.7], W0=[0, 0], trace=True)
    # multiplier of u1 <= 1 at the optimum: g1 + 2 nu = 0 with nu = -u2 -> lambda = 2 (Ex. 8.1)
    assert r.multipliers[0] == pytest.approx(2.0, abs=1e-12)
    assert r.multipliers[1] == 0.0
    # phase 1: minimum-norm step to Bu = 3.5: (0.7, 1.7) + 0.4/5 * (2, 1)
    np.testing.assert_allclose(r.trace[1], [0.86, 1.78], atol=1e-14)
    np.testing.assert_allclose(r.trace[-1], [1.0, 1.5], atol=1e-14)


def test_wls_within_gamma():
    # closed form with u1 = 1 active: u2 = gamma (3.5 - 2) / (gamma + 1)
    for gamma in (20.0, 1e6):
        r = wls_alloc(B, 3.5, [0, 1], [1, 2], gamma=gamma)
        np.testing.assert_allclose(r.u, [1.0, 1.5 * gamma / (gamma + 1)], rtol=1e-13)
        assert r.info["gamma"] == gamma


def test_wls_default_gamma_is_eq_8_5():
    r = wls_alloc(B, 3.5, [0, 1], [1, 2])
    assert r.info["gamma"] == pytest.approx(100 / 5)  # sigma_min([2 1])^2 = 5


def test_qcat_toy_outputs(refdata):
    z = np.load(refdata / "data/qcat/qcat_reference_visible.npz")
    for p in ("toy", "ex75"):
        lo, hi = z[f"{p}_umin"].ravel(), z[f"{p}_umax"].ravel()
        w = wls_alloc(z["toy_B"], z["toy_v"].ravel(), lo, hi, gamma=1e6)
        np.testing.assert_allclose(w.u, z[f"{p}_wls_u"].ravel(), atol=1e-12)
        assert w.iterations == int(z[f"{p}_wls_iter"].item())
        s = sls_alloc(z["toy_B"], z["toy_v"].ravel(), lo, hi)
        np.testing.assert_allclose(s.u, z[f"{p}_sls_u"].ravel(), atol=1e-14)
        np.testing.assert_array_equal(s.W, z[f"{p}_sls_W"].ravel())
        assert s.iterations == int(z[f"{p}_sls_iter"].item())
        np.testing.assert_allclose(mls_alloc(z["toy_B"], z["toy_v"].ravel(), lo, hi).u,
                                   z[f"{p}_mls_u"].ravel(), atol=1e-14)


@pytest.mark.parametrize("alg", ["wls", "sls"])
def test_qcat_admire_trajectories(refdata, alg):
    d = np.load(refdata / "data/qcat/admiredata.npz")
    z = np.load(refdata / "data/qcat/qcat_reference_visible.npz")
    opts = {"gamma": 1e6} if alg == "wls" else {}
    tr = simulate_allocation(d["B"], d["v"], d["plim"], d["rlim"], float(d["T"].item()), method=alg,
                             Wv=np.eye(3), Wu=np.eye(4), ud=np.zeros(4),
                             u_init=z[f"admire_{alg}_u_init"].ravel(),
                             W_init=z[f"admire_{alg}_W_init"].ravel(), **opts)
    assert np.abs(tr.u - z[f"admire_{alg}_u"]).max() < 1e-6
    np.testing.assert_allclose(tr.umin, z[f"admire_{alg}_umin"], atol=1e-12)
    np.testing.assert_allclose(tr.err, z[f"admire_{alg}_err"].ravel(), atol=1e-6)
    assert tr.optimal.all()
    if alg == "wls":
        np.testing.assert_array_equal(tr.iterations, z["admire_wls_iter"].ravel())
        np.testing.assert_array_equal(tr.saturation, z["admire_wls_W"])
    else:
        # QCAT's SLS stalls at imax = 100 on samples 176 and 356 (1-based); ours does not.
        qiter = z["admire_sls_iter"].ravel()
        assert set(np.flatnonzero(qiter == 100) + 1) == {176, 356}
        assert tr.iterations.max() < 20


def test_qcat_admire_summary_matches_readme_figures(refdata):
    # The README of the QCAT data quotes mean/max error 0.1774 / 6.046 for wls.
    from flightopt.data import load_admire

    d = load_admire()
    tr = simulate_allocation(d.B, d.v, d.plim, d.rlim, d.T["T"], method="wls", gamma=1e6)
    s = tr.summary()
    assert s["mean_err"] == pytest.approx(0.1774, abs=5e-5)
    assert s["max_err"] == pytest.approx(6.046, abs=5e-4)
