"""The flown FCS loop linearised about a trim, and gains that place its modes.

The discrete loop at T = 0.02 s:

* plant: one sample of the simulated aircraft (RK4 at 0.01 s, servos 0.05 s; limits inactive
  for small perturbations) from the state x_p = (V, α, β, p, q, r, θ, φ, δ_1..δ_7) with the
  seven surface commands u held, by central differences (ψ, the position and the engine,
  held in manoeuvring mode, do not act back on the loop);
* controller: :meth:`flightopt.fcs.Controller.step` with the working set frozen at the one the
  allocator reaches at the trim (``frozen=True``), by central differences in its state z (22:
  integrators, reference models, internal actuator model, previous command) and in its inputs
  (x_p, δ);

both about the plant's trim and the controller's initial state there. This is the loop the
aircraft flies — servos, the surfaces' forces, the plant's unsteady terms, the 50 Hz hold and
the allocation (9.1) included — unlike :func:`.design_loop.design_loop`, the loop §11.2.1
tunes (docs/fcs.md compares the two).
"""

from dataclasses import dataclass

import numpy as np

from ..aircraft import simulate
from ..exceptions import SolverError
from .controller import Controller
from .fly import fcs_config

__all__ = ["PLANT_STATES", "T", "jacobian", "sampled_plant", "linearise_loop", "classify_modes",
           "FlownLoop", "flown_loop"]

PLANT_STATES = (0, 1, 2, 3, 4, 5, 7, 8)  # V, α, β, p, q, r, θ, φ of flightopt.aircraft.eom
_STEP = 1e-6
T = 0.02
"""Sample time of the FCS and of its linearised loop [s]."""


def jacobian(f, z0):
    """∂f/∂z at z0 by central differences, step 1e-6 (relative above 1)."""
    cols = []
    for i in range(z0.size):
        h = _STEP * max(1.0, abs(z0[i]))
        zp, zm = z0.copy(), z0.copy()
        zp[i] += h
        zm[i] -= h
        cols.append((f(zp) - f(zm)) / (2.0 * h))
    return np.column_stack(cols)


def _plant_step(tr, params, failures, xp, command):
    """x_p after one sample T with the commands held (see the module docstring)."""
    x = tr.x.copy()
    x[list(PLANT_STATES)] = xp[:8]
    u = tr.u.copy()
    u[:7] = xp[8:]
    cmd = np.concatenate([command, [tr.u[7], tr.u[9]]])
    sim = simulate(x, T, cmd, u=u, params=params, failures=failures)
    return np.concatenate([sim.x[-1, list(PLANT_STATES)], sim.delta[-1, :7]])


def sampled_plant(tr, params, failures=()):
    """The plant sampled at T = 0.02 s about its trim: x_p(k+1) = Ap x_p(k) + Bp u(k).

    ``failures`` (:class:`flightopt.aircraft.Failure`) act from t = 0.

    Returns
    -------
    Ap : ndarray, shape (15, 15)
    Bp : ndarray, shape (15, 7)
        In x_p = (V, α, β, p, q, r, θ, φ, δ_1..δ_7) and the seven surface commands.
    """
    xp0 = np.concatenate([tr.x[list(PLANT_STATES)], tr.u[:7]])
    n = xp0.size
    AB = jacobian(lambda v: _plant_step(tr, params, failures, v[:n], v[n:]),
                  np.concatenate([xp0, tr.u[:7]]))
    return AB[:, :n], AB[:, n:]


def linearise_loop(tr, params, controller, state, r, failures=()):
    """Discrete plant (Ap, Bp, Cp) and controller (Ac, Bc, Cc, Dc) about a trim.

    Parameters
    ----------
    tr : Trim
        The plant's trim.
    params : Parameters
        The plant.
    controller : flightopt.fcs.Controller
    state : ControllerState
        The controller state at the trim, with the working set to freeze.
    r : ndarray, shape (3,)
        Commands at the trim.
    failures : sequence of Failure
        Of the plant, from t = 0.

    Returns
    -------
    tuple
        (Ap (15, 15), Bp (15, 7), Cp = I (15, 15), Ac (22, 22), Bc (22, 15), Cc (7, 22),
        Dc (7, 15)); the controller's input y is x_p.
    """
    xp0 = np.concatenate([tr.x[list(PLANT_STATES)], tr.u[:7]])
    n = xp0.size
    Ap, Bp = sampled_plant(tr, params, failures)
    nz = state.z.size

    def ctrl(v):
        z, y = v[:nz], v[nz:]
        x = tr.x.copy()
        x[list(PLANT_STATES)] = y[:8]
        delta = tr.u[:8].copy()
        delta[:7] = y[8:]
        new, u, _, _ = controller.step(type(state)(z, state.W.copy(), state.k, state.notified,
                                                   state.fixed_pos), x, delta, r, frozen=True)
        return np.concatenate([new.z, u])

    J = jacobian(ctrl, np.concatenate([state.z, xp0]))
    return Ap, Bp, np.eye(n), J[:nz, :nz], J[:nz, nz:], J[nz:, :nz], J[nz:, nz:]


