"""Rejection of constant input disturbances (thesis ch. 6).

The plant is

    ẋ = f(x) + B(u + θ),   θ ∈ ℝᵐ constant and unknown,                   (6.2)

with a nominal law u = k(x, p) and a Lyapunov function V(x, p) for θ = 0 (Assumption 6.1:
V̇ = V_x(f + Bk) = −W(x) < 0; p holds references such as a set point r). Each design adds a
disturbance estimate θ̂:

**Adaptive backstepping (Thm. 6.1).** u = k − θ̂ (6.4a), θ̂̇ = Γ(V_x B)ᵀ (6.4b). With
θ̃ = θ − θ̂ and V_a = V + ½θ̃ᵀΓ⁻¹θ̃ the θ̃ terms cancel: V̇_a = −W(x).

**Observer-based adaptation (Thm. 6.2).** The observer (6.7)

    x̂̇ = f(x) + B(u + θ̂) + K₁(x − x̂),   θ̂̇ = K₂(x − x̂)

has the linear error dynamics ε̇ = A_ε ε (6.10), ε = (x − x̂, θ − θ̂), A_ε = [[−K₁, B], [−K₂, 0]].
With Q solving QA_ε + A_εᵀQ = −M, M = diag(I, Γ⁻¹) (6.11), and the control

    u = k(x) − Γ(V_x B)ᵀ − θ̂                                           (6.6), (6.13)

V_o = V + εᵀQε satisfies, by completion of squares (an identity),

    V̇_o = −W − x̃ᵀx̃ − ¾θ̃ᵀΓ⁻¹θ̃ − [(V_xB)ᵀ − ½Γ⁻¹θ̃]ᵀ Γ [(V_xB)ᵀ − ½Γ⁻¹θ̃].

The §6.4 examples observe only the states θ enters (a reduced observer: ``observed``); the proof
is unchanged, x̃ then has the observed components only.

**Certainty equivalence (Cor. 6.1).** If k is optimal for ∫ q(x) + uᵀR(x)u dt (6.14) with
uᵀR(x)u ≤ uᵀR₀u, then u = k − θ̂ with the observer (6.7) is GAS: Γ = R₀⁻¹ in (6.11) and

    V̇_o = −q − x̃ᵀx̃ − θ̃ᵀ(R₀ − R)θ̃ − [½(V_xB)ᵀ − Rθ̃]ᵀ R⁻¹ [½(V_xB)ᵀ − Rθ̃].

For a single input, R(x) = −V_xB/(2k) (3.27) and q = −V_x f − ½V_xB k (3.26); their signs and
R ≤ R₀ are checked here by sampling a box; :mod:`flightopt.verify` certifies them.

**Nonlinear integral control (comparison, in the manner of Su et al.).** θ̂̇ = γ e_y(x, p) with
an output error e_y (e.g. y − r); u = k − θ̂. It also rejects disturbances that do not enter at
the input, but comes with no global Lyapunov function: only local stability (Hurwitz Jacobian at
the equilibrium) is checked.
"""

from dataclasses import dataclass
from fractions import Fraction

import casadi as ca
import numpy as np

from .._validate import as_matrix, as_vector, positive_float
from ..exceptions import DimensionError, InvalidValueError
from .design import GainCondition, enforce

__all__ = ["InputDisturbanceSystem", "DisturbanceDesign", "adaptive_design", "observer_design",
           "certainty_equivalence_design", "integral_design", "inverse_optimal_weights",
           "lyapunov_solution"]

SAMPLES = 4000


