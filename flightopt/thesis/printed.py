"""The numbers the thesis prints for results flightopt recomputes, as cited data.

Each :class:`PrintedNumber` records where a number is printed, the text as printed (its precision
follows from it), the driver item and key that recompute it, and a status: ``"ok"`` (the
recomputed number must match at the printed precision), ``"slip"`` (the printed number is a
mistake of the thesis) or ``"irreproducible"`` (no reading of the text reproduces it); the last
two carry their reason and are listed in ``docs/thesis-errata.md``. Tests pin every recomputed
number against this table; drivers never read it (they only compute).

Keys are ``.``-separated paths into the driver's JSON output, with an integer component for a
list or matrix index (``"S.3.0"`` is S[3, 0]); ``"case1.SLS.mean_iter"`` is a cell of the
``table8`` item; :func:`flightopt.report.build.recomputed` resolves them. Numbers that
flightopt does not recompute (computation times, the ADMIRE flight control system's row of
Table 9.1) are not here; §11.2.1's gains, design inputs of the flight control system, are, for
its tests.
"""

from dataclasses import dataclass, field
from decimal import Decimal
from fractions import Fraction

__all__ = ["PrintedNumber", "PRINTED", "ZERO_TOL", "printed", "lookup"]

#: Tolerance for a printed 0 (an exactly attained demand): machine-precision zero.
ZERO_TOL = 1e-12


@dataclass(frozen=True)
class PrintedNumber:
    """One printed number.

    Attributes
    ----------
    item : str
        The ``flightopt reproduce`` item (or a planned one) that recomputes it.
    key : str
        Path of the value in the item's output.
    text : str
        The number as printed ("6.14e-4", "2.5", "0", or an exact fraction "1/3").
    location : str
        Where in the thesis.
    status : str
        ``"ok"``, ``"slip"`` or ``"irreproducible"``.
    reason : str
        Why, for a slip or an irreproducible number.
    value : float
        The printed value (from ``text``).
    """

    item: str
    key: str
    text: str
    location: str
    status: str = "ok"
    reason: str = ""
    value: float = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "value", float(Fraction(self.text)))

    @property
    def tolerance(self):
        """Half a unit in the last printed digit (:data:`ZERO_TOL` for a printed 0 or an exact
        fraction)."""
        if "/" in self.text:
            return ZERO_TOL
        d = Decimal(self.text)
        if d == 0:
            return ZERO_TOL
        return float(Decimal(5).scaleb(d.as_tuple().exponent - 1))

    def matches(self, value):
        """Whether ``value`` rounds to the printed number."""
        return abs(float(value) - self.value) <= self.tolerance * (1 + 1e-9)


