"""Claim declarations used by the modules of ``verification/`` (see verification/README.md).

A claim stores what to check and the evidence class it expects; :meth:`run` performs the check
and returns a :class:`~.results.ClaimResult` carrying that expectation.
"""

import abc
import dataclasses
import time

import casadi as ca
import numpy as np

from ..exceptions import InvalidValueError
from .bounds import CONDITIONS, certified_max, ratio_bound
from .checks import check_identity, check_lyapunov, check_sign
from .results import EXPECTATIONS, ClaimResult, Scope


class Claim(abc.ABC):
    """Base class: a named statement with an expected evidence class.

    Subclasses implement :meth:`_run` (returning a ClaimResult without expectation).
    """

    def __init__(self, name, expect="certified", reference=""):
        if expect not in EXPECTATIONS:
            raise InvalidValueError(f"expect must be one of {EXPECTATIONS}, got {expect!r}")
        if not name:
            raise InvalidValueError("a claim needs a non-empty name")
        self.name = name
        self.expect = expect
        self.reference = reference

    def run(self, certify=True, seed=0):
        """Check the claim; ``certify=False`` stops after falsification (evidence "sampled")."""
        res = self._run(certify=certify, seed=seed)
        return dataclasses.replace(res, name=self.name, expect=self.expect,
                                   reference=self.reference)

    @abc.abstractmethod
    def _run(self, certify, seed):
        """Check the claim and return its result (implemented by each claim kind)."""

    def __repr__(self):
        return f"{type(self).__name__}({self.name!r}, expect={self.expect!r})"


class LyapunovClaim(Claim):
    """V > 0 and V̇ < 0 on a box except at x = 0, for a system and a control law.

    Parameters
    ----------
    name : str
    system : ControlAffineSystem
    u : casadi.SX
        Control law.
    V : casadi.SX
        Lyapunov function candidate.
    box : array_like, shape (n, 2)
    params : dict, optional
        Parameter name -> value or (low, high).
    expect, reference : str
    **options
        ``gain_margin``, ``check_divergence``, ``exclude_radius``, ``max_boxes``, ``samples``.
    """

    def __init__(self, name, system, u, V, box, params=None, expect="certified", reference="",
                 **options):
        super().__init__(name, expect, reference)
        self.system, self.u, self.V, self.box, self.params = system, u, V, box, params
        self.options = options

    def _run(self, certify, seed):
        return check_lyapunov(self.system, self.u, self.V, self.box, self.params, certify=certify,
                              seed=seed, **self.options)


class SignClaim(Claim):
    """expr < 0 (``sign="negative"``) or > 0 (``"positive"``) on a box (for x ≠ 0 if definite)."""

    def __init__(self, name, expr, x, box, sign="negative", p=None, params=None, definite=True,
                 expect="certified", reference="", **options):
        super().__init__(name, expect, reference)
        self.args = dict(expr=ca.SX(expr), x=x, box=box, sign=sign, p=p, params=params,
                         definite=definite, **options)

    def _run(self, certify, seed):
        return check_sign(certify=certify, seed=seed, **self.args)


class IdentityClaim(Claim):
    """expr ≡ closed_form in the variables (and parameters): SymPy, else sampling."""

    def __init__(self, name, expr, closed_form, variables, box, p=None, params=None,
                 expect="exact", reference="", samples=2000):
        super().__init__(name, expect, reference)
        self.args = dict(expr=ca.SX(expr), closed_form=ca.SX(closed_form), variables=variables,
                         box=box, p=p, params=params, samples=samples)

    def _run(self, certify, seed):
        return check_identity(seed=seed, **self.args)


