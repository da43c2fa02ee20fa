"""The ADMIRE aircraft's data and aerodynamic coefficients (SPEC §1, §5, §8).

ADMIRE (FOI/Saab) is a small delta-canard fighter; the thesis evaluates its flight control and
control allocation on it (thesis §2.3, ch. 10–11). This module holds its geometry and mass data
and the public, vectorised entry point to the coefficient build-up of :mod:`.buildup`.

Surfaces, in ADMIRE's order (thesis B-matrix columns are the first seven):
``drc, dlc`` right/left canard, ``droe, drie, dlie, dloe`` right outer, right inner, left inner,
left outer elevon, ``dr`` rudder, ``dle`` leading-edge flap. Canards and elevons are positive
trailing edge down, the rudder trailing edge left, the flap leading edge down.
"""

from dataclasses import dataclass, field, fields, replace

import numpy as np

from .._validate import as_matrix
from ..exceptions import InvalidValueError
from ..units import rad2deg
from ._jit import jit
from .buildup import UNCERTAINTY_NAMES, buildup_kernel

__all__ = [
    "INPUT_NAMES", "OUTPUT_NAMES", "SURFACE_NAMES", "AeroUncertainty", "Parameters", "NOMINAL",
    "MASS_UNCERTAINTY_NAMES",
    "coefficients", "coefficients_at", "cg_moment_coefficients", "lift_drag",
]

INPUT_NAMES = (
    "mach", "h", "alpha", "beta", "drc", "dlc", "droe", "drie", "dlie", "dloe", "dr", "dle",
    "pc", "qc", "rc", "alphad", "betad", "qacorr", "cai", "nz", "qdot", "ldg",
)
"""Columns of the :func:`coefficients` input (angles in degrees, SPEC §1.1)."""

OUTPUT_NAMES = ("CT", "CN", "Cm", "CC", "Cl", "Cn")
"""Columns of the :func:`coefficients` output."""

SURFACE_NAMES = ("drc", "dlc", "droe", "drie", "dlie", "dloe", "dr", "dle")

MASS_UNCERTAINTY_NAMES = ("dmass", "dIxx", "dIyy", "dIzz", "dIxz", "dxcg", "dycg", "dzcg")
"""Mass, inertia and c.g. uncertainties of SPEC §4.7 accepted by :meth:`Parameters.perturbed`."""


@dataclass(frozen=True)
class AeroUncertainty:
    """ADMIRE's aerodynamic uncertainty terms (SPEC §4.7), all zero in nominal ADMIRE.

    Added to the moment coefficients about the aerodynamic reference point:

    * Cm += dCm_alpha·α + dCm_q·q̂c + dCm_dne·δe + dCm_dey·δey + dCm_dei·δei
      (``dCm_dne`` multiplies the symmetric elevon δe, as coded in ADMIRE);
    * Cl += dCl_beta·β + dCl_p·p̂c + dCl_r·r̂c + dCl_day·δay + dCl_dai·δai + dCl_dr·δr;
    * Cn += dCn_0 + dCn_beta·β + dCn_p·p̂c + dCn_r·r̂c + dCn_dna·δna + dCn_dr·δr;

    with the angles in rad (ADMIRE's degrees times κ) and the nondimensional rates of SPEC §1.1.
    """

    dCm_alpha: float = 0.0
    dCm_q: float = 0.0
    dCm_dne: float = 0.0
    dCm_dey: float = 0.0
    dCm_dei: float = 0.0
    dCl_beta: float = 0.0
    dCl_p: float = 0.0
    dCl_r: float = 0.0
    dCl_day: float = 0.0
    dCl_dai: float = 0.0
    dCl_dr: float = 0.0
    dCn_0: float = 0.0
    dCn_beta: float = 0.0
    dCn_p: float = 0.0
    dCn_r: float = 0.0
    dCn_dna: float = 0.0
    dCn_dr: float = 0.0

    def vector(self):
        """The terms as an array of shape (17,), in the order of ``buildup.UNCERTAINTY_NAMES``."""
        return np.array([getattr(self, name) for name in UNCERTAINTY_NAMES])


