"""The headline checks of SPEC §13 (checks.json) and the ``admire-checks`` reproduce item."""

import json

import numpy as np
import pytest
from scipy.optimize import fsolve

from flightopt import thesis
from flightopt.aircraft.admire import NOMINAL, cg_moment_coefficients, coefficients_at, lift_drag
from flightopt.aircraft.atmosphere import atmosphere
from flightopt.aircraft.effectiveness import control_effectiveness
from flightopt.aircraft.engine import CAI_AS_CODED, CAI_KG_PER_S
from flightopt.aircraft.trim import trim
from flightopt.thesis.ch2 import lift_curve_maximum
from flightopt.units import deg2rad, rad2deg


@pytest.fixture(scope="module")
def checks(refdata):
    return json.loads((refdata / "admire" / "checks.json").read_text())


CASES = [
    ("trim_M022_h3000_cai_t=0", 0.22, 3000.0, CAI_KG_PER_S),
    ("trim_M022_h3000_cai_t>0", 0.22, 3000.0, CAI_AS_CODED),
    ("trim_M05_h1000_cai_t=0", 0.5, 1000.0, CAI_KG_PER_S),
    ("trim_M05_h1000_cai_t>0", 0.5, 1000.0, CAI_AS_CODED),
]


@pytest.fixture(scope="module")
def trims():
    return {key: trim(m, h, cai_model=c) for key, m, h, c in CASES}


@pytest.mark.parametrize("key", [c[0] for c in CASES])
def test_level_flight_trims(checks, trims, key):
    ref, t = checks[key], trims[key]
    # ADMIRE's full model converts radians with 57.29577951 (SPEC §1.2); 1e-10 relative
    assert rad2deg(t.alpha) == pytest.approx(ref["alpha_deg"], abs=1e-8)
    assert rad2deg(t.pitch_deflection) == pytest.approx(ref["elevon_deg"], abs=1e-8)
    assert t.throttle == pytest.approx(ref["tss"], abs=1e-9)
    assert t.outputs["nz"] == pytest.approx(ref["nz"], abs=1e-9)
    assert t.outputs["cai"] == pytest.approx(ref["cai"], rel=1e-8)
    assert t.outputs["Tx"] == pytest.approx(ref["thrust_N"], rel=1e-9)
    assert t.outputs["qbar"] == pytest.approx(ref["qbar_Pa"], rel=1e-12)
    assert t.residual < 1e-10
    # the trim is steady and the canards are at zero
    assert np.all(t.u[:2] == 0) and t.u[2] == t.u[3] == t.u[4] == t.u[5]


def test_thesis_trim_value(trims):
    """The thesis gives α = 12.7° at M 0.22 / 3000 m; the kg/s capture-air ratio gives it."""
    assert round(float(rad2deg(trims["trim_M022_h3000_cai_t=0"].alpha)), 1) == 12.7


@pytest.mark.parametrize("mach,h", [(0.22, 3000.0), (0.5, 1000.0)])
@pytest.mark.parametrize("cai", [0.0, 0.6, 1.0, 3.0])
def test_aero_only_trims(checks, mach, h, cai):
    """CL·q̄S = m g and Cm_cg = 0 with no thrust, nz = 1, elevons ganged (SPEC §13)."""
    rho, a = atmosphere(h)[2:]
    qs = 0.5 * rho * (mach * a) ** 2 * NOMINAL.S

    def eqs(z):
        alpha, de = z
        c = coefficients_at(mach, h, alpha, surfaces=[0, 0, de, de, de, de, 0, 0], cai=cai)
        cl, _ = lift_drag(c, alpha)
        return [cl[0] * qs - NOMINAL.mass * 9.81, cg_moment_coefficients(c)[0, 1]]

    alpha, de = fsolve(eqs, [0.1, 0.0], xtol=1e-13)
    ref = checks[f"aero_only_trim_M{mach:.2f}_h{h:.0f}_cai{cai}"]
    assert rad2deg(alpha) == pytest.approx(ref["alpha_deg"], abs=1e-8)
    assert rad2deg(de) == pytest.approx(ref["elevon_deg"], abs=1e-8)


@pytest.mark.parametrize("mach", [0.22, 0.30])
@pytest.mark.parametrize("cai", [0.0, 0.6, 1.0, 3.0])
def test_cl_max(checks, mach, cai):
    cl_max, alpha = lift_curve_maximum(mach, 3000.0, cai)
    ref = checks[f"CLmax_M{mach:.2f}_h3000_cai{cai}"]
    assert cl_max == pytest.approx(ref["CLmax"], abs=1e-12)
    assert alpha == ref["alpha_deg"]


