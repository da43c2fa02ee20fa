"""Clearance criteria, named after GARTEUR FM-AG11's (Fielding et al., *Advanced techniques for
clearance of flight control laws*, 2002), with the default limits of ``docs/clearance.md``.

Every criterion maps one evaluated case to a number and a pass/fail:

========================  =======  =======  ================================================
name                      sense    default  value
========================  =======  =======  ================================================
``aoa_exceedance``        upper    25 deg   largest α in the nonlinear simulation [deg]
``nz_exceedance``         upper    1        largest use of the load-factor margin,
                                            max(n_z − 1)/(n_z,max − 1), (1 − n_z)/(1 − n_z,min)
                                            with n_z,max = 9 g, n_z,min = −3 g
``eigenvalue``            lower    1 s      time to double of the most unstable eigenvalue
                                            of the discrete loop, s = ln z / T (inf if stable)
``stability_margin``      lower    1        Nichols margin: the least scaling of the exclusion
                                            polygon that touches a broken-loop locus
``saturation_time``       upper    1 s      time with at least one surface at a position limit
``allocation_error``      upper    0.5      largest ‖B u − v‖ [rad/s²]
========================  =======  =======  ================================================

"upper" means pass when value ≤ limit, "lower" pass when value ≥ limit. The *score* of a value,
value/limit (upper) or limit/value (lower), exceeds 1 exactly when the criterion fails; the
worst-case search maximises it. A NaN value (criterion not evaluated, e.g. a margin of an
open-loop evaluation) neither passes nor fails: its pass flag is None.
"""

import math
from dataclasses import dataclass

from ..exceptions import InvalidValueError

__all__ = ["Criterion", "CRITERIA", "criteria_with_limits", "score", "passes"]


@dataclass(frozen=True)
class Criterion:
    """A clearance criterion.

    Attributes
    ----------
    name : str
    sense : {"upper", "lower"}
        Pass when value ≤ limit ("upper") or value ≥ limit ("lower").
    limit : float
        Positive limit, in ``unit``.
    unit : str
    description : str
    """

    name: str
    sense: str
    limit: float
    unit: str
    description: str

    def __post_init__(self):
        if self.sense not in ("upper", "lower"):
            raise InvalidValueError(f"criterion {self.name}: sense must be 'upper' or 'lower'")
        if not (math.isfinite(self.limit) and self.limit > 0):
            raise InvalidValueError(f"criterion {self.name}: limit must be finite and > 0, "
                                    f"got {self.limit!r}")


CRITERIA = {c.name: c for c in (
    Criterion("aoa_exceedance", "upper", 25.0, "deg",
              "largest angle of attack in the nonlinear simulation"),
    Criterion("nz_exceedance", "upper", 1.0, "-",
              "largest fraction of the load-factor margin used (n_z in [-3, 9] g)"),
    Criterion("eigenvalue", "lower", 1.0, "s",
              "time to double of the most unstable closed-loop eigenvalue (s = ln z / T)"),
    Criterion("stability_margin", "lower", 1.0, "-",
              "Nichols margin of the loop broken at each actuator (1 = on the exclusion polygon)"),
    Criterion("saturation_time", "upper", 1.0, "s",
              "time with at least one surface at a position limit"),
    Criterion("allocation_error", "upper", 0.5, "rad/s^2",
              "largest allocation error ||B u - v||"),
)}
"""The criteria with their default limits, by name."""


def criteria_with_limits(overrides):
    """The criteria with limits replaced by ``overrides`` ({name: limit}).

    Raises
    ------
    InvalidValueError
        On an unknown criterion name or a limit that is not a positive number.
    """
    out = dict(CRITERIA)
    for name, limit in overrides.items():
        if name not in CRITERIA:
            raise InvalidValueError(f"criteria.{name}: unknown criterion (known: {', '.join(CRITERIA)})")
        c = CRITERIA[name]
        out[name] = Criterion(c.name, c.sense, float(limit), c.unit, c.description)
    return out


def score(criterion, value):
    """value/limit ("upper") or limit/value ("lower"); > 1 exactly when failing; NaN stays NaN."""
    if math.isnan(value):
        return math.nan
    if criterion.sense == "upper":
        return value / criterion.limit
    return math.inf if value <= 0 else criterion.limit / value


def passes(criterion, value):
    """True/False against the limit, None for NaN (not evaluated)."""
    if math.isnan(value):
        return None
    return value <= criterion.limit if criterion.sense == "upper" else value >= criterion.limit
