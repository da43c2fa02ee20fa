"""ADMIRE's uncertainty terms (SPEC §4.7) on the plant side: exact increments, nominal bits."""

import numpy as np
import pytest

from flightopt.aircraft import NOMINAL, evaluate, trim
from flightopt.aircraft.buildup import KAPPA
from flightopt.exceptions import InvalidValueError

LAG = np.array([1.1, 0.02, -0.01, 0.05])  # fixed [nz, α̇, β̇, q̇]: the coefficients are then explicit


@pytest.fixture(scope="module")
def point():
    t = trim(0.5, 1000.0)
    x = t.x.copy()
    x[2], x[3], x[4], x[5] = 0.03, 0.2, 0.1, -0.05  # β, p, q, r
    u = t.u.copy()
    u[:7] += np.array([0.02, -0.01, 0.03, -0.02, 0.01, 0.04, 0.05])
    return x, u


def _coeffs(x, u, params):
    y = evaluate(x, u, lagged=LAG, params=params, envelope=False)[1]
    return y[6], y[8], y[9]  # Cm, Cl, Cn about the aerodynamic reference point


def test_nominal_terms_are_bit_identical(point):
    x, u = point
    zero = NOMINAL.perturbed(dCm_alpha=0.0, dCn_0=0.0, dmass=0.0, dxcg=0.0)
    a = evaluate(x, u, params=NOMINAL, envelope=False)
    b = evaluate(x, u, params=zero, envelope=False)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_each_term_adds_its_spec_increment(point):
    """Cm, Cl, Cn move by exactly the §4.7 formula, from α, β, surfaces (deg) and nondimensional
    rates computed here from the state."""
    x, u = point
    V = x[0]
    al, be = np.degrees(x[1]), np.degrees(x[2])
    deg = np.degrees(u[:7])
    dei, dey = (deg[3] + deg[4]) / 2, (deg[2] + deg[5]) / 2
    dai, day = (deg[4] - deg[3]) / 2, (deg[5] - deg[2]) / 2
    dna, dr = (deg[1] - deg[0]) / 2, deg[6]
    pc, qc, rc = x[3] * 10 / (2 * V), x[4] * 5.2 / (2 * V), x[5] * 10 / (2 * V)
    base = np.array(_coeffs(x, u, NOMINAL))
    cases = {
        "dCm_alpha": (0, al * KAPPA), "dCm_q": (0, qc), "dCm_dne": (0, (dei + dey) / 2 * KAPPA),
        "dCm_dey": (0, dey * KAPPA), "dCm_dei": (0, dei * KAPPA),
        "dCl_beta": (1, be * KAPPA), "dCl_p": (1, pc), "dCl_r": (1, rc),
        "dCl_day": (1, day * KAPPA), "dCl_dai": (1, dai * KAPPA), "dCl_dr": (1, dr * KAPPA),
        "dCn_0": (2, 1.0), "dCn_beta": (2, be * KAPPA), "dCn_p": (2, pc), "dCn_r": (2, rc),
        "dCn_dna": (2, dna * KAPPA), "dCn_dr": (2, dr * KAPPA),
    }
    for name, (axis, factor) in cases.items():
        got = np.array(_coeffs(x, u, NOMINAL.perturbed(**{name: 0.3}))) - base
        want = np.zeros(3)
        want[axis] = 0.3 * factor
        assert got == pytest.approx(want, abs=1e-12), name


def test_mass_inertia_and_cg_terms():
    p = NOMINAL.perturbed(dmass=0.1, dIxx=-0.2, dIyy=0.05, dIzz=0.1, dIxz=0.5, dxcg=0.3, dzcg=-0.1)
    assert (p.mass, p.Ix, p.Iy, p.Iz, p.Ixz) == pytest.approx((10010.0, 16800.0, 85050.0, 111100.0, 3750.0))
    assert (p.xcg, p.ycg, p.zcg) == pytest.approx((0.3, 0.0, -0.25))
    # a c.g. aft of the reference point is destabilising (SPEC §5): the pitch trim moves
    assert trim(0.5, 1000.0, params=p).pitch_deflection != pytest.approx(trim(0.5, 1000.0).pitch_deflection)


def test_bad_terms_are_refused():
    with pytest.raises(InvalidValueError, match="unknown uncertainty term"):
        NOMINAL.perturbed(dCm_beta=0.1)
    with pytest.raises(InvalidValueError, match="mass"):
        NOMINAL.perturbed(dmass=-1.0)