def _table8():
    cols = ("mean_err", "max_err", "mean_sat", "mean_iter")
    rows = {  # Tables 8.2-8.4: mean error, max error, mean saturation, mean iterations
        "case1": {"SLS": ("0", "0", "1.8", "2.5"), "MLS": ("0", "0", "1.8", "2.5"),
                  "WLS": ("6.14e-4", "1.08e-3", "1.7", "1.4"),
                  "WLS2": ("7.54e-4", "7.53e-3", "1.7", "1.4"),
                  "CGI": ("0", "0", "2.0", "2.4"), "FXP": ("1.38e-2", "2.74e-2", "1.6", "50.0"),
                  "QP": ("0", "0", "1.8", None)},
        "case2": {"SLS": ("0", "0", "2.9", "2.9"), "MLS": ("0", "0", "2.9", "2.8"),
                  "WLS": ("5.38e-5", "3.31e-4", "2.9", "1.8"),
                  "WLS2": ("1.24e-3", "2.13e-2", "3.2", "1.6"),
                  "CGI": ("1.11e-2", "9.03e-2", "4.3", "3.0"),
                  "FXP": ("2.68e-2", "6.10e-2", "2.5", "50.0"), "QP": ("0", "0", "2.8", None)},
        "case3": {"SLS": ("4.51e-3", "1.25e-2", "6.1", "2.5"),
                  "MLS": ("4.51e-3", "1.25e-2", "6.1", "2.5"),
                  "WLS": ("3.09e-3", "1.15e-2", "5.4", "2.5"),
                  "WLS2": ("1.24e-3", "2.13e-2", "3.2", "1.6"),
                  "CGI": ("3.00e-2", "1.09e-1", "7.6", "2.6"),
                  "FXP": ("1.35e-2", "2.43e-2", "3.1", "50.0")},
    }
    where = {"case1": "Table 8.2", "case2": "Table 8.3", "case3": "Table 8.4"}
    fxp = ("no reading of §7.4.3 reproduces FXP's columns: with gamma of (8.5), gamma0 = 100 "
           "(§8.5.1) the mean errors are 9.9e-3 / 1.0e-2 / 1.15e-2 and saturations 1.15 / 1.19 "
           "/ 2.25; a fixed gamma = 1e3 (QCAT's default) comes closest (mean errors 1.28e-2 / "
           "2.57e-2 / 1.34e-2, with the case-2 degradation) but not in max error or saturation; "
           "cold starts, other step lengths, gamma in [10, 2000] and tolerant saturation counts "
           "do not either "
           "(docs/thesis-errata.md)")
    copy = ("slip", "Table 8.4's WLS2 row repeats Table 8.3's WLS2 row (its mean iterations, "
                    "1.6, happen to round like case 3's 1.65)")
    special = {("case3", "WLS2", col): copy for col in ("mean_err", "max_err", "mean_sat")}
    special[("case2", "QP", "mean_sat")] = ("irreproducible", "the QP row has SLS's solutions and "
                                            "counts 2.87 (printed 2.9 for SLS, MLS); LSQLIN's "
                                            "answers most likely stopped near, not at, a bound")
    for col in ("mean_err", "max_err", "mean_sat"):
        for case in ("case1", "case2", "case3"):
            special[(case, "FXP", col)] = ("irreproducible", fxp)
    out = []
    for case, table in rows.items():
        for label, texts in table.items():
            for col, text in zip(cols, texts, strict=True):
                if text is None:
                    continue
                status, reason = special.get((case, label, col), ("ok", ""))
                out.append(PrintedNumber("table8", f"{case}.{label}.{col}", text,
                                         f"{where[case]}, {label}, {col}", status, reason))
    return out


def _matrix(item, name, rows, location, scale="1", slips=None):
    slips = slips or {}
    out = []
    for i, row in enumerate(rows):
        for j, text in enumerate(row.split()):
            t = str(Decimal(text) * Decimal(scale)) if scale != "1" else text
            status, reason = slips.get((i, j), ("ok", ""))
            out.append(PrintedNumber(item, f"{name}.{i}.{j}", t, f"{location}, {name}[{i + 1}, "
                                     f"{j + 1}]", status, reason))
    return out


_S = ("0 0 0", "0 0 0", "-5.4 -1.6 -0.4", "-4.6 -2.6 -2.4", "4.6 -2.6 2.4", "5.4 -1.6 0.4",
      "3.0 0 -10.1")
_F = ("5.5 -1.4 2.9 3.4 4.3 1.8 -5.0", "-1.4 5.5 1.8 4.3 3.4 2.9 5.0",
      "0.7 0.4 6.4 -3.4 1.3 1.9 0.7", "0.9 1.1 -3.4 5.5 0.7 1.3 -0.8",
      "1.1 0.9 1.3 0.7 5.5 -3.4 0.8", "0.4 0.7 1.9 1.3 -3.4 6.4 -0.7",
      "-1.3 1.3 0.7 -0.8 0.8 -0.7 2.2")
_G = ("1.7 2.8 -5.3", "-1.7 2.8 5.4", "-5.3 -0.8 -0.6", "-4.7 -1.3 -2.2", "4.7 -1.3 2.2",
      "5.3 -0.8 0.6", "2.4 0 -8.2")
_ADMIRE_DATA = ("S, F and G_tot are computed here from the printed two-digit B at Mach 0.5, "
                "1000 m (the thesis used the unrounded B of ADMIRE 3.4h) and differ in the last "
                "printed digit; a random search over B within its printed rounding found none "
                "that reproduces every entry (best: 9 of 91 off)")


_B_M05 = ("0.5 -0.5 -4.9 -4.3 4.3 4.9 2.4", "8.8 8.8 -8.4 -13.8 -13.8 -8.4 0",
          "-1.7 1.7 -0.5 -2.2 2.2 0.5 -8.8")
_ELEVONS = ("ADMIRE's tables are piecewise linear with a slope break at 0 deg for the elevons, "
            "so their columns depend on the difference step: flightopt's central +-1 deg "
            "differences (ADMIRE 4.1 data) differ from the printed elevon entries by up to "
            "0.17e-2 (roll, yaw) and 0.9e-2 (pitch) per rad; the printed ones are closer to a "
            "forward 5 deg secant of ADMIRE 3.4h")


