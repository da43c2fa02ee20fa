"""Dynamic control allocation (thesis ch. 9).

The allocation objective of eq. (9.1) adds a penalty on the change of the control since the
previous sample, ``||W1 (u - u_s)||^2 + ||W2 (u - u(t-T))||^2``, so that the weights shape which
actuator works at which frequency. Without limits the optimum is the linear filter of Thm. 9.1;
with limits the two terms merge into one (Lemma 9.1) and the l2 solvers of ch. 8 apply.
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .._validate import (
    as_matrix,
    as_vector,
    content_key,
    positive_float,
    weight_matrix,
)
from ..exceptions import InvalidValueError
from ._engine import compiled_engine
from .methods import get_method
from .mls import mls_alloc
from .problem import AllocationProblem, iteration_cap
from .simulate import run_samples, solve_with, trajectory_inputs
from .sls import sls_alloc
from .wls import wls_alloc

__all__ = [
    "DynamicAllocationFilter", "dynamic_allocation_filter", "FilterEigenvalueCheck",
    "filter_eigenvalue_check", "SteadyStateDistribution", "steady_state_distribution",
    "MergedObjective", "merged_objective", "dynamic_allocate", "simulate_dynamic_allocation",
]

_SYM_TOL = 1e-10


def _symmetric_weight(W, name, m):
    """An m-by-m symmetric weight (a vector means a diagonal); may be singular."""
    a = as_matrix(np.diag(as_vector(W, name)) if np.ndim(W) == 1 else W, name, m, m)
    if not np.allclose(a, a.T, rtol=0.0, atol=_SYM_TOL * max(1.0, np.abs(a).max())):
        raise InvalidValueError(f"{name} must be symmetric (Assumption 9.1)")
    return 0.5 * (a + a.T)


def _net_weight(W1, W2):
    """W = (W1^2 + W2^2)^(1/2) of Thm. 9.1, checking that it is nonsingular (Assumption 9.1)."""
    H = W1 @ W1 + W2 @ W2
    lam = np.linalg.eigvalsh(H)
    if lam[0] <= 1e-12 * max(lam[-1], 1e-300):
        raise InvalidValueError(
            "W1^2 + W2^2 must be positive definite (Assumption 9.1); its smallest eigenvalue is "
            f"{lam[0]:.3g}")
    W = scipy.linalg.sqrtm(H)
    W = np.real_if_close(W, tol=1e6)
    if np.iscomplexobj(W):
        raise InvalidValueError("the square root of W1^2 + W2^2 is not real")
    return 0.5 * (W + W.T)


def _full_row_rank(B, name="B"):
    s = np.linalg.svd(B, compute_uv=False)
    if s.size < B.shape[0] or s[-1] <= 1e-12 * max(s[0], 1e-300):
        raise InvalidValueError(f"{name} must have full row rank ({B.shape[0]}), so that B u = v "
                                "is solvable for every v")


@dataclass(frozen=True)
class DynamicAllocationFilter:
    """The optimal unconstrained dynamic allocator of Thm. 9.1.

    ``u(t) = E u_s(t) + F u(t-T) + G v(t)``; with ``u_s = S v`` this is
    ``u(t) = F u(t-T) + G_tot v(t)``, ``G_tot = G + E S``.

    Attributes
    ----------
    B : ndarray, shape (k, m)
    W1, W2 : ndarray, shape (m, m)
        Position and rate weights of eq. (9.2).
    T : float
        Sample time [s].
    S : ndarray, shape (m, k)
        Steady-state distribution ``u_s = S v``.
    W : ndarray, shape (m, m)
        ``(W1^2 + W2^2)^(1/2)``.
    E, F : ndarray, shape (m, m)
    G : ndarray, shape (m, k)
    G_tot : ndarray, shape (m, k)
    """

    B: np.ndarray
    W1: np.ndarray
    W2: np.ndarray
    T: float
    S: np.ndarray
    W: np.ndarray
    E: np.ndarray
    F: np.ndarray
    G: np.ndarray
    G_tot: np.ndarray

    def state_space(self):
        """The filter as a discrete-time system from v to u (Cor. 9.1).

        With the state ``x(t) = F u(t-T)``:
        ``x(t+T) = F x(t) + F G_tot v(t)``, ``u(t) = x(t) + G_tot v(t)``.

        Returns
        -------
        A : ndarray, shape (m, m)
        Bss : ndarray, shape (m, k)
        C : ndarray, shape (m, m)
        D : ndarray, shape (m, k)
        """
        m = self.F.shape[0]
        return self.F.copy(), self.F @ self.G_tot, np.eye(m), self.G_tot.copy()

    def frequency_response(self, omega):
        """The transfer matrix ``z (zI - F)^-1 G_tot`` at ``z = exp(i omega T)``.

        Parameters
        ----------
        omega : array_like, shape (n,)
            Angular frequencies [rad/s], 0 <= omega <= pi / T.

        Returns
        -------
        ndarray of complex, shape (n, m, k)
        """
        w = as_vector(omega, "omega")
        if np.any(w < 0) or np.any(w > np.pi / self.T * (1 + 1e-12)):
            raise InvalidValueError(
                f"omega must lie in [0, pi/T] = [0, {np.pi / self.T:.6g}] rad/s")
        m = self.F.shape[0]
        z = np.exp(1j * w * self.T)
        return np.stack([zi * np.linalg.solve(zi * np.eye(m) - self.F, self.G_tot) for zi in z])

    def virtual_control_shares(self, omega):
        """Each actuator's share of each virtual control, ``B[j, i] H[i, j]`` (thesis Fig. 9.3).

        Since ``B u = v`` at every sample, the shares of virtual control j sum to 1 at every
        frequency.

        Returns
        -------
        ndarray of complex, shape (n, k, m)
            ``[n, j, i]`` is the response of actuator i to v_j, weighted by ``B[j, i]``.
        """
        H = self.frequency_response(omega)
        return self.B[None, :, :] * np.transpose(H, (0, 2, 1))


def dynamic_allocation_filter(B, W1, W2, T, S=None):
    """The unconstrained optimum of eq. (9.2) as a linear filter (Thm. 9.1).

    Solves, at every sample,

        min_u ||W1 (u - u_s(t))||^2 + ||W2 (u - u(t-T))||^2   s.t.  B u = v(t),

    whose solution is ``u(t) = E u_s(t) + F u(t-T) + G v(t)`` with ``W = (W1^2 + W2^2)^(1/2)``,
    ``G = W^-1 (B W^-1)^+``, ``E = (I - G B) W^-2 W1^2``, ``F = (I - G B) W^-2 W2^2``.

    Parameters
    ----------
    B : array_like, shape (k, m)
        Control effectiveness, full row rank.
    W1, W2 : array_like, shape (m, m) or (m,)
        Symmetric position and rate weights (a vector means a diagonal); ``W1^2 + W2^2`` must be
        positive definite (Assumption 9.1).
    T : float
        Sample time [s].
    S : array_like, shape (m, k), optional
        Steady-state distribution ``u_s = S v`` (default 0, i.e. ``u_s = 0``).

    Returns
    -------
    DynamicAllocationFilter
    """
    B = as_matrix(B, "B")
    k, m = B.shape
    _full_row_rank(B)
    W1 = _symmetric_weight(W1, "W1", m)
    W2 = _symmetric_weight(W2, "W2", m)
    T = positive_float(T, "T")
    S = np.zeros((m, k)) if S is None else as_matrix(S, "S", m, k)
    W = _net_weight(W1, W2)
    Wi = np.linalg.inv(W)
    G = Wi @ np.linalg.pinv(B @ Wi)
    N = (np.eye(m) - G @ B) @ Wi @ Wi
    E = N @ W1 @ W1
    F = N @ W2 @ W2
    return DynamicAllocationFilter(B, W1, W2, T, S, W, E, F, G, G + E @ S)


@dataclass(frozen=True)
class FilterEigenvalueCheck:
    """Outcome of the Thm. 9.2 check on the eigenvalues of F.

    Attributes
    ----------
    eigenvalues : ndarray, shape (m,)
        Eigenvalues of F (real parts), ascending.
    max_imag : float
        Largest absolute imaginary part found (0 in exact arithmetic).
    real_in_unit_interval : bool
        All eigenvalues are real and in [0, 1] (within ``tol``).
    stable : bool
        All eigenvalues are strictly below 1 - ``tol``; Thm. 9.2 guarantees this when W1 is
        nonsingular.
    w1_nonsingular : bool
    gap_bound : float
        sigma_min(W1)^2 / lambda_max(W1^2 + W2^2), the least distance of the eigenvalues from 1
        that the proof of Thm. 9.2 gives (F is similar to P W^-1 W2^2 W^-1, P a projector, and
        W^-1 W2^2 W^-1 = I - W^-1 W1^2 W^-1).
    holds : bool
        The statement of Thm. 9.2 holds for this filter: the eigenvalues are real and in
        [0, 1], and below 1 - ``tol`` when ``gap_bound`` exceeds ``tol`` (a W1 that is
        nonsingular but closer to singular, e.g. diag(1, 1e-10), puts an eigenvalue within
        1e-20 of 1: at this tolerance it cannot be told from a singular one).
    """

    eigenvalues: np.ndarray
    max_imag: float
    real_in_unit_interval: bool
    stable: bool
    w1_nonsingular: bool
    gap_bound: float
    holds: bool


def filter_eigenvalue_check(filt, tol=1e-9):
    """Check Thm. 9.2: the eigenvalues of F are real, in [0, 1], and < 1 if W1 is nonsingular
    (below 1 - ``tol`` when the theorem's gap, ``gap_bound``, exceeds ``tol``)."""
    if not isinstance(filt, DynamicAllocationFilter):
        raise TypeError(f"filt must be a DynamicAllocationFilter, got {type(filt).__name__}")
    tol = positive_float(tol, "tol")
    lam = np.linalg.eigvals(filt.F)
    max_imag = float(np.abs(lam.imag).max())
    re = np.sort(lam.real)
    in_unit = bool(max_imag <= tol and re[0] >= -tol and re[-1] <= 1 + tol)
    stable = bool(re[-1] < 1 - tol)
    s = np.linalg.svd(filt.W1, compute_uv=False)
    w1_nonsingular = bool(s[-1] > 1e-12 * max(s[0], 1e-300))
    gap_bound = float(s[-1] ** 2 / np.linalg.eigvalsh(filt.W @ filt.W)[-1])
    holds = in_unit and (stable or gap_bound <= tol)
    return FilterEigenvalueCheck(re, max_imag, in_unit, stable, w1_nonsingular, gap_bound, holds)


@dataclass(frozen=True)
class SteadyStateDistribution:
    """The steady-state control of eq. (9.7)-(9.8): ``u_s = S v + offset``.

    Attributes
    ----------
    S : ndarray, shape (m, k)
    offset : ndarray, shape (m,)
        ``(I - S B) ud``; zero when ``ud = 0``.
    """

    S: np.ndarray
    offset: np.ndarray

    def __call__(self, v):
        """``u_s`` for v of shape (k,) or (k, N)."""
        v = np.asarray(v, dtype=float)
        return self.S @ v + (self.offset if v.ndim == 1 else self.offset[:, None])


def steady_state_distribution(B, Ws=None, ud=None, fixed=None):
    """The steady-state distribution of eq. (9.7) with the constraints (9.8), by Lemma B.1.

    Solves ``min ||Ws (u_s - ud)||`` s.t. ``B u_s = v`` and ``u_s[i] = ud[i]`` for ``i`` in
    ``fixed``. With ``d = u_s - ud`` this is the minimum-norm problem over the free actuators,
    ``d_f = H^-1 B_f^T (B_f H^-1 B_f^T)^-1 (v - B ud)``, ``H = Ws_f^T Ws_f``.

    Parameters
    ----------
    B : array_like, shape (k, m)
    Ws : array_like, shape (m, m) or (m,), optional
        Nonsingular weight (default I).
    ud : array_like, shape (m,), optional
        Preferred steady position (default 0).
    fixed : sequence of int, optional
        Actuators held at ``ud`` in steady state (thesis §9.3: the canards at 0).

    Returns
    -------
    SteadyStateDistribution

    Raises
    ------
    InvalidValueError
        If the free actuators cannot produce every v (their columns of B lack full row rank).
    """
    B = as_matrix(B, "B")
    k, m = B.shape
    Ws = weight_matrix(Ws, "Ws", m)
    ud = np.zeros(m) if ud is None else as_vector(ud, "ud", m)
    fixed_idx = np.zeros(0, int) if fixed is None else np.unique(np.asarray(fixed, dtype=int))
    if fixed_idx.size and (fixed_idx.min() < 0 or fixed_idx.max() >= m):
        raise InvalidValueError(f"fixed must hold actuator indices in [0, {m - 1}], got {fixed}")
    free = np.setdiff1d(np.arange(m), fixed_idx)
    Bf = B[:, free]
    if free.size < k:
        raise InvalidValueError(f"fixed leaves {free.size} free actuators for {k} virtual controls")
    _full_row_rank(Bf, "B restricted to the free actuators (not in fixed)")
    Wf = Ws[:, free]
    Hinv_BfT = np.linalg.solve(Wf.T @ Wf, Bf.T)
    S = np.zeros((m, k))
    S[free] = Hinv_BfT @ np.linalg.inv(Bf @ Hinv_BfT)
    return SteadyStateDistribution(S, ud - S @ (B @ ud))


@dataclass(frozen=True)
class MergedObjective:
    """Lemma 9.1: ``||W1 (u - u_s)||^2 + ||W2 (u - u_prev)||^2 = ||W (u - ud)||^2 + constant``.

    Attributes
    ----------
    W : ndarray, shape (m, m)
        ``(W1^2 + W2^2)^(1/2)``.
    ud : ndarray, shape (m,)
        ``W^-2 (W1^2 u_s + W2^2 u_prev)``.
    constant : float
    """

    W: np.ndarray
    ud: np.ndarray
    constant: float


def merged_objective(W1, W2, u_s, u_prev):
    """Merge the two terms of eq. (9.1) into one weighted distance (Lemma 9.1).

    Parameters
    ----------
    W1, W2 : array_like, shape (m, m) or (m,)
        Symmetric weights with ``W1^2 + W2^2`` positive definite.
    u_s, u_prev : array_like, shape (m,)
        Desired steady-state control and the control at the previous sample.

    Returns
    -------
    MergedObjective
    """
    u_s = as_vector(u_s, "u_s")
    m = u_s.size
    u_prev = as_vector(u_prev, "u_prev", m)
    W1 = _symmetric_weight(W1, "W1", m)
    W2 = _symmetric_weight(W2, "W2", m)
    W = _net_weight(W1, W2)
    return _merge(W, W1 @ W1, W2 @ W2, u_s, u_prev)


def _merge(W, H1, H2, u_s, u_prev):
    H = H1 + H2
    ud = _desired(H, H1, H2, u_s, u_prev)
    const = float(u_s @ H1 @ u_s + u_prev @ H2 @ u_prev - ud @ H @ ud)
    return MergedObjective(W, ud, max(const, 0.0))


def _desired(H, H1, H2, u_s, u_prev):
    """ud of Lemma 9.1, H = H1 + H2 = W1^2 + W2^2."""
    return np.linalg.solve(H, H1 @ u_s + H2 @ u_prev)


def dynamic_allocate(B, v, umin, umax, W1, W2, u_s, u_prev, Wv=None, method="sls", u0=None,
                     W0=None, imax=None, **options):
    """One sample of the constrained dynamic allocation problem (9.1).

        Omega = argmin_{umin <= u <= umax} ||Wv (B u - v)||,
        u = argmin_{u in Omega} ||W1 (u - u_s)||^2 + ||W2 (u - u_prev)||^2,

    solved as ``min_{u in Omega} ||W (u - ud)||`` (Lemma 9.1) by an l2 method of ch. 8.

    Parameters
    ----------
    B : array_like, shape (k, m)
    v : array_like, shape (k,)
    umin, umax : array_like, shape (m,)
        The box, e.g. from :func:`rate_limited_bounds` (eq. (7.7)).
    W1, W2 : array_like, shape (m, m) or (m,)
    u_s, u_prev : array_like, shape (m,)
    Wv : array_like, shape (k, k) or (k,), optional
    method : {"sls", "wls", "mls"} or another registered warm-startable l2 method
    u0, W0, imax, **options
        Passed to the method.

    Returns
    -------
    AllocationResult
    """
    u_s = as_vector(u_s, "u_s")
    m = u_s.size
    u_prev = as_vector(u_prev, "u_prev", m)
    W, H1, H2, H = _merged_weights(W1, W2, m)
    ud = _desired(H, H1, H2, u_s, u_prev)
    opts = dict(options, imax=iteration_cap(imax, m))
    l2 = _L2.get(method)
    if l2 is not None:  # (what the registry calls, without an AllocationProblem first: the
        # function checks B, v, the box and Wv itself, the compiled one B and Wv once per B)
        return l2(B, v, umin, umax, Wv, W, ud, u0=u0, W0=W0, **opts)
    prob = AllocationProblem(B, v, umin, umax, Wv, W, ud)
    return solve_with(get_method(method), prob, u0, W0, opts)


_L2 = {"wls": wls_alloc, "sls": sls_alloc, "mls": mls_alloc}
_MERGED = {}  # {(W1, W2, m) by content: (W, W1^2, W2^2, their sum)}, insertion order (see _merged_weights)


def _merged_weights(W1, W2, m):
    """(W, W1^2, W2^2, W1^2 + W2^2) of Lemma 9.1 for the weights W1, W2 of m actuators, checked
    (Assumption 9.1) and kept for the next call with the same weights (a loop over samples; the
    16 last kept)."""
    key = (content_key(W1), content_key(W2), m)
    hit = _MERGED.get(key)
    if hit is None:
        W1 = _symmetric_weight(W1, "W1", m)
        W2 = _symmetric_weight(W2, "W2", m)
        H1, H2 = W1 @ W1, W2 @ W2
        hit = _MERGED[key] = (_net_weight(W1, W2), H1, H2, H1 + H2)
        if len(_MERGED) > 16:
            del _MERGED[next(iter(_MERGED))]
    return hit


def simulate_dynamic_allocation(B, v, plim, W1, W2, rlim=None, T=None, S=None, u_s=None,
                                Wv=None, method="sls", u_init=None, imax=None, *,
                                engine="compiled", **options):
    """Constrained dynamic allocation (9.1) along a virtual-control trajectory (QCAT's dyn_sim).

    At each sample the box is eq. (7.7) (position and, with ``rlim``, rate limits); the previous
    control enters both the box and the rate term ``||W2 (u - u(t-T))||``.

    Parameters
    ----------
    B : array_like, shape (k, m)
    v : array_like, shape (k, N)
        Virtual control demand per sample.
    plim : array_like, shape (m, 2)
        Position limits ``[min, max]``.
    W1, W2 : array_like, shape (m, m) or (m,)
        Symmetric weights, ``W1^2 + W2^2`` positive definite.
    rlim : array_like, shape (m, 2), optional
        Rate limits ``[min, max]`` [unit/s]; needs ``T``.
    T : float, optional
        Sample time [s].
    S : array_like, shape (m, k), optional
        Steady-state distribution, ``u_s = S v`` (default 0).
    u_s : array_like, shape (m, N), optional
        The desired steady-state control per sample instead of ``S v``.
    Wv : array_like, shape (k, k) or (k,), optional
    method : str
        A registered l2 method (default ``"sls"``).
    u_init : array_like, shape (m,), optional
        ``u(t-T)`` before the first sample (default 0 projected into the position limits).
    imax, **options
        Passed to the method. The previous solution and working set hot-start each sample.
    engine : {"compiled", "numpy"}
        ``"compiled"`` (default): for wls, sls and mls one compiled solver takes the ud of
        Lemma 9.1 of every sample by :meth:`~flightopt.allocation.compiled.Solver.update`
        (options: ``gamma``, ``gamma0`` for wls); cgi and fxp run compiled per sample.
        ``"numpy"``: the readable solvers. Other methods have one implementation.

    Returns
    -------
    AllocationTrace
    """
    meth = get_method(method)
    B, V, plim, pmin, pmax, rlim, T = trajectory_inputs(B, v, plim, rlim, T)
    k, m = B.shape
    N = V.shape[1]
    if S is not None and u_s is not None:
        raise InvalidValueError("give either S or u_s, not both")
    if u_s is not None:
        Us = as_matrix(u_s, "u_s", m, N)
    else:
        Us = (np.zeros((m, k)) if S is None else as_matrix(S, "S", m, k)) @ V
    W1 = _symmetric_weight(W1, "W1", m)
    W2 = _symmetric_weight(W2, "W2", m)
    W = _net_weight(W1, W2)
    H1, H2 = W1 @ W1, W2 @ W2
    Wv = weight_matrix(Wv, "Wv", k)
    opts = dict(options, imax=iteration_cap(imax, m))
    fast = compiled_engine(engine)
    if meth.engines:
        opts["engine"] = engine
    if fast is not None and method in fast.TRAJECTORY_METHODS:
        fast.check_options(method, options)
        solver = fast.Solver(method, B, Wv, W, None, options.get("gamma"),
                             gamma0=options.get("gamma0", 100.0), imax=opts["imax"])

        H = H1 + H2

        def sample(n, lo, hi, u_prev, W_prev):
            ud = _desired(H, H1, H2, Us[:, n], u_prev)
            return solver.update(B, ud).solve(V[:, n], lo, hi, u_prev, W_prev)
    else:
        def sample(n, lo, hi, u_prev, W_prev):
            merged = _merge(W, H1, H2, Us[:, n], u_prev)
            prob = AllocationProblem(B, V[:, n], lo, hi, Wv, W, merged.ud)
            return solve_with(meth, prob, u_prev, W_prev, opts)

    u_prev = np.clip(np.zeros(m) if u_init is None else as_vector(u_init, "u_init", m), pmin, pmax)
    return run_samples(B, V, plim, rlim, T, sample, u_prev, np.zeros(m, np.int8), method)
