"""ADMIRE's lift and side-force curves at a flight case, as CasADi SX expressions.

The §4.3 laws are designed on (4.37) with the lift L(α) = q̄S·C_L(α) and the side force
Y(β) = q̄S·C_Y(β) (wind axes, eq. (2.13); C_Y positive to the right) as functions of one angle,
everything else frozen (§4.3.1, Table 4.1). A :class:`ForceCurve` is that function for ADMIRE at
a stated flight case: Mach number and altitude fixed (so q̄ and V_T), the surfaces at their trim
deflections, zero rates and no lagged terms (α̇ = β̇ = q̇ = 0, n_z = 1), landing gear up, the
trim's capture-air ratio. Thrust is not part of it (it is neglected in f_α, f_β, §11.1.1).

Representation
--------------
ADMIRE's build-up gives body-axis coefficients (CT rearward, CN up, CC left). With them

    C_L(α) = CN(α) cos α − CT(α) sin α                              (lift, β = 0)
    C_Y(β) = −CC(β) cos β + (CT(β) cos α₀ + CN(β) sin α₀) sin β       (side force at α = α₀)

i.e. C(x) = A(x) cos x + B(x) sin x with A, B functions of the one angle x. Between consecutive
breakpoints of ADMIRE's tables every table is linear in x, so A and B are polynomials of degree at
most 2 there (a product of two tables, e.g. an elevon term times the |α|-dependent outer-elevon
share, is the only non-linearity); this is checked at the quarter points of every interval. A and
B are represented as **piecewise-linear** functions through the model's values at a subset of the
breakpoints (those where the slope changes by more than ``slope_tol``), clamped beyond the ends of
the envelope interval as ADMIRE's tables clamp. Because the model is piecewise quadratic on the
breakpoint intervals, the interpolation error is known exactly on each interval from three values;
:attr:`ForceCurve.error_bound` and :attr:`ForceCurve.slope_error_bound` are those maxima (plus a
rounding allowance) — a certified bound of |C_model − C_ADMIRE| and of the slope difference over
the envelope interval, not an estimate.

The SX expressions use only +, −, ×, sin, cos and fmax/fmin (hinges), so the verification tape
(:mod:`flightopt.verify.tape`) walks them; a CasADi interpolant would leave a call node it cannot.
The shifted forms ΔC(s) = C(r + s) − C(r) and their integrals vanish *exactly* at s = 0, so the
equilibrium of a shifted design sits exactly at the origin.
"""

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import casadi as ca
import numpy as np

from .._validate import positive_float
from ..aircraft import coefficients, trim
from ..aircraft.eom import envelope_limits
from ..exceptions import InvalidValueError, SolverError
from ..units import rad2deg

__all__ = ["PiecewiseLinear", "ForceCurve", "lift_curve", "side_force_curve"]

#: Relative slope change below which a breakpoint is dropped from the piecewise-linear curve.
SLOPE_TOL = 1e-7
#: Largest accepted departure of the model from a quadratic on a breakpoint interval (relative).
QUADRATIC_TOL = 1e-11
#: Rounding allowance added to the certified bounds (relative to the largest |coefficient|).
ROUNDING = 1e-13


@lru_cache(maxsize=1)
def _all_breakpoints():
    """Every breakpoint of every ADMIRE aerodynamic table (any axis), in table units."""
    with resources.files("flightopt.aircraft").joinpath("data", "aerodata.npz").open("rb") as fh:
        with np.load(fh) as npz:
            parts = [npz[k] for k in npz.files if ".bp" in k]
    return np.unique(np.concatenate(parts))


def _candidates(lo, hi):
    """Candidate knots in [lo, hi] rad: all table breakpoints read as degrees, and their negatives
    (tables of |α|, |β|), so no table bends strictly between two consecutive candidates."""
    bp = _all_breakpoints()
    deg = np.unique(np.concatenate([bp, -bp, [rad2deg(lo), rad2deg(hi)]]))
    x = np.deg2rad(deg[(deg >= rad2deg(lo)) & (deg <= rad2deg(hi))])
    keep = np.concatenate([[True], np.diff(x) > 1e-9])  # merge rounding duplicates
    return x[keep]


