"""The LQ tools on python-control StateSpace objects, cross-checked against control.lqr and
control.dcgain (python-control's own Riccati solver and frequency response)."""

import numpy as np
import pytest
import scipy.linalg

control = pytest.importorskip("control", reason="python-control not installed: pip install "
                              "'flightopt[control]'")

from flightopt.exceptions import ArgumentTypeError, InvalidValueError  # noqa: E402
from flightopt.lq import actuator_lq_design, lq2ca, virtual_control_split  # noqa: E402
from flightopt.lq.statespace import (  # noqa: E402
    allocated_lq_design_statespace,
    closed_loop_statespace,
    lq_design_statespace,
    model_from_statespace,
    to_statespace,
)
from flightopt.thesis.ch10 import admire_lq_example  # noqa: E402


@pytest.fixture(scope="module")
def ex():
    return admire_lq_example()


def test_design1_gains_equal_control_lqr(ex):
    m = ex.model
    sys = control.ss(m.A, m.B, m.C, 0)
    gains = lq_design_statespace(sys, ex.Q1, ex.R1)
    K, S, E = control.lqr(sys, ex.Q1, ex.R1)
    np.testing.assert_allclose(gains.K, K, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(gains.riccati, S, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(gains.closed_loop)),
                               np.sort_complex(E), rtol=1e-8)


def test_closed_loop_tracks_the_reference_in_steady_state(ex):
    m = ex.model
    sys = control.ss(m.A, m.B, m.C, 0)
    cl = closed_loop_statespace(sys, lq_design_statespace(sys, ex.Q1, ex.R1))
    assert isinstance(cl, control.StateSpace) and cl.dt == 0
    np.testing.assert_allclose(control.dcgain(cl), np.eye(3), atol=1e-9)


def test_design2_through_statespace_equals_design1_with_converted_weights(ex):
    """Thm. 10.3/10.4: with the weights of lq2ca, Design 2 gives Design 1's feedback."""
    m = ex.model
    B_v, B = virtual_control_split(m.B, ex.virtual_rows)
    R2, W = lq2ca(B, ex.R1)
    d2 = allocated_lq_design_statespace(control.ss(m.A, B_v, m.C, 0), B, ex.Q1, R2, W)
    K1, _, _ = control.lqr(control.ss(m.A, B_v @ B, m.C, 0), ex.Q1, ex.R1)
    np.testing.assert_allclose(d2.K, K1, rtol=1e-7, atol=1e-9)
    cl = closed_loop_statespace(control.ss(m.A, B_v @ B, m.C, 0), d2)
    np.testing.assert_allclose(control.dcgain(cl), np.eye(3), atol=1e-9)


def test_design3_on_the_augmented_statespace(ex):
    sys = to_statespace(ex.model)  # actuator positions as states
    assert sys.nstates == ex.model.n + ex.model.m
    Q = scipy.linalg.block_diag(ex.Q1, np.zeros((ex.model.m, ex.model.m)))
    K, _, _ = control.lqr(sys, Q, ex.R1)
    np.testing.assert_allclose(actuator_lq_design(ex.model, ex.Q1, ex.R1).K, K, rtol=1e-7,
                               atol=1e-9)
    back = model_from_statespace(control.ss(ex.model.A, ex.model.B, ex.model.C, 0), 20.0)
    np.testing.assert_array_equal(back.augmented()[0], sys.A)


def test_rejects_discrete_time_feedthrough_and_non_statespace(ex):
    m = ex.model
    with pytest.raises(InvalidValueError, match="continuous-time"):
        lq_design_statespace(control.ss(m.A, m.B, m.C, 0, 0.02), ex.Q1, ex.R1)
    with pytest.raises(InvalidValueError, match="D = 0"):
        lq_design_statespace(control.ss(m.A, m.B, m.C, np.ones((3, 4))), ex.Q1, ex.R1)
    with pytest.raises(ArgumentTypeError, match="control.StateSpace"):
        lq_design_statespace((m.A, m.B, m.C), ex.Q1, ex.R1)
