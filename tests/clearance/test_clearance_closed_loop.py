"""The FCS evaluation: the sampled plant against the continuous linearisation (healthy and with a
stuck surface), the nominal loop, a hardover never notified reported as failing, and the
saturation time of a failed surface."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from flightopt.aircraft import linearize, simulate, trim
from flightopt.aircraft.actuators import SERVO_TIME_CONSTANT
from flightopt.clearance.closed_loop import PLANT_STATES, analyse_loop, linear_failures, sampled_plant
from flightopt.clearance.evaluate import evaluate_case, saturation_time
from flightopt.clearance.study import make_case, parse_study
from flightopt.fcs import Controller, fcs_config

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
    # the rudder stuck from t = 0: its servo row is the identity, its command does nothing
    stuck = parse_study(STUDY).failures[1]
    As, Bs = sampled_plant(tr, tr.params, linear_failures(stuck))
    assert As[n + 6] == pytest.approx(np.eye(n + 7)[n + 6], abs=1e-9)
    assert Bs[:, 6] == pytest.approx(np.zeros(n + 7), abs=1e-9)
    assert Bs[:, :6] == pytest.approx(Bp[:, :6], abs=1e-9)


def test_linearised_loop_predicts_the_nonlinear_closed_loop():
    """Half a second of the nonlinear sampled loop (Controller.step and the simulated plant, on
    the full 12-state airframe) after a q, β perturbation, minus the unperturbed run, against
    A^25 of loop_at_input(linearise_loop(...)). V is left out: the trim is not the loop's
    equilibrium (the allocator redistributes the surfaces at once), and the speed, the slowest
    state, follows that drift (a quarter off here); every angle, rate, surface and controller state
    agrees to 1 % of the largest deviation. The nominal loop is stable with every broken loop
    outside the Nichols diamond."""
    tr = trim(0.5, 1000.0)
    ctl = Controller(fcs_config(tr))
    r = np.array([0.0, tr.alpha, 0.0])
    s1 = ctl.step(ctl.initial_state(tr.x, tr.u[:8], r), tr.x, tr.u[:8], r)[0]
    A = analyse_loop(tr).A
    idx, K, dq, dbeta = list(PLANT_STATES), 25, 0.005, 0.0025

    def run(dq, dbeta):
        x = tr.x.copy()
        x[4] += dq
        x[2] += dbeta
        u, state = tr.u.copy(), s1
        for _ in range(K):
            delta = tr.u[:8].copy()
            delta[:7] = u[:7]
            state, uc, _, _ = ctl.step(state, x, delta, r)
            sim = simulate(x, T, np.concatenate([uc, [tr.u[7], tr.u[9]]]), u=u)
            x, u = sim.x[-1].copy(), tr.u.copy()
            u[:7] = sim.delta[-1, :7]
        return np.concatenate([x[idx], u[:7], state.z])

    nonlinear = run(dq, dbeta) - run(0.0, 0.0)
    w0 = np.zeros(A.shape[0])
    w0[4], w0[2] = dq, dbeta
    linear = np.linalg.matrix_power(A, K) @ w0
    scale = np.abs(nonlinear[1:]).max()
    assert scale > dq / 2  # the loop moved
    assert linear[1:] == pytest.approx(nonlinear[1:], abs=0.01 * scale)
    a = analyse_loop(tr)
    assert a.time_to_double == np.inf and np.all(a.margins > 1.0)
    assert np.exp(a.s.real * T) * np.exp(1j * a.s.imag * T) == pytest.approx(a.eigenvalues, abs=1e-12)


STUDY = {
    "name": "fcs", "evaluation": "fcs", "duration": 5.0,
    "envelope": {"points": [[0.5, 1000.0]]},
    "failures": [{"name": "none"},
                 {"name": "dr hardover never notified", "kind": "hardover", "surface": "dr",
                  "position_deg": 30.0, "time": 1.0},
                 {"name": "dr hardover notified", "kind": "hardover", "surface": "dr",
                  "position_deg": 30.0, "time": 1.0, "notified": True, "notify_delay": 0.5}],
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
    # from fly's allocation_error series (no longer NaN): within the default limit
    assert 0.0 <= r["allocation_error"] < 0.5 and r["allocation_error_pass"]
    assert r["passed"]


def test_hardover_never_notified_fails(rows):
    """A 30 deg rudder hardover at M 0.5: the load factor leaves [-3, 9] g. Linearised, the
    loop that still believes in its rudder has an unstable mode; told of the failure, the
    allocator leaves the rudder alone and the loop is stable again."""
    bad, good = rows["dr hardover never notified"], rows["dr hardover notified"]
    assert bad["status"] == "ok" and not bad["passed"]
    assert bad["nz_exceedance_pass"] is False
    assert 0 < bad["eigenvalue"] < np.inf
    assert good["eigenvalue"] == np.inf


def test_saturation_time_leaves_out_the_failed_surface_from_its_onset():
    s = parse_study(STUDY)
    t = np.arange(5) * T
    lo, hi = -np.ones((5, 7)), np.ones((5, 7))
    u = np.zeros((5, 7))
    u[:, 6] = 1.0  # the rudder at its upper limit throughout
    u[4, 0] = -1.0  # a canard at its lower limit at the last sample
    none, rudder = s.failures[0], s.failures[1]
    assert saturation_time(t, u, lo, hi, none, T) == pytest.approx(5 * T)
    late = replace(rudder, time=2 * T)
    assert saturation_time(t, u, lo, hi, late, T) == pytest.approx(3 * T)  # t = 0, T; and 4T
