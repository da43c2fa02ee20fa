"""The closed-loop scenarios of thesis §4.3.3, §9.3 and §11.4, flown with :func:`.fly`.

``run_scenario(NAME)`` flies every run of a scenario and returns a :class:`ScenarioResult`.
The thesis prints no command amplitudes; the ones chosen here are stated in each scenario's
docstring (and in docs/fcs.md). Times in s, angles in deg in the docstrings (rad in the code).

The standard manoeuvre (:func:`standard_commands`): α steps from its trim value α0 to α0 + 5°
at t = 1 s and is held; p_w is 45 deg/s from t = 3 s to t = 5 s (a 90° bank) and 0 otherwise;
10 s. (With α0 + 10° and 60 deg/s the M0.22/200 m case saturates every surface and departs.)
"""

from dataclasses import dataclass, field

from ..aircraft import NOMINAL, Failure, trim
from ..aircraft.admire import Parameters
from ..exceptions import InvalidValueError
from ..units import deg2rad
from .fly import fly
from .gains import ManoeuvreGains

__all__ = ["run_scenario", "scenario_names", "describe", "ScenarioResult", "NOT_REPRODUCIBLE",
           "step", "pulse", "standard_commands"]

NOT_REPRODUCIBLE = {
    "fig9.6": "ADMIRE's own flight control system is not available in flightopt",
    "table9.1 (ADMIRE FCS row)": "needs ADMIRE's own flight control system",
}
"""Thesis results that need parts flightopt does not have."""

_REGISTRY = {}
_DESIGN = (0.5, 1000.0)
_HIGH_ALPHA = (0.3, 1000.0)
_STANDARD_DURATION = 10.0


def step(t0, base, value):
    """Breakpoint table: ``base`` until t0, then ``value`` (held)."""
    return [(0.0, base), (t0, base), (t0, value)]


def pulse(t0, t1, value, base=0.0):
    """Breakpoint table: ``value`` on [t0, t1), ``base`` elsewhere."""
    return [(0.0, base), (t0, base), (t0, value), (t1, value), (t1, base)]


def standard_commands(alpha0, pitch=True, roll=True):
    """The standard manoeuvre of this module's docstring about the trim α0 [rad]."""
    cmd = {}
    if pitch:
        cmd["alpha"] = step(1.0, alpha0, alpha0 + deg2rad(5.0))
    if roll:
        cmd["p_w"] = pulse(3.0, 5.0, deg2rad(45.0))
    return cmd


def _scenario(name):
    def register(func):
        _REGISTRY[name] = func
        return func
    return register


def _alpha0(mach, altitude, params=NOMINAL):
    return trim(mach, altitude, params=params).alpha


def _standard(case=_DESIGN, **options):
    return (*case, standard_commands(_alpha0(*case, options.get("plant") or NOMINAL)),
            _STANDARD_DURATION, options)


@_scenario("fig4.11")
def _fig4_11():
    """Angle-of-attack law (4.42) at high α, M0.3/1000 m, k_q = 5.7, k_α = 1.3 (k_p, k_r,
    k_β as §11.4.1), no integral action: α steps from trim to α_ref = 20, 30, 40 deg at
    t = 1 s; 8 s. Runs ``alpha_ref_20``, ``alpha_ref_30``, ``alpha_ref_40``."""
    gains = ManoeuvreGains(k_p=2.5, k_q=5.7, k_alpha=1.3, k_r=3.9, k_beta=2.0)
    a0 = _alpha0(*_HIGH_ALPHA)
    return {f"alpha_ref_{a}": (*_HIGH_ALPHA, {"alpha": step(1.0, a0, deg2rad(a))}, 8.0,
                               {"gains": gains, "integral": False}) for a in (20, 30, 40)}