class BoundClaim(Claim):
    """max (or min) of expr(var) over an interval equals ``value`` within ``tol``, or is at most
    ``upper`` / at least ``lower``.

    ``kind`` is ``"max"``, ``"min"``, or ``"ratio-max"`` / ``"ratio-min"`` for sup / inf of
    expr(x)/x over the interval without 0 (κ of Assumption 4.1; needs expr(0) = 0).
    With ``certify=False`` the extremum is estimated on a grid (evidence "sampled").
    """

    def __init__(self, name, expr, var, interval, kind="max", value=None, upper=None, lower=None,
                 tol=1e-6, expect="certified", reference=""):
        super().__init__(name, expect, reference)
        if value is None and upper is None and lower is None:
            raise InvalidValueError("BoundClaim needs value, upper or lower")
        self.expr, self.var, self.interval, self.kind = ca.SX(expr), var, interval, kind
        self.value, self.upper, self.lower, self.tol = value, upper, lower, tol

    def _judge(self, lo, hi):
        """(proved, refuted) for an enclosure [lo, hi] of the extremum."""
        proved, refuted = True, False
        if self.value is not None:
            proved &= self.value - self.tol <= lo and hi <= self.value + self.tol
            refuted |= hi < self.value - self.tol or lo > self.value + self.tol
        if self.upper is not None:
            proved &= hi <= self.upper
            refuted |= lo > self.upper
        if self.lower is not None:
            proved &= lo >= self.lower
            refuted |= hi < self.lower
        return proved, refuted

    def _run(self, certify, seed):
        t0 = time.perf_counter()
        name = self.var.name()
        scope = Scope({name: tuple(float(t) for t in self.interval)}, {})
        want = " ".join(s for s in (
            f"= {self.value:g} ± {self.tol:g}" if self.value is not None else "",
            f"<= {self.upper:g}" if self.upper is not None else "",
            f">= {self.lower:g}" if self.lower is not None else "") if s)
        statement = f"{self.kind} {self.expr} over [{self.interval[0]:g}, {self.interval[1]:g}] {want}"
        ratio = self.kind.startswith("ratio-")
        kind = self.kind.removeprefix("ratio-")
        if not certify:
            xs = np.linspace(*self.interval, 20000)
            xs = xs[xs != 0]
            f = self.expr / self.var if ratio else self.expr
            vals = np.asarray(ca.Function("f", [self.var], [f])(xs[None, :])).ravel()
            i = int(np.argmax(vals) if kind == "max" else np.argmin(vals))
            ok = not self._judge(vals[i], vals[i])[1]
            return ClaimResult(self.name, statement, ok, "sampled" if ok else "falsified",
                               "sampled" if ok else "falsified", None if ok else {name: xs[i]},
                               scope, f"grid estimate {vals[i]:.9g} at {name} = {xs[i]:.6g}",
                               time.perf_counter() - t0)
        if ratio:
            b = ratio_bound(self.expr, self.var, self.interval, kind=kind)
        else:
            b = certified_max(self.expr, self.var, self.interval, kind=kind)
        proved, refuted = self._judge(b.lower, b.upper)
        ev = "certified" if (proved and b.rechecked) else ("falsified" if refuted else "sampled")
        grade = ev if ev != "sampled" else "undecided"
        det = (f"certified enclosure [{b.lower:.10g}, {b.upper:.10g}] "
               f"({b.n_boxes} boxes, ball re-check {'passed' if b.rechecked else 'FAILED'})")
        return ClaimResult(self.name, statement, not refuted, ev, grade,
                           {name: b.argument, self.kind: b.lower if kind == 'max' else b.upper}
                           if refuted else None, scope, det, time.perf_counter() - t0)


class GainConditionClaim(Claim):
    """A thesis gain condition (see :mod:`flightopt.verify.bounds`) against certified bounds.

    Parameters
    ----------
    equation : str
        One of ``"4.8"`` (Thm. 4.1, needs ``psi`` and ``k``), ``"thm4.2"`` (Thm. 4.2, (4.14):
        ``psi``, ``k``), ``"cor4.1"`` (Cor. 4.1: ``k1, k2``), ``"4.17"`` (Cor. 4.2: ``k1, k2``),
        ``"4.24"`` (Thm. 4.3: ``k1, k2, k3``), ``"cor4.4"`` (Cor. 4.4: ``x0, k1, k2, k3``).
    phi : casadi.SX
        φ (or ψ for (4.8)) as an expression in ``variable``.
    interval : (float, float)
        Where the bounds are taken (the state range of the claim).
    gains : dict
    """

    def __init__(self, name, equation, phi, variable, interval, gains, expect="certified",
                 reference=""):
        super().__init__(name, expect, reference or f"eq. ({equation})")
        if equation not in CONDITIONS:
            raise InvalidValueError(f"equation must be one of {sorted(CONDITIONS)}, got {equation!r}")
        self.equation, self.phi, self.variable = equation, ca.SX(phi), variable
        self.interval, self.gains = interval, dict(gains)

    def _run(self, certify, seed):
        t0 = time.perf_counter()
        cond = CONDITIONS[self.equation](self.phi, self.variable, self.interval, **self.gains)
        rechecked = all(b.rechecked for b in cond.bounds.values())
        if cond.holds and rechecked:
            ev = "certified"
        elif cond.holds is False:
            ev = "falsified"
        else:
            ev = "sampled"
        scope = Scope({self.variable.name(): tuple(float(t) for t in self.interval)},
                      {k: float(v) for k, v in self.gains.items()})
        return ClaimResult(self.name, f"gain condition ({self.equation})", cond.holds is not False,
                           ev, ev if ev != "sampled" else "undecided", cond.witness if
                           cond.holds is False else None, scope, cond.statement,
                           time.perf_counter() - t0)