@pytest.mark.parametrize(
    "key,kwargs,cai",
    [
        ("B_M05_h1000_central_1", {}, CAI_KG_PER_S),
        ("B_M05_h1000_central_0.01", {"step": deg2rad(0.01)}, CAI_KG_PER_S),
        ("B_M05_h1000_fwd_5", {"step": deg2rad(5.0), "method": "forward"}, CAI_KG_PER_S),
        ("B_M05_h1000_caiADMIRE41_central_1", {}, CAI_AS_CODED),
    ],
)
def test_control_effectiveness_m05(checks, trims, key, kwargs, cai):
    t = trims["trim_M05_h1000_cai_t=0" if cai == CAI_KG_PER_S else "trim_M05_h1000_cai_t>0"]
    B = control_effectiveness(t, **kwargs).B
    # checks.json prints 3 decimals of B x 100
    np.testing.assert_allclose(100 * B, checks[key], rtol=0, atol=5e-4 + 1e-9)


def test_thesis_b_matrix(trims):
    """Thesis B (x 1e-2) agrees within ±0.1e-2 in the elevon columns, rounding elsewhere."""
    thesis_b = np.array([[0.5, -0.5, -4.9, -4.3, 4.3, 4.9, 2.4],
                         [8.8, 8.8, -8.4, -13.8, -13.8, -8.4, 0.0],
                         [-1.7, 1.7, -0.5, -2.2, 2.2, 0.5, -8.8]])
    B = 100 * control_effectiveness(trims["trim_M05_h1000_cai_t=0"]).B
    err = np.abs(B - thesis_b)
    elevons = [2, 3, 4, 5]
    assert np.delete(err, elevons, axis=1).max() <= 0.05 + 1e-9
    assert err[[0, 2]][:, elevons].max() <= 0.18  # SPEC: best combinations off by 0.07-0.13
    # the elevon pitch entries: the thesis's are closest to a forward 5° secant (SPEC §13)
    Bf = 100 * control_effectiveness(trims["trim_M05_h1000_cai_t=0"], step=deg2rad(5.0),
                                     method="forward").B
    assert np.abs(Bf[1, elevons] - thesis_b[1, elevons]).max() < 0.2


def test_qcat_admire_b(checks, refdata, trims):
    """QCAT's admiredata.B (angular-acceleration units, ganged columns) from a +5° secant."""
    with np.load(refdata / "data" / "qcat" / "admiredata.npz") as z:
        b_qcat = z["B"]
    e = control_effectiveness(trims["trim_M022_h3000_cai_t=0"], step=deg2rad(5.0),
                              method="forward", units="acceleration")
    B = e.B
    ganged = np.column_stack([B[:, 0] + B[:, 1], B[:, 2] + B[:, 3], B[:, 4] + B[:, 5], B[:, 6]])
    ref = checks["QCAT_admiredata_B_M022_h3000_cai_t=0"]["fwd_5"]
    np.testing.assert_allclose(ganged, ref["B_acc"], rtol=0, atol=5e-5 + 1e-9)
    assert np.abs(ganged - b_qcat).max() == pytest.approx(ref["max_abs_err_vs_qcat"], abs=1e-4)
    assert np.abs(ganged - b_qcat).max() < 0.025


def test_reproduce_item(checks):
    data = thesis.reproduce("admire-checks")
    assert set(data) == {"trim_M022_h3000", "trim_M05_h1000", "CL_max", "alpha_CL_max_deg",
                         "B_M05_h1000"}
    for key in ("trim_M022_h3000", "trim_M05_h1000"):
        assert set(data[key]) == {"alpha_deg", "elevon_deg", "throttle"}
        ref = checks[key + "_cai_t=0"]
        assert data[key]["alpha_deg"] == pytest.approx(ref["alpha_deg"], abs=1e-8)
        assert data[key]["throttle"] == pytest.approx(ref["tss"], abs=1e-9)
    # the M 0.22 trim's capture-air ratio is 0.627, between the cai = 0.6 and 1 values
    assert checks["CLmax_M0.22_h3000_cai0.6"]["CLmax"] < data["CL_max"]
    assert data["CL_max"] < checks["CLmax_M0.22_h3000_cai1.0"]["CLmax"]
    assert round(data["CL_max"], 2) == 1.51 and data["alpha_CL_max_deg"] == 32.0
    np.testing.assert_allclose(100 * np.array(data["B_M05_h1000"]),
                               checks["B_M05_h1000_central_1"], atol=5e-4 + 1e-9)
    json.dumps(data)
