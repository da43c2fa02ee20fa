"""The loop the §11.2.1 tuning is designed for, linearised at a trim.

The gains of §11.2.1 are derived on (4.37): the angular acceleration ω̇_w is the input
(u = ω̇_w, "given a control law in terms of u = ω̇_w, we can determine which net torque T ...
is required", (4.38)), so the design neglects how that torque is made — allocation, surfaces,
servos and the 50 Hz sampling. :func:`design_loop` is that loop on the full aircraft:

* the laws (4.41), (4.42), (4.46) and the torque (11.2) exactly as the FCS computes them (the
  compiled :func:`._kernels.manoeuvre_law`, lift at ᾱ with the current rates, surfaces at
  trim, thrust neglected in f_α);
* **ideal moment generation**: the torque (11.2) is realised exactly, so the body angular
  acceleration is ω̇ = T_bw(α, β) ω̇_w^des; the surfaces stay at their trim deflections;
* the forces and kinematics of the nonlinear rigid-body model (2.6) of ADMIRE — lift and side
  force with their rate and unsteady (α̇, β̇, q̇, n_z) terms, thrust, gravity, speed and attitude
  — none of which the reduced models of §11.2.1 keep;
* commands p̄_w = 0, β̄ = 0 and ᾱ such that the trim is an equilibrium of the loop (ᾱ differs
  from the trim α by ≈ 0.01° because f_α neglects the thrust; integral action would settle
  there), no integral action.

Linearised by central differences (step 1e-6, relative above 1) in the states
(V, α, β, p, q, r, θ, φ). The modes are told apart by their eigenvectors (ΔV scaled by 1/V):
the roll mode is the real eigenvalue with the largest share of p, the short period the complex
pair with the largest share of (α, q), the Dutch roll the pair with the largest share of (β, r).
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..aircraft import trim
from ..aircraft.admire import NOMINAL, Parameters
from ..aircraft.buildup import N_PARTS
from ..aircraft.engine import CAI_KG_PER_S
from ..aircraft.eom import N_OUTPUTS, derivative_kernel
from ..exceptions import ArgumentTypeError, SolverError
from . import _kernels
from .flown_loop import PLANT_STATES, classify_modes, jacobian
from .gains import ManoeuvreGains

__all__ = ["DesignLoop", "design_loop"]



@dataclass(frozen=True)
class DesignLoop:
    """The §11.2.1 design loop linearised at a trim (:func:`design_loop`).

    Attributes
    ----------
    A : ndarray, shape (8, 8)
        ∂ẋ/∂x in (V, α, β, p, q, r, θ, φ) [SI].
    eigenvalues : ndarray, complex, shape (8,)
    roll : float
        Roll-mode eigenvalue [1/s] (target −1/τ_roll).
    short_period, dutch_roll : complex
        Eigenvalue of the mode with positive imaginary part [1/s] (target −ζω + jω√(1 − ζ²)).
    alpha_bar : float
        The command ᾱ at which the trim is an equilibrium [rad].
    mach, altitude : float
    """

    A: np.ndarray
    eigenvalues: np.ndarray
    roll: float
    short_period: complex
    dutch_roll: complex
    alpha_bar: float
    mach: float
    altitude: float


def _derivative(x, u, wdot, prm, geo):
    """ẋ of the airframe with the body angular acceleration set to ``wdot`` (ideal torque); the
    lagged terms (n_z, α̇, β̇, q̇) of the aerodynamics solved by fixed-point iteration with q̇ the
    imposed one (as :func:`flightopt.aircraft.eom.f` solves them for its own q̇)."""
    dx = np.empty(12)
    y = np.empty(N_OUTPUTS)
    lag = np.array([1.0, 0.0, 0.0, wdot[1]])
    for _ in range(100):
        derivative_kernel(x, u, prm, geo, lag, True, CAI_KG_PER_S, dx, y)
        new = np.array([y[2], dx[1], dx[2], wdot[1]])
        change = np.max(np.abs(new - lag) / (1.0 + np.abs(lag)))
        lag = new
        if change < 1e-15:
            break
    derivative_kernel(x, u, prm, geo, lag, True, CAI_KG_PER_S, dx, y)
    dx[3:6] = wdot
    return dx


def _law(x, rbar, gains, d7, dle, cai, prm, geo):
    """(ω̇_w^des of (4.41), (4.42), (4.46), and ω̇ = T_bw ω̇_w^des) at x."""
    parts = np.empty(N_PARTS)
    qbar, _ = _kernels.aero_kernel(x, d7, dle, cai, rbar[1], geo, parts, np.empty(0), False)
    cl = parts[1] * np.cos(rbar[1]) - parts[0] * np.sin(rbar[1])
    a = np.array(_kernels.manoeuvre_law(x, rbar, gains, cl, qbar, geo, prm, True, np.empty(3)))
    ca, sa, cb, sb = np.cos(x[1]), np.sin(x[1]), np.cos(x[2]), np.sin(x[2])
    t_bw = np.array([[ca * cb, -ca * sb, -sa], [sb, cb, 0.0], [sa * cb, -sa * sb, ca]])
    return a, t_bw @ a


def design_loop(mach, altitude, gains, *, params=None):
    """Linearise the §11.2.1 design loop (module docstring) at a level trim.

    Parameters
    ----------
    mach, altitude : float
        Flight case (altitude in m).
    gains : ManoeuvreGains
        Gains of (4.41), (4.42), (4.46) (e.g. from :func:`flightopt.fcs.tune`).
    params : flightopt.aircraft.Parameters, optional
        The aircraft (default nominal ADMIRE); the FCS is given the same.

    Returns
    -------
    DesignLoop

    Raises
    ------
    ArgumentTypeError
        ``gains`` is not a ManoeuvreGains, or ``params`` not a Parameters.
    SolverError
        No ᾱ makes the trim an equilibrium, or a mode is missing (e.g. non-oscillatory).
    """
    if not isinstance(gains, ManoeuvreGains):
        raise ArgumentTypeError("gains must be a ManoeuvreGains")
    params = NOMINAL if params is None else params
    if not isinstance(params, Parameters):
        raise ArgumentTypeError("params must be a flightopt.aircraft.Parameters")
    tr = trim(mach, altitude, params=params)
    prm, geo = params.vector(), params.geometry()
    k = np.array([gains.k_p, gains.k_q, gains.k_alpha, gains.k_r, gains.k_beta])
    d7, dle, cai = tr.u[:7].copy(), float(tr.u[7]), float(tr.outputs["cai"])

    def a2(alpha_bar):
        return _law(tr.x, np.array([0.0, alpha_bar, 0.0]), k, d7, dle, cai, prm, geo)[0][1]

    try:
        alpha_bar = brentq(a2, tr.alpha - 0.05, tr.alpha + 0.05, xtol=1e-14)
    except ValueError:
        raise SolverError("no alpha_bar within 3 deg of the trim alpha makes the trim an "
                          "equilibrium of the design loop") from None
    rbar = np.array([0.0, alpha_bar, 0.0])
    idx = list(PLANT_STATES)

    def f(xs):
        x = tr.x.copy()
        x[idx] = xs
        return _derivative(x, tr.u, _law(x, rbar, k, d7, dle, cai, prm, geo)[1], prm, geo)[idx]

    A = jacobian(f, tr.x[idx].copy())
    values, vectors = np.linalg.eig(A)
    roll, sp, dr = classify_modes(values, vectors, tr.x[0])
    return DesignLoop(A=A, eigenvalues=values, roll=roll, short_period=sp, dutch_roll=dr,
                      alpha_bar=float(alpha_bar), mach=float(tr.mach),
                      altitude=float(tr.altitude))
