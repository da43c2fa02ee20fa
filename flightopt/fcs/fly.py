"""Fly ADMIRE with the ch. 11 flight control system: ``fly(mach, altitude, commands, duration)``.

Trim (wings level, elevons ganged, canards 0, at the *plant's* mass), then simulate the plant
(:func:`flightopt.aircraft.simulate`: RK4 at 0.01 s, servos, limits) with the FCS of
:mod:`.controller` sampled at T = 0.02 s. Everything is validated before the first sample.
"""

import numbers
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from .._validate import positive_float
from ..aircraft import NOMINAL, Failure, Parameters, simulate, trim
from ..aircraft.actuators import RATE_LIMITS
from ..aircraft.admire import coefficients_at, lift_drag
from ..aircraft.effectiveness import THESIS_SURFACES
from ..aircraft.eom import envelope_limits
from ..exceptions import ArgumentTypeError, InvalidValueError
from ..units import deg2rad
from .allocate import SOLVERS
from .controller import Controller, FcsConfig, pack_scalars
from .gains import ManoeuvreGains, PathGains
from .tuning import tune

__all__ = ["fly", "fcs_config", "FlyOptions", "FlightResult", "THESIS_GAINS", "THESIS_PATH_GAINS",
           "THESIS_TARGETS", "SIGNALS", "GANGINGS", "path_reference_model"]

THESIS_GAINS = ManoeuvreGains(k_p=2.5, k_q=5.7, k_alpha=1.3, k_r=3.9, k_beta=2.0)
"""The gains printed in §11.4.1 (M0.5, 1000 m)."""
THESIS_PATH_GAINS = PathGains(k1=1.0, k2=1.3, k3=5.7)
"""k1, k2, k3 of (4.48) printed in §4.3.3 and §11.4.1."""
THESIS_TARGETS = {"tau_roll": 0.4, "zeta_sp": 0.9, "omega_sp": 4.0, "zeta_dr": 0.7,
                  "omega_dr": 3.0}
"""Handling-quality targets of §11.4.1, also the reference models (11.3)."""
SIGNALS = ("p_w", "alpha", "beta", "gamma")
GANGINGS = {
    "none": ((0,), (1,), (2,), (3,), (4,), (5,), (6,)),
    "canards": ((0, 1), (2,), (3,), (4,), (5,), (6,)),
    "thesis": ((0, 1), (2, 3), (4, 5), (6,)),
}
"""Surface groups moved together (indices into THESIS_SURFACES); "thesis" is §11.4.1:
δ_rc = δ_lc, δ_roe = δ_rie, δ_lie = δ_loe."""
_W1 = np.full(7, 2.0)
_W2 = np.array([5.0, 5, 10, 10, 10, 10, 10])
_WV = np.array([1.0, 10.0, 100.0])
PATH_MODEL_CASE = (0.3, 1000.0)
"""Flight case of the γ reference model (the linearised nominal closed loop), §4.3.3."""