@dataclass(frozen=True)
class InputDisturbanceSystem:
    """The plant (6.2) with its nominal design, as CasADi SX expressions.

    Attributes
    ----------
    x : SX (n, 1)
        State.
    p : SX (q, 1)
        Parameters (references); may be empty.
    f : SX (n, 1)
        Drift.
    B : SX (n, m)
        Input matrix.
    k : SX (m, 1)
        Nominal law k(x, p).
    V : SX (1, 1)
        Nominal Lyapunov function V(x, p).
    """

    x: ca.SX
    p: ca.SX
    f: ca.SX
    B: ca.SX
    k: ca.SX
    V: ca.SX

    def __post_init__(self):
        n, m = self.x.numel(), self.B.shape[1]
        if self.f.shape != (n, 1):
            raise DimensionError(f"f must have shape ({n}, 1), got {self.f.shape}")
        if self.B.shape[0] != n:
            raise DimensionError(f"B must have {n} rows, got shape {self.B.shape}")
        if self.k.shape != (m, 1):
            raise DimensionError(f"k must have shape ({m}, 1), got {self.k.shape}")
        if self.V.numel() != 1:
            raise DimensionError("V must be a scalar expression")

    @property
    def VxB(self):
        """(V_x B)ᵀ, shape (m, 1)."""
        return ca.mtimes(ca.jacobian(self.V, self.x), self.B).T

    @property
    def nominal_rate(self):
        """V̇_nom = V_x (f + B k)."""
        return ca.jtimes(self.V, self.x, self.f + ca.mtimes(self.B, self.k))


@dataclass(frozen=True)
class DisturbanceDesign:
    """A disturbance-rejecting controller for an :class:`InputDisturbanceSystem`.

    Functions (all CasADi, named I/O): ``control (x, z, p) -> u``, ``controller_rate
    (x, z, p) -> zdot`` (with u = control applied), ``estimate (z) -> theta_hat``,
    ``closed_loop (x, z, p, theta, d) -> (xdot, zdot)`` for the model plant plus an unmodelled
    additive term d in ẋ, and, where the theorem provides one, ``lyapunov`` and
    ``lyapunov_rate`` ``(x, z, p, theta) -> V / Vdot`` (d = 0). ``z`` is the controller state.
    """

    name: str
    system: InputDisturbanceSystem
    z: ca.SX
    control: ca.Function
    controller_rate: ca.Function
    estimate: ca.Function
    closed_loop: ca.Function
    lyapunov: ca.Function | None
    lyapunov_rate: ca.Function | None
    conditions: tuple
    observed: tuple = ()

    @property
    def satisfied(self):
        """True when every condition holds."""
        return all(c.satisfied for c in self.conditions)

    def initial_state(self, x0, theta_hat0=None):
        """Controller state at start: θ̂ = ``theta_hat0`` (default 0), x̂ = x0 on the observed
        states (the observer is started at the measured state, as in §6.4.1)."""
        x0 = as_vector(x0, "x0", self.system.x.numel())
        m = self.system.B.shape[1]
        th = np.zeros(m) if theta_hat0 is None else as_vector(theta_hat0, "theta_hat0", m)
        return np.r_[x0[list(self.observed)], th]


def _assemble(name, sys, z, theta_hat, u, zdot, V_total, conditions, observed=()):
    m = sys.B.shape[1]
    theta = ca.SX.sym("theta", m)
    d = ca.SX.sym("d", sys.x.numel())
    xdot = sys.f + ca.mtimes(sys.B, u + theta) + d
    args, names = [sys.x, z, sys.p], ["x", "z", "p"]
    fun = lambda n, outs, on, extra=(), en=(): ca.Function(n, args + list(extra), outs,
                                                         names + list(en), on)
    lyap = rate = None
    if V_total is not None:
        V_total = V_total(theta)
        xd0 = ca.substitute(xdot, d, ca.DM.zeros(d.shape))
        vdot = ca.jtimes(V_total, sys.x, xd0) + ca.jtimes(V_total, z, zdot)
        lyap = fun("lyapunov", [V_total], ["V"], [theta], ["theta"])
        rate = fun("lyapunov_rate", [vdot], ["Vdot"], [theta], ["theta"])
    return DisturbanceDesign(
        name=name, system=sys, z=z,
        control=fun("control", [u], ["u"]),
        controller_rate=fun("controller_rate", [zdot], ["zdot"]),
        estimate=ca.Function("estimate", [z], [theta_hat], ["z"], ["theta_hat"]),
        closed_loop=fun("closed_loop", [xdot, zdot], ["xdot", "zdot"], [theta, d], ["theta", "d"]),
        lyapunov=lyap, lyapunov_rate=rate, conditions=tuple(conditions), observed=tuple(observed))


