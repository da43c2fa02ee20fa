"""Thesis chapter 6: input-disturbance rejection (§6.4.1 water tanks, §6.4.2 magnetic levitation)."""

import casadi as ca
import numpy as np

from ..backstepping.disturbance import (
    adaptive_design,
    certainty_equivalence_design,
    integral_design,
    observer_design,
)
from ..backstepping.examples import (
    MAGLEV,
    maglev_acceleration,
    maglev_input,
    maglev_lq_gains,
    maglev_system,
    water_tank_rates,
    water_tank_system,
)
from ..backstepping.simulate import simulate
from . import item

__all__ = ["TANKS", "tank_designs", "simulate_tanks", "MAGLEV_RUN", "maglev_design",
           "simulate_maglev"]

#: §6.4.1 scenario: reference, leak, inflow and their times [m, m³/s, s].
TANKS = {"r": 4.0, "x0": (1.0, 1.0), "theta": -3.0, "t_leak": 40.0, "inflow": 1.0,
         "t_inflow": 70.0, "t_final": 100.0, "box": ((0.25, 20.0), (0.25, 20.0))}


def tank_designs():
    """Nominal law (6.16) a = 1, b = 0.5 with the three §6.4.1 estimators.

    * observer: the reduced observer of x₁ with k₁ = 1, k₂ = 0.5 (poles −0.5 ± 0.5i) and
      u = k(x) − θ̂. As the thesis argues, this is Thm. 6.2 for the b = 0 law k₀ with Γ = b: the
      extra term −Γ(V_xB)ᵀ = b(r − x₁) of (6.6) is the b-term of (6.16);
    * adaptive: Thm. 6.1 with γₐ = 0.3, θ̂̇ = γₐ(x₁ − r) (6.17), i.e. u = (6.18);
    * integral: θ̂̇ = γᵢ(x₂ − r), γᵢ = 0.1.
    """
    s = water_tank_system(a=1.0, b=0.5)
    r = TANKS["r"]
    return {
        "observer": observer_design(water_tank_system(a=1.0, b=0.0), 1.0, 0.5, 0.5,
                                    observed=[0]),
        "adaptive": adaptive_design(s, 0.3),
        "integral": integral_design(s, 0.1, s.x[1] - s.p, equilibrium=[r, r], p_value=[r]),
    }


def simulate_tanks(design, samples=4001):
    """The Fig. 6.3 scenario for one design; returns (SimulationResult, theta_hat samples)."""
    c = TANKS
    n = 2

    def rhs(t, s):
        x = np.maximum(s[:n], 0.0)
        u = float(design.control(x, s[n:], c["r"]))
        theta = c["theta"] if t >= c["t_leak"] else 0.0
        inflow = c["inflow"] if t >= c["t_inflow"] else 0.0
        zdot = np.asarray(design.controller_rate(x, s[n:], c["r"])).ravel()
        return np.r_[water_tank_rates(s[:n], u, theta, inflow), zdot]

    x0 = np.array(c["x0"])
    res = simulate(rhs, np.r_[x0, design.initial_state(x0)], c["t_final"], samples=samples,
                   breakpoints=(c["t_leak"], c["t_inflow"]), method="LSODA")
    theta_hat = np.asarray(design.estimate(res.x[:, n:].T)).ravel()
    return res, theta_hat


def _first_crossing(t, y, level, after):
    """First time ≥ ``after`` where y reaches ``level`` (from above, level < 0), interpolated."""
    idx = np.flatnonzero((t >= after) & (y <= level))
    if idx.size == 0:
        return None
    i = int(idx[0])
    if i == 0 or t[i - 1] < after:
        return float(t[i])
    return float(np.interp(level, [y[i], y[i - 1]], [t[i], t[i - 1]]))


@item("water-tanks", "§6.4.1 two water tanks: observer, adaptive and integral rejection (Fig. 6.3)")
def water_tanks():
    """Per method: x₂ − r [m] at 70 s (after the leak) and at 100 s (after the inflow), the
    time [s] after 40 s for θ̂ to reach 90 % of θ (None if it never does), and x₁ [m] at 100 s
    (the adaptive law (6.18) holds the upper tank at x₁ = r = 4)."""
    c = TANKS
    out = {}
    for name, d in tank_designs().items():
        res, th = simulate_tanks(d)
        i70 = int(np.argmin(np.abs(res.t - c["t_inflow"])))
        t90 = _first_crossing(res.t, th, 0.9 * c["theta"], c["t_leak"])
        out[name] = {
            "err_after_leak": float(res.x[i70, 1] - c["r"]),
            "err_after_inflow": float(res.x[-1, 1] - c["r"]),
            "t90_theta": None if t90 is None else t90 - c["t_leak"],
            "x1_final": float(res.x[-1, 0]),
        }
    return out


