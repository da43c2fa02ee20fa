"""Backstepping for rigid-body motion (thesis ch. 5, Thm. 5.1 as printed).

Body-frame dynamics of a rigid body of mass m and inertia I (5.1), with the force of the form
(5.2), F = m(F_a(V) + u_V V̂), V̂ = V/|V| (thrust along the velocity vector):

    V̇ = −ω × V + F_a(V) + u_V V̂,     Iω̇ = −ω × Iω + T.

The design's inputs are the thrust F_V = m u_V [N] along V̂ and the torque T [N m]; Thm. 5.1
works with the angular acceleration u_T = I⁻¹(T − ω × Iω). ``force(V)`` gives m F_a(V) [N].

**Thm. 5.1.** With k₁, k₂, k₃, k₄ > 0 and the roll rate λ about V̂_o,

    u_V = k₁(V_o − V)ᵀV̂ − V̂ᵀF_a(V),
    ω_des = k₂(V_o × V) + (1/|V|) V̂ × F_a(V) + λV̂_o,
    u_T = k₃(V_o × V) + k₄(ω_des − ω) + φ(V, ω),   φ = dω_des/dt,

make V = V_o, ω = (1/|V_o|)V̂_o × F_a(V_o) + λV̂_o a GAS equilibrium except for the singular point
V = 0. φ is taken by automatic differentiation of ω_des along the closed loop (for F_a = 0 it
is the §5.4 closed form k₂V_o × (−ω × V + u_V V̂)). The Lyapunov function of the proof is
(5.4), W₂ = (k₃/2)|V − V_o|² + ½|ξ|², ξ = ω − ω_des, with

    Ẇ₂ = −k₃U(V, V_o) − k₄|ξ|²,   U = k₁((V_o − V)ᵀV̂)² + k₂|V_o × V|².

**Steady state (§5.2).** V = V_o, ω_o as above, u_V = −V̂_oᵀF_a(V_o) (5.3); the torque is then
T = ω_o × Iω_o. λ equals the wind-axis roll rate p_w there.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .._validate import as_matrix, as_vector, positive_float
from ..exceptions import DimensionError, InvalidValueError
from .design import GainCondition, enforce

__all__ = ["RigidBodyDesign", "rigid_body_design", "references", "flight_variables",
           "SteadyState", "steady_state"]


@dataclass(frozen=True)
class RigidBodyDesign:
    """Thm. 5.1 law; every function takes ``x = (V, ω)`` (6,) and ``p = (V_o, λ)`` (4,).

    Functions: ``control -> u = (F_V, T)`` (4,: thrust along V̂ [N], torque [N m]),
    ``lyapunov -> W₂``, ``lyapunov_rate -> Ẇ₂``, ``closed_loop -> xdot``, ``omega_des``,
    ``phi`` (dω_des/dt along the closed loop) and ``dynamics (x, u) -> xdot``.
    """

    x: ca.SX
    p: ca.SX
    dynamics: ca.Function
    control: ca.Function
    lyapunov: ca.Function
    lyapunov_rate: ca.Function
    closed_loop: ca.Function
    omega_des: ca.Function
    phi: ca.Function
    mass: float
    inertia: np.ndarray
    gains: tuple
    conditions: tuple

    @property
    def satisfied(self):
        """True when every gain condition holds."""
        return all(c.satisfied for c in self.conditions)


def _spd(M, name):
    lam = float(np.min(np.linalg.eigvalsh(0.5 * (M + M.T))))
    return GainCondition(f"Thm. 5.1: {name} symmetric positive definite",
                         bool(lam > 0 and np.allclose(M, M.T)), lam, "eigenvalues")


def rigid_body_design(k1, k2, k3, k4, *, mass=1.0, inertia=None, force=None, strict=True):
    """Thm. 5.1 for the rigid body (5.1)–(5.2).

    Parameters
    ----------
    k1, k2, k3, k4 : float
        Gains of Thm. 5.1, each > 0 (speed, direction, direction in the torque, angular rate).
    mass : float
        m [kg].
    inertia : (3, 3) array, optional
        I [kg m²] (identity by default).
    force : callable, optional
        ``force(V) -> m F_a(V)`` (3-vector SX) [N]; zero by default (the §5.4 example).
    strict : bool
        Raise if a condition fails.
    """
    k1, k2, k3, k4 = (positive_float(k, n) for k, n in ((k1, "k1"), (k2, "k2"), (k3, "k3"),
                                                         (k4, "k4")))
    m = positive_float(mass, "mass")
    I = np.eye(3) if inertia is None else as_matrix(inertia, "inertia", 3, 3)
    conds = [_spd(I, "inertia")]
    enforce(conds, strict, "Thm. 5.1")
    x = ca.SX.sym("x", 6)
    p = ca.SX.sym("p", 4)
    V, w = x[:3], x[3:]
    Vo, lam = p[:3], p[3]
    Fa = ca.SX.zeros(3) if force is None else ca.SX(force(V)) / m
    if Fa.shape != (3, 1):
        raise DimensionError(f"force(V) must return a 3-vector, got shape {Fa.shape}")
    nV = ca.norm_2(V)
    Vh = V / nV
    uV = k1 * ca.dot(Vo - V, Vh) - ca.dot(Vh, Fa)
    w_des = k2 * ca.cross(Vo, V) + ca.cross(Vh, Fa) / nV + lam * Vo / ca.norm_2(Vo)
    Vdot = -ca.cross(w, V) + Fa + uV * Vh
    phi = ca.jtimes(w_des, V, Vdot)
    uT = k3 * ca.cross(Vo, V) + k4 * (w_des - w) + phi
    Iw = ca.mtimes(ca.DM(I), w)
    u_expr = ca.vertcat(m * uV, ca.mtimes(ca.DM(I), uT) + ca.cross(w, Iw))
    u = ca.SX.sym("u", 4)
    f = ca.vertcat(-ca.cross(w, V) + Fa + u[0] / m * Vh,
                   ca.solve(ca.DM(I), -ca.cross(w, Iw) + u[1:]))
    f_cl = ca.substitute(f, u, u_expr)
    xi = w - w_des
    W2 = 0.5 * k3 * ca.sumsqr(V - Vo) + 0.5 * ca.sumsqr(xi)
    vdot = ca.jtimes(W2, x, f_cl)
    io = lambda name, outs, on: ca.Function(name, [x, p], outs, ["x", "p"], on)
    return RigidBodyDesign(
        x=x, p=p,
        dynamics=ca.Function("dynamics", [x, u], [f], ["x", "u"], ["xdot"]),
        control=io("control", [u_expr], ["u"]),
        lyapunov=io("lyapunov", [W2], ["V"]),
        lyapunov_rate=io("lyapunov_rate", [vdot], ["Vdot"]),
        closed_loop=io("closed_loop", [f_cl], ["xdot"]),
        omega_des=io("omega_des", [w_des], ["omega_des"]),
        phi=io("phi", [ca.substitute(phi, u, u_expr)], ["phi"]),
        mass=m, inertia=I, gains=(k1, k2, k3, k4), conditions=tuple(conds))


def references(V_T, alpha, beta, p_w):
    """Parameter vector p = (V_o, λ) for speed V_T [m/s], α, β [rad] and roll rate p_w [rad/s].

    V_o = V_T (cos α cos β, sin β, sin α cos β) (§5.4); λ = p_w. Requires V_T > 0 (Thm. 5.1 is
    singular only at V = 0).
    """
    V_T = positive_float(V_T, "V_T")
    ca_, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    return np.array([V_T * ca_ * cb, V_T * sb, V_T * sa * cb, float(p_w)])


def flight_variables(x):
    """(V_T, α, β, p_w) of states x (6,) or (N, 6); p_w = ω·V̂ (wind-axis roll rate)."""
    a = np.atleast_2d(as_matrix(x, "x", None, 6))
    V, w = a[:, :3], a[:, 3:]
    VT = np.linalg.norm(V, axis=1)
    if np.any(VT == 0):
        raise InvalidValueError("V = 0: the flight variables are undefined")
    out = np.column_stack([VT, np.arctan2(V[:, 2], V[:, 0]), np.arcsin(V[:, 1] / VT),
                           np.sum(w * V, axis=1) / VT])
    return out[0] if np.ndim(x) == 1 else out


@dataclass(frozen=True)
class SteadyState:
    """Equilibrium of §5.2: state x_o = (V_o, ω_o), thrust F_V = m u_V (5.3) and torque T."""

    x: np.ndarray
    thrust: float
    moment: np.ndarray


def steady_state(design, p):
    """The steady state of §5.2 for the references p = (V_o, λ)."""
    p = as_vector(p, "p", 4)
    Vo = p[:3]
    if not np.any(Vo):
        raise InvalidValueError("V_o = 0: Thm. 5.1 is singular there")
    x = np.r_[Vo, np.zeros(3)]
    w_o = np.asarray(design.omega_des(x, p)).ravel()
    x = np.r_[Vo, w_o]
    u = np.asarray(design.control(x, p)).ravel()
    return SteadyState(x=x, thrust=float(u[0]), moment=u[1:])