@dataclass(frozen=True)
class FlyOptions:
    """Options of :func:`fly` (keywords; defaults are the thesis's set-up, docs/fcs.md).

    Attributes
    ----------
    gains : ManoeuvreGains or PathGains or None
        Default the printed gains (:data:`THESIS_GAINS`, :data:`THESIS_PATH_GAINS`).
    targets : mapping or None
        Handling-quality targets (keys of :data:`THESIS_TARGETS`) for the reference models;
        with ``gains=None`` in manoeuvring mode they are also tuned by
        :func:`flightopt.fcs.tune` at the flight case.
    integral : bool
        Integral control on the reference (§11.1.3).
    k_I : float
        Integrator gain (0.2, §11.4.1).
    inertia_coupling : bool
        False drops the pitch component (I_x − I_z)pr + I_xz(p² − r²) of ω × Iω in (11.2).
    allocation : {"dynamic", "static", "min_norm"}
        (9.1) with W1 = 2I, W2 = diag(5,5,10,...,10), u_s = S ṽ; "static": W2 = 0;
        "min_norm": W2 = 0 and u_s = 0.
    solver : {"wls", "sls"}
    delta0 : {"previous", "fixed"}
        Linearise about the internal actuator model's δ̂ (§11.1.2) or about δ0 = 0 (§11.2.2).
    ganging : {"thesis", "canards", "none"} or None
        None: "thesis" without failures, "canards" with (as §11.4.1).
    failures : sequence of flightopt.aircraft.Failure
    notify_at : float or None
        Time [s] from which the allocator holds the failed surfaces (u̲ = ū = δ).
    plant : Parameters or None
        The simulated aircraft (default nominal); the trim is for this aircraft.
    model : Parameters or None
        What the FCS believes (default nominal).
    model_efficiency : float
        Scale of C_M in the allocator (both B and C_M(x, δ0)), Fig. 11.7.
    speed_gain : float
        k_V of the flight-path mode's speed controller tss = tss0 + k_V (V0 − V) [1/(m/s)].
    effectiveness_step : float
        Difference step of B [rad] (1°).
    effectiveness_method : {"central", "forward"}
    imax : int
        Allocator iteration cap (100).
    gamma0 : float
        γ0 of (8.5) (100).
    """

    gains: object = None
    targets: object = None
    integral: bool = True
    k_I: float = 0.2
    inertia_coupling: bool = True
    allocation: str = "dynamic"
    solver: str = "wls"
    delta0: str = "previous"
    ganging: object = None
    failures: tuple = ()
    notify_at: float | None = None
    plant: Parameters | None = None
    model: Parameters | None = None
    model_efficiency: float = 1.0
    speed_gain: float = 0.05
    effectiveness_step: float = float(deg2rad(1.0))
    effectiveness_method: str = "central"
    imax: int = 100
    gamma0: float = 100.0

    def summary(self):
        """JSON-able summary (Parameters and Failures as dicts)."""
        out = {}
        for f in fields(self):
            val = getattr(self, f.name)
            if isinstance(val, ManoeuvreGains | PathGains | Parameters):
                val = asdict(val)
            elif f.name == "failures":
                val = [asdict(fl) for fl in val]
            elif isinstance(val, np.ndarray):
                val = val.tolist()
            out[f.name] = val
        return out


def _choice(value, name, allowed):
    if value not in allowed:
        raise InvalidValueError(f"{name} must be one of {tuple(allowed)}, got {value!r}")
    return value


def flight_setup(mach, altitude, commands, duration, options, T):
    """The checks and setup shared by :func:`fly` and ``design_loop.design_flight``, before the
    first sample: ``(options, plant, trim point, sample times, command table, mode)``."""
    o = _options(options)
    duration = positive_float(duration, "duration")
    n = int(round(duration / T))
    if n < 1:
        raise InvalidValueError(f"duration must be at least one sample ({T} s), got {duration}")
    plant = o.plant or NOMINAL
    tp = trim(positive_float(mach, "mach"), positive_float(altitude, "altitude"), params=plant)
    t = np.arange(n) * T
    R, mode = _command_table(commands, t, tp)
    return o, plant, tp, t, R, mode