def _b_m05():
    off = ("irreproducible", _ELEVONS)
    slips = {(i, j): off for i in range(3) for j in (2, 3, 4, 5) if (i, j) not in
             ((0, 2), (0, 5))}
    return _matrix("admire-checks", "B_M05_h1000", _B_M05, "§9.3, B at Mach 0.5, 1000 m", "0.01",
                   slips=slips)


_TABLE9_1 = ("C_D at t = 0.9 s comes from flightopt's ch. 11 FCS on the ADMIRE 4.1 aerodata (the "
             "thesis flew ADMIRE 3.4h): 0.7-1.1 % below the printed values (0.014375 / 0.014365 / "
             "0.014700); the printed 2 % drag increase of min ||u|| is 2.3 % here")


def _ch9():
    off = ("irreproducible", _ADMIRE_DATA)
    out = _matrix("ch9", "S", _S, "§9.3, (9.9)", slips={(3, 0): off, (4, 0): off, (6, 0): off})
    out += _matrix("ch9", "F", _F, "§9.3", "0.1",
                   slips={(0, 1): off, (1, 0): off, (0, 6): off, (1, 6): off, (2, 1): off,
                          (5, 0): off, (2, 2): off, (5, 5): off, (6, 6): off})
    out += _matrix("ch9", "G_tot", _G, "§9.3", slips={(0, 2): off, (6, 0): off, (6, 2): off})
    eig = ("0", "0", "0", "0.88", "0.91", "0.96", "0.96")
    out += [PrintedNumber("ch9", f"eig_F.{i}", t, "§9.3, λ(F) (real, in ascending order)")
            for i, t in enumerate(eig)]
    out.append(PrintedNumber("ch9", "eig_F_count", "8", "§9.3, λ(F)", "slip",
                             "λ(F) lists eight values (four zeros) for the 7 x 7 F: seven "
                             "values, three zeros"))
    return out


