"""A clearance study: its definition (a TOML file, documented in ``docs/clearance.md``) and cases.

A study is the product of envelope points (Mach, altitude) × failure cases × manoeuvres ×
``samples`` points of the uncertainty box, drawn from a scrambled Halton sequence
(:class:`scipy.stats.qmc.Halton`, fixed ``seed``) and shared by every cell so that cells are
compared on the same uncertainties. ``quick.toml`` beside this module is the built-in ``--quick``
study.
"""

import hashlib
import json
import math
import tomllib
from dataclasses import asdict, dataclass, field
from importlib import resources

import numpy as np

from ..aircraft.admire import MASS_UNCERTAINTY_NAMES, SURFACE_NAMES, AeroUncertainty
from ..exceptions import ArgumentTypeError, InvalidValueError
from .criteria import criteria_with_limits
from .margins import NICHOLS_POLYGON

__all__ = ["EVALUATIONS", "UNCERTAINTY_NAMES", "FailureCase", "Manoeuvre", "SearchOptions",
           "Study", "load_study", "quick_study", "parse_study", "sweep_cases", "case_id"]

EVALUATIONS = ("fcs", "airframe")
"""``"fcs"``: the closed loop of :func:`flightopt.fcs.fly`; ``"airframe"``: the bare ADMIRE
airframe with open-loop surface inputs (cheap, no controller)."""

UNCERTAINTY_NAMES = tuple(f.name for f in AeroUncertainty.__dataclass_fields__.values()) \
    + MASS_UNCERTAINTY_NAMES + ("efficiency",)
"""Parameters an uncertainty box may span: the SPEC §4.7 aerodynamic terms, the relative mass
and inertia changes and c.g. shifts [m], and the plant-side control efficiency (all surfaces)."""

MAX_MACH, MAX_ALTITUDE = 1.2, 6000.0  # ADMIRE's envelope per the FOI report (SPEC §6.1)


@dataclass(frozen=True)
class FailureCase:
    """An actuator failure case (``kind = "none"`` for the healthy aircraft).

    ``position`` in rad (hardover/stuck; None = stuck where it is), ``notified``: the FCS is
    told ``notify_delay`` s after onset (its allocator then holds the surface at its position).
    """

    name: str
    kind: str = "none"
    surface: str = ""
    time: float = 0.0
    position: float | None = None
    effectiveness: float = 1.0
    notified: bool = False
    notify_delay: float = 0.5


@dataclass(frozen=True)
class Manoeuvre:
    """A manoeuvre: a step or a pulse from ``start`` (lasting ``width`` s for a pulse).

    With the FCS, ``pitch`` is an α command above trim [rad] and ``roll`` a wind-axis roll-rate
    command p_w [rad/s]; with the airframe evaluation, ``pitch`` is a symmetric elevon and
    ``roll`` an antisymmetric (left up) elevon deflection above trim [rad].
    """

    name: str
    kind: str = "step"
    pitch: float = 0.0
    roll: float = 0.0
    start: float = 0.5
    width: float = 1.0

    def signal(self, t):
        """Pitch and roll amplitude at times ``t`` [s], each of shape of ``t``."""
        t = np.asarray(t, dtype=float)
        on = t >= self.start
        if self.kind == "pulse":
            on &= t < self.start + self.width
        return self.pitch * on, self.roll * on


@dataclass(frozen=True)
class SearchOptions:
    """Worst-case search: ``seeds`` worst cells, each searched by differential evolution with a
    population of ``population`` and ``maxiter`` generations; the ``resimulate`` worst cases are
    re-simulated with full time histories."""

    seeds: int = 1
    population: int = 8
    maxiter: int = 3
    resimulate: int = 3


