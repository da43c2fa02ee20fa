"""The ``"fcs"`` evaluation: the ch. 11 FCS flying the uncertain, failed plant, and the closed
loop of the sampled FCS linearised about the plant's trim.

Linearisation (eigenvalue and stability-margin criteria): the discrete loop at T = 0.02 s,

* plant: one sample of the simulated aircraft (RK4 at 0.01 s, servos 0.05 s; limits inactive
  for small perturbations) from the state x_p = (V, α, β, p, q, r, θ, φ, δ_1..δ_7) with the
  seven surface commands u held, by central differences (ψ, the position and the engine,
  held in manoeuvring mode, do not act back on the loop);
* controller: :meth:`flightopt.fcs.Controller.step` with the working set frozen at the one the
  allocator reaches at the trim (``frozen=True``), by central differences in its state z (22:
  integrators, reference models, internal actuator model, previous command) and in its inputs
  (x_p, δ);

both about the plant's trim and the controller's initial state there (the FCS believes the
nominal model, so with uncertainties this is a trim of the plant, not an equilibrium of the
loop). The loop is broken at each of the seven actuators (:mod:`.margins`).
"""

import numpy as np

from ..aircraft import simulate, trim
from ..aircraft.actuators import Failure
from .evaluate import plant_parameters
from .margins import broken_loop_margins, loop_at_input, time_to_double

__all__ = ["fcs_commands", "fcs_criteria", "sampled_plant", "linearise_loop", "PLANT_STATES"]

PLANT_STATES = (0, 1, 2, 3, 4, 5, 7, 8)  # V, α, β, p, q, r, θ, φ of flightopt.aircraft.eom
_STEP = 1e-6


def fcs_commands(manoeuvre, alpha0):
    """``fly`` commands of a manoeuvre: α = α0 + pitch and p_w = roll while it is on, as
    breakpoint tables (a repeated time makes a step)."""
    s = manoeuvre.start
    e = s + manoeuvre.width
    if manoeuvre.kind == "step":
        shape = [(0.0, 0.0), (s, 0.0), (s, 1.0)]
    else:
        shape = [(0.0, 0.0), (s, 0.0), (s, 1.0), (e, 1.0), (e, 0.0)]
    out = {}
    if manoeuvre.pitch:
        out["alpha"] = [(t, alpha0 + manoeuvre.pitch * v) for t, v in shape]
    if manoeuvre.roll:
        out["p_w"] = [(t, manoeuvre.roll * v) for t, v in shape]
    return out


def _plant_step(tr, params, xp, command):
    """x_p after one sample T with the commands held (see the module docstring)."""
    x = tr.x.copy()
    x[list(PLANT_STATES)] = xp[:8]
    u = tr.u.copy()
    u[:7] = xp[8:]
    cmd = np.concatenate([command, [tr.u[7], tr.u[9]]])
    sim = simulate(x, 0.02, cmd, u=u, params=params)
    return np.concatenate([sim.x[-1, list(PLANT_STATES)], sim.delta[-1, :7]])


def _jacobian(f, z0):
    cols = []
    for i in range(z0.size):
        h = _STEP * max(1.0, abs(z0[i]))
        zp, zm = z0.copy(), z0.copy()
        zp[i] += h
        zm[i] -= h
        cols.append((f(zp) - f(zm)) / (2.0 * h))
    return np.column_stack(cols)


def sampled_plant(tr, params):
    """The plant sampled at T = 0.02 s about its trim: x_p(k+1) = Ap x_p(k) + Bp u(k).

    Returns
    -------
    Ap : ndarray, shape (15, 15)
    Bp : ndarray, shape (15, 7)
        In x_p = (V, α, β, p, q, r, θ, φ, δ_1..δ_7) and the seven surface commands.
    """
    xp0 = np.concatenate([tr.x[list(PLANT_STATES)], tr.u[:7]])
    n = xp0.size
    AB = _jacobian(lambda v: _plant_step(tr, params, v[:n], v[n:]),
                   np.concatenate([xp0, tr.u[:7]]))
    return AB[:, :n], AB[:, n:]


def linearise_loop(tr, params, controller, state, r):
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

    Returns
    -------
    tuple
        (Ap (15, 15), Bp (15, 7), Cp = I (15, 15), Ac (22, 22), Bc (22, 15), Cc (7, 22),
        Dc (7, 15)); the controller's input y is x_p.
    """
    xp0 = np.concatenate([tr.x[list(PLANT_STATES)], tr.u[:7]])
    n = xp0.size
    Ap, Bp = sampled_plant(tr, params)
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

    J = _jacobian(ctrl, np.concatenate([state.z, xp0]))
    return Ap, Bp, np.eye(n), J[:nz, :nz], J[:nz, nz:], J[nz:, :nz], J[nz:, nz:]


def _linear_criteria(study, tr, params):
    from ..fcs import Controller, fcs_config

    ctl = Controller(fcs_config(tr))
    r = np.array([0.0, tr.alpha, 0.0])
    state = ctl.initial_state(tr.x, tr.u[:8], r)
    state = ctl.step(state, tr.x, tr.u[:8], r)[0]  # the allocator's working set at the trim
    Ap, Bp, Cp, Ac, Bc, Cc, Dc = linearise_loop(tr, params, ctl, state, r)
    A = loop_at_input(Ap, Bp, Cp, Ac, Bc, Cc, Dc)
    t2 = time_to_double(np.linalg.eigvals(A), study.sample_time)
    margins = broken_loop_margins(Ap, Bp, Cp, Ac, Bc, Cc, Dc, study.sample_time, study.polygon)
    return t2, float(np.min(margins))


def fcs_criteria(study, case):
    """Criteria of the ``"fcs"`` evaluation and the :class:`flightopt.fcs.FlightResult`.

    α and n_z (at the pilot station, the load factor :func:`flightopt.fcs.fly` records) come
    from the nonlinear run, saturation from its commands on the position limits, eigenvalues
    and margins from :func:`linearise_loop` of the nominal-failure-free loop at the plant's
    trim. The allocation error is not evaluated (NaN): ``fly`` does not record B u − v.
    """
    from ..fcs import fly

    params = plant_parameters(study, case)
    fc = next(f for f in study.failures if f.name == case["failure"])
    man = next(m for m in study.manoeuvres if m.name == case["manoeuvre"])
    tr = trim(case["mach"], case["altitude"], params=params)
    failures = [] if fc.kind == "none" else [Failure(fc.surface, fc.kind, fc.time, fc.position,
                                                      fc.effectiveness)]
    notify = fc.time + fc.notify_delay if failures and fc.notified else None
    res = fly(case["mach"], case["altitude"], fcs_commands(man, tr.alpha), study.duration,
              plant=params, failures=failures, notify_at=notify)
    nz = res["nz_pilot"]
    nz_use = max(float(np.max((nz - 1.0) / (study.nz_max - 1.0))),
                 float(np.max((1.0 - nz) / (1.0 - study.nz_min))))
    u = np.column_stack(list(res.surface_command.values()))
    at_limit = np.any((u <= res.lower + 1e-6) | (u >= res.upper - 1e-6), axis=1)
    t2, margin = _linear_criteria(study, tr, params)
    values = dict(aoa_exceedance=float(np.degrees(np.max(res["alpha"]))), nz_exceedance=nz_use,
                  saturation_time=float(np.count_nonzero(at_limit) * res.sample_time),
                  eigenvalue=t2, stability_margin=margin, allocation_error=float("nan"))
    return values, res
