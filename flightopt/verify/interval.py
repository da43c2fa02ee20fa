"""Vectorised interval arithmetic with outward rounding (numpy), for the branch-and-bound search.

A value is a pair ``(lo, hi)`` of float64 arrays of equal shape: one interval per box, so one
pass over a tape bounds a function on N boxes at once. Results are rounded outwards:

* + − × ÷ and sqrt are correctly rounded by IEEE 754, so one ulp (``np.nextafter``) suffices;
  results known to be exact (a zero factor, a zero sum) are not widened, so that ``f(0) = 0``
  stays exactly zero (the local certificate needs that).
* library functions (exp, log, sin ...) are widened by a few ulps, relative plus absolute.

Domain errors (log of a non-positive number, division by an interval containing 0, ...) give
``[-inf, inf]``, which no bound can certify; NaN never leaves an operation.

Booleans are intervals in {0, 1}; ``[0, 1]`` is "undecided". Every ``select``/``if_else_zero``
with an undecided condition (and ``sign`` across 0) is recorded in :attr:`undecided`, because
CasADi's derivative ignores such jumps and a mean-value bound is then unsound.
"""

import numpy as np

_EPS = np.finfo(float).eps
_TINY = 4.9e-324 * 8
_LIB_ULPS = 8.0
_PI = np.pi
_TWO_PI = 2.0 * np.pi


def _down(a):
    return np.nextafter(a, -np.inf)


def _up(a):
    return np.nextafter(a, np.inf)


def _lib_down(v, exact):
    w = v - (np.abs(v) * (_LIB_ULPS * _EPS) + _TINY)
    return np.where(exact, v, w)


def _lib_up(v, exact):
    w = v + (np.abs(v) * (_LIB_ULPS * _EPS) + _TINY)
    return np.where(exact, v, w)


def _clean(lo, hi):
    lo = np.where(np.isnan(lo), -np.inf, lo)
    hi = np.where(np.isnan(hi), np.inf, hi)
    return lo, hi