@dataclass(frozen=True)
class PiecewiseLinear:
    """A continuous piecewise-linear function, constant beyond its first and last knot.

    Attributes
    ----------
    knots : ndarray, shape (n,)
        Strictly increasing abscissae [rad].
    values : ndarray, shape (n,)
        Function values at the knots.
    """

    knots: np.ndarray
    values: np.ndarray

    @property
    def slopes(self):
        """Slopes of the n − 1 segments, shape (n − 1,)."""
        return np.diff(self.values) / np.diff(self.knots)

    def __call__(self, x):
        """Value at ``x`` (array_like, rad), clamped beyond the ends."""
        return np.interp(x, self.knots, self.values)

    def slope(self, x):
        """Derivative at ``x`` (the right-hand one at a knot; 0 beyond the ends), vectorised."""
        x = np.asarray(x, dtype=float)
        s = np.concatenate([[0.0], self.slopes, [0.0]])
        return s[np.searchsorted(self.knots, x, side="right")]

    def hinges(self, ref):
        """(m, d, c) with f(ref + s) − f(ref) = m·s + Σ c_i h_i(s), h_i(s) = max(0, s − d_i) for
        d_i > 0 and min(0, s − d_i) for d_i < 0 (so every term vanishes at s = 0).

        ``ref`` must not be a knot.
        """
        k = self.knots
        j = int(np.searchsorted(k, ref, side="right"))  # segment j-1 .. j holds ref
        if (j > 0 and k[j - 1] == ref) or (j < k.size and k[j] == ref):
            raise InvalidValueError(f"ref = {ref!r} is a knot of the curve; shift it slightly")
        s = np.concatenate([[0.0], self.slopes, [0.0]])  # s[j] is the slope around ref
        m = s[j]
        d = k - ref
        c = np.where(d > 0, s[1:] - s[:-1], s[:-1] - s[1:])  # slope change crossing knot i
        return float(m), d, c

    def value_at(self, ref):
        """f(ref) as a float."""
        return float(np.interp(ref, self.knots, self.values))

    def local_radius(self, ref):
        """Distance from ``ref`` to the nearest knot (where the curve is linear around ref)."""
        return float(np.min(np.abs(self.knots - ref)))


def _weighted_terms(f, ref, s, weight, local):
    """SX of Δf(s)·w(ref + s) and of ∫₀ˢ Δf(t)·w(ref + t) dt, w = cos or sin.

    Δf(s) = f(ref + s) − f(ref) = m s + Σ c_i h_i(s). With P′ = w and Q′ = P, a hinge integrates
    to h_i(s) P(ref + s) − [Q(ref + clip_i(s)) − Q(ref + d_i)], clip_i(s) = max(s, d_i) for
    d_i > 0 and min(s, d_i) for d_i < 0; the bracket is written as a product that is exactly
    zero at s = 0.
    """
    m, d, c = f.hinges(ref)
    # ∫ t w(r+t) dt = t P(r+t) − Q(r+t) with P′ = w, Q′ = P
    if weight == "cos":
        w, P = ca.cos, ca.sin                       # Q = −cos

        def dQ(a, b):  # Q(ref + b) − Q(ref + a) = cos(ref + a) − cos(ref + b)
            return 2 * ca.sin(ref + (a + b) / 2) * ca.sin((b - a) / 2)
    else:
        w, P = ca.sin, (lambda a: -ca.cos(a))      # Q = −sin

        def dQ(a, b):  # sin(ref + a) − sin(ref + b)
            return -2 * ca.cos(ref + (a + b) / 2) * ca.sin((b - a) / 2)
    value = m * s * w(ref + s)
    # ∫₀ˢ m t w(ref+t) dt = m [t P(ref+t)]₀ˢ − m [Q(ref+t)]₀ˢ
    integral = m * (s * P(ref + s) - dQ(0.0, s))
    if not local:
        for di, ci in zip(d, c, strict=True):
            if ci == 0.0:
                continue
            h = ca.fmax(0.0, s - di) if di > 0 else ca.fmin(0.0, s - di)
            clip = ca.fmax(s, di) if di > 0 else ca.fmin(s, di)
            value += ci * h * w(ref + s)
            integral += ci * (h * P(ref + s) - dQ(di, clip))
    return value, integral