@_scenario("fig4.12")
def _fig4_12():
    """Flight-path-angle law (4.48) at M0.3/1000 m, k = (1.0, 1.3, 5.7), integral action:
    γ steps from 0 to γ_ref = 30 deg at t = 1 s; 12 s. Run ``gamma_ref_30``."""
    return {"gamma_ref_30": (*_HIGH_ALPHA, {"gamma": step(1.0, 0.0, deg2rad(30.0))}, 12.0, {})}


def _fig9(labels):
    opts = {"solver": "sls", "ganging": "none"}
    return {lab: _standard(allocation=lab, **opts) for lab in labels}


@_scenario("fig9.4")
def _fig9_4():
    """§9.3 in closed loop with this FCS in place of ADMIRE's: the standard manoeuvre (pitch
    at t = 1 s, roll at t = 3 s) at M0.5/1000 m, no ganging, SLS; runs ``dynamic`` (W2 =
    diag(5,5,10,...), canards for high frequencies), ``static`` (W2 = 0) and ``min_norm``
    (W2 = 0, u_s = 0). Fig. 9.4 is the n_z,pilot blow-up near t = 1 s."""
    return _fig9(("dynamic", "static", "min_norm"))


@_scenario("fig9.5")
def _fig9_5():
    """Run ``dynamic`` of fig9.4 (the standard manoeuvre, dynamic allocation)."""
    return _fig9(("dynamic",))


@_scenario("fig9.7")
def _fig9_7():
    """Run ``static`` of fig9.4 (W2 = 0: δ_c = 0 at steady state)."""
    return _fig9(("static",))


@_scenario("fig9.8")
def _fig9_8():
    """Run ``min_norm`` of fig9.4 (W2 = 0, u_s = 0: min ‖u‖)."""
    return _fig9(("min_norm",))


@_scenario("fig11.2")
def _fig11_2():
    """The standard manoeuvre at M0.5/1000 m, M0.22/200 m and M0.8/5000 m with the gains of
    the design point (α commanded as α0 + 5 deg of each case); runs ``M0.5_1000m``,
    ``M0.22_200m``, ``M0.8_5000m``."""
    cases = {"M0.5_1000m": (0.5, 1000.0), "M0.22_200m": (0.22, 200.0),
             "M0.8_5000m": (0.8, 5000.0)}
    return {lab: _standard(case) for lab, case in cases.items()}


@_scenario("fig11.3")
def _fig11_3():
    """Decoupling at M0.5/1000 m: ``pitch`` (the standard α step only), ``roll`` (the standard
    p_w pulse only) and ``both``; 10 s."""
    a0 = _alpha0(*_DESIGN)
    runs = {"pitch": (True, False), "roll": (False, True), "both": (True, True)}
    return {lab: (*_DESIGN, standard_commands(a0, *pr), _STANDARD_DURATION, {})
            for lab, pr in runs.items()}


@_scenario("fig11.4")
def _fig11_4():
    """Actuator failure at M0.5/1000 m, only the canards ganged: the right outer elevon runs
    hard over to −30 deg at t = 1 s, the allocator is told at t = 1.5 s (u̲ = ū = −30 deg),
    a roll command p_w = 60 deg/s on [4, 5.5) s, α held at trim; 8 s. Run ``hardover``."""
    a0 = _alpha0(*_DESIGN)
    fail = Failure("droe", "hardover", time=1.0, position=float(deg2rad(-30.0)))
    return {"hardover": (*_DESIGN, {"alpha": step(0.0, a0, a0),
                                    "p_w": pulse(4.0, 5.5, deg2rad(60.0))}, 8.0,
                         {"failures": (fail,), "notify_at": 1.5, "ganging": "canards"})}