def _options(options):
    known = {f.name for f in fields(FlyOptions)}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ArgumentTypeError(f"fly: unknown option(s) {unknown}; known: {sorted(known)}")
    o = FlyOptions(**options)
    _choice(o.allocation, "allocation", ("dynamic", "static", "min_norm"))
    _choice(o.solver, "solver", SOLVERS)
    _choice(o.delta0, "delta0", ("previous", "fixed"))
    _choice(o.effectiveness_method, "effectiveness_method", ("central", "forward"))
    for name in ("integral", "inertia_coupling"):
        if not isinstance(getattr(o, name), bool):
            raise ArgumentTypeError(f"{name} must be True or False")
    positive_float(o.k_I, "k_I", strict=False)
    positive_float(o.model_efficiency, "model_efficiency")
    positive_float(o.speed_gain, "speed_gain", strict=False)
    positive_float(o.effectiveness_step, "effectiveness_step")
    positive_float(o.gamma0, "gamma0")
    if isinstance(o.imax, bool) or not isinstance(o.imax, numbers.Integral) or o.imax < 1:
        raise InvalidValueError(f"imax must be an integer >= 1, got {o.imax!r}")
    for name in ("plant", "model"):
        if getattr(o, name) is not None and not isinstance(getattr(o, name), Parameters):
            raise ArgumentTypeError(f"{name} must be a flightopt.aircraft.Parameters")
    failures = tuple(o.failures)
    for fl in failures:
        if not isinstance(fl, Failure):
            raise ArgumentTypeError(f"failures must hold flightopt.aircraft.Failure objects, got "
                                    f"{type(fl).__name__}")
        if fl.surface not in THESIS_SURFACES:
            raise InvalidValueError(f"failures: the FCS does not command {fl.surface!r}")
    if o.notify_at is not None:
        positive_float(o.notify_at, "notify_at", strict=False)
    ganging = o.ganging if o.ganging is not None else ("canards" if failures else "thesis")
    groups = _ganging(ganging)
    for fl in failures:
        i = THESIS_SURFACES.index(fl.surface)
        if o.notify_at is not None and any(i in g and len(g) > 1 for g in groups):
            raise InvalidValueError(f"ganging: the failed surface {fl.surface!r} is ganged with "
                                    "another; the allocator cannot hold it alone")
    targets = dict(THESIS_TARGETS)
    if o.targets is not None:
        tget = o.targets if isinstance(o.targets, dict) else {
            k: getattr(o.targets, k) for k in THESIS_TARGETS if hasattr(o.targets, k)}
        bad = sorted(set(tget) - set(THESIS_TARGETS))
        if bad:
            raise ArgumentTypeError(f"targets: unknown key(s) {bad}; known: {list(THESIS_TARGETS)}")
        targets.update({k: positive_float(v, f"targets[{k!r}]") for k, v in tget.items()})
    return o.__class__(**{**o.__dict__, "failures": failures, "ganging": ganging,
                          "targets": targets})


def _ganging(ganging):
    if isinstance(ganging, str):
        return GANGINGS[_choice(ganging, "ganging", GANGINGS)]
    try:
        groups = tuple(tuple(THESIS_SURFACES.index(s) if isinstance(s, str) else int(s)
                             for s in g) for g in ganging)
    except (TypeError, ValueError):
        raise InvalidValueError("ganging must be a name of GANGINGS or a sequence of surface "
                                f"groups (names of THESIS_SURFACES), got {ganging!r}") from None
    flat = sorted(i for g in groups for i in g)
    if flat != list(range(7)):
        raise InvalidValueError("ganging groups must hold each of the seven surfaces exactly once")
    return groups


def _command_function(value, name):
    if callable(value):
        return value
    try:
        table = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        table = None
    if table is None or table.ndim != 2 or table.shape[1] != 2 or table.shape[0] < 1:
        raise ArgumentTypeError(f"commands[{name!r}] must be a callable of t or a (t, value) "
                                "breakpoint table of shape (n, 2)")
    if not np.all(np.isfinite(table)):
        raise InvalidValueError(f"commands[{name!r}] contains NaN or inf")
    tp, vp = table[:, 0], table[:, 1]
    if np.any(np.diff(tp) < 0):
        raise InvalidValueError(f"commands[{name!r}]: breakpoint times must not decrease")

    def f(t):
        i = np.searchsorted(tp, t, side="right")
        if i == 0:
            return vp[0]
        if i == tp.size:
            return vp[-1]
        return vp[i - 1] + (vp[i] - vp[i - 1]) * (t - tp[i - 1]) / (tp[i] - tp[i - 1])
    return f


