"""ADMIRE's surface actuators and a failure model (SPEC §10).

Each of the eight surfaces (drc, dlc, droe, drie, dlie, dloe, dr, dle) is driven through

1. a Mach-dependent position limiter (``act_pos_lim``),
2. a rate limiter acting on the limited command (slew ≤ rate limit · step),
3. a first-order servo 1/(0.05 s + 1), started at the trim deflection.

The servo input never leaves the position limits and moves at most at the rate limit, so the
surface position (a lagged copy of it) stays within both while the Mach band does not change.

Failures (:class:`Failure`), active from their ``time`` on:

``"stuck"``
    the surface stays at ``position`` (or where it is at ``time`` when ``position`` is None);
``"hardover"``
    the surface is commanded to ``position`` (through the limiters and servo, as a runaway
    actuator would drive it);
``"loss"``
    the aerodynamics see ``effectiveness``·δ instead of δ (loss of effectiveness, e.g. damage).
"""

from dataclasses import dataclass

import numpy as np

from ..exceptions import ArgumentTypeError, InvalidValueError
from ._jit import jit
from .admire import SURFACE_NAMES
from .buildup import KAPPA

__all__ = [
    "SERVO_TIME_CONSTANT", "RATE_LIMITS", "MACH_BANDS", "position_limits", "Failure",
    "failure_arrays", "limits_kernel", "FAIL_NONE", "FAIL_STUCK", "FAIL_HARDOVER", "FAIL_LOSS",
]

SERVO_TIME_CONSTANT = 0.05
"""Time constant of every surface servo [s]."""

RATE_LIMITS = np.array([50, 50, 150, 150, 150, 150, 100, 10], dtype=float) / 57.3
"""Rate limits of the eight surfaces [rad/s] (``setup_ratelims.m``: deg/s divided by 57.3)."""

MACH_BANDS = np.array([0.5, 0.8, 0.9, 0.95, 1.4, 1.5, 2.5])
"""Upper Mach bound of each position-limit band (each band includes its upper bound)."""

# rows: bands of MACH_BANDS; columns: canard lo/hi, elevon lo/hi, rudder lo/hi, LEF lo/hi [deg]
_BAND_DEG = np.array([
    [-55, 25, -30, 30, -30, 30, -10, 30],
    [-25, 25, -30, 25, -25, 25, -10, 30],
    [-15, 15, -30, 25, -20, 20, -10, 20],
    [-15, 15, -30, 25, -15, 15, -10, 20],
    [-15, 15, -30, 25, -15, 15, -10, 15],
    [-15, 15, -30, 25, -15, 15, -10, 10],
    [-15, 15, -30, 25, -10, 10, -10, 10],
], dtype=float)
_GROUP = np.array([0, 0, 1, 1, 1, 1, 2, 3])  # canard, elevon, rudder, LEF
LOWER_TABLE = _BAND_DEG[:, 2 * _GROUP] * KAPPA
UPPER_TABLE = _BAND_DEG[:, 2 * _GROUP + 1] * KAPPA

FAIL_NONE, FAIL_STUCK, FAIL_HARDOVER, FAIL_LOSS = 0, 1, 2, 3
_KINDS = {"stuck": FAIL_STUCK, "hardover": FAIL_HARDOVER, "loss": FAIL_LOSS}


@jit
def limits_kernel(mach, lower_table, upper_table, bands, lo, hi):
    """Fill ``lo``, ``hi`` (8,) with the position limits [rad] at ``mach``; False above M 2.5."""
    for band in range(bands.size):
        if mach <= bands[band]:
            for i in range(lo.size):  # element by element: no temporary (callers without NRT)
                lo[i] = lower_table[band, i]
                hi[i] = upper_table[band, i]
            return True
    return False


def position_limits(mach):
    """Position limits of the eight surfaces at Mach ``mach`` (SPEC §10).

    Parameters
    ----------
    mach : float
        Mach number, 0 ≤ mach ≤ 2.5.

    Returns
    -------
    lower, upper : ndarray, shape (8,)
        Limits [rad] in the order drc, dlc, droe, drie, dlie, dloe, dr, dle (converted with
        ADMIRE's κ = 0.017453293).
    """
    mach = float(mach)
    if not np.isfinite(mach) or mach < 0:
        raise InvalidValueError(f"mach must be finite and >= 0, got {mach}")
    lo = np.empty(8)
    hi = np.empty(8)
    if not limits_kernel(mach, LOWER_TABLE, UPPER_TABLE, MACH_BANDS, lo, hi):
        raise InvalidValueError(f"mach {mach} is above 2.5, where ADMIRE defines no limits")
    return lo, hi


@dataclass(frozen=True)
class Failure:
    """A surface failure (see the module docstring).

    Attributes
    ----------
    surface : str
        One of :data:`.admire.SURFACE_NAMES`.
    kind : {"stuck", "hardover", "loss"}
    time : float
        Onset [s].
    position : float or None
        Stuck or hardover position [rad]; required for "hardover".
    effectiveness : float
        Remaining effectiveness for "loss", in [0, 1].
    """

    surface: str
    kind: str
    time: float = 0.0
    position: float | None = None
    effectiveness: float = 1.0

    def __post_init__(self):
        if self.surface not in SURFACE_NAMES:
            raise ArgumentTypeError(f"surface: unknown surface {self.surface!r}")
        if self.kind not in _KINDS:
            raise InvalidValueError(f"kind must be one of {tuple(_KINDS)}, got {self.kind!r}")
        if not np.isfinite(self.time) or self.time < 0:
            raise InvalidValueError(f"time must be finite and >= 0, got {self.time}")
        if self.kind == "hardover" and self.position is None:
            raise InvalidValueError("a hardover failure needs a position")
        if self.position is not None and not np.isfinite(self.position):
            raise InvalidValueError("position must be finite")
        if not 0.0 <= self.effectiveness <= 1.0:
            raise InvalidValueError(f"effectiveness must lie in [0, 1], got {self.effectiveness}")


def failure_arrays(failures):
    """Per-surface arrays (kind, time, position, effectiveness) for the simulation kernel.

    A stuck surface without a position gets NaN ("where it is at onset").
    """
    kind = np.zeros(8, dtype=np.int64)
    time = np.zeros(8)
    position = np.full(8, np.nan)
    effectiveness = np.ones(8)
    for fl in failures:
        if not isinstance(fl, Failure):
            raise ArgumentTypeError(f"failures must hold Failure objects, got {type(fl).__name__}")
        i = SURFACE_NAMES.index(fl.surface)
        if kind[i] != FAIL_NONE:
            raise InvalidValueError(f"failures: more than one failure of {fl.surface!r}")
        kind[i] = _KINDS[fl.kind]
        time[i] = fl.time
        if fl.position is not None:
            position[i] = fl.position
        effectiveness[i] = fl.effectiveness
    return kind, time, position, effectiveness
