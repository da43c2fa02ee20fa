"""Thesis ch. 11: the flight control system's gains from handling qualities (§11.2.1).

The closed-loop scenarios of §11.4 are ``flightopt simulate NAME`` (:mod:`flightopt.fcs.scenarios`);
Table 9.1 is in :mod:`.ch9`.
"""

from . import item

__all__ = ["ch11_gains"]

DESIGN_POINT = (0.5, 1000.0)
"""Mach number and altitude [m] of the design point (§11.4.1)."""


@item("ch11-gains", "Gains k_p, k_q, k_alpha, k_r, k_beta tuned from the handling-quality targets "
      "of §11.4.1 at M0.5/1000 m, with the model slopes a = f'_alpha(alpha_ref), b = f'_beta(0)")
def ch11_gains():
    from ..fcs import THESIS_TARGETS, model_slopes, tune  # noqa: PLC0415 - the FCS sits above

    mach, altitude = DESIGN_POINT
    s = model_slopes(mach, altitude)
    g = tune(mach, altitude, THESIS_TARGETS)
    return {"flight_case": f"M{mach:g}_{altitude:g}m", "a": s.a, "b": s.b, "k_p": g.k_p,
            "k_q": g.k_q, "k_r": g.k_r, "k_alpha": g.k_alpha, "k_beta": g.k_beta}