@dataclass(frozen=True)
class ForceCurve:
    """A static force coefficient of ADMIRE as a function of one angle, C(x) = A(x)cos x +
    B(x)sin x (see the module docstring).

    Attributes
    ----------
    coefficient : str
        ``"C_L"`` (x = α, β = 0) or ``"C_Y"`` (x = β at α = ``alpha``).
    mach, altitude : float
        Flight case (altitude in m).
    alpha, beta : float
        The trim angle of attack (the frozen α of C_Y) and sideslip (0, the frozen β of C_L)
        [rad].
    theta : float
        Pitch angle of the trim [rad] (the frozen attitude of the design, wings level).
    surfaces : ndarray, shape (8,)
        Trim surface deflections [rad] (drc … dle).
    qbar, speed, mass, area : float
        q̄ [Pa], V_T [m/s], m [kg], S [m²] at the trim.
    domain : (float, float)
        The envelope interval of x [rad] over which the bounds hold.
    A, B : PiecewiseLinear
        The two weighted parts.
    error_bound, slope_error_bound : float
        Certified max |C − C_ADMIRE| and max |C′ − C′_ADMIRE| over ``domain`` [per rad].
    """

    coefficient: str
    mach: float
    altitude: float
    alpha: float
    beta: float
    theta: float
    surfaces: np.ndarray
    qbar: float
    speed: float
    mass: float
    area: float
    domain: tuple
    A: PiecewiseLinear
    B: PiecewiseLinear
    error_bound: float
    slope_error_bound: float

    @property
    def scale(self):
        """q̄S/(m V_T) [1/s]: f = scale·C for the force terms of (4.39)/(4.40)."""
        return self.qbar * self.area / (self.mass * self.speed)

    def __call__(self, x):
        """C(x), vectorised (x in rad)."""
        x = np.asarray(x, dtype=float)
        return self.A(x) * np.cos(x) + self.B(x) * np.sin(x)

    def slope(self, x):
        """dC/dx of the piecewise-linear model (right-hand at a knot), vectorised."""
        x = np.asarray(x, dtype=float)
        return ((self.A.slope(x) + self.B(x)) * np.cos(x)
                + (self.B.slope(x) - self.A(x)) * np.sin(x))

    def expression(self, x):
        """C(x) as an SX expression of the SX scalar ``x`` (absolute, hinge form)."""
        u = np.union1d(self.A.knots, self.B.knots)
        ref = 0.5 * (u[0] + u[1])
        dA, _ = _weighted_terms(self.A, ref, x - ref, "cos", False)
        dB, _ = _weighted_terms(self.B, ref, x - ref, "sin", False)
        return dA + dB + self.A.value_at(ref) * ca.cos(x) + self.B.value_at(ref) * ca.sin(x)

    def local_radius(self, ref):
        """Half-width of the interval around ``ref`` on which A and B are linear."""
        return min(self.A.local_radius(ref), self.B.local_radius(ref))

    def shifted(self, s, ref, *, local=False):
        """ΔC(s) = C(ref + s) − C(ref) and I(s) = ∫₀ˢ ΔC(t) dt as SX of the SX scalar ``s``.

        Both vanish exactly at s = 0. With ``local=True`` only the segment through ``ref`` is used
        (no hinges: a smooth expression equal to the curve for |s| < :meth:`local_radius`).
        """
        ref = float(ref)
        a_r, b_r = self.A.value_at(ref), self.B.value_at(ref)
        dA, iA = _weighted_terms(self.A, ref, s, "cos", local)
        dB, iB = _weighted_terms(self.B, ref, s, "sin", local)
        half = ca.sin(s / 2)
        dcos = -2 * ca.sin(ref + s / 2) * half          # cos(ref + s) − cos(ref)
        dsin = 2 * ca.cos(ref + s / 2) * half           # sin(ref + s) − sin(ref)
        value = dA + dB + a_r * dcos + b_r * dsin
        # ∫₀ˢ cos(ref+t) − cos ref dt = dsin − s cos ref ; ∫₀ˢ sin(ref+t) − sin ref = −dcos − s sin ref
        integral = (iA + iB + a_r * (dsin - s * np.cos(ref))
                    + b_r * (-dcos - s * np.sin(ref)))
        return value, integral


