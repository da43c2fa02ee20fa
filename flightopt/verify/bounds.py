"""Certified bounds of scalar functions over an interval, and the thesis's gain conditions.

:func:`certified_max` encloses max_{x∈[a,b]} f(x) between a proved lower bound (a point value)
and a proved upper bound (interval branch and bound; the discarded boxes and the final bound are
re-checked in ball arithmetic). From it:

* κ = sup φ(x)/x (Assumption 4.1) by :func:`ratio_bound`; near 0 the quotient is replaced by
  φ′ (mean-value theorem, φ(0) = 0), so no division by an interval containing 0 occurs;
* max ψ′, min/max φ′ (Cor. 4.2) by differentiating with CasADi.

The gain conditions are checked against these enclosures. Keys of :data:`CONDITIONS` are the
printed equation number where the thesis numbers the condition, else the result it belongs to:

* ``"4.8"`` Thm. 4.1, (4.7)–(4.8): ψ′ > 0 and k > max ψ′.
* ``"thm4.2"`` Thm. 4.2, (4.14): k > 2 max ψ′ (inverse optimality).
* ``"cor4.1"`` Cor. 4.1 (unnumbered): k₂ > k₁ > max(0, κ), κ of (4.4).
* ``"4.17"`` Cor. 4.2, (4.17) (x₁-linearising virtual law ψ = φ + k₁x₁): k₁ > max(0, −min φ′)
  and k₂ > k₁ + max φ′.
* ``"4.24"`` Thm. 4.3, (4.24) with Assumption 4.3 (4.22): k₁ > −1, k₂ > 0, k₃ > k₂ if k₁ ≤ 0
  and k₃ > k₂(1 + k₁) if k₁ > 0; αφ(α) > 0 for α ≠ 0.
* ``"cor4.4"`` Cor. 4.4 (unnumbered): (4.24) for φ̃(α) = φ(x₀ + α), x₀ the zero crossing of φ
  (Assumption 4.4).
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..exceptions import InvalidValueError
from .ball import recheck
from .bnb import mean_value_upper
from .interval import evaluate_intervals
from .tape import tape_of


@dataclass(frozen=True)
class Bound:
    """Enclosure [lower, upper] of an extremum, with the point that attains ``lower``.

    Attributes
    ----------
    kind : str
        ``"max"`` or ``"min"``.
    lower, upper : float
        Proved bounds of the extremum.
    argument : float
        Where the best point value was found.
    n_boxes : int
    rechecked : bool
        Whether the ball-arithmetic re-check confirmed the bound.
    """

    kind: str
    lower: float
    upper: float
    argument: float
    n_boxes: int
    rechecked: bool


def certified_max(expr, var, interval, tol=1e-8, max_boxes=200_000, kind="max", recheck_ball=True):
    """Enclose max (or min, ``kind="min"``) of ``expr(var)`` over ``interval``.

    Parameters
    ----------
    expr : casadi.SX
        Scalar expression in the single symbol ``var``.
    var : casadi.SX
    interval : (float, float)
    tol : float
        Target width of the enclosure (absolute, plus relative to the value).
    """
    if kind not in ("max", "min"):
        raise InvalidValueError(f"kind must be 'max' or 'min', got {kind!r}")
    a, b = (float(t) for t in interval)
    if not a <= b:
        raise InvalidValueError(f"interval must have low <= high, got ({a}, {b})")
    h = ca.SX(expr) if kind == "max" else -ca.SX(expr)
    vt = tape_of(h, var)
    gt = tape_of([h, ca.gradient(h, var)], var)
    lo = np.array([[a]])
    hi = np.array([[b]])
    best, arg = -np.inf, a
    n_boxes = 0
    discarded_lo, discarded_hi = [], []
    while True:
        n_boxes += lo.shape[0]
        upper, _, centre_lo, _ = mean_value_upper(gt, vt, lo, hi)
        i = int(np.argmax(centre_lo))
        if centre_lo[i] > best:
            best, arg = float(centre_lo[i]), float(0.5 * (lo[i, 0] + hi[i, 0]))
        # point values at the endpoints too (extrema often sit there)
        for end in (lo[:, 0], hi[:, 0]):
            e_lo, _, _ = evaluate_intervals(vt, end[:, None], end[:, None])
            j = int(np.argmax(e_lo[:, 0]))
            if e_lo[j, 0] > best:
                best, arg = float(e_lo[j, 0]), float(end[j])
        keep = upper >= best
        discarded_lo.append(lo[~keep])
        discarded_hi.append(hi[~keep])
        lo, hi, upper = lo[keep], hi[keep], upper[keep]
        top = float(np.max(upper)) if upper.size else best
        if top - best <= tol * (1 + abs(best)) or n_boxes > max_boxes:
            break
        mid = 0.5 * (lo + hi)
        lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
    top = max(top, best)
    ok = True
    if recheck_ball:
        # prove h − top' < 0 on every box in ball arithmetic; arb stores radii with 30 bits, so
        # top' = top + 1e-8 (1 + |top|) leaves room for that rounding on wide boxes
        c = ca.SX.sym("c")
        top_b = top + 1e-8 * (1 + abs(top))
        vt_c = tape_of(h - c, ca.vertcat(var, c))
        gt_c = tape_of([h - c, ca.gradient(h - c, ca.vertcat(var, c))], ca.vertcat(var, c))
        boxes_lo = np.concatenate(discarded_lo + [lo])
        boxes_hi = np.concatenate(discarded_hi + [hi])
        col = np.full((boxes_lo.shape[0], 1), top_b)
        failed, _ = recheck(vt_c, gt_c, np.hstack([boxes_lo, col]), np.hstack([boxes_hi, col]))
        ok = failed == 0
        top = top_b
    if kind == "max":
        return Bound("max", best, top, arg, n_boxes, ok)
    return Bound("min", -top, -best, arg, n_boxes, ok)


def ratio_bound(phi, var, interval, kind="max", delta=1e-3, **kw):
    """Enclose sup (or inf) of φ(x)/x over ``interval`` \\ {0}, e.g. κ of Assumption 4.1.

    Near 0 (|x| <= delta) the quotient equals φ′(ξ) for some ξ between 0 and x (mean-value
    theorem, requires φ(0) = 0, checked exactly), so φ′ is bounded there instead.
    """
    a, b = (float(t) for t in interval)
    phi = ca.SX(phi)
    z_lo, z_hi, _ = evaluate_intervals(tape_of(phi, var), np.zeros((1, 1)), np.zeros((1, 1)))
    if not (z_lo[0, 0] == 0 and z_hi[0, 0] == 0):
        raise InvalidValueError("ratio_bound needs φ(0) = 0 exactly")
    pieces = []
    if a < -delta:
        pieces.append(certified_max(phi / var, var, (a, -delta), kind=kind, **kw))
    if b > delta:
        pieces.append(certified_max(phi / var, var, (delta, b), kind=kind, **kw))
    if a <= delta and b >= -delta:
        pieces.append(certified_max(ca.jacobian(phi, var), var, (max(a, -delta), min(b, delta)),
                                    kind=kind, **kw))
    pick = max if kind == "max" else min
    best = pick(pieces, key=lambda p: p.lower if kind == "max" else p.upper)
    if kind == "max":
        return Bound("max", max(p.lower for p in pieces), max(p.upper for p in pieces),
                     best.argument, sum(p.n_boxes for p in pieces),
                     all(p.rechecked for p in pieces))
    return Bound("min", min(p.lower for p in pieces), min(p.upper for p in pieces), best.argument,
                 sum(p.n_boxes for p in pieces), all(p.rechecked for p in pieces))


@dataclass(frozen=True)
class GainCondition:
    """A gain condition checked against certified bounds.

    Attributes
    ----------
    equation : str
    holds : bool or None
        True if proved, False if violated even by the most favourable end of the
        enclosures, None if the enclosures are too wide to decide.
    statement : str
        The inequalities with the numbers filled in.
    bounds : dict
        Name -> Bound used.
    witness : dict or None
        For a violation: where the bound is attained.
    """

    equation: str
    holds: bool | None
    statement: str
    bounds: dict
    witness: dict | None = None


def _decide(proved, refuted):
    return True if proved else (False if refuted else None)


def condition_4_8(psi, var, interval, k):
    """Thm. 4.1, (4.8): k > max ψ′ over the interval (and ψ′ > 0 there)."""
    dpsi = ca.jacobian(ca.SX(psi), var)
    mx = certified_max(dpsi, var, interval, kind="max")
    mn = certified_max(dpsi, var, interval, kind="min")
    holds = _decide(k > mx.upper and mn.lower > 0, k <= mx.lower or mn.upper <= 0)
    return GainCondition("4.8", holds, f"k = {k:g} > max ψ′ ∈ [{mx.lower:.6g}, {mx.upper:.6g}], "
                         f"min ψ′ ∈ [{mn.lower:.6g}, {mn.upper:.6g}] > 0",
                         {"max_dpsi": mx, "min_dpsi": mn},
                         None if holds else {"x": mx.argument, "dpsi(x)": mx.lower, "k": k})


def condition_cor4_1(phi, var, interval, k1, k2):
    """Cor. 4.1: k₂ > k₁ > max(0, κ), κ = sup φ(x)/x (Assumption 4.1, (4.4))."""
    kappa = ratio_bound(phi, var, interval, kind="max")
    holds = _decide(k2 > k1 > max(0.0, kappa.upper), not (k2 > k1 > max(0.0, kappa.lower)))
    return GainCondition("cor4.1", holds, f"k₂ = {k2:g} > k₁ = {k1:g} > max(0, κ), κ ∈ "
                         f"[{kappa.lower:.6g}, {kappa.upper:.6g}]", {"kappa": kappa},
                         None if holds else {"x": kappa.argument, "phi(x)/x": kappa.lower})


def condition_4_17(phi, var, interval, k1, k2):
    """Cor. 4.2, (4.17): k₁ > max(0, −min φ′) and k₂ > k₁ + max φ′."""
    dphi = ca.jacobian(ca.SX(phi), var)
    mx = certified_max(dphi, var, interval, kind="max")
    mn = certified_max(dphi, var, interval, kind="min")
    proved = k1 > max(0.0, -mn.lower) and k2 > k1 + mx.upper
    refuted = not (k1 > max(0.0, -mn.upper) and k2 > k1 + mx.lower)
    holds = _decide(proved, refuted)
    return GainCondition("4.17", holds,
                         f"k₁ = {k1:g} > max(0, −min φ′), min φ′ ∈ [{mn.lower:.6g}, "
                         f"{mn.upper:.6g}]; k₂ = {k2:g} > k₁ + max φ′, max φ′ ∈ "
                         f"[{mx.lower:.6g}, {mx.upper:.6g}]", {"min_dphi": mn, "max_dphi": mx},
                         None if holds is not False else {"k1": k1, "k2": k2,
                                                          "min_dphi": mn.upper,
                                                          "max_dphi": mx.lower})


def k3_bound_4_24(k1, k2):
    """The lower bound on k₃ in (4.24): k₂ if k₁ ≤ 0, k₂(1 + k₁) if k₁ > 0."""
    return k2 if k1 <= 0 else k2 * (1 + k1)


def gains_4_24(k1, k2, k3):
    """Whether (k₁, k₂, k₃) satisfy (4.24): k₁ > −1, k₂ > 0, k₃ > :func:`k3_bound_4_24`."""
    return k1 > -1 and k2 > 0 and k3 > k3_bound_4_24(k1, k2)


def condition_4_24(phi, var, interval, k1, k2, k3, equation="4.24"):
    """Thm. 4.3, (4.24) and Assumption 4.3: k₁ > −1, k₂ > 0, k₃ > k₂ (k₁ ≤ 0) or
    k₃ > k₂(1 + k₁) (k₁ > 0), and αφ(α) > 0 for α ≠ 0 (4.22)."""
    sector = ratio_bound(phi, var, interval, kind="min")
    gains = gains_4_24(k1, k2, k3)
    holds = _decide(gains and sector.lower > 0, (not gains) or sector.upper <= 0)
    if holds:
        witness = None
    elif not gains:
        witness = {"k1": k1, "k2": k2, "k3": k3, "k3 bound": k3_bound_4_24(k1, k2)}
    else:
        witness = {"alpha": sector.argument, "phi(alpha)/alpha": sector.upper}
    return GainCondition(equation, holds, f"k = ({k1:g}, {k2:g}, {k3:g}): k₁ > −1, k₂ > 0, k₃ > "
                         f"{k3_bound_4_24(k1, k2):g}; inf φ(α)/α ∈ [{sector.lower:.6g}, "
                         f"{sector.upper:.6g}] > 0", {"sector": sector}, witness)


def condition_cor4_4(phi, var, interval, x0, k1, k2, k3):
    """Cor. 4.4: (4.24) for φ̃(α) = φ(x₀ + α), where φ(x₀) = 0 (Assumption 4.4)."""
    shifted = ca.substitute(ca.SX(phi), var, var + x0)
    return condition_4_24(shifted, var, (interval[0] - x0, interval[1] - x0), k1, k2, k3,
                          equation="cor4.4")


def condition_thm_4_2(psi, var, interval, k):
    """Thm. 4.2, (4.14): the law u = −k(x₂ + ψ(x₁)) is inverse optimal if k > 2 max ψ′."""
    mx = certified_max(ca.jacobian(ca.SX(psi), var), var, interval, kind="max")
    holds = _decide(k > 2 * mx.upper, k <= 2 * mx.lower)
    return GainCondition("Thm. 4.2", holds, f"k = {k:g} > 2 max ψ′, max ψ′ ∈ [{mx.lower:.6g}, "
                         f"{mx.upper:.6g}]", {"max_dpsi": mx}, None if holds else
                         {"x": mx.argument, "2 dpsi(x)": 2 * mx.lower, "k": k})


CONDITIONS = {"thm4.2": condition_thm_4_2, "4.8": condition_4_8, "cor4.1": condition_cor4_1,
              "4.17": condition_4_17, "4.24": condition_4_24, "cor4.4": condition_cor4_4}
