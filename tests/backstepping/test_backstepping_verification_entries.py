"""The ch. 5/6 claim modules of verification/, checked by sampling their expressions directly
(independent of the verification engine)."""

import importlib.util
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2] / "verification"
RNG = np.random.default_rng(7)


def _load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _sample(box, n):
    b = np.asarray(box, dtype=float)
    pts = b[:, 0] + (b[:, 1] - b[:, 0]) * RNG.random((n, len(b)))
    return pts[np.linalg.norm(pts, axis=1) > 1e-3]


def _eval(expr, x, pts):
    return np.asarray(ca.Function("f", [x], [expr])(pts.T)).ravel()


def test_ch5_rigid_body_entry():
    b = _load("ch5_rigid_body").build()
    pts = _sample(b["box"], 4000)
    closed = b["f"] + ca.mtimes(b["g"], b["u"])
    vdot = ca.jtimes(b["V"], b["x"], closed)
    assert np.all(_eval(b["V"], b["x"], pts) > 0)
    assert np.all(_eval(vdot, b["x"], pts) < 0)
    # the equilibrium is the shifted origin
    np.testing.assert_allclose(_eval(closed, b["x"], np.zeros((1, 6))), 0, atol=1e-12)


def test_ch6_water_tank_entry():
    b = _load("ch6_water_tanks").build()
    xb, tt = b["xb"], b["theta_tilde"]
    pts = _sample([(-3.9, 12.0)] * 2, 4000)
    assert np.all(_eval(b["V_nom"], xb, pts) > 0)
    assert np.all(_eval(b["W1"], xb, pts) > 0)
    # (6.16) by hand: V̇ = −W₁ − b(x₁ − r)², b = 0.5, r = 4
    x1, x2 = pts.T + 4.0
    w1 = (x1 - 4) * (np.sqrt(x1) - 2) + (x2 - 4) * (np.sqrt(x2) - 2)
    np.testing.assert_allclose(_eval(b["vdot_nom"], xb, pts), -w1 - 0.5 * (x1 - 4) ** 2,
                               rtol=1e-9, atol=1e-9)
    pts3 = _sample([(-3.5, 12.0)] * 2 + [(-3, 3)], 2000)
    xt = ca.vertcat(xb, tt)
    np.testing.assert_allclose(_eval(b["vdot_adaptive"], xt, pts3),
                               _eval(b["vdot_nom"], xt, pts3), rtol=1e-9, atol=1e-10)
    s = b["state_observer"]
    pts4 = _sample(b["box_observer"], 4000)
    assert np.all(_eval(b["V_observer"], s, pts4) > 0)
    assert np.all(_eval(b["vdot_observer"], s, pts4) < 0)


def test_ch6_maglev_entry():
    mod = _load("ch6_maglev")
    b = mod.build()
    pts = _sample(mod.BOX, 4000)
    # the LQ data by hand: q = 196 e² + 9972 x₂², R = 1
    np.testing.assert_allclose(_eval(b["q"], b["xb"], pts),
                               196 * pts[:, 0] ** 2 + 9972 * pts[:, 1] ** 2, rtol=1e-9)
    np.testing.assert_allclose(_eval(b["R"], b["xb"], pts), 1.0, rtol=1e-9)
    pts4 = _sample(b["box"], 4000)
    assert np.all(_eval(b["vdot"], b["state"], pts4) < 0)
    np.testing.assert_allclose(_eval(b["vdot"], b["state"], pts4),
                               _eval(b["vdot_closed"], b["state"], pts4), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("name", ["ch5_rigid_body", "ch6_water_tanks", "ch6_maglev"])
def test_entries_declare_claims_lazily(name):
    mod = _load(name)
    assert callable(mod.claims) and not hasattr(mod, "CLAIMS")