PRINTED = tuple([
    *_table8(),
    # Examples 7.1-7.6 (B = [2 1])
    PrintedNumber("examples7", "ex7_1.0", "1", "Ex. 7.1, the unique solution for v = 3"),
    PrintedNumber("examples7", "ex7_1.1", "-1", "Ex. 7.1, the unique solution for v = 3",
                  "slip", "2u₁ + u₂ = 3 in the box [-1, 1]² has the one solution u = (1, 1): "
                  "(1, -1) gives v = 1 (Ex. 7.3 has u* = (1, 1))"),
    PrintedNumber("examples7", "direct.0", "1/3", "Ex. 7.3, u = u*/3"),
    PrintedNumber("examples7", "direct.1", "1/3", "Ex. 7.3, u = u*/3"),
    PrintedNumber("examples7", "l1.0", "0.5", "Ex. 7.2, l1 solution"),
    PrintedNumber("examples7", "l1.1", "0", "Ex. 7.2, l1 solution"),
    PrintedNumber("examples7", "l2.0", "0.4", "Ex. 7.2, l2 solution"),
    PrintedNumber("examples7", "l2.1", "0.2", "Ex. 7.2, l2 solution"),
    PrintedNumber("examples7", "daisy.0", "0.5", "Ex. 7.4"),
    PrintedNumber("examples7", "daisy.1", "0", "Ex. 7.4"),
    PrintedNumber("examples7", "cgi_7_5.0", "1", "Ex. 7.5, (7.29)"),
    PrintedNumber("examples7", "cgi_7_5.1", "1.5", "Ex. 7.5, (7.29)"),
    PrintedNumber("examples7", "cgi_7_6.0", "1", "Ex. 7.6"),
    PrintedNumber("examples7", "cgi_7_6.1", "1", "Ex. 7.6"),
    # Example 8.1 (SLS iterates)
    PrintedNumber("ex8.1", "iterates.1.0", "0.84", "Ex. 8.1, u¹ = u_Ω", "slip",
                  "the minimum-norm step from u⁰ = (0.7, 1.7) to Bu = 3.5 gives (0.86, 1.78)"),
    PrintedNumber("ex8.1", "iterates.1.1", "1.82", "Ex. 8.1, u¹ = u_Ω", "slip",
                  "the minimum-norm step from u⁰ = (0.7, 1.7) to Bu = 3.5 gives (0.86, 1.78)"),
    PrintedNumber("ex8.1", "iterates.2.0", "1", "Ex. 8.1, u²"),
    PrintedNumber("ex8.1", "iterates.2.1", "1.5", "Ex. 8.1, u²"),
    PrintedNumber("ex8.1", "u.0", "1", "Ex. 8.1, u = u³"),
    PrintedNumber("ex8.1", "u.1", "1.5", "Ex. 8.1, u = u³"),
    PrintedNumber("ex8.1", "multipliers.0", "2", "Ex. 8.1, λ"),
    # §5.4: the simultaneous run's worst sideslip (the roll-rate command, not printed, is
    # calibrated to it, so this pins the calibration, not an independent check)
    PrintedNumber("rigid-body", "simultaneous.beta_min", "-5", "§5.4, worst sideslip of the "
                  "simultaneous run (calibrated roll-rate command)"),
    # §6.4.1: "(6.18) forces the upper tank to maintain its nominal level x1 = 4"
    PrintedNumber("water-tanks", "adaptive.x1_final", "4", "§6.4.1, adaptive backstepping"),
    # §6.4.2 maglev: the LQ design; the stand-in's second-ball force share is fitted to the
    # text's "theta-hat only increases by about 5"
    PrintedNumber("maglev", "K_P", "14", "§6.4.2"),
    PrintedNumber("maglev", "K_D", "100", "§6.4.2"),
    PrintedNumber("maglev", "theta_hat_rise_second_ball", "5", "§6.4.2, Fig. 6.6 (fitted: the "
                  "stand-in's force share on the second ball)"),
    # §10.4: the trim at Mach 0.22, 3000 m (x0, delta0 of the linearisation)
    PrintedNumber("admire-checks", "trim_M022_h3000.alpha_deg", "12.7", "§10.4, x0 (alpha, deg)"),
    PrintedNumber("admire-checks", "trim_M022_h3000.elevon_deg", "5.4", "§10.4, delta0 "
                  "(elevons, deg)"),
    # §9.3
    *_b_m05(),
    *_ch9(),
    # §10.4: design 3's modes
    PrintedNumber("ch10", "design3.zeta_sp", "0.98", "§10.4"),
    PrintedNumber("ch10", "design3.omega_sp", "1.84", "§10.4"),
    PrintedNumber("ch10", "design3.zeta_dr", "0.58", "§10.4"),
    PrintedNumber("ch10", "design3.omega_dr", "1.72", "§10.4"),
    PrintedNumber("ch10", "design3.tau_roll", "0.42", "§10.4"),
    # Table 9.1 (flown with flightopt's flight control system, issue 16; the ADMIRE FCS row,
    # 0.01453, is not recomputed)
    PrintedNumber("table9.1", "dynamic", "0.01452", "Table 9.1, δ_c for high freq.",
                  "irreproducible", _TABLE9_1),
    PrintedNumber("table9.1", "static", "0.01452", "Table 9.1, δ_c = 0", "irreproducible",
                  _TABLE9_1),
    PrintedNumber("table9.1", "min_norm", "0.01481", "Table 9.1, min ||u||", "irreproducible",
                  _TABLE9_1),
    # §11.2.1's gains: design inputs of the flight control system, for its tests
    PrintedNumber("ch11-gains", "k_p", "2.5", "§11.2.1"),
    PrintedNumber("ch11-gains", "k_q", "5.7", "§11.2.1"),
    PrintedNumber("ch11-gains", "k_r", "3.9", "§11.2.1 (k_r = 3.9 < 2k_β = 4.0 violates the "
                  "sideslip condition after (4.46); see docs/thesis-errata.md)"),
    PrintedNumber("ch11-gains", "k_alpha", "1.3", "§11.2.1"),
    PrintedNumber("ch11-gains", "k_beta", "2.0", "§11.2.1"),
])


def printed(item=None):
    """The printed numbers of ``item`` (all of them when None)."""
    return tuple(p for p in PRINTED if item is None or p.item == item)


def lookup(item, key):
    """The :class:`PrintedNumber` of ``item`` at ``key``; ``KeyError`` if none."""
    for p in PRINTED:
        if p.item == item and p.key == key:
            return p
    raise KeyError(f"no printed number for {item!r} / {key!r}")