def _command_table(commands, t, trim_point):
    """Commands at the samples t, shape (N, 3), and the mode."""
    if not isinstance(commands, dict):
        raise ArgumentTypeError("commands must be a dict mapping signal names to commands")
    unknown = sorted(set(commands) - set(SIGNALS))
    if unknown:
        raise InvalidValueError(f"commands: unknown signal(s) {unknown}; known: {SIGNALS}")
    path = "gamma" in commands
    if path and set(commands) - {"gamma"}:
        raise InvalidValueError("commands: 'gamma' (flight-path law) cannot be mixed with "
                                "'alpha', 'beta' or 'p_w' (manoeuvring laws)")
    names = ("gamma",) if path else ("p_w", "alpha", "beta")
    default = {"p_w": 0.0, "alpha": trim_point.alpha, "beta": 0.0, "gamma": trim_point.gamma}
    R = np.zeros((t.size, 3))
    for j, name in enumerate(names):
        f = _command_function(commands[name], name) if name in commands else None
        col = np.full(t.size, default[name]) if f is None else np.array(
            [float(f(tk)) for tk in t])
        if not np.all(np.isfinite(col)):
            raise InvalidValueError(f"commands[{name!r}] gives NaN or inf at "
                                    f"t = {t[~np.isfinite(col)][0]:.3g} s")
        R[:, j] = col
    amin, amax, bmax = envelope_limits(trim_point.mach)
    checks = [("gamma", 0, -np.pi / 2, np.pi / 2)] if path else [
        ("alpha", 1, amin, amax), ("beta", 2, -bmax, bmax)]
    for name, j, lo, hi in checks:
        bad = np.flatnonzero((R[:, j] < lo) | (R[:, j] > hi))
        if bad.size:
            raise InvalidValueError(
                f"commands[{name!r}] = {np.rad2deg(R[bad[0], j]):.4g} deg at t = {t[bad[0]]:.3g} s "
                f"is outside the envelope [{np.rad2deg(lo):.4g}, {np.rad2deg(hi):.4g}] deg at "
                f"Mach {trim_point.mach:.3g}")
    return R, ("path" if path else "manoeuvre")


def lift_slope_term(point, params=NOMINAL, step=float(deg2rad(0.5))):
    """a = −q̄ S C_Lα / (m V_T) at a trim (central difference of ADMIRE's C_L at the trim
    surfaces, zero rates; §11.2.1's approximation of f′_α)."""
    u = point.u
    al = point.alpha + np.array([step, -step])
    cl = lift_drag(coefficients_at(point.mach, point.altitude, al, 0.0, surfaces=u[:8]), al)[0]
    qbar = point.outputs["qbar"]
    return float(-qbar * params.S * (cl[0] - cl[1]) / (2 * step) / (params.mass * point.x[0]))


def path_reference_model(gains, T, a):
    """The γ reference model: the closed loop of (4.48) about level trim, linearised.

    States s = (Δα, Δq, Δγ): Δα̇ = Δq + aΔα, Δγ̇ = −aΔα (lift turns the path),
    Δq̇ = −k3(Δq + k2(Δα + (1 + k1)(Δγ − Δγ_ref))); discretised by forward Euler at T.

    Returns
    -------
    Ad : ndarray, shape (3, 3)
    Bd : ndarray, shape (3,)
    C : ndarray, shape (3,)
        y_nom = γ0 + C s.
    """
    k1, k2, k3 = gains.k1, gains.k2, gains.k3
    A = np.array([[a, 1.0, 0.0], [-k3 * k2, -k3, -k3 * k2 * (1 + k1)], [-a, 0.0, 0.0]])
    Bc = np.array([0.0, k3 * k2 * (1 + k1), 0.0])
    return np.eye(3) + T * A, T * Bc, np.array([0.0, 0.0, 1.0])


