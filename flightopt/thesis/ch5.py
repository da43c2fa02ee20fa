"""Thesis chapter 5: rigid-body backstepping, the §5.4 example (Figs. 5.3, 5.4)."""

import numpy as np

from ..backstepping.rigid_body import (
    flight_variables,
    references,
    rigid_body_design,
    steady_state,
)
from ..backstepping.simulate import simulate
from ..units import deg2rad, rad2deg
from . import item

__all__ = ["SCENARIOS", "V_T0", "P_W_REF", "example_design", "command_schedule",
           "simulate_scenario"]

#: Step times [s] of the V_T (V_T0 → 4 m/s), α (0 → 30°) and p_w (0 → P_W_REF) commands; β_ref = 0.
#: Printed: V from (4, 0, 0) to (2√3, 0, 2) during the α step, the α step from t = 6 s in the
#: sequential run (Fig. 5.2), all commands at t = 2 s in the simultaneous one. Chosen: the
#: other step times.
SCENARIOS = {"sequential": {"VT": 1.0, "alpha": 6.0, "pw": 12.0},
             "simultaneous": {"VT": 2.0, "alpha": 2.0, "pw": 2.0}}
T_FINAL = 20.0
#: Initial speed [m/s]: not printed ("an increase in the total velocity"); chosen.
V_T0 = 3.0
#: Velocity-vector roll rate command [rad/s]: not printed. Chosen so that the simultaneous run's
#: worst sideslip is the printed −5° (β_min is close to linear in it, ≈ −1.8° per rad/s): a
#: calibration, not a check. The sequential run's β ≈ 0 is then a check.
P_W_REF = 2.8


def example_design():
    """§5.4: F_a = 0, unit mass and inertia, k₁ = k₄ = 1, k₂ = k₃ = 0.2."""
    return rigid_body_design(1.0, 0.2, 0.2, 1.0)


def command_schedule(times):
    """p(t) = (V_o, λ) for the step times ``times`` (dict with keys VT, alpha, pw); β_ref = 0."""

    def p(t):
        VT = 4.0 if t >= times["VT"] else V_T0
        alpha = deg2rad(30.0) if t >= times["alpha"] else 0.0
        pw = P_W_REF if t >= times["pw"] else 0.0
        return references(VT, alpha, 0.0, pw)

    return p


def simulate_scenario(name, samples=2001):
    """Simulate one §5.4 scenario from V = (V_T0, 0, 0), ω = 0 over 20 s.

    Returns (SimulationResult, flight variables (N, 4), reference function).
    """
    times = SCENARIOS[name]
    d = example_design()
    p = command_schedule(times)
    rhs = lambda t, x: np.asarray(d.closed_loop(x, p(t))).ravel()
    res = simulate(rhs, [V_T0, 0, 0, 0, 0, 0], T_FINAL, samples=samples,
                   breakpoints=sorted(set(times.values())))
    return res, flight_variables(res.x), p


@item("rigid-body", "§5.4 rigid-body backstepping: sequential and simultaneous commands")
def rigid_body():
    """Per scenario: min V_T [m/s] between the α command and the next command (or the end),
    peak |β| and the signed extremes β_min, β_max [deg] over the run (p_w^ref > 0 is a right
    roll), and |x(20 s) − x_o| (state (V, ω) against the §5.2 steady state of the final
    references, m/s and rad/s mixed)."""
    d = example_design()
    out = {}
    for name, times in SCENARIOS.items():
        res, fv, p = simulate_scenario(name)
        later = [t for t in times.values() if t > times["alpha"]]
        end = min(later) if later else T_FINAL
        window = (res.t >= times["alpha"]) & (res.t < end) if end > times["alpha"] else \
            res.t >= times["alpha"]
        x_o = steady_state(d, p(T_FINAL)).x
        out[name] = {
            "VT_min_during_alpha": float(np.min(fv[window, 0])),
            "beta_peak": float(rad2deg(np.max(np.abs(fv[:, 2])))),
            "beta_min": float(rad2deg(np.min(fv[:, 2]))),
            "beta_max": float(rad2deg(np.max(fv[:, 2]))),
            "final_error": float(np.linalg.norm(res.x[-1] - x_o)),
        }
    return out