@dataclass(frozen=True)
class Parameters:
    """Mass, inertia and geometry of ADMIRE (SPEC §8; FOI report Table 2.1).

    Lengths in m, mass in kg, inertias in kg·m². The c.g. offsets are measured from the
    aerodynamic reference point (25 % mean aerodynamic chord); ``zcg = -0.15`` puts the c.g.
    0.15 m *above* it (z is down). ``x_pilot`` is the pilot station ahead of the c.g. used by
    the pilot load factor (thesis eq. (2.18)). ``aero_uncertainty`` holds the SPEC §4.7
    aerodynamic terms (zero by default); :meth:`perturbed` applies all §4.7 terms.
    ``efficiency`` is the plant-side control efficiency: the aerodynamics see efficiency·δ for
    the canards, elevons and rudder (1 by default; a controller's model keeps its own).
    """

    mass: float = 9100.0
    xcg: float = 0.0
    ycg: float = 0.0
    zcg: float = -0.15
    Ix: float = 21000.0
    Iy: float = 81000.0
    Iz: float = 101000.0
    Ixz: float = 2500.0
    S: float = 45.0
    cbar: float = 5.2
    b: float = 10.0
    zeng: float = -0.15
    yeng: float = 0.0
    nozzle_arm: float = 5.5
    x_pilot: float = 1.0
    aero_uncertainty: AeroUncertainty = field(default_factory=AeroUncertainty)
    efficiency: float = 1.0

    def perturbed(self, **terms):
        """These parameters with ADMIRE's uncertainty terms applied (SPEC §4.7).

        Parameters
        ----------
        **terms : float
            Relative mass and inertia changes ``dmass``, ``dIxx``, ``dIyy``, ``dIzz``, ``dIxz``
            (m·(1 + dmass), Ix·(1 + dIxx), ...), c.g. shifts ``dxcg``, ``dycg``, ``dzcg`` [m]
            (xcg + dxcg, ...), any field of :class:`AeroUncertainty` (replacing its value), and
            ``efficiency`` (replacing the control efficiency, in [0, 1]).

        Returns
        -------
        Parameters

        Raises
        ------
        InvalidValueError
            On an unknown term, a non-finite value, or a mass or inertia made non-positive.
        """
        aero_names = {f.name for f in fields(AeroUncertainty)}
        for name, value in terms.items():
            if name not in aero_names and name not in MASS_UNCERTAINTY_NAMES + ("efficiency",):
                raise InvalidValueError(
                    f"{name}: unknown uncertainty term (expected one of "
                    f"{MASS_UNCERTAINTY_NAMES + tuple(sorted(aero_names))})"
                )
            if not np.isfinite(value):
                raise InvalidValueError(f"{name} must be finite, got {value!r}")
        t = {name: float(terms.get(name, 0.0)) for name in MASS_UNCERTAINTY_NAMES}
        changed = dict(
            mass=self.mass * (1.0 + t["dmass"]), Ix=self.Ix * (1.0 + t["dIxx"]),
            Iy=self.Iy * (1.0 + t["dIyy"]), Iz=self.Iz * (1.0 + t["dIzz"]),
            Ixz=self.Ixz * (1.0 + t["dIxz"]), xcg=self.xcg + t["dxcg"],
            ycg=self.ycg + t["dycg"], zcg=self.zcg + t["dzcg"],
        )
        for name in ("mass", "Ix", "Iy", "Iz"):
            if not changed[name] > 0:
                raise InvalidValueError(f"the uncertainty terms make {name} = {changed[name]:.4g} <= 0")
        if "efficiency" in terms:
            if not 0.0 <= terms["efficiency"] <= 1.0:
                raise InvalidValueError(f"efficiency must lie in [0, 1], got {terms['efficiency']!r}")
            changed["efficiency"] = float(terms["efficiency"])
        aero = {name: float(v) for name, v in terms.items() if name in aero_names}
        return replace(self, aero_uncertainty=replace(self.aero_uncertainty, **aero), **changed)

    def vector(self):
        """The kernel parameter vector ``[m, xcg, ycg, zcg, Ix, Iy, Iz, Ixz]`` (SPEC §9.1)."""
        return np.array(
            [self.mass, self.xcg, self.ycg, self.zcg, self.Ix, self.Iy, self.Iz, self.Ixz]
        )

    def geometry(self):
        """The kernel geometry vector, shape (25,): ``[S, c̄, b, zeng, yeng, nozzle arm, x_pilot]``,
        the 17 aerodynamic uncertainty terms (:meth:`AeroUncertainty.vector`) and the control
        efficiency."""
        return np.concatenate([
            [self.S, self.cbar, self.b, self.zeng, self.yeng, self.nozzle_arm, self.x_pilot],
            self.aero_uncertainty.vector(), [self.efficiency],
        ])

    def inertia(self):
        """The inertia matrix about the c.g. in body axes, shape (3, 3)."""
        return np.array([[self.Ix, 0.0, -self.Ixz], [0.0, self.Iy, 0.0], [-self.Ixz, 0.0, self.Iz]])


