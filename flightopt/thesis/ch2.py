"""Thesis ch. 2 (and §9.3's B, §13 of the ADMIRE specification): the ADMIRE aircraft model."""

import numpy as np

from ..aircraft.admire import coefficients_at, lift_drag
from ..aircraft.effectiveness import control_effectiveness
from ..aircraft.trim import trim
from ..units import deg2rad, rad2deg
from . import item

TRIM_CONDITIONS = {"trim_M022_h3000": (0.22, 3000.0), "trim_M05_h1000": (0.5, 1000.0)}


def lift_curve_maximum(mach, altitude, cai):
    """(CL_max, α at CL_max [deg]) over α = 0...60° in 0.1° steps, clean aircraft, n_z = 1."""
    alpha_deg = np.arange(601) / 10.0
    alpha = deg2rad(alpha_deg)
    cl, _ = lift_drag(coefficients_at(mach, altitude, alpha, cai=cai), alpha)
    k = int(np.argmax(cl))
    return float(cl[k]), float(alpha_deg[k])


@item("admire-checks", "ADMIRE trims (M 0.22/3000 m, M 0.5/1000 m), CL_max, B at M 0.5/1000 m")
def admire_checks():
    """Level-flight trims (canards 0, elevons ganged, kg/s capture-air ratio), the maximum lift
    coefficient at M 0.22/3000 m with that trim's capture-air ratio, and the control
    effectiveness B (per rad, about the c.g., central ±1° differences at the M 0.5 trim)."""
    out = {}
    trims = {}
    for key, (mach, altitude) in TRIM_CONDITIONS.items():
        t = trim(mach, altitude)
        trims[key] = t
        out[key] = {
            "alpha_deg": rad2deg(t.alpha),
            "elevon_deg": rad2deg(t.pitch_deflection),
            "throttle": t.throttle,
        }
    cl_max, alpha_max = lift_curve_maximum(0.22, 3000.0, trims["trim_M022_h3000"].outputs["cai"])
    out["CL_max"] = cl_max
    out["alpha_CL_max_deg"] = alpha_max
    out["B_M05_h1000"] = control_effectiveness(trims["trim_M05_h1000"], step=deg2rad(1.0)).B
    return out
