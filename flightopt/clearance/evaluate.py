"""Evaluation of one clearance case: build the plant, fly the manoeuvre, compute the criteria.

:func:`evaluate_case` is the function the sweep engine maps over the cluster; it never raises
for a case that cannot be flown (no trim, departure, a solver failure): that is a result, with a
``status`` and a ``message``.

Evaluations (``Study.evaluation``):

``"airframe"``
    The bare ADMIRE airframe (no controller) with the manoeuvre as open-loop surface inputs
    above trim: ``pitch`` on the four elevons together, ``roll`` antisymmetric (left elevons
    +roll, right −roll). Eigenvalues are those of the continuous linearisation of the uncertain
    airframe at its trim (states V, α, β, p, q, r, θ, φ). No loop, so no margins and no
    allocation: those criteria are NaN (not evaluated).
``"fcs"``
    The closed loop of :func:`flightopt.fcs.fly` (thesis ch. 11) flying the commands; the FCS
    keeps its nominal model while the plant carries the case's uncertainties and failures.

Plant side: the SPEC §4.7 terms and the control efficiency (the aerodynamics see
efficiency·δ of the seven commanded surfaces) through :meth:`Parameters.perturbed`; the trim is
the plant's.
"""

import math
import time

import numpy as np

from ..aircraft.actuators import Failure
from ..aircraft.admire import NOMINAL, SURFACE_NAMES
from ..aircraft.linearize import linearize
from ..aircraft.simulate import STATUS, simulate
from ..aircraft.trim import ELEVONS, trim
from ..exceptions import FlightoptError
from ..units import rad2deg
from .criteria import passes, score
from .margins import time_to_double

__all__ = ["plant_parameters", "failure_case", "plant_failures", "saturation_time",
           "airframe_criteria", "evaluate_case", "assess", "CRITERION_NAMES"]

CRITERION_NAMES = ("aoa_exceedance", "nz_exceedance", "eigenvalue", "stability_margin",
                   "saturation_time", "allocation_error")
COMMANDED = SURFACE_NAMES[:7]  # the FCS commands the canards, elevons and rudder (no LEF)
_AIRFRAME_STATES = [0, 1, 2, 3, 4, 5, 7, 8]  # V, α, β, p, q, r, θ, φ (ψ, positions neutral)
_LEFT = ("dlie", "dloe")


def plant_parameters(study, case):
    """The plant's :class:`~flightopt.aircraft.Parameters` of ``case`` (SPEC §4.7 terms and the
    control efficiency)."""
    return NOMINAL.perturbed(**{name: case[name] for name, _, _ in study.uncertainty})


def failure_case(study, case):
    """The :class:`~.study.FailureCase` of ``case``."""
    return next(f for f in study.failures if f.name == case["failure"])


def plant_failures(study, case):
    """The plant's :class:`~flightopt.aircraft.Failure` list (the case's failure, if any)."""
    fc = failure_case(study, case)
    return [] if fc.kind == "none" else [Failure(fc.surface, fc.kind, fc.time, fc.position,
                                                 fc.effectiveness)]


def _history_criteria(study, case, sim):
    """α, n_z and saturation criteria from a simulation's histories."""
    nz = sim["nz"]
    nz_use = max(float(np.max((nz - 1.0) / (study.nz_max - 1.0))),
                 float(np.max((1.0 - nz) / (1.0 - study.nz_min))))
    idx = [SURFACE_NAMES.index(s) for s in COMMANDED]
    sat = saturation_time(sim.t[1:], sim.servo_input[1:, idx], sim.lower[1:, idx],
                          sim.upper[1:, idx], failure_case(study, case), sim.dt)
    return dict(aoa_exceedance=float(rad2deg(np.max(sim["alpha"]))), nz_exceedance=nz_use,
                saturation_time=sat)


def saturation_time(t, command, lower, upper, failure, dt):
    """Time [s] with at least one working surface commanded at a position limit.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times [s], each standing for ``dt`` s.
    command, lower, upper : ndarray, shape (N, 7)
        Commands of the seven commanded surfaces and the position limits in force [rad].
    failure : FailureCase
        The failed surface does not count from its onset (its command no longer moves it, and a
        notified FCS holds it where it is, possibly at a limit).
    dt : float

    Returns
    -------
    float
        dt × the number of samples at a limit (tolerance 1e-6 rad).
    """
    tol = 1e-6
    at = (command <= lower + tol) | (command >= upper - tol)
    if failure.kind != "none" and failure.surface in COMMANDED:
        at[t >= failure.time - 1e-9, COMMANDED.index(failure.surface)] = False
    return float(np.count_nonzero(np.any(at, axis=1)) * dt)


def airframe_criteria(study, case):
    """Criteria of the ``"airframe"`` evaluation (module docstring) and the
    :class:`~flightopt.aircraft.Simulation`."""
    params = plant_parameters(study, case)
    tr = trim(case["mach"], case["altitude"], params=params)
    A = linearize(tr).A[np.ix_(_AIRFRAME_STATES, _AIRFRAME_STATES)]
    man = next(m for m in study.manoeuvres if m.name == case["manoeuvre"])
    base = np.concatenate([tr.u[:8], [tr.u[9]]])
    elevons = np.array([s in ELEVONS for s in SURFACE_NAMES] + [False])
    sign = np.array([1.0 if s in _LEFT else -1.0 for s in SURFACE_NAMES] + [0.0])

    def controller(t, x, y, delta):
        pitch, roll = man.signal(t)
        return base + elevons * (pitch + roll * sign)

    sim = simulate(tr, study.duration, controller, failures=plant_failures(study, case),
                   sample_time=study.sample_time, params=params)
    values = dict(eigenvalue=time_to_double(np.linalg.eigvals(A)), stability_margin=math.nan,
                  allocation_error=math.nan, **_history_criteria(study, case, sim))
    return values, sim


def evaluate_case(study, case, history=False):
    """Evaluate one case; never raises for a case that cannot be flown.

    Returns
    -------
    row : dict
        The case, the criterion values (:data:`CRITERION_NAMES`, NaN if not evaluated), their
        pass flags and scores (:func:`assess`), ``status`` ("ok", "departed", "no trim" or
        "error"), ``message`` and ``seconds``.
    sim : Simulation or None
        The time histories (only with ``history``).
    """
    start = time.perf_counter()
    sim = None
    status, message = "ok", ""
    values = dict.fromkeys(CRITERION_NAMES, math.nan)
    try:
        if study.evaluation == "airframe":
            got, sim = airframe_criteria(study, case)
        else:
            from .closed_loop import fcs_criteria

            got, sim = fcs_criteria(study, case)
        values.update(got)
        if sim is not None and sim.status != STATUS[0]:
            status, message = "departed", sim.status
    except FlightoptError as exc:
        status, message = "error", f"{type(exc).__name__}: {exc}"
    row = dict(case, **values, status=status, message=message)
    row.update(assess(study, values, status))
    row["seconds"] = time.perf_counter() - start
    return row, (sim if history else None)


def assess(study, values, status):
    """Pass flags ``<name>_pass`` (None if not evaluated), ``score`` (the largest criterion
    score, > 1 when failing) and ``passed`` (every evaluated criterion passed and the case was
    flown to the end: a departure or an error fails)."""
    out = {}
    scores = []
    for name, crit in study.criteria.items():
        v = values[name]
        out[f"{name}_pass"] = passes(crit, v)
        s = score(crit, v)
        if not math.isnan(s):
            scores.append(s)
    out["score"] = max(scores) if scores else math.nan
    out["passed"] = status == "ok" and all(out[f"{n}_pass"] is not False for n in study.criteria)
    return out