def _config(o, mode, trim_point, T):
    model = o.model or NOMINAL
    tg = o.targets
    if mode == "manoeuvre":
        gains = o.gains
        if gains is None:
            if o.targets is not None and tuple(tg.values()) != tuple(THESIS_TARGETS.values()):
                gains = tune(trim_point.mach, trim_point.altitude, tg, params=o.model)
            else:
                gains = THESIS_GAINS
        if not isinstance(gains, ManoeuvreGains):
            raise ArgumentTypeError("gains must be a ManoeuvreGains for alpha/beta/p_w commands")
        kvec = np.array([gains.k_p, gains.k_q, gains.k_alpha, gains.k_r, gains.k_beta])
        pg = THESIS_PATH_GAINS
        path_model = (np.eye(3), np.zeros(3), np.zeros(3))
    else:
        pg = THESIS_PATH_GAINS if o.gains is None else o.gains
        if not isinstance(pg, PathGains):
            raise ArgumentTypeError("gains must be a PathGains for gamma commands")
        kvec = np.zeros(5)
        ref_trim = trim(*PATH_MODEL_CASE, params=model)
        path_model = path_reference_model(pg, T, lift_slope_term(ref_trim, model))
    groups = _ganging(o.ganging)
    G = np.zeros((7, len(groups)))
    for c, g in enumerate(groups):
        G[list(g), c] = 1.0
    w2 = _W2 if o.allocation == "dynamic" else np.zeros(7)
    fp = pack_scalars(
        T=T, k_I=o.k_I if o.integral else 0.0, dle=trim_point.u[7],
        cai=trim_point.outputs["cai"], step=o.effectiveness_step,
        central=o.effectiveness_method == "central", coupling=o.inertia_coupling,
        efficiency=o.model_efficiency, gamma0=o.gamma0,
        targets=[tg[k] for k in THESIS_TARGETS], alpha0=trim_point.alpha,
        path_gains=(pg.k1, pg.k2, pg.k3), delta0_fixed=o.delta0 == "fixed",
        us_mode=0 if o.allocation == "min_norm" else 1, gamma_trim=trim_point.gamma,
        path_model=path_model)
    failed = tuple((THESIS_SURFACES.index(fl.surface),
                    None if fl.kind != "hardover" else float(fl.position)) for fl in o.failures)
    return FcsConfig(
        mode=mode, fp=fp, gains=kvec, prm=model.vector(), geo=model.geometry(), ganging=G,
        w1sq=_W1**2, w2sq=w2**2, wv=_WV.copy(), fixed0=np.array([1, 1, 0, 0, 0, 0, 0], bool),
        solver=o.solver, imax=int(o.imax),
        throttle=(trim_point.throttle, float(trim_point.x[0]), float(o.speed_gain)),
        failed=failed if o.notify_at is not None else (), notify_at=o.notify_at)


def fcs_config(trim_point, mode="manoeuvre", **options):
    """The :class:`FcsConfig` that :func:`fly` would build at ``trim_point`` (a
    :class:`flightopt.aircraft.Trim`), for using :class:`Controller` directly.

    Parameters
    ----------
    trim_point : Trim
    mode : {"manoeuvre", "path"}
    **options
        As for :func:`fly` (:class:`FlyOptions`).
    """
    _choice(mode, "mode", ("manoeuvre", "path"))
    return _config(_options(options), mode, trim_point, 0.02)