NOMINAL = Parameters()


@jit
def _coefficients_rows(X):
    n = X.shape[0]
    res = np.empty((n, 6))
    parts = np.empty(15)
    no_cache = np.empty(0)
    for i in range(n):
        r = X[i]
        dei = (r[8] + r[7]) / 2.0
        dey = (r[9] + r[6]) / 2.0
        dai = (r[8] - r[7]) / 2.0
        day = (r[9] - r[6]) / 2.0
        dne = (r[5] + r[4]) / 2.0
        dna = (r[5] - r[4]) / 2.0
        buildup_kernel(r[0], r[1], r[2], r[3], dei, dey, dai, day, dne, dna, r[11], r[10],
                       r[12], r[13], r[14], r[17], r[18], r[21], parts, no_cache)
        adot, bdot, nz1, qdot = r[15], r[16], r[19] - 1.0, r[20]
        res[i, 0] = parts[0]
        res[i, 1] = parts[1] + parts[6] * adot + parts[7] * nz1 + parts[8] * qdot
        res[i, 2] = parts[2] + parts[9] * adot + parts[10] * nz1 + parts[11] * qdot
        res[i, 3] = parts[3] + parts[12] * bdot
        res[i, 4] = parts[4] + parts[13] * bdot
        res[i, 5] = parts[5] + parts[14] * bdot
    return res


def coefficients(inputs):
    """ADMIRE's six aerodynamic coefficients about the aerodynamic reference point.

    A literal implementation of the GAM/ADMIRE 4.1 build-up (SPEC §3–§4). Angles are in
    **degrees** here, as in ADMIRE's coefficient functions, so that the reference points can be
    matched to round-off; everything else in :mod:`flightopt.aircraft` is SI/radians.

    Parameters
    ----------
    inputs : array_like, shape (N, 22) or (22,)
        Rows in the order of :data:`INPUT_NAMES`: Mach, altitude [m], α, β, the eight surfaces
        drc, dlc, droe, drie, dlie, dloe, dr, dle [deg], nondimensional rates p·b/(2V),
        q·c̄/(2V), r·b/(2V), α̇·c̄/(2V), β̇·b/(2V), dynamic pressure ×1e-4 [Pa], capture-air ratio,
        normal load factor, pitch acceleration q̇ [rad/s²], landing gear (0 up, 1 down).
        Arguments beyond a table's range are clamped to its end (no extrapolation).

    Returns
    -------
    ndarray, shape (N, 6)
        CT (positive rearward), CN (positive up), Cm, CC (positive left), Cl, Cn, in the order of
        :data:`OUTPUT_NAMES`.

    Raises
    ------
    DimensionError
        If ``inputs`` does not have 22 columns.
    InvalidValueError
        On NaN/inf, a negative Mach number, dynamic pressure or capture-air ratio, or a landing
        gear value outside [0, 1].
    """
    X = as_matrix(inputs, "inputs", cols=len(INPUT_NAMES))
    for col, rule in ((0, "mach"), (17, "qacorr"), (18, "cai")):
        if np.any(X[:, col] < 0):
            raise InvalidValueError(f"inputs column {col} ({rule}) must be >= 0")
    if np.any((X[:, 21] < 0) | (X[:, 21] > 1)):
        raise InvalidValueError("inputs column 21 (ldg) must lie in [0, 1]")
    return _coefficients_rows(X)


