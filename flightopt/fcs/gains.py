"""Gains of the §4.3 backstepping laws used by the flight control system of ch. 11."""

from dataclasses import dataclass

from .._validate import positive_float
from ..exceptions import InvalidValueError

__all__ = ["ManoeuvreGains", "PathGains"]


@dataclass(frozen=True)
class ManoeuvreGains:
    """Gains of the manoeuvring laws (4.41), (4.42) and (4.46), in 1/s.

    Attributes
    ----------
    k_p : float
        Roll-rate gain of (4.41), k_p = 1/tau_roll (§11.2.1).
    k_q, k_alpha : float
        Pitch-rate and angle-of-attack gains of (4.42).
    k_r, k_beta : float
        Yaw-rate and sideslip gains of (4.46).
    """

    k_p: float
    k_q: float
    k_alpha: float
    k_r: float
    k_beta: float

    def __post_init__(self):
        for name in ("k_p", "k_q", "k_alpha", "k_r", "k_beta"):
            object.__setattr__(self, name, positive_float(getattr(self, name), name))


@dataclass(frozen=True)
class PathGains:
    """Gains k1, k2, k3 of the flight-path-angle law (4.48) (k1 > -1, k2, k3 > 0)."""

    k1: float
    k2: float
    k3: float

    def __post_init__(self):
        for name in ("k2", "k3"):
            object.__setattr__(self, name, positive_float(getattr(self, name), name))
        k1 = float(self.k1)
        if not k1 > -1.0:
            raise InvalidValueError(f"k1 must be > -1 and finite, got {k1}")
        object.__setattr__(self, "k1", k1)