@dataclass(frozen=True)
class FlightResult:
    """A closed-loop run, one value per controller sample t_k = kT (SI units).

    ``result["alpha"]`` gives a series by name (:attr:`series`); surface series are
    ``"u_<surface>"`` (commands) and ``"<surface>"`` (positions).

    Attributes
    ----------
    status : str
        One of :data:`flightopt.aircraft.simulate.STATUS` ("completed", "left the flight
        envelope", ...).
    t : ndarray, shape (N,)
    series : dict of str -> ndarray, shape (N,)
        alpha, beta, p_w, q_w, r_w, p, q, r, V, gamma, theta, phi, nz_pilot, mach, h, CD,
        throttle (all from the plant), and ``allocation_error``: per sample the part of ṽ the
        allocator did not produce, ‖I⁻¹ q̄ S diag(b, c̄, b)(B u − ṽ)‖₂ [rad/s²] (B, ṽ of (7.15)
        and I of the model the FCS believes; 0 when ṽ is attainable).
    commands, modified_reference, reference_model : dict of str -> ndarray, shape (N,)
        r, r̄ and y_nom for each controlled signal.
    surface_command, surface_position : dict of str -> ndarray, shape (N,)
        u and δ for each surface of THESIS_SURFACES [rad].
    lower, upper : ndarray, shape (N, 7)
        Position limits in force [rad].
    nonoptimal : int
        Samples at which the allocator stopped at imax (its feasible iterate was used).
    iterations : ndarray of int, shape (N,)
    mode : {"manoeuvre", "path"}
    options : FlyOptions
    mach, altitude : float
        The flight case.
    trim : flightopt.aircraft.Trim
    sample_time : float
    """

    status: str
    t: np.ndarray
    series: dict
    commands: dict
    modified_reference: dict
    reference_model: dict
    surface_command: dict
    surface_position: dict
    lower: np.ndarray
    upper: np.ndarray
    nonoptimal: int
    iterations: np.ndarray
    mode: str
    options: FlyOptions
    mach: float
    altitude: float
    trim: object = field(repr=False)
    sample_time: float = 0.02

    def __getitem__(self, name):
        if name in self.series:
            return self.series[name]
        if name in self.surface_position:
            return self.surface_position[name]
        if name.startswith("u_") and name[2:] in self.surface_command:
            return self.surface_command[name[2:]]
        raise KeyError(f"no series named {name!r}")

    @property
    def completed(self):
        """True if the run reached its duration inside the envelope."""
        return self.status == "completed"

    def tracking_error(self, signal, window=2.0):
        """max |y − r| over the last ``window`` seconds [rad or rad/s]."""
        sel = self.t >= self.t[-1] - window + 1e-9
        return float(np.max(np.abs(self.series[signal][sel] - self.commands[signal][sel])))

    def tracks(self, signal, window=2.0):
        """The run *tracks* ``signal``: it completed and |y − r| ≤ max(1°, 5 % of |r|) over its
        last ``window`` seconds (issue 16, Definitions)."""
        if not self.completed:
            return False
        sel = self.t >= self.t[-1] - window + 1e-9
        r = self.commands[signal][sel]
        bound = np.maximum(deg2rad(1.0), 0.05 * np.abs(r))
        return bool(np.all(np.abs(self.series[signal][sel] - r) <= bound))

    def saturation(self, samples=3):
        """Per surface, whether its command sat at a position limit or moved at its rate limit
        for at least ``samples`` consecutive samples: {surface: {"position", "rate"}}.

        Judged on the commands u (the allocator puts them exactly on the box (7.7)), with a
        tolerance of 1e-6 rad.
        """
        tol = 1e-6
        out = {}
        for j, s in enumerate(THESIS_SURFACES):
            u = self.surface_command[s]
            at_pos = (u <= self.lower[:, j] + tol) | (u >= self.upper[:, j] - tol)
            du = np.abs(np.diff(u, prepend=u[0]))
            at_rate = du >= RATE_LIMITS[j] * self.sample_time - tol
            out[s] = {"position": _run_length(at_pos) >= samples,
                      "rate": _run_length(at_rate) >= samples}
        return out

    def to_dict(self, units="deg"):
        """The run as the JSON object of ``flightopt simulate`` (issue 16 schema).

        ``units="deg"``: degrees, deg/s, g, metres, seconds; ``"si"``: rad, rad/s, g, m, s.
        """
        if units not in ("deg", "si"):
            raise InvalidValueError(f"units must be 'deg' or 'si', got {units!r}")
        ang = np.rad2deg if units == "deg" else (lambda a: np.asarray(a))

        def lst(a):
            return np.round(np.asarray(a, float), 10).tolist()

        s = self.series
        out = {"status": self.status, "options": self.options.summary(), "t": lst(self.t)}
        for name in ("alpha", "beta", "p_w", "q", "r", "gamma"):
            out[name] = lst(ang(s[name]))
        for name in ("nz_pilot", "mach", "h", "CD"):
            out[name] = lst(s[name])
        for key in ("commands", "modified_reference", "reference_model"):
            out["command" if key == "commands" else key] = {
                k: lst(ang(v)) for k, v in getattr(self, key).items()}
        out["surface_command"] = {k: lst(ang(v)) for k, v in self.surface_command.items()}
        out["surface_position"] = {k: lst(ang(v)) for k, v in self.surface_position.items()}
        return out

    def plot(self, title=None):
        """Figure in the thesis's layout: states left, surfaces right (see :mod:`.plot`)."""
        from .plot import plot_flight  # noqa: PLC0415 - matplotlib only when plotting

        return plot_flight([self], [title or ""])