def _spd(M, name):
    M = np.asarray(M, dtype=float)
    sym = 0.5 * (M + M.T)
    lam = float(np.min(np.linalg.eigvalsh(sym)))
    return GainCondition(f"{name} positive definite", bool(np.allclose(M, M.T) and lam > 0), lam,
                         "eigenvalues of the symmetric matrix")


def _gain_matrix(g, name, n):
    a = np.asarray(g, dtype=float)
    if a.ndim == 0:
        return positive_float(float(a), name) * np.eye(n)
    return as_matrix(a, name, n, n)


def adaptive_design(system, gamma, *, strict=True):
    """Thm. 6.1: u = k − θ̂ (6.4a), θ̂̇ = Γ (V_x B)ᵀ (6.4b), V_a = V + ½ θ̃ᵀΓ⁻¹θ̃.

    ``gamma`` is a scalar or an (m, m) symmetric positive definite matrix.
    """
    m = system.B.shape[1]
    G = _gain_matrix(gamma, "gamma", m)
    conds = [_spd(G, "Thm. 6.1: Gamma")]
    enforce(conds, strict, "Thm. 6.1")
    z = ca.SX.sym("theta_hat", m)
    Gi = ca.DM(np.linalg.inv(G))
    V_total = lambda th: system.V + 0.5 * ca.mtimes([(th - z).T, Gi, th - z])
    zdot = ca.mtimes(ca.DM(G), system.VxB)
    return _assemble("Thm. 6.1 adaptive backstepping", system, z, z, system.k - z, zdot,
                     V_total, conds)


def _box(box, n):
    b = as_matrix(box, "box", n, 2)
    if np.any(b[:, 0] >= b[:, 1]):
        raise InvalidValueError("box rows must be (low, high) with low < high")
    return b[:, 0], b[:, 1]


def _observed(system, observed):
    """Indices of the observed states; θ may enter no other state (B rows zero there)."""
    n = system.x.numel()
    idx = list(range(n)) if observed is None else sorted({int(i) for i in observed})
    if not idx or idx[0] < 0 or idx[-1] >= n:
        raise InvalidValueError(f"observed must be indices in 0..{n - 1}, got {observed}")
    if ca.depends_on(system.B, ca.vertcat(system.x, system.p)):
        raise InvalidValueError("B must be constant for the observer of Thm. 6.2")
    Bn = np.asarray(ca.evalf(system.B), dtype=float)
    rest = [i for i in range(n) if i not in idx]
    if rest and np.any(Bn[rest] != 0):
        raise InvalidValueError(f"B must vanish in the unobserved rows {rest}: theta would "
                                "enter states the observer does not reproduce")
    return idx, Bn[idx]


def lyapunov_solution(A, M):
    """Q with QA + AᵀQ = −M (6.11), solved in exact rational arithmetic and rounded once.

    The float entries of A and M are exact binary rationals, so the exact solution is rational;
    with it, identities such as Thm. 6.2's completion of squares hold exactly (SymPy can prove
    them) whenever that solution is itself a float, e.g. Q = [[1, −1], [−1, 4]] for the §6.4.1
    observer. A must be Hurwitz (the solution is then unique and symmetric).
    """
    n = A.shape[0]
    a = [[Fraction(float(v)) for v in row] for row in A]
    # vec(QA + AᵀQ) = −vec(M), unknown Q[i][j] at index i*n + j
    rows = []
    for i in range(n):
        for j in range(n):
            r = [Fraction(0)] * (n * n)
            for k in range(n):
                r[i * n + k] += a[k][j]   # (QA)[i][j] = Σ_k Q[i][k] A[k][j]
                r[k * n + j] += a[k][i]   # (AᵀQ)[i][j] = Σ_k A[k][i] Q[k][j]
            rows.append(r + [-Fraction(float(M[i, j]))])
    size = n * n
    for c in range(size):  # Gauss-Jordan elimination (A Hurwitz: the system is nonsingular)
        piv = next(r for r in range(c, size) if rows[r][c] != 0)
        rows[c], rows[piv] = rows[piv], rows[c]
        head = rows[c][c]
        rows[c] = [v / head for v in rows[c]]
        for r in range(size):
            if r != c and rows[r][c] != 0:
                f = rows[r][c]
                rows[r] = [v - f * w for v, w in zip(rows[r], rows[c])]
    return np.array([[float(rows[i * n + j][-1]) for j in range(n)] for i in range(n)])