class IntervalArithmetic:
    """Arithmetic on ``(lo, hi)`` array pairs of a fixed shape, for :meth:`Tape.evaluate`.

    Parameters
    ----------
    shape : tuple
        Shape of the bound arrays (the number of boxes).
    """

    def __init__(self, shape):
        self.shape = tuple(np.atleast_1d(shape)) if np.ndim(shape) else (int(shape),)
        self.undecided = np.zeros(self.shape, dtype=bool)

    # -- construction ------------------------------------------------------------------------
    def const(self, c):
        v = np.full(self.shape, float(c))
        return v, v

    def assign(self, a):
        return a

    # -- exactly rounded operations ----------------------------------------------------------
    def add(self, a, b):
        lo = a[0] + b[0]
        hi = a[1] + b[1]
        lo = np.where((a[0] == 0) | (b[0] == 0) | (lo == 0), lo, _down(lo))
        hi = np.where((a[1] == 0) | (b[1] == 0) | (hi == 0), hi, _up(hi))
        return _clean(lo, hi)

    def sub(self, a, b):
        return self.add(a, self.neg(b))

    def neg(self, a):
        return -a[1], -a[0]

    def twice(self, a):
        return 2.0 * a[0], 2.0 * a[1]

    def mul(self, a, b):
        # the four endpoint products, each rounded outwards (exactly 0 with a zero factor)
        zero_a, zero_b = (a[0] == 0, a[1] == 0), (b[0] == 0, b[1] == 0)
        lo = hi = None
        with np.errstate(invalid="ignore", over="ignore"):
            for x, zx in zip(a, zero_a):
                for y, zy in zip(b, zero_b):
                    p, zero = x * y, zx | zy
                    pl, ph = np.where(zero, 0.0, _down(p)), np.where(zero, 0.0, _up(p))
                    lo = pl if lo is None else np.minimum(lo, pl)
                    hi = ph if hi is None else np.maximum(hi, ph)
        return _clean(lo, hi)

    def div(self, a, b):
        return self.mul(a, self.inv(b))

    def inv(self, a):
        bad = (a[0] <= 0) & (a[1] >= 0)
        with np.errstate(divide="ignore"):
            lo = _down(1.0 / a[1])
            hi = _up(1.0 / a[0])
        return np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi)

    def sq(self, a):
        l2 = a[0] * a[0]
        h2 = a[1] * a[1]
        straddle = (a[0] < 0) & (a[1] > 0)
        lo = np.where(straddle, 0.0, np.maximum(_down(np.minimum(l2, h2)), 0.0))
        m = np.maximum(l2, h2)
        return lo, np.where(m == 0, 0.0, _up(m))

    def sqrt(self, a):
        bad = a[0] < 0
        lo = np.sqrt(np.maximum(a[0], 0.0))
        hi = np.sqrt(np.maximum(a[1], 0.0))
        lo = np.where(a[0] <= 0, 0.0, _down(lo))
        hi = np.where(a[1] == 0, 0.0, _up(hi))
        return np.where(bad, -np.inf, np.maximum(lo, 0.0)), np.where(bad, np.inf, hi)

    # -- powers --------------------------------------------------------------------------------
    def powi(self, a, n):
        if n == 0:
            return self.const(1.0)
        if n < 0:
            return self.inv(self.powi(a, -n))
        if n == 1:
            return a
        if n == 2:
            return self.sq(a)
        with np.errstate(over="ignore"):
            pl = np.power(a[0], n)
            ph = np.power(a[1], n)
        tol = (n + 2) * _EPS
        exact_l, exact_h = a[0] == 0, a[1] == 0
        dl = np.where(exact_l, pl, pl - np.abs(pl) * tol - _TINY)
        ul = np.where(exact_l, pl, pl + np.abs(pl) * tol + _TINY)
        dh = np.where(exact_h, ph, ph - np.abs(ph) * tol - _TINY)
        uh = np.where(exact_h, ph, ph + np.abs(ph) * tol + _TINY)
        if n % 2:
            return dl, uh
        straddle = (a[0] < 0) & (a[1] > 0)
        lo = np.where(straddle, 0.0, np.maximum(np.minimum(dl, dh), 0.0))
        return lo, np.maximum(ul, uh)

    def pow(self, a, b):
        """x**y = exp(y log x) for x > 0 (non-integer exponents)."""
        return self.exp(self.mul(b, self.log(a)))

    # -- monotone library functions ---------------------------------------------------------
    def _increasing(self, f, a, zero_exact=True):
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            vl, vh = f(a[0]), f(a[1])
        el = (a[0] == 0) if zero_exact else np.zeros(self.shape, bool)
        eh = (a[1] == 0) if zero_exact else np.zeros(self.shape, bool)
        return _clean(_lib_down(vl, el), _lib_up(vh, eh))

    def exp(self, a):
        lo, hi = self._increasing(np.exp, a)
        return np.maximum(lo, 0.0), hi

    def log(self, a):
        bad = a[0] <= 0
        with np.errstate(divide="ignore", invalid="ignore"):
            vl, vh = np.log(np.where(bad, 1.0, a[0])), np.log(np.maximum(a[1], 1e-320))
        lo = _lib_down(vl, a[0] == 1)
        hi = _lib_up(vh, a[1] == 1)
        return np.where(bad, -np.inf, lo), np.where(a[1] <= 0, np.inf, hi)

    def atan(self, a):
        return self._increasing(np.arctan, a)

    def tanh(self, a):
        lo, hi = self._increasing(np.tanh, a)
        return np.maximum(lo, -1.0), np.minimum(hi, 1.0)

    def sinh(self, a):
        return self._increasing(np.sinh, a)

    def cosh(self, a):
        m = np.maximum(np.abs(a[0]), np.abs(a[1]))
        with np.errstate(over="ignore"):
            hi = _lib_up(np.cosh(m), m == 0)
        mn = np.where((a[0] <= 0) & (a[1] >= 0), 0.0, np.minimum(np.abs(a[0]), np.abs(a[1])))
        with np.errstate(over="ignore"):
            lo = np.maximum(_lib_down(np.cosh(mn), mn == 0), 1.0)
        return lo, hi

    # -- trigonometric functions ------------------------------------------------------------
    @staticmethod
    def _contains(a, offset, period):
        """Whether [a] contains offset + k*period for some integer k (with a safety margin)."""
        slack = 1e-12 * (1.0 + np.maximum(np.abs(a[0]), np.abs(a[1])))
        k = np.ceil((a[0] - slack - offset) / period)
        return offset + k * period <= a[1] + slack

    def sin(self, a):
        with np.errstate(invalid="ignore"):
            vl, vh = np.sin(a[0]), np.sin(a[1])
        lo = _lib_down(np.minimum(vl, vh), (a[0] == 0) & (a[1] == 0))
        hi = _lib_up(np.maximum(vl, vh), (a[0] == 0) & (a[1] == 0))
        wide = ~np.isfinite(a[0]) | ~np.isfinite(a[1]) | (a[1] - a[0] >= _TWO_PI)
        hi = np.where(wide | self._contains(a, 0.5 * _PI, _TWO_PI), 1.0, np.minimum(hi, 1.0))
        lo = np.where(wide | self._contains(a, -0.5 * _PI, _TWO_PI), -1.0, np.maximum(lo, -1.0))
        return lo, hi

    def cos(self, a):
        with np.errstate(invalid="ignore"):
            vl, vh = np.cos(a[0]), np.cos(a[1])
        exact = (a[0] == 0) & (a[1] == 0)
        lo = _lib_down(np.minimum(vl, vh), exact)
        hi = _lib_up(np.maximum(vl, vh), exact)
        wide = ~np.isfinite(a[0]) | ~np.isfinite(a[1]) | (a[1] - a[0] >= _TWO_PI)
        hi = np.where(wide | self._contains(a, 0.0, _TWO_PI), 1.0, np.minimum(hi, 1.0))
        lo = np.where(wide | self._contains(a, _PI, _TWO_PI), -1.0, np.maximum(lo, -1.0))
        return lo, hi

    def tan(self, a):
        pole = ~np.isfinite(a[0]) | ~np.isfinite(a[1]) | (a[1] - a[0] >= _PI)
        pole |= self._contains(a, 0.5 * _PI, _PI)
        lo, hi = self._increasing(np.tan, a)
        return np.where(pole, -np.inf, lo), np.where(pole, np.inf, hi)

    # -- non-smooth operations --------------------------------------------------------------
    def fabs(self, a):
        straddle = (a[0] < 0) & (a[1] > 0)
        m = np.maximum(np.abs(a[0]), np.abs(a[1]))
        lo = np.where(straddle, 0.0, np.minimum(np.abs(a[0]), np.abs(a[1])))
        return lo, m

    def fmin(self, a, b):
        return np.minimum(a[0], b[0]), np.minimum(a[1], b[1])

    def fmax(self, a, b):
        return np.maximum(a[0], b[0]), np.maximum(a[1], b[1])

    def sign(self, a):
        lo = np.where(a[0] > 0, 1.0, np.where(a[0] == 0, 0.0, -1.0))
        hi = np.where(a[1] < 0, -1.0, np.where(a[1] == 0, 0.0, 1.0))
        self.undecided |= lo != hi
        return lo, hi

    # -- logic ----------------------------------------------------------------------------------
    def _bool(self, surely, possibly):
        return np.where(surely, 1.0, 0.0), np.where(possibly, 1.0, 0.0)

    def lt(self, a, b):
        return self._bool(a[1] < b[0], a[0] < b[1])

    def le(self, a, b):
        return self._bool(a[1] <= b[0], a[0] <= b[1])

    def eq(self, a, b):
        return self._bool((a[0] == a[1]) & (b[0] == b[1]) & (a[0] == b[0]),
                          (a[0] <= b[1]) & (b[0] <= a[1]))

    def ne(self, a, b):
        return self.not_(self.eq(a, b))

    def not_(self, a):
        return 1.0 - a[1], 1.0 - a[0]

    def and_(self, a, b):
        return self._bool((a[0] > 0) & (b[0] > 0), (a[1] > 0) & (b[1] > 0))

    def or_(self, a, b):
        return self._bool((a[0] > 0) | (b[0] > 0), (a[1] > 0) | (b[1] > 0))

    def select(self, c, a, b):
        true, false = c[0] > 0, c[1] <= 0
        mixed = ~true & ~false
        self.undecided |= mixed
        lo = np.where(true, a[0], np.where(false, b[0], np.minimum(a[0], b[0])))
        hi = np.where(true, a[1], np.where(false, b[1], np.maximum(a[1], b[1])))
        return lo, hi

    def if_else_zero(self, c, a):
        zero = np.zeros(self.shape)
        return self.select(c, a, (zero, zero))


def evaluate_intervals(tape, lo, hi):
    """Bound every output of ``tape`` on N boxes.

    Parameters
    ----------
    tape : Tape
    lo, hi : ndarray, shape (N, n_in)
        Box bounds.

    Returns
    -------
    out_lo, out_hi : ndarray, shape (N, n_out)
    undecided : ndarray of bool, shape (N,)
        Boxes on which a branch condition was undecided.
    """
    arith = IntervalArithmetic(lo.shape[0])
    vals = tape.evaluate(arith, [(lo[:, j], hi[:, j]) for j in range(lo.shape[1])])
    return (np.stack([v[0] for v in vals], axis=1), np.stack([v[1] for v in vals], axis=1),
            arith.undecided)
