"""Fixed-step simulation of ADMIRE with actuators, engine lag and a sampled controller.

The simulated state is z = [x (12, :mod:`.eom`), δ (8 surface positions), tss], integrated by
the classical Runge–Kutta method (RK4) with step ``dt`` ≤ 0.01 s. The controller is sampled
every ``sample_time`` (the thesis's T = 0.02 s) and its command is held between samples
(zero-order hold). Between controller and surfaces sit the actuators of :mod:`.actuators`
(position limiter, rate limiter — both updated once per integration step — and the 0.05 s servo,
integrated with the airframe), and between throttle command and tss the engine lag 1/(2s + 1).

A controller is a callable ``controller(t, x, y, delta) -> command`` receiving the time [s], the
state x (12), the outputs y (:data:`.eom.OUTPUT_NAMES`) and the surface positions δ (8, rad),
and returning 9 numbers: the eight surface commands [rad] and the throttle command (0...1).
A constant array of 9 may be given instead; ``None`` holds the initial deflections and throttle.

Like ADMIRE, the simulation stops when the aircraft leaves the flight envelope (SPEC §11), drops
below 0.1 m or slows below 1 m/s; :attr:`Simulation.status` says why.
"""

from dataclasses import dataclass

import numpy as np

from .._validate import as_vector, positive_float
from ..exceptions import InvalidValueError
from ._jit import jit
from .actuators import (
    FAIL_HARDOVER,
    FAIL_LOSS,
    FAIL_STUCK,
    LOWER_TABLE,
    MACH_BANDS,
    RATE_LIMITS,
    SERVO_TIME_CONSTANT,
    UPPER_TABLE,
    failure_arrays,
    limits_kernel,
)
from .admire import SURFACE_NAMES
from .engine import ENGINE_TIME_CONSTANT
from .eom import (
    ENVELOPE_TABLE,
    N_INPUTS,
    N_OUTPUTS,
    N_STATES,
    N_WORK,
    OUTPUT_NAMES,
    STATE_NAMES,
    derivative_core,
    derivative_kernel,
    envelope_kernel,
)
from .trim import operating_point

__all__ = ["Simulation", "simulate", "integrate", "STATUS", "PlantRun", "sample_kernel"]

STATUS = ("completed", "left the flight envelope", "altitude below 0.1 m", "airspeed below 1 m/s")
_NZ = N_STATES + 9  # size of the augmented state
NO_LAG = np.bool_(False)  # use_lag of the derivative kernels: a runtime boolean (a literal False
# would make numba compile derivative_core once more beside its bool signature)


@jit
def _rk4_fixed_input(x, u, prm, geo, cai_model, dt, n, out):
    """n RK4 steps of ẋ = f(x, u) with u held; out (n + 1, 12) receives the states."""
    lag = np.zeros(4)
    y = np.empty(N_OUTPUTS)
    k1 = np.empty(N_STATES)
    k2 = np.empty(N_STATES)
    k3 = np.empty(N_STATES)
    k4 = np.empty(N_STATES)
    out[0] = x
    for i in range(n):
        derivative_kernel(x, u, prm, geo, lag, NO_LAG, cai_model, k1, y)
        derivative_kernel(x + 0.5 * dt * k1, u, prm, geo, lag, NO_LAG, cai_model, k2, y)
        derivative_kernel(x + 0.5 * dt * k2, u, prm, geo, lag, NO_LAG, cai_model, k3, y)
        derivative_kernel(x + dt * k3, u, prm, geo, lag, NO_LAG, cai_model, k4, y)
        x = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        out[i + 1] = x
    return out


_AUG_WORK = N_INPUTS + 4 + N_WORK  # scratch of _augmented
_N_SCRATCH = 16 + N_OUTPUTS + 4 * _NZ + _AUG_WORK  # scratch of _run