#: §6.4.2 stand-in for the two hardware experiments (Figs 6.5, 6.6 are measurements; the
#: thesis prints no numbers of the runs, so everything here except the law, the observer and the
#: model parameters is chosen):
#:
#: * ``force_ratio``: the true magnet force is 6.6 % above the force of the parameter
#:   estimates, so that θ = −g(1 − 1/r_F) ≈ −0.61 at hover, inside the −0.45…−0.85 of
#:   Fig. 6.5 (one value: the stand-in has no operating-point dependence);
#: * experiment 1: a square-wave reference (levels, half period) long enough for the slow
#:   closed-loop pole −0.14 of K = (14, 100) to settle, with and without θ̂ in (6.19);
#: * experiment 2: a constant reference; a second ball attached at ``t_attach`` (Fig. 6.6:
#:   between t = 2 and 3 s) feeling the share ``second_ball_share`` of the magnet's force on the
#:   first. Δθ = (g/r_F)(1 − s)/(1 + s), so s = 0 gives the 9.8 the text rules out and
#:   s = 0.30 the "about 5" it reports: s is fitted to the text, not a check of it.
MAGLEV_RUN = {"force_ratio": 1.066, "r_levels": (0.2, 0.3), "half_period": 40.0,
              "t_final_square": 150.0, "x0": (0.2, 0.0), "box": ((-1.0, 1.0), (-2.0, 2.0)),
              "r_constant": 0.25, "t_attach": 2.5, "second_ball_share": 0.30,
              "t_final_attach": 60.0}


def _square_wave(t):
    c = MAGLEV_RUN
    return c["r_levels"][int(t // c["half_period"]) % 2]


def maglev_design():
    """Cor. 6.1: the LQ PD law (R = R₀ = 1) with the reduced observer of x₂, k = (1.4, 1.0)."""
    return certainty_equivalence_design(maglev_system(), 1.4, 1.0, 1.0, MAGLEV_RUN["box"], [0.0],
                                        observed=[1])


def simulate_maglev(adaptation, experiment="square", samples=4001):
    """One stand-in experiment: ``"square"`` (Fig. 6.5) or ``"attach"`` (Fig. 6.6); with
    ``adaptation`` False the θ̂ term of (6.19) is left out. Returns (SimulationResult,
    reference samples, θ̂ samples or None)."""
    c = MAGLEV_RUN
    s = maglev_system()
    design = maglev_design() if adaptation else None
    square = experiment == "square"
    reference = _square_wave if square else (lambda t: c["r_constant"])
    n = 2
    s_k = ca.Function("k", [s.x, s.p], [s.k])

    def rhs(t, y):
        r = reference(t)
        share = None if square or t < c["t_attach"] else c["second_ball_share"]
        if design is None:
            v, zdot = float(s_k(y[:n], r)), np.zeros(0)
        else:
            v = float(design.control(y[:n], y[n:], r))
            zdot = np.asarray(design.controller_rate(y[:n], y[n:], r)).ravel()
        u = maglev_input(y[0], v)
        return np.r_[y[1], maglev_acceleration(y[0], u, c["force_ratio"], share), zdot]

    x0 = np.array(c["x0"] if square else (c["r_constant"], 0.0))
    z0 = design.initial_state(x0) if design is not None else np.zeros(0)
    if not square and design is not None:
        # started from the single-ball steady state: θ̂ = θ = −g(1 − 1/r_F)
        z0 = design.initial_state(x0, [-MAGLEV["g"] * (1 - 1 / c["force_ratio"])])
    t_final = c["t_final_square"] if square else c["t_final_attach"]
    cuts = (list(np.arange(c["half_period"], t_final, c["half_period"])) if square
            else [c["t_attach"]])
    res = simulate(rhs, np.r_[x0, z0], t_final, samples=samples, breakpoints=cuts,
                   method="LSODA")
    th = None if design is None else np.asarray(design.estimate(res.x[:, n:].T)).ravel()
    return res, np.array([reference(t) for t in res.t]), th


@item("maglev", "§6.4.2 magnetic levitation: LQ PD law with and without observer adaptation "
      "(simulated stand-in for the hardware experiments of Figs 6.5, 6.6)")
def maglev():
    """LQ gains K_P, K_D; x₁ − r at the end of the square wave with and without θ̂; θ̂ there;
    and the rise of θ̂ when the second ball is attached (Fig. 6.6, the text: about 5)."""
    KP, KD, _ = maglev_lq_gains()
    errs, theta_end = {}, None
    for adaptation in (True, False):
        res, r, th = simulate_maglev(adaptation, "square")
        errs[adaptation] = float(res.x[-1, 0] - r[-1])
        if th is not None:
            theta_end = float(th[-1])
    res, r, th = simulate_maglev(True, "attach")
    before = th[np.searchsorted(res.t, MAGLEV_RUN["t_attach"]) - 1]
    return {"K_P": KP, "K_D": KD, "steady_error_with_adaptation": errs[True],
            "steady_error_without": errs[False], "theta_hat_square_end": theta_end,
            "theta_hat_rise_second_ball": float(th[-1] - before),
            "attach_error_final": float(res.x[-1, 0] - r[-1])}
