"""Control-affine systems ẋ = f(x, p) + g(x, p)u and the Lyapunov quantities of thesis ch. 3.

Everything is CasADi SX, so derivatives are exact (automatic differentiation): the Lie
derivatives L_fV = ∇V·f and L_gV = ∇V·g, the closed-loop derivative V̇ = ∇V·(f + g k) (via
``jtimes``), Sontag's formula, eq. (3.5), and the inverse-optimal cost of §3.6, eqs. (3.26)/(3.27).
"""

import casadi as ca

from ..exceptions import ArgumentTypeError, DimensionError, InvalidValueError


def _symbols(v, name):
    if v is None:
        return ca.SX(0, 1)
    if not isinstance(v, ca.SX):
        raise ArgumentTypeError(f"{name} must be a casadi SX column of symbols, got {type(v).__name__}")
    if v.numel() and (v.size2() != 1 or not v.is_valid_input()):
        raise InvalidValueError(f"{name} must be a column vector of distinct SX symbols")
    return v


class ControlAffineSystem:
    """ẋ = f(x, p) + g(x, p) u with named states, inputs and parameters.

    Parameters
    ----------
    x : casadi.SX, shape (n, 1)
        State symbols (their names are the state names).
    f : casadi.SX, shape (n, 1)
        Drift.
    g : casadi.SX, shape (n, m)
        Input matrix.
    p : casadi.SX, shape (n_p, 1), optional
        Parameter symbols (gains, set points, uncertain coefficients).
    input_names : sequence of str, optional
        Names of the m inputs (default ``u``, ``u1``, ``u2`` ...).
    """

    def __init__(self, x, f, g, p=None, input_names=None):
        self.x = _symbols(x, "x")
        self.p = _symbols(p, "p")
        n = self.x.numel()
        if n == 0:
            raise DimensionError("x must have at least one state")
        f = ca.SX(f)
        g = ca.SX(g)
        if f.shape != (n, 1):
            raise DimensionError(f"f must have shape ({n}, 1), got {f.shape}")
        if g.size1() != n:
            raise DimensionError(f"g must have {n} rows, got shape {g.shape}")
        allowed = {s.name() for s in ca.symvar(ca.vertcat(self.x, self.p))}
        used = {s.name() for s in ca.symvar(ca.vertcat(f, ca.vec(g)))}
        if not used <= allowed:
            raise InvalidValueError(f"f and g use symbols that are neither states nor parameters: "
                                    f"{sorted(used - allowed)}")
        self.f = f
        self.g = g
        m = g.size2()
        if input_names is None:
            input_names = ["u"] if m == 1 else [f"u{i + 1}" for i in range(m)]
        if len(input_names) != m:
            raise DimensionError(f"input_names must have {m} entries, got {len(input_names)}")
        self.input_names = tuple(input_names)

    @property
    def state_names(self):
        return tuple(s.name() for s in ca.vertsplit(self.x))

    @property
    def param_names(self):
        return tuple(s.name() for s in ca.vertsplit(self.p)) if self.p.numel() else ()

    @property
    def n_states(self):
        return self.x.numel()

    @property
    def n_inputs(self):
        return self.g.size2()

    def _input(self, u):
        u = ca.SX(u)
        if u.shape != (self.n_inputs, 1):
            raise DimensionError(f"u must have shape ({self.n_inputs}, 1), got {u.shape}")
        return u

    def _scalar(self, V, name="V"):
        V = ca.SX(V)
        if V.shape != (1, 1):
            raise DimensionError(f"{name} must be a scalar expression, got shape {V.shape}")
        return V

    def closed_loop(self, u):
        """ẋ = f + g u for the control law ``u`` (SX, shape (m, 1))."""
        return self.f + ca.mtimes(self.g, self._input(u))

    def lie_f(self, V):
        """L_fV = ∇V · f (scalar SX)."""
        return ca.jtimes(self._scalar(V), self.x, self.f)

    def lie_g(self, V):
        """L_gV = ∇V · g (row, shape (1, m))."""
        return ca.mtimes(ca.jacobian(self._scalar(V), self.x), self.g)

    def vdot(self, u, V):
        """Closed-loop V̇ = ∇V · (f + g u), by a directional derivative (``jtimes``)."""
        return ca.jtimes(self._scalar(V), self.x, self.closed_loop(u))

    def function(self, name="closed_loop", u=None):
        """CasADi Function (x, p) -> xdot of the open loop with input u (or closed loop)."""
        if u is None:
            uu = ca.SX.sym("u", self.n_inputs)
            return ca.Function(name, [self.x, self.p, uu], [self.closed_loop(uu)],
                               ["x", "p", "u"], ["xdot"])
        return ca.Function(name, [self.x, self.p], [self.closed_loop(u)], ["x", "p"], ["xdot"])


def sontag(system, V):
    """Sontag's formula as printed in eq. (3.5), for a control Lyapunov function V.

    u = −(a + √(a² + |b|²)) / |b|² · bᵀ with a = L_fV, b = L_gV, and u = 0 where b = 0; for a
    single input this is (3.5), u = −(a + √(a² + b²))/b, and V̇ = −√(a² + |b|²) (3.6). (The
    printed form has b² under the root, not the b⁴ of Sontag's smooth formula: it need not be
    continuous at the origin.)

    Returns
    -------
    casadi.SX, shape (m, 1)
    """
    a = system.lie_f(V)
    b = system.lie_g(V)
    bb = ca.mtimes(b, b.T)
    gain = -(a + ca.sqrt(a ** 2 + bb)) / bb
    return ca.if_else(bb > 0, gain * b.T, ca.SX.zeros(system.n_inputs, 1))


def inverse_optimal_cost(system, u, V):
    """The cost ∫ q(x) + uᵀR(x)u dt for which ``u`` is optimal with value function V (§3.6).

    R from eq. (3.27) (single input): u = −½ R⁻¹ L_gVᵀ, i.e. R = −L_gV / (2u);
    q from eq. (3.26): q = −L_fV + ¼ L_gV R⁻¹ L_gVᵀ = −L_fV − ½ L_gV u.

    Parameters
    ----------
    system : ControlAffineSystem
        Single-input system.
    u : casadi.SX, shape (1, 1)
        The control law.
    V : casadi.SX, scalar
        The candidate value function.

    Returns
    -------
    q, R : casadi.SX
        Scalar expressions in x (and p). The law is inverse optimal on a region where q > 0 and
        R > 0 (Thm. 3.6); R is a quotient that may be 0/0 on a manifold — check it by an
        identity (:class:`~flightopt.verify.IdentityClaim`) rather than by intervals.
    """
    if system.n_inputs != 1:
        raise DimensionError("inverse_optimal_cost uses eq. (3.27), which is for a single input; "
                             f"the system has {system.n_inputs} inputs")
    u = system._input(u)
    lgv = system.lie_g(V)
    R = -lgv / (2 * u)
    q = -system.lie_f(V) - 0.5 * ca.mtimes(lgv, u)
    return q, R