def _body(point, mach, altitude, alpha_deg, beta_deg):
    """CT, CN, CC of the static build-up at the trim surfaces, rows per angle (degrees in)."""
    n = np.broadcast(alpha_deg, beta_deg).size
    rows = np.zeros((n, 22))
    rows[:, 0], rows[:, 1] = mach, altitude
    rows[:, 2], rows[:, 3] = alpha_deg, beta_deg
    rows[:, 4:12] = rad2deg(point.u[:8])
    rows[:, 17] = point.outputs["qbar"] * 1e-4
    rows[:, 18] = point.outputs["cai"]
    rows[:, 19] = 1.0
    c = coefficients(rows)
    return c[:, 0], c[:, 1], c[:, 3]


def _prune(x, y, tol):
    """Indices of the knots where the slope of (x, y) changes by more than ``tol`` (relative)."""
    keep = [0]
    for i in range(1, x.size - 1):
        s1 = (y[i] - y[keep[-1]]) / (x[i] - x[keep[-1]])
        s2 = (y[i + 1] - y[i]) / (x[i + 1] - x[i])
        if abs(s1 - s2) > tol * (1.0 + abs(s1)):
            keep.append(i)
    keep.append(x.size - 1)
    return np.asarray(keep)


def _fit(x, f, name, slope_tol):
    """PiecewiseLinear through a subset of the candidates x of the samples f = (f0, f¼, f½, f¾),
    with the certified max |error| and max |slope error| over [x0, x_end]."""
    f0, fq1, fm, fq3 = f
    scale = 1.0 + float(np.max(np.abs(f0)))
    # the model is a quadratic on every candidate interval: predict the quarter points
    a, b, m = f0[:-1], f0[1:], fm
    pred1, pred3 = (3 * a + 6 * m - b) / 8, (-a + 6 * m + 3 * b) / 8
    dev = max(np.max(np.abs(pred1 - fq1)), np.max(np.abs(pred3 - fq3)))
    if dev > QUADRATIC_TOL * scale:
        raise SolverError(f"{name} is not quadratic between ADMIRE's breakpoints (deviation "
                          f"{dev:.3g}); the certified bound does not apply")
    keep = _prune(x, f0, slope_tol)
    pl = PiecewiseLinear(x[keep].copy(), f0[keep].copy())
    w = np.diff(x)
    mid = 0.5 * (x[:-1] + x[1:])
    e0, e1, em = a - pl(x[:-1]), b - pl(x[1:]), m - pl(mid)
    # e(t) = e0 + β t + γ t² on t ∈ [0, 1] (t = (x − x_j)/w_j)
    beta = -3 * e0 + 4 * em - e1
    gamma = 2 * e0 - 4 * em + 2 * e1
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = np.where(gamma != 0, -beta / (2 * gamma), 0.0)
    tv = np.clip(tv, 0.0, 1.0)
    emax = np.max(np.maximum.reduce([np.abs(e0), np.abs(e1), np.abs(e0 + beta * tv
                                                                   + gamma * tv**2)]))
    smax = np.max(np.maximum(np.abs(beta), np.abs(beta + 2 * gamma)) / w)
    eps = ROUNDING * scale
    return pl, float(emax + eps), float(smax + 8 * eps / np.min(w))


