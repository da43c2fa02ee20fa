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

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..aircraft import trim
from ..aircraft.admire import NOMINAL, Parameters
from ..aircraft.atmosphere import atmosphere_kernel
from ..aircraft.buildup import N_PARTS
from ..aircraft.engine import CAI_KG_PER_S, ENGINE_TIME_CONSTANT
from ..aircraft.eom import N_OUTPUTS, check_envelope, derivative_kernel
from ..exceptions import ArgumentTypeError, InvalidValueError, SolverError
from . import _kernels
from .controller import Controller
from .flown_loop import PLANT_STATES, T, classify_modes, jacobian
from .fly import _config, flight_setup
from .gains import ManoeuvreGains

__all__ = ["DesignLoop", "design_loop", "DesignFlight", "design_flight"]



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


@dataclass(frozen=True)
class DesignFlight:
    """A flight of the design loop (:func:`design_flight`), one value per FCS sample t_k = kT.

    Attributes
    ----------
    status : {"completed", "left the flight envelope"}
    t : ndarray, shape (N,)
    series : dict of str -> ndarray, shape (N,)
        alpha, beta, p_w, q, gamma, V, theta, phi of the airframe [SI].
    commands, modified_reference, reference_model : dict of str -> ndarray, shape (N,)
        r, r̄ and y_nom of each controlled signal, as in :class:`.fly.FlightResult`.
    mode : {"manoeuvre", "path"}
    trim : flightopt.aircraft.Trim
    """

    status: str
    t: np.ndarray
    series: dict
    commands: dict
    modified_reference: dict
    reference_model: dict
    mode: str
    trim: object = field(repr=False)

    def __getitem__(self, name):
        return self.series[name]

    @property
    def completed(self):
        """True if the flight reached its duration inside the envelope."""
        return self.status == "completed"


def design_flight(mach, altitude, commands, duration, **options):
    """Fly ``commands`` on the design loop: the FCS of :func:`.fly` with the moments it demands
    realised exactly (the input u = ω̇_w of (4.37) for the manoeuvring laws, u = q̇ of (4.47)
    for the flight-path law), the surfaces at trim.

    Every T = 0.02 s the FCS (:meth:`.Controller.step`: integral control and reference models
    of §11.1.3, the laws (11.1)–(11.2) or (4.48)–(4.49), the speed controller) gives its
    virtual control v = (C_l, C_m, C_n), before (7.15); over the sample the full rigid-body
    ADMIRE of :func:`design_loop` (forces with their rate and unsteady terms, thrust, gravity;
    RK4 at 0.01 s, engine lag) flies with the torque held,
    I ω̇ + ω × I ω = q̄ S diag(b, c̄, b) v / e,
    e = ``model_efficiency``: an allocator whose C_M is e times the aircraft's produces 1/e of
    the moment it is asked for (Fig. 11.7). The FCS's internal actuator model and previous
    command are kept at the trim surfaces, so the lift at ᾱ in (4.42) is that of the trim
    surfaces. The difference to :func:`.fly` is the moment generation: the allocation, the
    surfaces (their forces, limits and servos) and the allocator's static model of the moments.

    Parameters
    ----------
    mach, altitude, commands, duration
        As for :func:`.fly`.
    **options
        As for :func:`.fly`; those of the laws, the integral control, the speed controller,
        ``plant``, ``model`` and ``model_efficiency`` act (the allocation options do not).

    Returns
    -------
    DesignFlight

    Raises
    ------
    ArgumentTypeError, InvalidValueError
        As :func:`.fly`, before the first sample.
    """
    o, plant, tp, t, R, mode = flight_setup(mach, altitude, commands, duration, options, T)
    n = t.size
    ctl = Controller(_config(o, mode, tp, T))
    prm, geo, inertia = plant.vector(), plant.geometry(), plant.inertia()
    scale = np.array([geo[0] * geo[2], geo[0] * geo[1], geo[0] * geo[2]]) / o.model_efficiency
    held = np.concatenate([tp.u[:7], tp.u[:7]])  # δ̂ and u(t − T) of the controller state
    state = ctl.initial_state(tp.x, tp.u[:8], R[0])
    u = tp.u.copy()
    z = np.concatenate([tp.x, [tp.throttle]])  # airframe and engine (tss after the lag)
    dt = T / 2
    rec = np.zeros((n, 12))
    diag = np.zeros((n, 6))
    status = "completed"
    k_done = n

    def derivative(zs, torque, tss):
        x = zs[:12]
        w = x[3:6]
        u[9] = zs[12]
        wdot = np.linalg.solve(inertia, torque - np.cross(w, inertia @ w))
        return np.concatenate([_derivative(x, u, wdot, prm, geo),
                               [(tss - zs[12]) / ENGINE_TIME_CONSTANT]])

    for k in range(n):
        rec[k] = z[:12]
        state, _, tss, info = ctl.step(state, z[:12], tp.u[:8], R[k])
        state.z[8:22] = held
        diag[k] = info.values[10:16]
        torque = info["qbar"] * scale * info.values[7:10]
        for _ in range(2):
            k1 = derivative(z, torque, tss)
            k2 = derivative(z + dt / 2 * k1, torque, tss)
            k3 = derivative(z + dt / 2 * k2, torque, tss)
            k4 = derivative(z + dt * k3, torque, tss)
            z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        mach_now = z[0] / atmosphere_kernel(-z[11])[3]
        try:
            check_envelope(mach_now, z[1], z[2], -z[11])
        except InvalidValueError:
            status, k_done = "left the flight envelope", k + 1
            break
    rec, diag = rec[:k_done], diag[:k_done]
    series = {"alpha": rec[:, 1], "beta": rec[:, 2], "q": rec[:, 4], "V": rec[:, 0],
              "theta": rec[:, 7], "phi": rec[:, 8],
              "p_w": np.array([_kernels.wind_rates(x)[0] for x in rec]),
              "gamma": np.array([_kernels.flight_path_angle(x) for x in rec])}
    names = ("gamma",) if mode == "path" else ("p_w", "alpha", "beta")
    return DesignFlight(
        status=status, t=t[:k_done], series=series,
        commands={nm: R[:k_done, j] for j, nm in enumerate(names)},
        modified_reference={nm: diag[:, j] for j, nm in enumerate(names)},
        reference_model={nm: diag[:, 3 + j] for j, nm in enumerate(names)},
        mode=mode, trim=tp)