def _run_length(mask):
    best = run = 0
    for m in mask:
        run = run + 1 if m else 0
        best = max(best, run)
    return best


def fly(mach, altitude, commands, duration, **options):
    """Trim ADMIRE at (mach, altitude) and fly ``commands`` with the ch. 11 FCS.

    Parameters
    ----------
    mach : float
        Mach number of the trim.
    altitude : float
        Altitude [m].
    commands : dict
        ``"alpha"``, ``"beta"`` [rad], ``"p_w"`` [rad/s] (manoeuvring laws (4.41), (4.42),
        (4.46)) or ``"gamma"`` [rad] (flight-path law (4.48)), each a callable of t [s] or a
        ``(t, value)`` breakpoint table of shape (n, 2) (linear between breakpoints, held
        beyond; a repeated time makes a step). Absolute values; signals not given hold their
        trim value (α0, β = 0, p_w = 0, γ0 = 0).
    duration : float
        Simulated time [s]; the result has one sample per T = 0.02 s.
    **options
        See :class:`FlyOptions`.

    Returns
    -------
    FlightResult

    Raises
    ------
    ArgumentTypeError, InvalidValueError
        Unknown signal or option, NaN, a command outside the envelope, mixing ``gamma`` with
        the manoeuvring signals, bad option values — all before the first sample.
    SolverError
        No trim at the flight case.
    """
    T = 0.02
    o, plant, tp, t, R, mode = flight_setup(mach, altitude, commands, duration, options, T)
    n = t.size
    cfg = _config(o, mode, tp, T)
    ctl = Controller(cfg)
    s0 = ctl.initial_state(tp.x, tp.u[:8], R[0])
    out = []

    def closed_loop(run):
        k, steps, status, *records = ctl.fly(s0, run, R)
        out.extend((k, *records))
        return steps, status

    sim = simulate(tp, n * T, failures=o.failures, params=plant, loop=closed_loop)
    k_done, rec_u, rec_diag, rec_opt, rec_it = out
    idx = np.arange(k_done) * int(round(T / sim.dt))
    series = {name: sim[name][idx] for name in (
        "alpha", "beta", "p_w", "q_w", "r_w", "p", "q", "r", "V", "gamma", "theta", "phi",
        "nz_pilot", "mach", "h", "CD", "tss")}
    series["throttle"] = series.pop("tss")
    series["allocation_error"] = rec_diag[:k_done, 20]
    names = ("gamma",) if mode == "path" else ("p_w", "alpha", "beta")
    sig = slice(0, 1) if mode == "path" else slice(0, 3)
    cols = range(3)[sig]
    commands_out = {nm: R[:k_done, j] for nm, j in zip(names, cols)}
    rbar = {nm: rec_diag[:k_done, 10 + j] for nm, j in zip(names, cols)}
    ynom = {nm: rec_diag[:k_done, 13 + j] for nm, j in zip(names, cols)}
    return FlightResult(
        status=sim.status, t=t[:k_done], series=series, commands=commands_out,
        modified_reference=rbar, reference_model=ynom,
        surface_command={s: rec_u[:k_done, j] for j, s in enumerate(THESIS_SURFACES)},
        surface_position={s: sim[s][idx] for s in THESIS_SURFACES},
        lower=sim.lower[idx][:, :7], upper=sim.upper[idx][:, :7],
        nonoptimal=int(np.count_nonzero(~rec_opt[:k_done])), iterations=rec_it[:k_done],
        mode=mode, options=o, mach=tp.mach, altitude=tp.altitude, trim=tp, sample_time=T)

