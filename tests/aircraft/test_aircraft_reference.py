"""ADMIRE's own coefficient and state-derivative values (reference_points.npz, SPEC §12)."""

import numpy as np
import pytest

from flightopt.aircraft.admire import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    cg_moment_coefficients,
    coefficients,
    lift_drag,
)
from flightopt.aircraft.engine import CAI_AS_CODED
from flightopt.aircraft.eom import OUTPUT_NAMES as Y_NAMES
from flightopt.aircraft.eom import evaluate


@pytest.fixture(scope="module")
def ref(refdata):
    with np.load(refdata / "admire" / "reference_points.npz") as z:
        return {k: z[k] for k in z.files}


def test_layout_matches_reference_file(ref):
    assert tuple(ref["input_names"]) == INPUT_NAMES
    assert tuple(ref["output_names"]) == OUTPUT_NAMES


def test_all_coefficient_points(ref):
    got = coefficients(ref["inputs"])
    err = np.abs(got - ref["outputs"])
    assert err.max() < 1e-12, f"max deviation {err.max():.3g} at row {np.argmax(err.max(1))}"
    # every kind of point is exercised: grid, in-envelope, full box, special cases
    assert set(np.unique(ref["kind"])) == {0, 1, 2, 3}


def test_derived_columns(ref):
    out = coefficients(ref["inputs"])
    cl, cd = lift_drag(out, np.deg2rad(ref["inputs"][:, 2]))
    names = list(ref["derived_names"])
    np.testing.assert_allclose(cl, ref["derived"][:, names.index("CL")], rtol=0, atol=1e-12)
    np.testing.assert_allclose(cd, ref["derived"][:, names.index("CD")], rtol=0, atol=1e-12)
    np.testing.assert_allclose(cg_moment_coefficients(out),
                               ref["derived"][:, [names.index(n) for n in ("Cl_cg", "Cm_cg",
                                                                             "Cn_cg")]],
                               rtol=0, atol=1e-12)


def test_single_row_input(ref):
    row = ref["inputs"][5]
    np.testing.assert_allclose(coefficients(row), ref["outputs"][5:6], rtol=0, atol=1e-12)


def _all_derivatives(ref):
    dx = np.empty_like(ref["deriv_dx"])
    ys = []
    for i in range(dx.shape[0]):
        dx[i], y = evaluate(ref["deriv_x"][i], ref["deriv_u"][i], lagged=ref["deriv_prev"][i],
                            cai_model=CAI_AS_CODED, envelope=False)
        ys.append(y)
    return dx, np.array(ys)


def test_all_derivative_points(ref):
    dx, y = _all_derivatives(ref)
    want = ref["deriv_dx"]
    rel = np.abs(dx - want) / np.maximum(np.abs(want), 1e-300)
    assert rel.max() < 1e-10, f"max relative deviation {rel.max():.3g}"
    # the evaluation's own coefficients, Mach, load factors (deriv_aux)
    aux = ref["deriv_aux"]
    for j, name in enumerate(ref["deriv_aux_names"]):
        np.testing.assert_allclose(y[:, Y_NAMES.index(str(name))], aux[:, j],
                                   rtol=1e-10, atol=1e-13, err_msg=str(name))
    # ADMIRE's outputs: flight-path angle, CL/CD, total X/Z force and pitching moment
    yref = ref["deriv_y"]
    for col, name in ((21, "gamma"), (22, "CD"), (23, "CL"), (28, "X_total"),
                      (29, "Z_total"), (30, "M_total")):
        np.testing.assert_allclose(y[:, Y_NAMES.index(name)], yref[:, col], rtol=1e-10,
                                   atol=1e-9, err_msg=name)
