"""The ``"fcs"`` evaluation: the ch. 11 FCS flying the uncertain, failed plant, and the closed
loop of the sampled FCS linearised about the plant's trim.

Linearisation (eigenvalue and stability-margin criteria): the discrete loop at T = 0.02 s of
:mod:`flightopt.fcs.flown_loop` (one sample of the simulated plant and
:meth:`flightopt.fcs.Controller.step` with a frozen working set, by central differences),
both about the plant's trim and the controller's initial state there (the FCS believes the
nominal model, so with uncertainties this is a trim of the plant, not an equilibrium of the
loop). A failed surface is frozen at its trim position (stuck and hardover alike: the linear
analysis sees the loss of the surface, the nonlinear run also its offset) or keeps its
remaining effectiveness (loss); a notified FCS holds it there from the first sample, with the
ganging :func:`flightopt.fcs.fly` uses when failures are given. The loop is broken at each of
the seven actuators (:mod:`.margins`). :func:`sampled_plant` and :func:`linearise_loop` are
re-exported from :mod:`flightopt.fcs.flown_loop`.
"""

from dataclasses import dataclass

import numpy as np

from ..aircraft import trim
from ..aircraft.actuators import Failure
from ..fcs.flown_loop import PLANT_STATES, T, linearise_loop, sampled_plant
from .evaluate import COMMANDED, failure_case, plant_failures, plant_parameters, saturation_time
from .margins import NICHOLS_POLYGON, broken_loop_margins, loop_at_input, time_to_double

__all__ = ["fcs_commands", "fcs_criteria", "linear_failures", "sampled_plant", "linearise_loop",
           "LoopAnalysis", "analyse_loop", "clear_cache", "PLANT_STATES", "T"]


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


def linear_failures(failure):
    """The :class:`~flightopt.aircraft.Failure` list the linearisation uses for a
    :class:`~.study.FailureCase` (module docstring): from t = 0, stuck where it is or its loss."""
    if failure.kind == "none":
        return []
    if failure.kind == "loss":
        return [Failure(failure.surface, "loss", 0.0, None, failure.effectiveness)]
    return [Failure(failure.surface, "stuck", 0.0)]


_LINEAR = {}  # this process's last linear criteria, by plant (see _linear_criteria)
_LINEAR_KEEP = 64


def clear_cache():
    """Forget this process's memoised linearisations (for timing the evaluation)."""
    _LINEAR.clear()


def _linear_criteria(study, case, tr, params, failure):
    """Time to double and the least Nichols margin of the linearised loop; memoised per
    process on what they depend on (not the manoeuvre)."""
    key = (case["mach"], case["altitude"], tuple((n, case[n]) for n, _, _ in study.uncertainty),
           failure, study.sample_time, study.polygon)
    if key not in _LINEAR:
        if len(_LINEAR) >= _LINEAR_KEEP:
            _LINEAR.pop(next(iter(_LINEAR)))
        a = analyse_loop(tr, params, failure, study.polygon)
        _LINEAR[key] = (a.time_to_double, float(np.min(a.margins)))
    return _LINEAR[key]


@dataclass(frozen=True)
class LoopAnalysis:
    """The sampled FCS loop linearised about a trim (:func:`analyse_loop`).

    Attributes
    ----------
    A : ndarray, shape (37, 37)
        Closed-loop matrix in (x_p (15), controller state z (22)), one sample T apart.
    eigenvalues : ndarray, complex, shape (37,)
        Its eigenvalues z.
    s : ndarray, complex, shape (37,)
        ln z / T [1/s] (−inf + 0j for z = 0).
    time_to_double : float
        Of the most unstable eigenvalue [s] (:func:`.margins.time_to_double`); inf if stable.
    margins : ndarray, shape (7,)
        Nichols margin of the loop broken at each actuator (drc, dlc, droe, drie, dlie, dloe,
        dr); 1 = on the exclusion polygon.
    sample_time : float
        T [s].
    """

    A: np.ndarray
    eigenvalues: np.ndarray
    s: np.ndarray
    time_to_double: float
    margins: np.ndarray
    sample_time: float = T


def analyse_loop(tr, params=None, failure=None, polygon=NICHOLS_POLYGON):
    """Linearise the ch. 11 FCS (nominal model) with the plant ``params`` about the trim ``tr``.

    Parameters
    ----------
    tr : Trim
        The plant's trim.
    params : Parameters, optional
        The plant (default: the trim's).
    failure : FailureCase, optional
        Frozen at trim or its loss (:func:`linear_failures`); notified or not.
    polygon : array_like, shape (V, 2)
        Nichols exclusion polygon (:data:`.margins.NICHOLS_POLYGON`).

    Returns
    -------
    LoopAnalysis
    """
    from ..fcs import Controller, fcs_config

    params = tr.params if params is None else params
    failures = [] if failure is None else linear_failures(failure)
    ctl = Controller(fcs_config(tr, failures=failures,
                                notify_at=0.0 if failures and failure.notified else None))
    r = np.array([0.0, tr.alpha, 0.0])
    state = ctl.initial_state(tr.x, tr.u[:8], r)
    state = ctl.step(state, tr.x, tr.u[:8], r)[0]  # the allocator's working set at the trim
    loop = linearise_loop(tr, params, ctl, state, r, failures)
    A = loop_at_input(*loop)
    z = np.linalg.eigvals(A)
    with np.errstate(divide="ignore"):
        s = np.log(np.abs(z)) / T + 1j * (np.angle(z) / T)
    return LoopAnalysis(A=A, eigenvalues=z, s=s, time_to_double=time_to_double(z, T),
                        margins=broken_loop_margins(*loop, T, polygon))


def fcs_criteria(study, case):
    """Criteria of the ``"fcs"`` evaluation and the :class:`flightopt.fcs.FlightResult`.

    α and n_z (at the pilot station, the load factor :func:`flightopt.fcs.fly` records) come
    from the nonlinear run, saturation (:func:`.evaluate.saturation_time`) from its commands on
    the position limits, eigenvalues and margins from :func:`linearise_loop` of the loop with
    the case's plant and failure at the plant's trim; the allocation error is the largest of
    ``fly``'s ``allocation_error`` series (‖B u − ṽ‖ as body angular acceleration [rad/s²]).
    """
    from ..fcs import fly

    params = plant_parameters(study, case)
    fc = failure_case(study, case)
    man = next(m for m in study.manoeuvres if m.name == case["manoeuvre"])
    tr = trim(case["mach"], case["altitude"], params=params)
    failures = plant_failures(study, case)
    notify = fc.time + fc.notify_delay if failures and fc.notified else None
    res = fly(case["mach"], case["altitude"], fcs_commands(man, tr.alpha), study.duration,
              plant=params, failures=failures, notify_at=notify)
    nz = res["nz_pilot"]
    nz_use = max(float(np.max((nz - 1.0) / (study.nz_max - 1.0))),
                 float(np.max((1.0 - nz) / (1.0 - study.nz_min))))
    u = np.column_stack([res.surface_command[s] for s in COMMANDED])
    t2, margin = _linear_criteria(study, case, tr, params, fc)
    values = dict(aoa_exceedance=float(np.degrees(np.max(res["alpha"]))), nz_exceedance=nz_use,
                  saturation_time=saturation_time(res.t, u, res.lower, res.upper, fc,
                                                  res.sample_time),
                  eigenvalue=t2, stability_margin=margin,
                  allocation_error=float(np.max(res["allocation_error"])))
    return values, res