def _curve(coefficient, point, slope_tol):
    mach, altitude = point.mach, point.altitude
    amin, amax, bmax = envelope_limits(mach)
    alpha0 = point.alpha
    if coefficient == "C_L":
        lo, hi = amin, amax
    else:
        lo, hi = -bmax, bmax
    x = _candidates(lo, hi)
    quarter = np.diff(x) / 4
    samples = [x, x[:-1] + quarter, x[:-1] + 2 * quarter, x[:-1] + 3 * quarter]
    if coefficient == "C_L":
        body = [_body(point, mach, altitude, rad2deg(s), 0.0) for s in samples]
        a_part = [cn for _, cn, _ in body]                      # CN, weight cos α
        b_part = [-ct for ct, _, _ in body]                     # −CT, weight sin α
    else:
        body = [_body(point, mach, altitude, rad2deg(alpha0), rad2deg(s)) for s in samples]
        a_part = [-cc for _, _, cc in body]                     # −CC, weight cos β
        b_part = [ct * np.cos(alpha0) + cn * np.sin(alpha0) for ct, cn, _ in body]
    A, ea, sa = _fit(x, a_part, f"{coefficient}: A", slope_tol)
    B, eb, sb = _fit(x, b_part, f"{coefficient}: B", slope_tol)
    prm = point.params
    return ForceCurve(
        coefficient=coefficient, mach=float(mach), altitude=float(altitude),
        alpha=float(alpha0), beta=float(point.x[2]), theta=float(point.x[7]),
        surfaces=point.u[:8].copy(), qbar=float(point.outputs["qbar"]),
        speed=float(point.x[0]), mass=float(prm.mass), area=float(prm.S),
        domain=(float(lo), float(hi)), A=A, B=B,
        error_bound=ea + eb, slope_error_bound=sa + sb + ea + eb,
    )


@lru_cache(maxsize=16)
def _cached(coefficient, mach, altitude, slope_tol):
    return _curve(coefficient, trim(mach, altitude), slope_tol)


def _make(coefficient, mach, altitude, point, slope_tol):
    if point is not None:
        return _curve(coefficient, point, slope_tol)
    mach = positive_float(mach, "mach")
    altitude = positive_float(altitude, "altitude", strict=False)
    return _cached(coefficient, mach, altitude, float(slope_tol))


def lift_curve(mach, altitude, *, point=None, slope_tol=SLOPE_TOL):
    """C_L(α) of ADMIRE at Mach ``mach``, altitude ``altitude`` [m] (β = 0, trim surfaces).

    Parameters
    ----------
    mach, altitude : float
        Flight case; trimmed level (:func:`flightopt.aircraft.trim`) unless ``point`` is given.
    point : flightopt.aircraft.Trim, optional
        The trim point to use (its Mach number and altitude override the arguments).
    slope_tol : float
        Relative slope change below which a breakpoint is dropped.

    Returns
    -------
    ForceCurve
        Over the envelope interval of α at this Mach number (α ∈ [−30°, 90°] up to M0.5).
    """
    return _make("C_L", mach, altitude, point, slope_tol)


def side_force_curve(mach, altitude, *, point=None, slope_tol=SLOPE_TOL):
    """C_Y(β) (wind axes, positive right) of ADMIRE at the trim α, surfaces and zero rates.

    Parameters and result as :func:`lift_curve`; the domain is |β| <= β_max of the envelope.
    """
    return _make("C_Y", mach, altitude, point, slope_tol)