def _pick(values, share, complex_pair):
    cand = (values.imag > 1e-9) if complex_pair else (np.abs(values.imag) <= 1e-9)
    if not np.any(cand):
        raise SolverError("the loop has no mode of the expected kind "
                          f"({'oscillatory' if complex_pair else 'real'})")
    return values[np.flatnonzero(cand)[np.argmax(share[cand])]]


def classify_modes(values, vectors, speed):
    """Roll, short-period and Dutch-roll eigenvalues of a linearised loop, by eigenvector.

    Parameters
    ----------
    values : ndarray, complex, shape (n,)
        Continuous-time eigenvalues [1/s] (of a sampled loop: log(z)/T).
    vectors : ndarray, complex, shape (n, n)
        Their eigenvectors (columns); rows 0–7 are (V, α, β, p, q, r, θ, φ) [SI], any further
        rows (surfaces, controller states, in rad) count in the norm only.
    speed : float
        V at the linearisation point [m/s] (ΔV/V makes the speed row comparable).

    Returns
    -------
    roll : float
        The real eigenvalue with the largest share of p.
    short_period, dutch_roll : complex
        The eigenvalues with positive imaginary part with the largest share of (α, q), (β, r).

    Raises
    ------
    SolverError
        No real or no oscillatory eigenvalue.
    """
    v = np.array(vectors, dtype=complex)
    v[0] /= speed
    mag = np.abs(v) ** 2
    total = np.sum(mag, axis=0)
    share = {rows: np.sum(mag[list(rows)], axis=0) / total for rows in ((3,), (1, 4), (2, 5))}
    return (float(_pick(values, share[(3,)], False).real),
            complex(_pick(values, share[(1, 4)], True)),
            complex(_pick(values, share[(2, 5)], True)))


@dataclass(frozen=True)
class FlownLoop:
    """The flown loop without integral action, linearised at a trim (:func:`flown_loop`).

    Attributes
    ----------
    A : ndarray, shape (29, 29)
        Closed-loop matrix, one sample T apart, in x_p (15) and the controller states that act
        without integral action: the internal actuator model and the previous command (14).
    eigenvalues : ndarray, complex, shape (29,)
        Its eigenvalues z.
    s : ndarray, complex
        log z / T [1/s] of the eigenvalues z ≠ 0.
    roll : float
    short_period, dutch_roll : complex
        The modes (:func:`classify_modes`) [1/s].
    """

    A: np.ndarray
    eigenvalues: np.ndarray
    s: np.ndarray
    roll: float
    short_period: complex
    dutch_roll: complex


def flown_loop(trim_point, gains, **options):
    """Linearise the flown loop (module docstring) with the manoeuvring ``gains`` at a trim.

    Parameters
    ----------
    trim_point : flightopt.aircraft.Trim
        The trim (its parameters are the plant's).
    gains : ManoeuvreGains
    **options
        As for :func:`flightopt.fcs.fly` (e.g. ``allocation``, ``model``); ``integral`` is off.

    Returns
    -------
    FlownLoop
    """
    options = {**options, "integral": False}
    ctl = Controller(fcs_config(trim_point, gains=gains, **options))
    tr = trim_point
    r = np.array([0.0, tr.alpha, 0.0])
    state = ctl.initial_state(tr.x, tr.u[:8], r)
    state = ctl.step(state, tr.x, tr.u[:8], r)[0]  # the allocator's working set at the trim
    Ap, Bp, Cp, Ac, Bc, Cc, Dc = linearise_loop(tr, tr.params, ctl, state, r)
    k = slice(8, 22)  # the integrators and reference models do not act on the loop
    A = np.block([[Ap + Bp @ Dc @ Cp, Bp @ Cc[:, k]], [Bc[k] @ Cp, Ac[k, k]]])
    z, vectors = np.linalg.eig(A)
    keep = np.abs(z) > 1e-12
    s = np.log(z[keep].astype(complex)) / T
    roll, sp, dr = classify_modes(s, vectors[:, keep], tr.x[0])
    return FlownLoop(A=A, eigenvalues=z, s=s, roll=roll, short_period=sp, dutch_roll=dr)