@jit(nrt=False)
def _augmented(prm, geo, cai_model, z, r, tss_cmd, scale, stuck, base_u, dz, y, work):
    """Derivative of the augmented state z = [x, δ, tss] (servos, engine lag, airframe);
    ``work``: scratch (:data:`_AUG_WORK`)."""
    u = work[:N_INPUTS]
    for i in range(N_INPUTS):
        u[i] = base_u[i]
    for i in range(8):
        u[i] = z[N_STATES + i] * scale[i]
    u[9] = z[N_STATES + 8]
    lag = work[N_INPUTS:N_INPUTS + 4]
    for i in range(4):
        lag[i] = 0.0
    derivative_core(z[:N_STATES], u, prm, geo, lag, NO_LAG, cai_model, dz[:N_STATES], y,
                    work[N_INPUTS + 4:])
    for i in range(8):
        dz[N_STATES + i] = 0.0 if stuck[i] else (r[i] - z[N_STATES + i]) / SERVO_TIME_CONSTANT
    dz[N_STATES + 8] = (tss_cmd - z[N_STATES + 8]) / ENGINE_TIME_CONSTANT


@jit(nrt=False)
def _run(prm, geo, cai_model, z, r, cmd, base_u, fkind, ftime, fpos, feff, scale, stuck, k1,
         t0, dt, nsteps, k0, rec_z, rec_r, rec_y, rec_lo, rec_hi, scratch):
    """Advance ``nsteps`` RK4 steps with the command ``cmd`` held; record after each step.

    ``scale``, ``stuck`` (failure state) and ``k1`` (the derivative at z) persist between
    calls: the evaluation recorded at the end of a step is the
    first RK4 stage of the next one unless a failure sets in (the servo input only enters
    the actuator rows, which are recomputed). ``scratch``: work array (:data:`_N_SCRATCH`).
    Returns (steps done, status index into STATUS).
    """
    lo = scratch[0:8]
    hi = scratch[8:16]
    y = scratch[16:16 + N_OUTPUTS]
    o = 16 + N_OUTPUTS
    k2 = scratch[o:o + _NZ]
    k3 = scratch[o + _NZ:o + 2 * _NZ]
    k4 = scratch[o + 2 * _NZ:o + 3 * _NZ]
    zs = scratch[o + 3 * _NZ:o + 4 * _NZ]  # the state of a stage
    work = scratch[o + 4 * _NZ:]
    tss_cmd = min(max(cmd[8], 0.0), 1.0)
    fresh = True
    for j in range(nsteps):
        t = t0 + j * dt
        if not limits_kernel(rec_y[k0 + j, 0], LOWER_TABLE, UPPER_TABLE, MACH_BANDS, lo, hi):
            return j, 1
        for i in range(8):
            active = fkind[i] != 0 and t >= ftime[i] - 1e-9 * dt
            c = cmd[i]
            if active and fkind[i] == FAIL_HARDOVER:
                c = fpos[i]
            c = min(max(c, lo[i]), hi[i])
            slew = RATE_LIMITS[i] * dt
            r[i] += min(max(c - r[i], -slew), slew)
            if active and fkind[i] == FAIL_STUCK:
                if np.isnan(fpos[i]):
                    fpos[i] = z[N_STATES + i]
                if not stuck[i] or z[N_STATES + i] != fpos[i]:
                    fresh = False
                z[N_STATES + i] = fpos[i]
                stuck[i] = True
            new_scale = feff[i] if active and fkind[i] == FAIL_LOSS else 1.0
            if new_scale != scale[i]:
                fresh = False
            scale[i] = new_scale
        if fresh:
            for i in range(8):
                k1[N_STATES + i] = 0.0 if stuck[i] else (r[i] - z[N_STATES + i]) / SERVO_TIME_CONSTANT
            k1[N_STATES + 8] = (tss_cmd - z[N_STATES + 8]) / ENGINE_TIME_CONSTANT
        else:
            _augmented(prm, geo, cai_model, z, r, tss_cmd, scale, stuck, base_u, k1, y, work)
        for i in range(_NZ):
            zs[i] = z[i] + 0.5 * dt * k1[i]
        _augmented(prm, geo, cai_model, zs, r, tss_cmd, scale, stuck, base_u, k2, y, work)
        for i in range(_NZ):
            zs[i] = z[i] + 0.5 * dt * k2[i]
        _augmented(prm, geo, cai_model, zs, r, tss_cmd, scale, stuck, base_u, k3, y, work)
        for i in range(_NZ):
            zs[i] = z[i] + dt * k3[i]
        _augmented(prm, geo, cai_model, zs, r, tss_cmd, scale, stuck, base_u, k4, y, work)
        for i in range(_NZ):
            z[i] = z[i] + (dt / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        _augmented(prm, geo, cai_model, z, r, tss_cmd, scale, stuck, base_u, k1, y, work)
        fresh = True
        k = k0 + j + 1
        for i in range(_NZ):
            rec_z[k, i] = z[i]
        for i in range(N_OUTPUTS):
            rec_y[k, i] = y[i]
        for i in range(8):
            rec_r[k, i] = r[i]
            rec_lo[k, i] = lo[i]
            rec_hi[k, i] = hi[i]
        if y[27] < 0.1:
            return j + 1, 2
        if z[0] < 1.0:
            return j + 1, 3
        if not envelope_kernel(y[0], y[28], y[29], ENVELOPE_TABLE):
            return j + 1, 1
    return nsteps, 0


@jit(nrt=False)
def sample_kernel(prm, geo, cai_model, z, r, base_u, fkind, ftime, fpos, feff, scale, stuck, k1,
                  dt, sub, nsteps, rec_z, rec_r, rec_y, rec_lo, rec_hi, commands, scratch, cmd,
                  done):
    """One controller sample from step ``done``: ``cmd`` (9) held (recorded in ``commands``)
    for min(sub, nsteps - done) RK4 steps of :func:`_run`. Returns (steps done, status)."""
    m = min(sub, nsteps - done)
    for i in range(done, done + m + 1):
        for j in range(9):
            commands[i, j] = cmd[j]
    return _run(prm, geo, cai_model, z, r, cmd, base_u, fkind, ftime, fpos, feff, scale, stuck,
                k1, done * dt, dt, m, done, rec_z, rec_r, rec_y, rec_lo, rec_hi, scratch)


@dataclass(frozen=True)
class Simulation:
    """Time histories of a simulation; ``sim["alpha"]`` gives a history by name.

    Names are those of :data:`.eom.STATE_NAMES`, :data:`.eom.OUTPUT_NAMES`, the surfaces
    (positions, rad), ``"<surface>_cmd"`` (the rate-limited servo input), ``"tss"``,
    ``"<surface>_min"``/``"_max"`` (position limits at each step).

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time [s].
    x : ndarray, shape (n, 12)
        Airframe states.
    delta : ndarray, shape (n, 8)
        Surface positions [rad].
    servo_input : ndarray, shape (n, 8)
        Position- and rate-limited commands [rad].
    throttle : ndarray, shape (n,)
        tss after the engine lag.
    commands : ndarray, shape (n, 9)
        Controller output held at each step (zero-order hold).
    y : ndarray, shape (n, 30)
        Outputs (:data:`.eom.OUTPUT_NAMES`).
    lower, upper : ndarray, shape (n, 8)
        Position limits in force [rad].
    status : str
        One of :data:`STATUS`.
    dt, sample_time : float
    """

    t: np.ndarray
    x: np.ndarray
    delta: np.ndarray
    servo_input: np.ndarray
    throttle: np.ndarray
    commands: np.ndarray
    y: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    status: str
    dt: float
    sample_time: float

    def __getitem__(self, name):
        if name in STATE_NAMES:
            return self.x[:, STATE_NAMES.index(name)]
        if name in OUTPUT_NAMES:
            return self.y[:, OUTPUT_NAMES.index(name)]
        if name in SURFACE_NAMES:
            return self.delta[:, SURFACE_NAMES.index(name)]
        if name == "tss":
            return self.throttle
        for suffix, arr in (("_cmd", self.servo_input), ("_min", self.lower),
                            ("_max", self.upper)):
            if name.endswith(suffix) and name[: -len(suffix)] in SURFACE_NAMES:
                return arr[:, SURFACE_NAMES.index(name[: -len(suffix)])]
        raise KeyError(f"no time history named {name!r}")


def _controller(controller, n_cmd, initial):
    if controller is None:
        return lambda t, x, y, d: initial
    if callable(controller):
        return controller
    const = as_vector(controller, "controller", n_cmd)
    return lambda t, x, y, d: const


def simulate(point, duration, controller=None, *, u=None, dt=0.01, sample_time=0.02,
             failures=(), params=None, cai_model=None, loop=None):
    """Simulate ADMIRE from an operating point (thesis §11 set-up: RK4, ZOH, T = 0.02 s).

    Parameters
    ----------
    point : Trim or array_like, shape (12,)
        Initial condition: a trim, or a state with ``u`` (the initial surface positions,
        throttle and landing gear are taken from u; wind inputs of u are held constant).
    duration : float
        Simulated time [s].
    controller : callable, array_like (9,) or None
        See the module docstring.
    u : array_like, shape (16,), optional
        Initial input when ``point`` is a state.
    dt : float
        RK4 step [s], ≤ 0.01.
    sample_time : float
        Controller period [s], an integer multiple of ``dt``.
    failures : sequence of Failure
        Actuator failures (:class:`.actuators.Failure`).
    params, cai_model : optional
        Default those of the Trim, else nominal.
    loop : callable, optional
        Instead of a controller, a closed loop that drives the simulation itself:
        ``loop(run)`` advances the :class:`PlantRun` ``run`` sample by sample with
        :func:`sample_kernel` (from compiled code, e.g. :func:`flightopt.fcs.fly`) and returns
        (RK4 steps done, status index into :data:`STATUS`).

    Returns
    -------
    Simulation
    """
    run = PlantRun(point, duration, u=u, dt=dt, sample_time=sample_time, failures=failures,
                   params=params, cai_model=cai_model)
    if loop is not None:
        return run.result(*loop(run))
    ctrl = _controller(controller, 9, run.initial)
    z, rec_y, args = run.z, run.rec_y, run.args
    done = 0
    status = 0
    while done < run.nsteps and status == 0:
        cmd = as_vector(ctrl(done * run.dt, z[:N_STATES].copy(), rec_y[done].copy(),
                             z[N_STATES:-1].copy()), "controller command", 9)
        steps, status = sample_kernel(*args, cmd, done)
        done += steps
    return run.result(done, status)


class PlantRun:
    """The arrays of one simulation (validated set-up of :func:`simulate`): state, actuator and
    failure state, and the records, for :func:`sample_kernel` (``sample_kernel(*run.args, cmd,
    done)``, also called from compiled closed loops such as :func:`flightopt.fcs.fly`).

    Attributes
    ----------
    z : ndarray, shape (21,)
        The augmented state [x, δ, tss] (advanced in place).
    initial : ndarray, shape (9,)
        The initial command (surfaces and throttle).
    nsteps, dt, sub : int, float, int
        RK4 steps, step [s], steps per controller sample.
    args : tuple
        The leading arguments of :func:`sample_kernel`.
    """

    def __init__(self, point, duration, *, u=None, dt=0.01, sample_time=0.02, failures=(),
                 params=None, cai_model=None):
        x0, u0, params, cai_model = operating_point(point, u, params, cai_model)
        duration = positive_float(duration, "duration")
        dt = positive_float(dt, "dt")
        sample_time = positive_float(sample_time, "sample_time")
        if dt > 0.01 + 1e-15:
            raise InvalidValueError(f"dt must be <= 0.01 s, got {dt}")
        sub = int(round(sample_time / dt))
        if sub < 1 or abs(sub * dt - sample_time) > 1e-9 * sample_time:
            raise InvalidValueError(
                f"sample_time ({sample_time}) must be an integer multiple of dt ({dt})"
            )
        kind, ftime, fpos, feff = failure_arrays(failures)
        self.initial = np.concatenate([u0[:8], [u0[9]]])
        nsteps = int(round(duration / dt))
        n = nsteps + 1
        self.rec_z = np.zeros((n, _NZ))
        self.rec_r = np.zeros((n, 8))
        self.rec_y = np.zeros((n, N_OUTPUTS))
        self.rec_lo = np.zeros((n, 8))
        self.rec_hi = np.zeros((n, 8))
        self.commands = np.zeros((n, 9))
        self.z = z = np.concatenate([x0, u0[:8], [u0[9]]])
        r = u0[:8].copy()
        base_u = u0.copy()
        prm = params.vector()
        geo = params.geometry()
        scale = np.ones(8)
        stuck = np.zeros(8, dtype=np.bool_)
        k1 = np.empty(_NZ)
        scratch = np.empty(_N_SCRATCH)
        _augmented(prm, geo, cai_model, z, r, self.initial[8], scale, stuck, base_u, k1,
                   self.rec_y[0], scratch[:_AUG_WORK])
        self.rec_z[0], self.rec_r[0] = z, r
        self.rec_lo[0], self.rec_hi[0] = _limits_or_nan(self.rec_y[0, 0])
        self.nsteps, self.dt, self.sub, self.sample_time = nsteps, dt, sub, sample_time
        self.args = (prm, geo, cai_model, z, r, base_u, kind, ftime, fpos, feff, scale, stuck,
                     k1, dt, sub, nsteps, self.rec_z, self.rec_r, self.rec_y, self.rec_lo,
                     self.rec_hi, self.commands, scratch)

    def result(self, done, status):
        """The :class:`Simulation` after ``done`` steps ending with ``status`` (index into
        :data:`STATUS`)."""
        k = done + 1
        return Simulation(
            t=np.arange(k) * self.dt, x=self.rec_z[:k, :N_STATES],
            delta=self.rec_z[:k, N_STATES:-1], servo_input=self.rec_r[:k],
            throttle=self.rec_z[:k, -1], commands=self.commands[:k], y=self.rec_y[:k],
            lower=self.rec_lo[:k], upper=self.rec_hi[:k], status=STATUS[status], dt=self.dt,
            sample_time=self.sample_time,
        )


def _limits_or_nan(mach):
    """Position limits at ``mach``, or NaN above Mach 2.5."""
    lo = np.empty(8)
    hi = np.empty(8)
    if not limits_kernel(mach, LOWER_TABLE, UPPER_TABLE, MACH_BANDS, lo, hi):
        lo[:] = np.nan
        hi[:] = np.nan
    return lo, hi


def integrate(point, duration, *, u=None, dt=0.01, params=None, cai_model=None):
    """RK4 integration of the bare airframe ẋ = f(x, u) with u held (no actuators, no stops).

    Parameters
    ----------
    point : Trim or array_like, shape (12,)
        Initial state (a trim, or x with ``u``).
    duration : float
        Simulated time [s].
    u : array_like, shape (16,), optional
        Held input when ``point`` is a state.
    dt : float
        Step [s], ≤ 0.01.

    Returns
    -------
    t : ndarray, shape (n,)
    x : ndarray, shape (n, 12)
    """
    x0, u0, params, cai_model = operating_point(point, u, params, cai_model)
    duration = positive_float(duration, "duration")
    dt = positive_float(dt, "dt")
    if dt > 0.01 + 1e-15:
        raise InvalidValueError(f"dt must be <= 0.01 s, got {dt}")
    n = int(round(duration / dt))
    out = np.empty((n + 1, N_STATES))
    _rk4_fixed_input(x0, u0, params.vector(),
                     params.geometry(), cai_model, dt, n, out)
    return np.arange(n + 1) * dt, out
