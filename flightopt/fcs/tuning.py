"""Gains from handling-quality targets (thesis §11.2.1).

Linearising the α loop about α^ref (α̇ = q̃_w + aα, q̃̇_w = −k_q(q̃_w + k_α(α − α^ref))) and the
β loop about β = 0 in the same way, the closed loops have the characteristic polynomials
s² + (k_q − a)s + k_q(k_α − a) and s² + (k_r − b)s + k_r(k_β − b); matching them to the
reference models (11.3) gives

    k_p = 1/τ_roll,  k_q = 2ζ_sp ω_sp + a,  k_α = ω_sp²/k_q + a,
    k_r = 2ζ_dr ω_dr + b,  k_β = ω_dr²/k_r + b,

with a = f′_α(α^ref) and b = f′_β(0) of (4.39)/(4.40) at the trim.

How a and b are computed
------------------------
From the model's tables, not by a finite-difference step: f′_α and f′_β are differentiated on
the piecewise-linear lift and side-force curves of :mod:`.lift_curve` (built from ADMIRE's
breakpoints; their slope differs from the tables' by less than the certified
``slope_error_bound``, ≈ 2e-5 per rad). At a breakpoint (β = 0 is one) the mean of the two
one-sided slopes is taken. The gravity terms of f′ are included; in level trim they vanish
(θ − α = γ = 0), so a = −q̄S C_Lα/(mV_T) and b = q̄S C_Yβ/(mV_T), the approximations of
§11.2.1.
"""

from dataclasses import dataclass

import numpy as np

from .._validate import positive_float
from ..aircraft import trim
from ..aircraft.atmosphere import G
from ..exceptions import ArgumentTypeError
from .gains import ManoeuvreGains
from .lift_curve import lift_curve, side_force_curve

__all__ = ["tune", "model_slopes", "Slopes", "TARGET_KEYS"]

TARGET_KEYS = ("tau_roll", "zeta_sp", "omega_sp", "zeta_dr", "omega_dr")
_ONE_SIDED = 1e-9  # rad: offset to read the one-sided slopes at a breakpoint


@dataclass(frozen=True)
class Slopes:
    """a = f′_α(α^ref) and b = f′_β(0) [1/s] at a trim (α^ref = the trim α)."""

    a: float
    b: float
    mach: float
    altitude: float
    alpha: float


def _slope(curve, x):
    return 0.5 * float(curve.slope(x - _ONE_SIDED) + curve.slope(x + _ONE_SIDED))


def model_slopes(mach, altitude, *, params=None):
    """a = f′_α(α_ref) and b = f′_β(0) of the model at a level trim (see the module docstring).

    Parameters
    ----------
    mach, altitude : float
        Flight case (altitude in m).
    params : flightopt.aircraft.Parameters, optional
        The model (default nominal ADMIRE).

    Returns
    -------
    Slopes
    """
    mach = positive_float(mach, "mach")
    altitude = positive_float(altitude, "altitude", strict=False)
    point = None if params is None else trim(mach, altitude, params=params)
    cl = lift_curve(mach, altitude, point=point)
    cy = side_force_curve(mach, altitude, point=point)
    a0, theta = cl.alpha, cl.theta
    grav = G / cl.speed * (np.cos(a0) * np.sin(theta) - np.sin(a0) * np.cos(theta))
    a = -cl.scale * _slope(cl, a0) + grav
    b = cy.scale * _slope(cy, 0.0) + grav
    return Slopes(float(a), float(b), cl.mach, cl.altitude, float(a0))


def tune(mach, altitude, targets, *, params=None):
    """Gains of (4.41), (4.42), (4.46) placing the linearised closed loop on the targets.

    Parameters
    ----------
    mach, altitude : float
        Design flight case (altitude in m).
    targets : mapping
        ``tau_roll`` [s], ``zeta_sp``, ``omega_sp`` [rad/s], ``zeta_dr``, ``omega_dr`` [rad/s]
        (e.g. :data:`flightopt.fcs.THESIS_TARGETS`).
    params : flightopt.aircraft.Parameters, optional
        The model the slopes are taken from (default nominal).

    Returns
    -------
    ManoeuvreGains

    Raises
    ------
    ArgumentTypeError
        ``targets`` is not a mapping with exactly the five keys.
    InvalidValueError
        A target is not positive and finite, or the gains come out non-positive (e.g. a
        statically unstable case with a slow target).
    """
    if not hasattr(targets, "keys") or set(targets.keys()) != set(TARGET_KEYS):
        raise ArgumentTypeError(f"targets must be a mapping with the keys {TARGET_KEYS}")
    tg = {k: positive_float(targets[k], f"targets[{k!r}]") for k in TARGET_KEYS}
    s = model_slopes(mach, altitude, params=params)
    k_q = 2 * tg["zeta_sp"] * tg["omega_sp"] + s.a
    k_r = 2 * tg["zeta_dr"] * tg["omega_dr"] + s.b
    return ManoeuvreGains(k_p=1.0 / tg["tau_roll"], k_q=k_q,
                          k_alpha=tg["omega_sp"] ** 2 / k_q + s.a, k_r=k_r,
                          k_beta=tg["omega_dr"] ** 2 / k_r + s.b)