@dataclass(frozen=True)
class Study:
    """A clearance study (see the module docstring and ``docs/clearance.md``)."""

    name: str
    evaluation: str
    envelope: tuple  # ((mach, altitude [m]), ...)
    uncertainty: tuple  # ((name, low, high), ...)
    samples: int
    failures: tuple
    manoeuvres: tuple
    limits: dict
    duration: float = 6.0
    sample_time: float = 0.02
    seed: int = 1
    nz_max: float = 9.0
    nz_min: float = -3.0
    polygon: tuple = tuple(map(tuple, NICHOLS_POLYGON.tolist()))
    batch_size: int = 0
    batch_seconds: float = 20.0
    search: SearchOptions = field(default_factory=SearchOptions)

    @property
    def criteria(self):
        """The criteria with this study's limits ({name: Criterion})."""
        return criteria_with_limits(self.limits)

    @property
    def n_sweep(self):
        """Number of sweep cases."""
        return len(self.envelope) * len(self.failures) * len(self.manoeuvres) * self.samples

    def config(self):
        """The study as JSON-able data."""
        return json.loads(json.dumps(asdict(self)))

    def config_hash(self):
        """SHA-256 of the canonical JSON of :meth:`config` without the batching keys
        (``batch_size``, ``batch_seconds`` change no result): ``--resume`` requires it unchanged."""
        config = {k: v for k, v in self.config().items() if k not in ("batch_size", "batch_seconds")}
        text = json.dumps(config, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def unit_to_values(self, unit):
        """Map a point of the unit cube (shape (d,)) to {uncertainty name: value}."""
        return {name: lo + float(u) * (hi - lo) for (name, lo, hi), u in zip(self.uncertainty, unit)}


def _number(value, where, *, positive=False, minimum=None):
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ArgumentTypeError(f"{where} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or (positive and value <= 0) or (minimum is not None and value < minimum):
        rule = "> 0" if positive else f">= {minimum}" if minimum is not None else "finite"
        raise InvalidValueError(f"{where} must be {rule}, got {value!r}")
    return value


def _integer(value, where, minimum):
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InvalidValueError(f"{where} must be an integer >= {minimum}, got {value!r}")
    return value


def _angle(table, key, where, default=0.0):
    """A value given in degrees (``key_deg``) or radians (``key``)."""
    if f"{key}_deg" in table:
        return math.radians(_number(table[f"{key}_deg"], f"{where}.{key}_deg"))
    if f"{key}_deg_s" in table:
        return math.radians(_number(table[f"{key}_deg_s"], f"{where}.{key}_deg_s"))
    return _number(table.get(key, default), f"{where}.{key}")


def _check_keys(table, allowed, where):
    extra = set(table) - set(allowed)
    if extra:
        raise InvalidValueError(f"{where}: unknown key(s) {', '.join(sorted(extra))}")


def _failure(t, i):
    where = f"failures[{i}]"
    _check_keys(t, {"name", "kind", "surface", "time", "position", "position_deg", "effectiveness",
                    "notified", "notify_delay"}, where)
    kind = t.get("kind", "none")
    if kind not in ("none", "stuck", "hardover", "loss"):
        raise InvalidValueError(f"{where}.kind must be none, stuck, hardover or loss, got {kind!r}")
    surface = t.get("surface", "")
    if kind != "none" and surface not in SURFACE_NAMES:
        raise InvalidValueError(f"{where}.surface must be one of {SURFACE_NAMES}, got {surface!r}")
    has_pos = "position" in t or "position_deg" in t
    if kind == "hardover" and not has_pos:
        raise InvalidValueError(f"{where}: a hardover needs position_deg")
    return FailureCase(
        name=str(t.get("name", f"{kind} {surface}".strip())), kind=kind, surface=surface,
        time=_number(t.get("time", 0.0), f"{where}.time", minimum=0.0),
        position=_angle(t, "position", where) if has_pos else None,
        effectiveness=_number(t.get("effectiveness", 1.0), f"{where}.effectiveness", minimum=0.0),
        notified=bool(t.get("notified", False)),
        notify_delay=_number(t.get("notify_delay", 0.5), f"{where}.notify_delay", minimum=0.0),
    )


def _manoeuvre(t, i):
    where = f"manoeuvres[{i}]"
    _check_keys(t, {"name", "kind", "pitch", "pitch_deg", "roll", "roll_deg", "roll_deg_s",
                    "start", "width"}, where)
    kind = t.get("kind", "step")
    if kind not in ("step", "pulse"):
        raise InvalidValueError(f"{where}.kind must be step or pulse, got {kind!r}")
    return Manoeuvre(
        name=str(t.get("name", kind)), kind=kind, pitch=_angle(t, "pitch", where),
        roll=_angle(t, "roll", where),
        start=_number(t.get("start", 0.5), f"{where}.start", minimum=0.0),
        width=_number(t.get("width", 1.0), f"{where}.width", positive=True),
    )


def parse_study(data, name="study"):
    """Build a :class:`Study` from parsed TOML ``data`` (see ``docs/clearance.md``).

    Raises
    ------
    InvalidValueError, ArgumentTypeError
        Naming the offending key and the rule broken.
    """
    _check_keys(data, {"name", "evaluation", "seed", "duration", "sample_time", "batch_size",
                       "batch_seconds", "envelope", "uncertainty", "failures", "manoeuvres",
                       "criteria", "search"}, "study")
    evaluation = data.get("evaluation", "fcs")
    if evaluation not in EVALUATIONS:
        raise InvalidValueError(f"evaluation must be one of {EVALUATIONS}, got {evaluation!r}")
    env = data.get("envelope", {})
    _check_keys(env, {"mach", "altitude", "points"}, "envelope")
    if "points" in env:
        points = [tuple(p) for p in env["points"]]
    else:
        points = [(m, h) for h in env.get("altitude", []) for m in env.get("mach", [])]
    if not points:
        raise InvalidValueError("envelope: give mach and altitude lists, or points")
    envelope = []
    for k, p in enumerate(points):
        if len(p) != 2:
            raise InvalidValueError(f"envelope.points[{k}] must be [mach, altitude]")
        m = _number(p[0], f"envelope point {k} mach", positive=True)
        h = _number(p[1], f"envelope point {k} altitude", minimum=0.1)
        if m > MAX_MACH or h > MAX_ALTITUDE:
            raise InvalidValueError(f"envelope point {k} (M {m}, {h} m) is outside ADMIRE's "
                                    f"envelope M <= {MAX_MACH}, h <= {MAX_ALTITUDE:.0f} m")
        envelope.append((m, h))
    unc = dict(data.get("uncertainty", {}))
    samples = _integer(unc.pop("samples", 1), "uncertainty.samples", 1)
    box = []
    for key, rng in unc.items():
        if key not in UNCERTAINTY_NAMES:
            raise InvalidValueError(f"uncertainty.{key}: unknown parameter (known: {', '.join(UNCERTAINTY_NAMES)})")
        if not isinstance(rng, list) or len(rng) != 2:
            raise InvalidValueError(f"uncertainty.{key} must be [low, high]")
        lo = _number(rng[0], f"uncertainty.{key}[0]")
        hi = _number(rng[1], f"uncertainty.{key}[1]")
        if lo > hi:
            raise InvalidValueError(f"uncertainty.{key}: low {lo} > high {hi}")
        if key == "efficiency" and not 0 <= lo <= hi <= 1:
            raise InvalidValueError("uncertainty.efficiency must lie in [0, 1]")
        box.append((key, lo, hi))
    failures = tuple(_failure(t, i) for i, t in enumerate(data.get("failures", [{"name": "none"}])))
    manoeuvres = tuple(_manoeuvre(t, i) for i, t in enumerate(data.get("manoeuvres", [])))
    if not manoeuvres:
        raise InvalidValueError("manoeuvres: at least one [[manoeuvres]] table is needed")
    for group, items in (("failures", failures), ("manoeuvres", manoeuvres)):
        names = [x.name for x in items]
        if len(set(names)) != len(names):
            raise InvalidValueError(f"{group}: names must be unique, got {names}")
    crit = data.get("criteria", {})
    limits, extra = {}, {}
    for cname, table in crit.items():
        _check_keys(table, {"limit", "nz_max", "nz_min", "polygon"}, f"criteria.{cname}")
        if "limit" in table:
            limits[cname] = _number(table["limit"], f"criteria.{cname}.limit", positive=True)
        for key in ("nz_max", "nz_min"):
            if key in table:
                extra[key] = _number(table[key], f"criteria.{cname}.{key}")
        if "polygon" in table:
            extra["polygon"] = tuple(tuple(float(v) for v in p) for p in table["polygon"])
    criteria_with_limits(limits)  # validates the names
    search = data.get("search", {})
    _check_keys(search, {"seeds", "population", "maxiter", "resimulate"}, "search")
    so = SearchOptions(
        seeds=_integer(search.get("seeds", 1), "search.seeds", 0),
        population=_integer(search.get("population", 8), "search.population", 5),
        maxiter=_integer(search.get("maxiter", 3), "search.maxiter", 0),
        resimulate=_integer(search.get("resimulate", 3), "search.resimulate", 0),
    )
    study = Study(
        name=str(data.get("name", name)), evaluation=evaluation, envelope=tuple(envelope),
        uncertainty=tuple(box), samples=samples, failures=failures, manoeuvres=manoeuvres,
        limits=limits, duration=_number(data.get("duration", 6.0), "duration", positive=True),
        sample_time=_number(data.get("sample_time", 0.02), "sample_time", positive=True),
        seed=_integer(data.get("seed", 1), "seed", 0),
        batch_size=_integer(data.get("batch_size", 0), "batch_size", 0),
        batch_seconds=_number(data.get("batch_seconds", 20.0), "batch_seconds", positive=True),
        search=so, **extra,
    )
    if study.nz_min >= 1.0 or study.nz_max <= 1.0:
        raise InvalidValueError("criteria.nz_exceedance: need nz_min < 1 < nz_max")
    from .margins import nichols_margin
    nichols_margin([1.0], study.polygon)  # validates the polygon
    return study


def load_study(path):
    """Read a study TOML file (:func:`parse_study`); errors name the file."""
    with open(path, "rb") as fh:
        try:
            data = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise InvalidValueError(f"{path}: not valid TOML: {exc}") from None
    return parse_study(data, name=str(path))


def quick_study():
    """The built-in ``--quick`` study (``quick.toml`` beside this module)."""
    text = resources.files(__package__).joinpath("quick.toml").read_text(encoding="utf-8")
    return parse_study(tomllib.loads(text), name="quick")


def case_id(phase, key):
    """A case id: ``phase`` ("s" sweep, "w" worst-case search, "r" re-simulation) and a key."""
    return f"{phase}{key}"


def _unit_samples(study):
    d = len(study.uncertainty)
    if d == 0:
        return np.zeros((study.samples, 0))
    from scipy.stats import qmc

    return qmc.Halton(d, scramble=True, seed=study.seed).random(study.samples)


def sweep_cases(study):
    """The sweep's cases, in a fixed order (envelope, failure, sample, manoeuvre): the
    manoeuvres of one plant are neighbours, so they mostly share a batch (and the FCS
    evaluation's linearisation, which does not depend on the manoeuvre).

    Returns
    -------
    list of dict
        Each with ``case_id``, ``phase``, ``cell`` (envelope index), ``mach``, ``altitude``,
        ``failure``, ``manoeuvre`` (names), ``unit`` (the point of the unit cube) and one entry
        per uncertainty parameter.
    """
    unit = _unit_samples(study)
    cases = []
    for e in range(len(study.envelope)):
        for fl in study.failures:
            for j in range(study.samples):
                for man in study.manoeuvres:
                    cases.append(make_case(study, case_id("s", f"{len(cases):06d}"), "sweep", e,
                                           fl.name, man.name, unit[j]))
    return cases


def make_case(study, cid, phase, cell, failure, manoeuvre, unit):
    """One case dict (see :func:`sweep_cases`)."""
    mach, alt = study.envelope[cell]
    unit = [float(u) for u in unit]
    return dict(case_id=cid, phase=phase, cell=int(cell), mach=float(mach), altitude=float(alt),
                failure=failure, manoeuvre=manoeuvre, unit=unit, **study.unit_to_values(unit))
