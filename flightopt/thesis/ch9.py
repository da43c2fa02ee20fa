"""Thesis ch. 9: dynamic control allocation for ADMIRE at Mach 0.5, 1000 m (§9.3)."""

from dataclasses import dataclass

import numpy as np

from ..allocation import (
    dynamic_allocation_filter,
    filter_eigenvalue_check,
    simulate_dynamic_allocation,
    steady_state_distribution,
)
from ..units import deg2rad
from . import item

__all__ = ["AdmireDynamicExample", "admire_dynamic_example", "pitch_roll_demand",
           "simulate_pitch_roll"]

ACTUATORS = ("right canard", "left canard", "right outer elevon", "right inner elevon",
             "left inner elevon", "left outer elevon", "rudder")
CANARDS = (0, 1)


@dataclass(frozen=True)
class AdmireDynamicExample:
    """The data of §9.3 (controls in ADMIRE's order, see ``ACTUATORS``; SI units).

    Attributes
    ----------
    B : ndarray, shape (3, 7)
        Roll, pitch, yaw effectiveness per rad.
    plim, rlim : ndarray, shape (7, 2)
        Position [rad] and rate [rad/s] limits ``[min, max]``.
    T : float
        Sample time [s].
    W1, W2 : ndarray, shape (7, 7)
        Position and rate weights of eq. (9.1).
    S : ndarray, shape (7, 3)
        Steady-state distribution (9.9): min ||u_s|| s.t. B u_s = v, canards at 0.
    """

    B: np.ndarray
    plim: np.ndarray
    rlim: np.ndarray
    T: float
    W1: np.ndarray
    W2: np.ndarray
    S: np.ndarray


def admire_dynamic_example():
    """The §9.3 design data; S is computed by :func:`steady_state_distribution`."""
    B = 1e-2 * np.array([[0.5, -0.5, -4.9, -4.3, 4.3, 4.9, 2.4],
                         [8.8, 8.8, -8.4, -13.8, -13.8, -8.4, 0.0],
                         [-1.7, 1.7, -0.5, -2.2, 2.2, 0.5, -8.8]])
    pmin = deg2rad(np.array([-55, -55, -30, -30, -30, -30, -30], float))
    pmax = deg2rad(np.array([25, 25, 30, 30, 30, 30, 30], float))
    rate = deg2rad(np.array([50, 50, 150, 150, 150, 150, 100], float))
    S = steady_state_distribution(B, fixed=CANARDS).S
    return AdmireDynamicExample(B, np.column_stack([pmin, pmax]), np.column_stack([-rate, rate]),
                                0.02, 2.0 * np.eye(7),
                                np.diag([5.0, 5.0, 10.0, 10.0, 10.0, 10.0, 10.0]), S)


def pitch_roll_demand(T, duration=4.0, pitch=0.05, roll=0.03):
    """A pitch step at 0.5 s, then a roll pulse from 2 s to 3 s (virtual control units).

    Returns
    -------
    t : ndarray, shape (N,)
    v : ndarray, shape (3, N)
        (roll, pitch, yaw) demand.
    """
    t = np.arange(0.0, duration, T)
    v = np.zeros((3, t.size))
    v[1] = pitch * (t >= 0.5)
    v[0] = roll * ((t >= 2.0) & (t < 3.0))
    return t, v


def simulate_pitch_roll(ex=None):
    """The constrained dynamic allocator of §9.3 along :func:`pitch_roll_demand`.

    Returns
    -------
    t : ndarray, shape (N,)
    v : ndarray, shape (3, N)
    trace : AllocationTrace
    """
    ex = ex or admire_dynamic_example()
    t, v = pitch_roll_demand(ex.T)
    trace = simulate_dynamic_allocation(ex.B, v, ex.plim, ex.W1, ex.W2, ex.rlim, ex.T, S=ex.S)
    return t, v, trace


@item("ch9", "Dynamic control allocation filter for ADMIRE (§9.3, Thm. 9.1, eq. (9.9))")
def ch9():
    ex = admire_dynamic_example()
    filt = dynamic_allocation_filter(ex.B, ex.W1, ex.W2, ex.T, ex.S)
    static = dynamic_allocation_filter(ex.B, ex.W1, np.zeros((7, 7)), ex.T)
    return {"S": ex.S, "F": filt.F, "G": filt.G, "E": filt.E, "G_tot": filt.G_tot,
            "eig_F": filter_eigenvalue_check(filt).eigenvalues, "static": {"G": static.G_tot}}


@item("ch9-sim", "Constrained dynamic allocation of a pitch step and a roll pulse (§9.3)")
def ch9_sim():
    t, v, trace = simulate_pitch_roll()
    canard = np.abs(trace.u[list(CANARDS)]).max(axis=0)
    change = np.flatnonzero(np.any(np.diff(v, axis=1) != 0, axis=0))  # last sample before
    settled = np.append(change[1:], t.size - 1)  # the last sample of each hold after a change
    return {"max_canard": float(canard.max()), "canard_before_each_change": canard[settled],
            "times": t[settled], "max_err": float(trace.err.max()),
            "max_iterations": int(trace.iterations.max())}


@item("table9.1", "Trimmed C_D at t = 0.9 s for the three allocation strategies of §9.3, flown "
      "in closed loop with flightopt's FCS (the ADMIRE-FCS row is not reproducible)")
def table9_1():
    from ..fcs.scenarios import run_scenario  # noqa: PLC0415 - the FCS sits above ch. 9

    res = run_scenario("fig9.4", duration=1.0)
    out = {}
    for label, run in res.runs.items():
        k = int(round(0.9 / run.sample_time))
        out[label] = float(run["CD"][k])
    return out
