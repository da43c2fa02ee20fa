"""The constrained control allocation problem (thesis §7.1, §7.3.1).

Given the control effectiveness B (k x m) and a demanded virtual control v (k,), find actuator
positions u (m,) with umin <= u <= umax such that Bu = v, or as close as possible in the
sense of ||Wv(Bu - v)||, preferring small ||Wu(u - ud)||.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from .._validate import as_matrix, as_vector, check_bounds, positive_float, positive_int, weight_matrix
from ..exceptions import ArgumentTypeError, InvalidValueError
from .result import frozen

__all__ = ["AllocationProblem", "rate_limited_bounds", "default_gamma", "problem_gamma",
           "check_range", "SCALE_RANGE"]


@dataclass(frozen=True)
class AllocationProblem:
    """A validated allocation problem, eq. (7.5)-(7.6).

    Parameters
    ----------
    B : array_like, shape (k, m)
        Control effectiveness matrix.
    v : array_like, shape (k,)
        Demanded virtual control.
    umin, umax : array_like, shape (m,)
        Lower and upper actuator bounds (``umin <= umax``; equal entries fix an actuator).
    Wv : array_like, shape (k, k) or (k,), optional
        Nonsingular weight on the allocation error (default I). A vector means a diagonal.
    Wu : array_like, shape (m, m) or (m,), optional
        Nonsingular weight on the control (default I).
    ud : array_like, shape (m,), optional
        Desired control (default 0).

    Raises
    ------
    DimensionError, InvalidValueError
        On wrong shapes, NaN/inf, crossed bounds or singular weights.
    """

    B: np.ndarray
    v: np.ndarray
    umin: np.ndarray
    umax: np.ndarray
    Wv: np.ndarray = field(default=None)
    Wu: np.ndarray = field(default=None)
    ud: np.ndarray = field(default=None)

    def __post_init__(self):
        for name in ("B", "v", "umin", "umax", "Wv", "Wu", "ud"):
            _refuse_complex(getattr(self, name), name)
        B = as_matrix(self.B, "B")
        k, m = B.shape
        set_ = lambda name, val: object.__setattr__(self, name, val)
        set_("B", B)
        set_("v", as_vector(self.v, "v", k))
        lo, hi = check_bounds(self.umin, self.umax, m)
        set_("umin", lo)
        set_("umax", hi)
        set_("Wv", weight_matrix(self.Wv, "Wv", k))
        set_("Wu", weight_matrix(self.Wu, "Wu", m))
        set_("ud", np.zeros(m) if self.ud is None else as_vector(self.ud, "ud", m))
        for name, W in (("Wv", self.Wv), ("Wu", self.Wu)):
            d = np.diag(W)
            if np.array_equal(W, np.diag(d)) and np.any(d < 0):
                i = int(np.flatnonzero(d < 0)[0])
                raise InvalidValueError(f"{name} must have nonnegative weights, got {d[i]!r} "
                                        f"for entry {i}")
        for what, val in (("||Wv B||_F", magnitude(self.Wv @ B)),
                          ("||Wu||_F", magnitude(self.Wu)),
                          ("max(|umin|, |umax|)", _box_size(lo, hi)),
                          ("||Wv v||", magnitude(self.Wv @ self.v)),
                          ("||Wu ud||", magnitude(self.Wu @ self.ud))):
            check_range(val, what)

    def with_demand(self, v, umin, umax):
        """This problem with the demand ``v`` and the box ``[umin, umax]`` instead of its own:
        they get the constructor's checks and conversions (the same messages), B and the
        weights are not validated again (what a loop over samples with one B repeats).

        Returns
        -------
        AllocationProblem
        """
        for name, x in (("v", v), ("umin", umin), ("umax", umax)):
            _refuse_complex(x, name)
        v = as_vector(v, "v", self.k)
        lo, hi = check_bounds(umin, umax, self.m)
        check_range(_box_size(lo, hi), "max(|umin|, |umax|)")
        check_range(magnitude(self.Wv @ v), "||Wv v||")
        return self._replaced(v=v, umin=lo, umax=hi)

    def with_desired(self, ud):
        """This problem with the desired control ``ud`` (``None``: 0) instead of its own,
        checked as the constructor checks it; nothing else is validated again.

        Returns
        -------
        AllocationProblem
        """
        _refuse_complex(ud, "ud")
        ud = np.zeros(self.m) if ud is None else as_vector(ud, "ud", self.m)
        check_range(magnitude(self.Wu @ ud), "||Wu ud||")
        return self._replaced(ud=ud)

    def _replaced(self, **fields):
        return frozen(AllocationProblem, **{**self.__dict__, **fields})

    @property
    def k(self):
        """Number of virtual controls."""
        return self.B.shape[0]

    @property
    def m(self):
        """Number of actuators."""
        return self.B.shape[1]


def _refuse_complex(x, name):
    if np.iscomplexobj(x):
        raise ArgumentTypeError(f"{name} must be real, got a complex array (the imaginary part "
                                "would be dropped)")


def _box_size(lo, hi):
    """max(|umin|, |umax|) over the actuators (0 for none)."""
    return float(np.maximum(np.abs(lo), np.abs(hi)).max(initial=0.0))


SCALE_RANGE = (1e-60, 1e60)
"""The magnitudes (nonzero norms of Wv B, Wu, the box, Wv v, Wu ud; sqrt(gamma) ||Wv B||)
the solvers accept: every tolerance is relative, so any units within it give the same
solution; beyond it squares and products of the data would over- or underflow."""


def magnitude(x):
    """||x||_F without the under- or overflow of its squares (0 only for x = 0)."""
    if x.ndim == 1 and x.size <= 64:  # (math.hypot scales as well, a tenth of the time)
        return math.hypot(*x.tolist())
    a = float(np.abs(x).max(initial=0.0))
    return a * float(np.linalg.norm(x / a)) if 0.0 < a < np.inf else a


def check_range(value, what):
    """Refuse a nonzero magnitude outside :data:`SCALE_RANGE`, naming it and the range."""
    lo, hi = SCALE_RANGE
    if value != 0.0 and not lo <= value <= hi:
        raise InvalidValueError(f"{what} = {value:.3g} is outside the supported range "
                                f"[{lo:g}, {hi:g}]; express the problem in other units")


def default_gamma(B, Wv, Wu, gamma0=100.0):
    """The WLS weight of eq. (8.5): gamma = gamma0 * sigma_max(Wu)^2 / sigma_min(Wv B)^2.

    ``sigma_min`` is the smallest *nonzero* singular value (the k-th when Wv B has full rank).
    The ratio is formed before it is squared, so gamma is finite for data in
    :data:`SCALE_RANGE`; a gamma that would still overflow is refused.
    """
    s = np.linalg.svd(Wv @ B, compute_uv=False)
    if s.size == 0 or s[0] == 0.0:
        raise InvalidValueError("B is zero: the WLS weight of eq. (8.5) is undefined")
    s = s[s > 1e-12 * s[0]]
    gamma = float(gamma0 * (np.linalg.norm(Wu, 2) / s[-1]) ** 2)
    if not np.isfinite(gamma):
        raise InvalidValueError("the WLS weight of eq. (8.5) overflows (gamma0 sigma_max(Wu)^2 "
                                "/ sigma_min(Wv B)^2 > 1.8e308); pass gamma or rescale")
    return gamma


def problem_gamma(prob, gamma, gamma0):
    """The WLS weight of a problem: ``gamma`` if given, else eq. (8.5) with ``gamma0``; 1 when
    k = 0 (no allocation error to weigh). sqrt(gamma) ||Wv B||_F must lie in
    :data:`SCALE_RANGE`."""
    if gamma is None:
        gamma0 = positive_float(gamma0, "gamma0")
        g = default_gamma(prob.B, prob.Wv, prob.Wu, gamma0) if prob.k else 1.0
    else:
        g = positive_float(gamma, "gamma")
    check_range(np.sqrt(g) * magnitude(prob.Wv @ prob.B), "sqrt(gamma) ||Wv B||_F")
    return g


def rate_limited_bounds(umin, umax, u_prev, rate_min, rate_max, T):
    """The overall box of eq. (7.7) combining position and rate limits.

    Parameters
    ----------
    umin, umax : array_like, shape (m,)
        Position limits.
    u_prev : array_like, shape (m,)
        Actuator position at the previous sample.
    rate_min, rate_max : array_like, shape (m,)
        Rate limits [unit/s], ``rate_min <= 0 <= rate_max`` (staying put is always allowed;
        limits that exclude zero, or magnitudes given as [r, r], are refused).
    T : float
        Sample time [s], > 0.

    Returns
    -------
    lo, hi : ndarray, shape (m,)
        ``max(umin, u_prev + T rate_min)`` and ``min(umax, u_prev + T rate_max)``. When the previous
        position lies outside the position limits by more than a rate step, the box is empty; it
        is then collapsed onto the reachable position limit (``lo = hi``) so that the result is
        still a valid box.
    """
    umin, umax = check_bounds(umin, umax, None)
    m = umin.size
    u_prev = as_vector(u_prev, "u_prev", m)
    rmin, rmax = check_rate_limits(rate_min, rate_max, m)
    T = positive_float(T, "T")
    lo = np.maximum(umin, u_prev + T * rmin)
    hi = np.minimum(umax, u_prev + T * rmax)
    crossed = lo > hi
    if np.any(crossed):
        # The actuator cannot reach the position box this sample: stay as close as it can get.
        snap = np.where(u_prev[crossed] > umax[crossed], lo[crossed], hi[crossed])
        lo[crossed] = snap
        hi[crossed] = snap
    return lo, hi


def check_rate_limits(rate_min, rate_max, m, names=("rate_min", "rate_max")):
    """Two length-m rate-limit vectors with rate_min <= 0 <= rate_max (eq. (7.7) needs the
    previous position inside its own rate box)."""
    rmin, rmax = check_bounds(rate_min, rate_max, m, names=names)
    for name, r, bad in ((names[0], rmin, rmin > 0), (names[1], rmax, rmax < 0)):
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InvalidValueError(
                f"{name} must satisfy rate_min <= 0 <= rate_max, got {r[i]!r} for actuator {i} "
                "(rate limits are [min, max] with min <= 0, not magnitudes)")
    return rmin, rmax


def iteration_cap(imax, m):
    """The iteration cap of the l2 active-set solvers (WLS, SLS, MLS) for ``m`` actuators.

    ``imax`` when given (an integer >= 1); ``None`` gives ``max(100, 8 m)``: the thesis's and
    QCAT's 100 for up to 12 actuators, and room for the iterations that larger problems with
    many saturating actuators need (near-singular B with m = 28..40 takes up to 137 SLS and
    280 MLS iterations; docs/allocation-correctness.md).
    """
    if imax is None:
        return max(100, 8 * int(m))
    return positive_int(imax, "imax")


def normalised(p):
    """``p`` in units where the box, stage 1 and Wu have unit scale: ``(q, factor, s_u)``.

    q has u / s_u (s_u the largest |bound|), Wv (B u - v) / (||Wv B||_F s_u + ||Wv v||) (Wv
    folded into B and v) and Wu / ||Wu||_F; a solution of q times s_u solves ``p``, and a WLS
    weight gamma of ``p`` is ``gamma * factor`` for q. Reference solvers with absolute
    tolerances (DAQP, ProxSuite, HiGHS) see the same problem in any units this way.
    """
    su = float(np.max(np.maximum(np.abs(p.umin), np.abs(p.umax)), initial=0.0)) or 1.0
    c1 = float(np.linalg.norm(p.Wv @ p.B)) * su + float(np.linalg.norm(p.Wv @ p.v)) or 1.0
    nW = float(np.linalg.norm(p.Wu))
    q = AllocationProblem(p.Wv @ p.B * su / c1, p.Wv @ p.v / c1, p.umin / su, p.umax / su,
                          None, p.Wu / nW, p.ud / su)
    return q, c1 ** 2 / (su ** 2 * nW ** 2), su
