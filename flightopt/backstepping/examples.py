"""Plant models and nominal laws of the thesis's ch. 6 examples (problem data).

* Two water tanks (§6.4.1): ẋ₁ = −√x₁ + u + θ, ẋ₂ = −√x₂ + √x₁ (6.15) (levels in m, flows in
  m³/s; the thesis sets all constants to unity).
* Magnetic levitation (§6.4.2): ẋ₁ = x₂, ẋ₂ = g − F/m, F = k(u + U₀)²/(x₁ + X₀)².
"""

import casadi as ca
import numpy as np
from scipy.linalg import solve_continuous_are

from .._validate import as_matrix, positive_float
from ..exceptions import InvalidValueError
from .disturbance import InputDisturbanceSystem

__all__ = ["water_tank_system", "water_tank_dissipation", "water_tank_rates", "MAGLEV",
           "maglev_lq_gains", "maglev_system", "maglev_input", "maglev_acceleration"]

#: §6.4.2 data: k/m, X₀, U₀ as printed (the thesis gives no units: x₁ and X₀ are in the gap
#: sensor's units, u and U₀ in volts) and g [m/s²] (the text's "an increase in θ of 9.8").
MAGLEV = {"k_over_m": 23.9, "X0": 0.88, "U0": 0.46, "g": 9.81}


def water_tank_system(a=1.0, b=0.5):
    """The nominal law (6.16) for the two tanks (6.15), as an :class:`InputDisturbanceSystem`.

    With V = ½(x₁ − r)² + (a/2)(x₂ − r)² the thesis's ad hoc Lyapunov design gives

        u = k(x) = √r + b(r − x₁) + a(r − x₂)/(√x₁ + √r),   a > 0, b ≥ 0,      (6.16)

    and V̇ = −W₁(x) − b(x₁ − r)², W₁ = (x₁ − r)(√x₁ − √r) + a(x₂ − r)(√x₂ − √r) > 0 for
    x ≠ (r, r). B = (1, 0)ᵀ, so V_xB = x₁ − r. Parameter p = (r,), the reference level of the
    lower tank [m]. Valid for x₁, x₂ > 0.
    """
    a = positive_float(a, "a")
    b = positive_float(b, "b", strict=False)
    x = ca.SX.sym("x", 2)
    r = ca.SX.sym("r")
    k = ca.sqrt(r) + b * (r - x[0]) + a * (r - x[1]) / (ca.sqrt(x[0]) + ca.sqrt(r))
    V = 0.5 * (x[0] - r) ** 2 + 0.5 * a * (x[1] - r) ** 2
    f = ca.vertcat(-ca.sqrt(x[0]), -ca.sqrt(x[1]) + ca.sqrt(x[0]))
    return InputDisturbanceSystem(x=x, p=r, f=f, B=ca.SX(ca.DM([[1.0], [0.0]])), k=k, V=V)


def water_tank_dissipation(system, a=1.0):
    """W₁(x) = (x₁ − r)(√x₁ − √r) + a(x₂ − r)(√x₂ − √r), the b-free part of −V̇ under (6.16)."""
    x, r = system.x, system.p
    return ((x[0] - r) * (ca.sqrt(x[0]) - ca.sqrt(r))
            + a * (x[1] - r) * (ca.sqrt(x[1]) - ca.sqrt(r)))


def maglev_lq_gains(Q=((196.0, 0.0), (0.0, 9972.0)), R=1.0):
    """LQ-optimal PD gains (K_P, K_D) and the Riccati solution P for ẍ = v.

    For Q = diag(q₁, q₂), R = 1 the gains are K_P = √q₁, K_D = √(q₂ + 2√q₁). The §6.4.2 weights
    give K_P = √196 = 14 and K_D = √(9972 + 28) = 100 exactly, so they were evidently chosen for
    these round gains (closed-loop poles −0.14 and −99.86 rad/s).

    Parameters
    ----------
    Q : array_like (2, 2)
        State weight on (x₁ − r, x₂).
    R : float
        Weight on v.
    """
    Q = as_matrix(Q, "Q", 2, 2)
    R = positive_float(R, "R")
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    P = solve_continuous_are(A, B, Q, np.array([[R]]))
    K = (B.T @ P / R).ravel()
    return float(K[0]), float(K[1]), P