def _observer(system, k1, k2, gamma_inv_weight, u, observed, name, conds):
    """The observer (6.7) on the ``observed`` states, Q of (6.11) and V_o = V + εᵀQε."""
    idx, Bo = _observed(system, observed)
    no, m = len(idx), system.B.shape[1]
    K1 = _gain_matrix(k1, "k1", no)
    K2 = (positive_float(float(k2), "k2") * Bo.T if np.ndim(k2) == 0
          else as_matrix(k2, "k2", m, no))
    A = np.block([[-K1, Bo], [-K2, np.zeros((m, m))]])
    eig = np.linalg.eigvals(A)
    conds = [GainCondition("Thm. 6.2: A_eps Hurwitz (6.10)", bool(np.max(eig.real) < 0),
                           float(-np.max(eig.real)), f"eigenvalues {np.round(eig, 6).tolist()}"),
             *conds]
    M = np.block([[np.eye(no), np.zeros((no, m))], [np.zeros((m, no)), gamma_inv_weight]])
    Q = lyapunov_solution(A, M)  # Q A + Aᵀ Q = −M  (6.11)
    xo = system.x[idx]
    xh, th = ca.SX.sym("x_hat", no), ca.SX.sym("theta_hat", m)
    z = ca.vertcat(xh, th)
    f_o = system.f[idx]
    xh_dot = f_o + ca.mtimes(ca.DM(Bo), u(th) + th) + ca.mtimes(ca.DM(K1), xo - xh)
    th_dot = ca.mtimes(ca.DM(K2), xo - xh)

    def V_total(theta):
        e = ca.vertcat(xo - xh, theta - th)
        return system.V + ca.mtimes([e.T, ca.DM(Q), e])

    return _assemble(name, system, z, th, u(th), ca.vertcat(xh_dot, th_dot), V_total, conds, idx)


def observer_design(system, k1, k2, gamma, *, observed=None, strict=True,
                    name="Thm. 6.2 observer-based adaptation"):
    """Thm. 6.2: u = k − Γ(V_xB)ᵀ − θ̂ (6.6) with the observer (6.7), V_o = V + εᵀQε.

    Parameters
    ----------
    system : InputDisturbanceSystem
        B must be constant; k and V must satisfy Assumption 6.1.
    k1 : float or (n_o, n_o) array
        Observer gain K₁ (a scalar means k1·I).
    k2 : float or (m, n_o) array
        Observer gain K₂ (a scalar means k2·B_oᵀ).
    gamma : float or (m, m) array
        Γ, symmetric positive definite (a scalar means γI).
    observed : sequence of int, optional
        The states the observer reproduces (default: all). θ must enter no other state.

    Returns
    -------
    DisturbanceDesign
        With ``lyapunov``/``lyapunov_rate`` of V_o = V + εᵀQε.
    """
    m = system.B.shape[1]
    G = _gain_matrix(gamma, "gamma", m)
    conds = [_spd(G, "Thm. 6.2: Gamma")]
    enforce(conds, strict, name)
    VxB = system.VxB
    d = _observer(system, k1, k2, np.linalg.inv(G),
                     lambda th: system.k - ca.mtimes(ca.DM(G), VxB) - th, observed, name, conds)
    enforce(d.conditions, strict, name)
    return d


def inverse_optimal_weights(system):
    """(q, R) of (3.26)–(3.27) for a single-input law k: R = −V_xB/(2k), q = −V_x f − ½V_xB k.

    Returns SX expressions in (x, p). R is 0/0 where k = V_xB = 0 (the equilibrium).
    """
    if system.B.shape[1] != 1:
        raise DimensionError("inverse_optimal_weights needs a single input (m = 1), got "
                             f"m = {system.B.shape[1]}")
    VxB = system.VxB[0]
    R = -VxB / (2 * system.k[0])
    q = -ca.jtimes(system.V, system.x, system.f) - 0.5 * VxB * system.k[0]
    return q, R