def coefficients_at(mach, altitude, alpha, beta=0.0, *, surfaces=None, cai=1.0, nz=1.0,
                    ldg=0.0):
    """Static coefficients (rates and lagged terms zero) from SI inputs, vectorised.

    A convenience front end to :func:`coefficients` for lift curves and the like.

    Parameters
    ----------
    mach, altitude : array_like
        Mach number and altitude [m]; the dynamic pressure follows from ADMIRE's atmosphere.
    alpha, beta : array_like
        Angle of attack and sideslip [rad].
    surfaces : array_like, shape (8,) or (N, 8), optional
        drc, dlc, droe, drie, dlie, dloe, dr, dle [rad]; default all 0.
    cai, nz, ldg : array_like
        Capture-air ratio, normal load factor, landing gear.

    Returns
    -------
    ndarray, shape (N, 6)
        CT, CN, Cm, CC, Cl, Cn; N is the broadcast size of the arguments.
    """
    from .atmosphere import atmosphere

    surf = np.zeros((1, 8)) if surfaces is None else np.atleast_2d(np.asarray(surfaces, float))
    if surf.ndim != 2 or surf.shape[1] != 8:
        raise InvalidValueError(f"surfaces must have shape (8,) or (N, 8), got {surf.shape}")
    args = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)).ravel()
                                 for v in (mach, altitude, alpha, beta, cai, nz, ldg)),
                               np.zeros(surf.shape[0]))
    mach, altitude, alpha, beta, cai, nz, ldg = args[:7]
    n = mach.size
    rows = np.zeros((n, len(INPUT_NAMES)))
    rows[:, 0] = mach
    rows[:, 1] = altitude
    rows[:, 2] = rad2deg(alpha)
    rows[:, 3] = rad2deg(beta)
    rows[:, 4:12] = rad2deg(np.broadcast_to(surf, (n, 8)))
    rho, a = atmosphere(altitude)[2:]
    rows[:, 17] = 0.5 * rho * (mach * a) ** 2 * 1e-4
    rows[:, 18] = cai
    rows[:, 19] = nz
    rows[:, 21] = ldg
    return coefficients(rows)


def cg_moment_coefficients(coeffs, params=NOMINAL):
    """Moment coefficients about the c.g. without thrust (SPEC §5).

    Parameters
    ----------
    coeffs : array_like, shape (N, 6)
        CT, CN, Cm, CC, Cl, Cn about the aerodynamic reference point.
    params : Parameters
        Geometry and c.g. position.

    Returns
    -------
    ndarray, shape (N, 3)
        Cl_cg = Cl + (zcg/b)·CC − (ycg/b)·CN, Cm_cg = Cm + (xcg/c̄)·CN − (zcg/c̄)·CT,
        Cn_cg = Cn − (xcg/b)·CC + (ycg/b)·CT.
    """
    C = as_matrix(coeffs, "coeffs", cols=6)
    ct, cn, cm, cc, cl, cyaw = C.T
    p = params
    return np.column_stack([
        cl + (p.zcg / p.b) * cc - (p.ycg / p.b) * cn,
        cm + (p.xcg / p.cbar) * cn - (p.zcg / p.cbar) * ct,
        cyaw - (p.xcg / p.b) * cc + (p.ycg / p.b) * ct,
    ])


def lift_drag(coeffs, alpha):
    """Lift and drag coefficients CL = CN cos α − CT sin α, CD = CN sin α + CT cos α (SPEC §5).

    Parameters
    ----------
    coeffs : array_like, shape (N, 6)
        Output of :func:`coefficients`.
    alpha : array_like, shape (N,)
        Angle of attack [rad].

    Returns
    -------
    CL, CD : ndarray, shape (N,)
    """
    C = as_matrix(coeffs, "coeffs", cols=6)
    a = np.broadcast_to(np.asarray(alpha, dtype=float), (C.shape[0],))
    ct, cn = C[:, 0], C[:, 1]
    return cn * np.cos(a) - ct * np.sin(a), cn * np.sin(a) + ct * np.cos(a)