def maglev_system(Q=((196.0, 0.0), (0.0, 9972.0)), R=1.0):
    """The feedback-linearised levitator ẋ₁ = x₂, ẋ₂ = v + θ with the LQ PD law.

    Nominal law v = K_P(r − x₁) − K_D x₂, V = x̄ᵀPx̄, x̄ = (x₁ − r, x₂); p = (r,).
    """
    KP, KD, P = maglev_lq_gains(Q, R)
    x = ca.SX.sym("x", 2)
    r = ca.SX.sym("r")
    xb = ca.vertcat(x[0] - r, x[1])
    k = KP * (r - x[0]) - KD * x[1]
    V = ca.mtimes([xb.T, ca.DM(P), xb])
    return InputDisturbanceSystem(x=x, p=r, f=ca.vertcat(x[1], 0), B=ca.SX(ca.DM([[0.0], [1.0]])),
                                  k=k, V=V)


def maglev_input(x1, v, data=MAGLEV):
    """Coil input u realising ẋ₂ = v for the nominal mass: (x₁ + X₀)√((g − v)/(k/m)) − U₀.

    The magnet can only attract, so g − v is clipped at 0 (u = −U₀, no force).
    """
    return (x1 + data["X0"]) * np.sqrt(np.maximum(data["g"] - v, 0.0) / data["k_over_m"]) \
        - data["U0"]


def maglev_acceleration(x1, u, force_ratio=1.0, second_ball_share=None, data=MAGLEV):
    """ẋ₂ of the levitated ball(s) for a true magnet force r_F · F, F = k(u + U₀)²/(x₁ + X₀)².

    One ball: ẋ₂ = g − r_F F/m. With a second ball of the same mass attached below the first,
    feeling the share s of the magnet's force on the first: ẋ₂ = g − (1 + s) r_F F/(2m)
    (s = 0 doubles the gravitational pull on the magnet's force, the 9.8 of §6.4.2).

    Parameters
    ----------
    force_ratio : float
        r_F > 0, true force over the force of the §6.4.2 parameter estimates.
    second_ball_share : float, optional
        s in [0, 1]; None for a single ball.
    """
    force_ratio = positive_float(force_ratio, "force_ratio")
    force = force_ratio * data["k_over_m"] * (u + data["U0"]) ** 2 / (x1 + data["X0"]) ** 2
    if second_ball_share is None:
        return data["g"] - force
    s = float(second_ball_share)
    if not 0.0 <= s <= 1.0:
        raise InvalidValueError(f"second_ball_share must lie in [0, 1], got {s}")
    return data["g"] - (1.0 + s) * force / 2.0


def water_tank_rates(x, u, theta, inflow):
    """ẋ of the physical tanks: pump flow u ≥ 0, levels that cannot fall below zero.

    Parameters
    ----------
    x : array_like (2,)
        Levels (x₁ upper, x₂ lower) [m].
    u : float
        Commanded pump flow [m³/s]; a pump cannot run backwards, so u < 0 acts as 0.
    theta : float
        Input disturbance (a leak is negative) [m³/s].
    inflow : float
        Unmodelled inflow into the lower tank [m³/s].
    """
    lv = np.maximum(np.asarray(x, dtype=float), 0.0)
    rates = np.array([-np.sqrt(lv[0]) + max(u, 0.0) + theta,
                      -np.sqrt(lv[1]) + np.sqrt(lv[0]) + inflow])
    return np.where((lv <= 0.0) & (rates < 0.0), 0.0, rates)