def certainty_equivalence_design(system, k1, k2, R0, box, p_value=(), *, observed=None,
                                 strict=True, samples=SAMPLES, seed=0):
    """Cor. 6.1: u = k − θ̂ with the observer (6.7), for k optimal w.r.t. (6.14), R(x) ≤ R₀.

    The hypothesis is checked on ``box`` (sampled): q(x) > 0, 0 < R(x) ≤ R₀ with q, R from
    :func:`inverse_optimal_weights`. V_o = V + εᵀQε with Γ = R₀⁻¹ in (6.11), i.e.
    M = diag(I, R₀).

    Parameters
    ----------
    R0 : float
        R₀ > 0 (single input).
    box : sequence of (low, high)
        Region of x for the hypothesis check.
    p_value : array_like
        Parameter values for that check.
    """
    name = "Cor. 6.1 certainty equivalence"
    R0 = positive_float(R0, "R0")
    q, R = inverse_optimal_weights(system)
    lo, hi = _box(box, system.x.numel())
    pv = as_vector(p_value, "p_value", system.p.numel()) if system.p.numel() else np.zeros(0)
    fun = ca.Function("qR", [system.x, system.p], [q, R, system.k])
    pts = lo + (hi - lo) * np.random.default_rng(seed).random((samples, lo.size))
    qv, Rv, kv = (np.asarray(v).ravel() for v in fun(pts.T, np.tile(pv[:, None], (1, samples))))
    ok = np.abs(kv) > 1e-9 * max(1.0, float(np.max(np.abs(kv))))
    conds = [GainCondition("Cor. 6.1: q(x) > 0 (3.26)", bool(np.min(qv) > 0), float(np.min(qv)),
                           f"sampled min q on the box ({samples} points)"),
             GainCondition("Cor. 6.1: 0 < R(x) <= R0 (3.27)",
                           bool(np.min(Rv[ok]) > 0 and np.max(Rv[ok]) <= R0 * (1 + 1e-12)),
                           float(min(np.min(Rv[ok]), R0 - np.max(Rv[ok]))),
                           f"sampled R in [{np.min(Rv[ok]):.6g}, {np.max(Rv[ok]):.6g}], "
                           f"R0 = {R0:g}")]
    enforce(conds, strict, name)
    d = _observer(system, k1, k2, np.array([[R0]]), lambda th: system.k - th, observed, name,
                     conds)
    enforce(d.conditions, strict, name)
    return d


def integral_design(system, gamma, output_error, *, equilibrium, p_value=(), strict=True):
    """Nonlinear integral control: θ̂̇ = γ e_y(x, p), u = k − θ̂.

    Parameters
    ----------
    output_error : casadi.SX (m, 1)
        e_y(x, p), zero at the set point.
    equilibrium : array_like (n,)
        The nominal equilibrium (θ = 0) at which local stability is tested.
    """
    m = system.B.shape[1]
    G = _gain_matrix(gamma, "gamma", m)
    e_y = ca.SX(output_error)
    if e_y.shape != (m, 1):
        raise DimensionError(f"output_error must have shape ({m}, 1), got {e_y.shape}")
    z = ca.SX.sym("theta_hat", m)
    u = system.k - z
    zdot = ca.mtimes(ca.DM(G), e_y)
    xdot = system.f + ca.mtimes(system.B, u)
    s = ca.vertcat(system.x, z)
    J = ca.Function("J", [s, system.p], [ca.jacobian(ca.vertcat(xdot, zdot), s)])
    xe = as_vector(equilibrium, "equilibrium", system.x.numel())
    pv = as_vector(p_value, "p_value", system.p.numel()) if system.p.numel() else np.zeros(0)
    eig = np.linalg.eigvals(np.asarray(J(np.r_[xe, np.zeros(m)], pv)))
    conds = [_spd(G, "integral gain"),
             GainCondition("local stability: closed-loop Jacobian Hurwitz",
                           bool(np.max(eig.real) < 0), float(-np.max(eig.real)),
                           f"eigenvalues {np.round(eig, 6).tolist()} at the equilibrium")]
    enforce(conds, strict, "integral control")
    return _assemble("nonlinear integral control", system, z, z, u, zdot, None, conds)
