"""Linear clearance analysis against closed forms: time to double, broken loops, Nichols margins."""

import math

import numpy as np
import pytest

from flightopt.clearance.criteria import CRITERIA, criteria_with_limits, passes, score
from flightopt.clearance.margins import (
    broken_loop_margins,
    frequency_response,
    loop_at_input,
    nichols_margin,
    time_to_double,
)
from flightopt.exceptions import InvalidValueError

T = 0.02


def test_time_to_double_maps_z_by_log():
    s = np.array([0.7 + 2j, 0.7 - 2j, -3.0, 0.2])
    assert time_to_double(np.exp(s * T), T) == pytest.approx(math.log(2) / 0.7, rel=1e-12)
    assert time_to_double(s) == pytest.approx(math.log(2) / 0.7, rel=1e-12)
    assert time_to_double(np.exp(np.array([-1.0, -0.1j]) * T), T) == math.inf
    assert time_to_double([0.0, 0.5], T) == math.inf  # z = 0 is infinitely stable


def test_time_to_double_counts_a_finite_difference_unit_eigenvalue_as_neutral():
    """|z| = 1 + 2e-11 (Re s = 1e-9 1/s, the bank angle of a linearised loop) is neutral; a
    doubling in an hour (Re s = ln 2 / 3600 = 1.9e-4 1/s) is still unstable."""
    assert time_to_double([1.0 + 2e-11, 0.9], T) == math.inf
    z = math.exp(math.log(2) / 3600 * T)
    assert time_to_double([1.0 + 2e-11, z], T) == pytest.approx(3600, rel=1e-9)
    assert time_to_double([1.0 + 2e-11], T, neutral=0.0) == pytest.approx(
        math.log(2) * T / math.log1p(2e-11), rel=1e-6)


def test_scalar_loop_broken_at_its_actuator():
    """x+ = a x + b u, u = -k x: closed loop a - b k; broken, L(z) = k b / (z - a)."""
    a, b, k = 1.05, 0.3, 2.0
    A = loop_at_input([[a]], [[b]], [[1.0]], None, None, None, [[-k]])
    assert A == pytest.approx(np.array([[a - b * k]]))
    Ab, bb, cb = loop_at_input([[a]], [[b]], [[1.0]], None, None, None, [[-k]], i=0)
    omega = np.array([0.1, 3.0, 50.0])
    z = np.exp(1j * omega * T)
    assert frequency_response(Ab, bb, cb, T, omega) == pytest.approx(k * b / (z - a))


def test_dynamic_controller_loop_matches_transfer_functions():
    """Plant 1/(z - a), controller C(z) = d + c/(z - e) (u = C y, negative sign inside d, c):
    L(z) = -C(z)/(z - a) broken at the input."""
    a, e, c, d = 0.9, 0.5, -0.4, -1.5
    Ab, bb, cb = loop_at_input([[a]], [[1.0]], [[1.0]], [[e]], [[1.0]], [[c]], [[d]], i=0)
    omega = np.array([0.3, 10.0])
    z = np.exp(1j * omega * T)
    want = -(d + c / (z - e)) / (z - a)
    assert frequency_response(Ab, bb, cb, T, omega) == pytest.approx(want)


def test_nichols_margin_of_a_delay_loop_is_its_gain_over_six_db():
    """L = K/z: constant gain, phase -ωT reaching -180 deg at the Nyquist frequency, where the
    diamond's gauge is |20 log10 K| / 6."""
    for K in (0.5, 0.8, 2.5):
        m = broken_loop_margins([[0.0]], [[1.0]], [[1.0]], None, None, None, [[-K]], T)
        assert m[0] == pytest.approx(abs(20 * math.log10(K)) / 6.0, rel=1e-9)


def test_nichols_margin_on_the_phase_axis():
    """|L| = 1 at phase -180 + 17.5 deg is half-way to the 35 deg vertex."""
    L = np.exp(1j * math.radians(-180 + 17.5))
    assert nichols_margin([L]) == pytest.approx(0.5)
    with pytest.raises(InvalidValueError, match="polygon"):
        nichols_margin([L], [[-100, 0], [-90, 5], [-80, 0]])  # does not contain (-180, 0)


def test_criteria_scores_and_overrides():
    aoa, eig = CRITERIA["aoa_exceedance"], CRITERIA["eigenvalue"]
    assert score(aoa, 30.0) == pytest.approx(1.2) and passes(aoa, 30.0) is False
    assert score(eig, 2.0) == pytest.approx(0.5) and passes(eig, 2.0) is True
    assert score(eig, math.inf) == 0.0 and passes(eig, math.nan) is None
    assert criteria_with_limits({"aoa_exceedance": 30.0})["aoa_exceedance"].limit == 30.0
    with pytest.raises(InvalidValueError, match="unknown criterion"):
        criteria_with_limits({"aoa": 30.0})