@_scenario("fig11.5")
def _fig11_5():
    """Inertia coupling at M0.5/1000 m: α steps to α0 + 10 deg at t = 0.5 s (the coupling
    (I_x − I_z)pr grows with r = p tan α in a stability-axis roll), then p_w = 90 deg/s on
    [2, 4) s (a 180° roll); 6 s. Runs ``compensated`` (full (11.2)) and ``uncompensated``
    (pitch component of ω × Iω removed)."""
    a0 = _alpha0(*_DESIGN)
    cmd = {"alpha": step(0.5, a0, a0 + deg2rad(10.0)), "p_w": pulse(2.0, 4.0, deg2rad(90.0))}
    return {lab: (*_DESIGN, cmd, 6.0, {"inertia_coupling": flag})
            for lab, flag in (("compensated", True), ("uncompensated", False))}


@_scenario("fig11.6")
def _fig11_6():
    """Mass error at M0.5/1000 m: the standard manoeuvre with the aircraft ``nominal`` and
    30 % heavier (``mass_plus30pct``: trimmed at 11 830 kg, inertias kept) while the FCS
    believes the nominal mass."""
    heavy = Parameters(**{**NOMINAL.__dict__, "mass": 1.3 * NOMINAL.mass})
    return {"nominal": _standard(), "mass_plus30pct": _standard(plant=heavy)}


@_scenario("fig11.7")
def _fig11_7():
    """Control-effectiveness error at M0.5/1000 m: the standard manoeuvre with C_M in the
    allocator (B and C_M(x, δ0)) scaled by 1 (``nominal``), 0.67 and 1.5."""
    return {"nominal": _standard(), "efficiency_x0.67": _standard(model_efficiency=0.67),
            "efficiency_x1.5": _standard(model_efficiency=1.5)}


def scenario_names():
    """Names accepted by :func:`run_scenario`."""
    return tuple(_REGISTRY)


def describe(name):
    """The docstring of scenario ``name`` (its commands and duration)."""
    return " ".join(_lookup(name).__doc__.split())


def _lookup(name):
    if name not in _REGISTRY:
        raise InvalidValueError(f"unknown scenario {name!r}; known: {', '.join(_REGISTRY)}")
    return _REGISTRY[name]


@dataclass(frozen=True)
class ScenarioResult:
    """The runs of one scenario.

    Attributes
    ----------
    name : str
    runs : dict of str -> FlightResult
    description : str
    """

    name: str
    runs: dict
    description: str = field(default="")

    def __getitem__(self, label):
        return self.runs[label]

    def to_dict(self, units="deg"):
        """``{"schema": 1, "scenario": NAME, "runs": {LABEL: FlightResult.to_dict()}}``."""
        return {"schema": 1, "scenario": self.name,
                "runs": {lab: run.to_dict(units) for lab, run in self.runs.items()}}

    def plot(self):
        """All runs overlaid in the thesis's layout (states left, surfaces right)."""
        from .plot import plot_flight  # noqa: PLC0415 - matplotlib only when plotting

        return plot_flight(list(self.runs.values()), list(self.runs), title=self.name)


def run_scenario(name, *, labels=None, duration=None, progress=None):
    """Fly scenario ``name`` (see :func:`scenario_names`, :func:`describe`).

    Parameters
    ----------
    name : str
    labels : sequence of str, optional
        Only these runs.
    duration : float, optional
        Override every run's duration [s] (e.g. to read the trimmed C_D at 0.9 s).
    progress : callable, optional
        ``progress(done, total, label)``, called before each run and once at the end.

    Returns
    -------
    ScenarioResult
    """
    spec = _lookup(name)()
    if labels is not None:
        missing = sorted(set(labels) - set(spec))
        if missing:
            raise InvalidValueError(f"scenario {name!r} has no run(s) {missing}; runs: "
                                    f"{list(spec)}")
        spec = {lab: spec[lab] for lab in labels}
    runs = {}
    for i, (lab, (mach, alt, commands, dur, options)) in enumerate(spec.items()):
        if progress is not None:
            progress(i, len(spec), lab)
        runs[lab] = fly(mach, alt, commands, dur if duration is None else duration, **options)
    if progress is not None:
        progress(len(spec), len(spec), name)
    return ScenarioResult(name, runs, describe(name))

