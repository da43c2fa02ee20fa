"""The FCS evaluation: the sampled plant against the continuous linearisation, the nominal loop,
and a hardover never notified reported as failing."""

import numpy as np
import pytest
from scipy.linalg import expm

from flightopt.aircraft import linearize, trim
from flightopt.aircraft.actuators import SERVO_TIME_CONSTANT
from flightopt.clearance.closed_loop import PLANT_STATES, sampled_plant
from flightopt.clearance.evaluate import evaluate_case
from flightopt.clearance.study import make_case, parse_study

T = 0.02


def test_sampled_plant_is_the_zero_order_hold_of_the_continuous_linearisation():
    """RK4 over one sample (the simulation) against expm of the continuous Jacobians of
    flightopt.aircraft.linearize with the 0.05 s servos, commands held."""
    tr = trim(0.5, 1000.0)
    Ap, Bp = sampled_plant(tr, tr.params)
    lin = linearize(tr)
    idx = list(PLANT_STATES)
    n = len(idx)
    Ac = np.zeros((n + 7, n + 7))
    Ac[:n, :n] = lin.A[np.ix_(idx, idx)]
    Ac[:n, n:] = lin.B[idx, :7]
    Ac[n:, n:] = -np.eye(7) / SERVO_TIME_CONSTANT
    Bc = np.zeros((n + 7, 7))
    Bc[n:] = np.eye(7) / SERVO_TIME_CONSTANT
    M = np.zeros((n + 14, n + 14))
    M[:n + 7, :n + 7] = Ac
    M[:n + 7, n + 7:] = Bc
    E = expm(M * T)
    assert Ap == pytest.approx(E[:n + 7, :n + 7], abs=2e-5)
    assert Bp == pytest.approx(E[:n + 7, n + 7:], abs=2e-5)


STUDY = {
    "name": "fcs", "evaluation": "fcs", "duration": 5.0,
    "envelope": {"points": [[0.5, 1000.0]]},
    "failures": [{"name": "none"},
                 {"name": "droe hardover never notified", "kind": "hardover", "surface": "droe",
                  "position_deg": -30.0, "time": 1.0},
                 {"name": "droe hardover notified", "kind": "hardover", "surface": "droe",
                  "position_deg": -30.0, "time": 1.0, "notified": True, "notify_delay": 0.5}],
    "manoeuvres": [{"name": "roll step", "roll_deg_s": 60.0, "start": 2.5}],
}


@pytest.fixture(scope="module")
def rows():
    s = parse_study(STUDY)
    return {f.name: evaluate_case(s, make_case(s, f.name, "sweep", 0, f.name, "roll step", []))[0]
            for f in s.failures}


def test_nominal_closed_loop_is_stable_with_margins(rows):
    r = rows["none"]
    assert r["status"] == "ok"
    assert r["eigenvalue"] == np.inf and r["eigenvalue_pass"]
    assert r["stability_margin"] > 1.0
    assert r["passed"]


def test_hardover_never_notified_fails(rows):
    bad, good = rows["droe hardover never notified"], rows["droe hardover notified"]
    assert not bad["passed"]
    assert bad["score"] > good["score"]
