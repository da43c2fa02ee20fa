"""Rigid-body equations of motion of ADMIRE (thesis Tables 2.1–2.2, eq. (2.6); SPEC §5, §9).

State vector ``x`` (12), SPEC §9.1 / :data:`STATE_NAMES`::

    x = [V_T (m/s), α, β (rad), p, q, r (rad/s, body axes), ψ, θ, φ (rad),
         x_e, y_e, z_e (m, flat earth, z down; altitude h = −z_e)]

Input vector ``u`` (16), :data:`INPUT_NAMES`::

    u = [drc, dlc, droe, drie, dlie, dloe, dr, dle (rad, surface *positions*), ldg (0/1),
         tss (throttle after the engine lag, 0...1), dty, dtz (nozzle, rad),
         u_wind, v_wind, w_wind (m/s, body axes), p_wind (rad/s)]

The aerodynamic coefficients depend on α̇, β̇, q̇ and n_z. ADMIRE feeds these back from the
previous derivative evaluation (SPEC §9.3). :func:`f` instead solves the implicit equations
``lagged = g(x, u, lagged)`` for the current-step values by fixed-point iteration (a deliberate
deviation that makes ``f`` a function of (x, u) alone; the loop gain is a few per cent, so a
handful of iterations converge to round-off). Pass ``lagged=`` to evaluate ADMIRE's formula with
given previous values instead; that reproduces ADMIRE's ``mdlDerivatives`` to round-off.
"""

import numpy as np

from .._validate import as_vector
from ..exceptions import InvalidValueError
from ..units import deg2rad, rad2deg
from ._jit import jit
from .admire import NOMINAL, Parameters
from .atmosphere import G, atmosphere_kernel
from .buildup import N_PARTS, N_UNCERTAINTY, buildup_kernel, uncertainty_kernel
from .engine import CAI_KG_PER_S, check_cai_model, engine_kernel, thrust_vector_kernel

__all__ = [
    "STATE_NAMES", "INPUT_NAMES", "OUTPUT_NAMES", "N_STATES", "N_INPUTS",
    "f", "outputs", "evaluate", "raw_evaluate", "check_envelope", "envelope_limits", "derivative_kernel",
    "envelope_kernel", "ENVELOPE_TABLE", "derivative_core", "N_WORK",
]

STATE_NAMES = ("V", "alpha", "beta", "p", "q", "r", "psi", "theta", "phi", "x_e", "y_e", "z_e")
INPUT_NAMES = (
    "drc", "dlc", "droe", "drie", "dlie", "dloe", "dr", "dle", "ldg", "tss", "dty", "dtz",
    "u_wind", "v_wind", "w_wind", "p_wind",
)
OUTPUT_NAMES = (
    "mach", "qbar", "nz", "ny", "CT", "CN", "Cm", "CC", "Cl", "Cn", "CL", "CD",
    "Tx", "Ty", "Tz", "cai", "alpha_dot", "beta_dot", "qdot", "gamma", "nz_pilot",
    "p_w", "q_w", "r_w", "X_total", "Z_total", "M_total", "h", "alpha_air", "beta_air",
)
"""Named outputs of :func:`outputs` (forces in N, moments in N·m, angles in rad).

``X_total``/``Z_total`` are the body-axis forces of aerodynamics, thrust and gravity, and
``M_total`` the pitching moment about the c.g. (ADMIRE's outputs); ``alpha_air``/``beta_air``
include the wind; ``p_w, q_w, r_w`` are the wind-axes angular rates of thesis Table 2.2;
``nz_pilot`` is the load factor at the pilot station, eq. (2.18)."""

N_STATES = len(STATE_NAMES)
N_INPUTS = len(INPUT_NAMES)
N_OUTPUTS = len(OUTPUT_NAMES)

_N_GEOMETRY = 7  # [S, c̄, b, zeng, yeng, nozzle arm, x_pilot]; the §4.7 terms follow
_R2D = 57.29577951  # ADMIRE's rad->deg constants (SPEC §1.2)
_R2D_HALF = 28.64788976


_N_K = 20  # entries of _constants
N_WORK = _N_K + N_PARTS + 4 + N_INPUTS
"""Length of the scratch array of :func:`derivative_core`."""


@jit
def _constants(x, prm):
    """Trigonometric functions of the state and the inertia constants C1...C9 (SPEC §9.4)."""
    k = np.empty(_N_K)
    _constants_into(x, prm, k)
    return k


@jit(nrt=False)
def _constants_into(x, prm, k):
    """:func:`_constants` into ``k`` (20)."""
    k[0], k[1] = np.cos(x[1]), np.sin(x[1])
    k[2], k[3] = np.cos(x[2]), np.sin(x[2])
    k[4], k[5] = np.cos(x[7]), np.sin(x[7])
    k[6], k[7] = np.cos(x[8]), np.sin(x[8])
    k[8], k[9] = np.cos(x[6]), np.sin(x[6])
    k[10] = np.tan(x[7])
    ix, iy, iz, ixz = prm[4], prm[5], prm[6], prm[7]
    gam = ix * iz - ixz * ixz
    k[11] = ((iy - iz) * iz - ixz * ixz) / gam
    k[12] = (ix - iy + iz) * ixz / gam
    k[13] = iz / gam
    k[14] = ixz / gam
    k[15] = (iz - ix) / iy
    k[16] = ixz / iy
    k[17] = 1.0 / iy
    k[18] = (ix * (ix - iy) + ixz * ixz) / gam
    k[19] = ix / gam


@jit(nrt=False)
def _rigid_body(x, prm, geo, k, parts, qbar, thr, adc_scale, bdc_scale, lag, dx):
    """Forces, moments and state derivative for given lagged values; returns the new lag.

    ``lag = [nz, α̇, β̇, q̇]``; the aerodynamic coefficients are ``parts`` (base values and
    lagged-term sensitivities, see :mod:`.buildup`) completed with ``lag``; ``k`` is
    :func:`_constants`.
    """
    vt, p, q, r = x[0], x[3], x[4], x[5]
    m, xcg, ycg, zcg = prm[0], prm[1], prm[2], prm[3]
    s, cbar, b, zeng, yeng, arm = geo[0], geo[1], geo[2], geo[3], geo[4], geo[5]
    adc = lag[1] * adc_scale
    bdc = lag[2] * bdc_scale
    nz1 = lag[0] - 1.0
    ct = parts[0]
    cn = parts[1] + parts[6] * adc + parts[7] * nz1 + parts[8] * lag[3]
    cm = parts[2] + parts[9] * adc + parts[10] * nz1 + parts[11] * lag[3]
    cc = parts[3] + parts[12] * bdc
    cl = parts[4] + parts[13] * bdc
    cyaw = parts[5] + parts[14] * bdc
    qs = qbar * s
    fx = -qs * ct
    fy = -qs * cc
    fz = -qs * cn
    tx, ty, tz = thr[0], thr[1], thr[2]
    mx = qs * b * cl - zcg * fy + ycg * fz
    my = qs * cbar * cm - xcg * fz + zcg * fx + zeng * tx + arm * tz
    mz = qs * b * cyaw + xcg * fy - ycg * fx - yeng * tx - arm * ty
    ca, sa, cb, sb = k[0], k[1], k[2], k[3]
    cth, sth, cph, sph, cps, sps = k[4], k[5], k[6], k[7], k[8], k[9]
    ub = vt * ca * cb
    vb = vt * sb
    wb = vt * sa * cb
    udot = r * vb - q * wb - G * sth + (fx + tx) / m
    vdot = -r * ub + p * wb + G * sph * cth + (fy + ty) / m
    wdot = q * ub - p * vb + G * cph * cth + (fz + tz) / m
    vtdot = (ub * udot + vb * vdot + wb * wdot) / vt
    adot = (ub * wdot - wb * udot) / (ub * ub + wb * wb)
    bdot = (vdot * vt - vb * vtdot) / (vt * vt * cb)
    pdot = (k[11] * r + k[12] * p) * q + k[13] * mx + k[14] * mz
    qdot = k[15] * p * r - k[16] * (p * p - r * r) + k[17] * my
    rdot = (k[18] * p - k[12] * r) * q + k[14] * mx + k[19] * mz
    dx[0] = vtdot
    dx[1] = adot
    dx[2] = bdot
    dx[3] = pdot
    dx[4] = qdot
    dx[5] = rdot
    dx[6] = (q * sph + r * cph) / cth
    dx[7] = q * cph - r * sph
    dx[8] = p + k[10] * (q * sph + r * cph)
    dx[9] = cth * cps * ub + (sph * sth * cps - cph * sps) * vb + (cph * sth * cps + sph * sps) * wb
    dx[10] = cth * sps * ub + (sph * sth * sps + cph * cps) * vb + (cph * sth * sps - sph * cps) * wb
    dx[11] = -sth * ub + sph * cth * vb + cph * cth * wb
    return (-fz / (m * G), adot, bdot, qdot, ct, cn, cm, cc, cl, cyaw, fx, fy, fz, my)


@jit
def derivative_kernel(x, u, prm, geo, lag_in, use_lag, cai_model, dx, y):
    """State derivative ``dx`` (12) and outputs ``y`` (:data:`OUTPUT_NAMES`) at (x, u).

    ``prm`` is ``Parameters.vector()``, ``geo`` = ``Parameters.geometry()``: [S, c̄, b, zeng, yeng,
    nozzle arm, x_pilot], optionally followed by the 17 uncertainty terms of SPEC §4.7
    (:data:`.buildup.UNCERTAINTY_NAMES`) and the plant-side control efficiency (scaling the
    seven canard, elevon and rudder deflections the aerodynamics see).
    With ``use_lag`` the lagged values ``lag_in = [nz, α̇, β̇, q̇]`` are used as given (ADMIRE);
    otherwise they are solved for. Returns the number of fixed-point iterations.
    """
    return derivative_core(x, u, prm, geo, lag_in, use_lag, cai_model, dx, y, np.empty(N_WORK))


@jit(nrt=False)
def derivative_core(x, u, prm, geo, lag_in, use_lag, cai_model, dx, y, work):
    """:func:`derivative_kernel` with its scratch given (``work``, :data:`N_WORK`): no array
    is created, for the simulation loop."""
    vt = x[0]
    k = work[:_N_K]
    _constants_into(x, prm, k)
    ca, sa, cb, sb = k[0], k[1], k[2], k[3]
    ub = vt * ca * cb
    vb = vt * sb
    wb = vt * sa * cb
    ud, vd, wd, pd = u[12], u[13], u[14], u[15]
    vnew = np.sqrt(vt * vt + ud * ud + vd * vd + wd * wd)
    al_air = np.arctan((wb + wd) / (ub + ud))  # atan, not atan2, as ADMIRE
    be_air = np.arcsin((vb + vd) / vnew)
    al_deg = al_air * _R2D
    be_deg = be_air * _R2D
    h = -x[11]
    rho, a = atmosphere_kernel(h)[2:]
    qbar = 0.5 * rho * vnew * vnew
    mach = vnew / a
    mach_x = (ub + ud) / a
    cbar, b = geo[1], geo[2]
    if vnew < 0.01:
        c2v = 260.0
        b2v = 500.0
    else:
        c2v = cbar / (2.0 * vnew)
        b2v = b / (2.0 * vnew)
    tss = u[9]
    thrust, air_flow, cai = engine_kernel(tss, h, mach_x, vt, cai_model)
    thr = thrust_vector_kernel(thrust, air_flow, ub, u[10], u[11])
    parts = work[_N_K:_N_K + N_PARTS]
    lag = work[_N_K + N_PARTS:_N_K + N_PARTS + 4]
    if geo.size > _N_GEOMETRY + N_UNCERTAINTY and geo[_N_GEOMETRY + N_UNCERTAINTY] != 1.0:
        scaled = work[_N_K + N_PARTS + 4:]  # plant-side control efficiency: the aerodynamics
        for i in range(N_INPUTS):          # see efficiency·δ
            scaled[i] = u[i] * geo[_N_GEOMETRY + N_UNCERTAINTY] if i < 7 else u[i]
        u = scaled
    dei = (u[4] + u[3]) * _R2D_HALF
    dey = (u[5] + u[2]) * _R2D_HALF
    dai = (u[4] - u[3]) * _R2D_HALF
    day = (u[5] - u[2]) * _R2D_HALF
    dna = (u[1] - u[0]) * _R2D_HALF
    dr = u[6] * _R2D
    pc = (x[3] + pd) * b2v
    qc = x[4] * c2v
    rc = x[5] * b2v
    buildup_kernel(mach, h, al_deg, be_deg, dei, dey, dai, day, (u[1] + u[0]) * _R2D_HALF, dna,
                   u[7] * _R2D, dr, pc, qc, rc, qbar * 1e-4, cai, u[8], parts, work[:0])
    if geo.size > _N_GEOMETRY:
        uncertainty_kernel(geo[_N_GEOMETRY:_N_GEOMETRY + N_UNCERTAINTY], al_deg, be_deg, dei, dey, dai, day, dna, dr,
                           pc, qc, rc, parts)
    iterations = 0
    if use_lag:
        for i in range(4):
            lag[i] = lag_in[i]
        res = _rigid_body(x, prm, geo, k, parts, qbar, thr, c2v, b2v, lag, dx)
    else:
        lag[0] = qbar * geo[0] * parts[1] / (prm[0] * G)
        lag[1] = 0.0
        lag[2] = 0.0
        lag[3] = 0.0
        for _ in range(100):
            res = _rigid_body(x, prm, geo, k, parts, qbar, thr, c2v, b2v, lag, dx)
            iterations += 1
            change = 0.0
            for i in range(4):
                change = max(change, abs(res[i] - lag[i]) / (1.0 + abs(lag[i])))
                lag[i] = res[i]
            if change < 1e-14:
                break
        res = _rigid_body(x, prm, geo, k, parts, qbar, thr, c2v, b2v, lag, dx)
    nz, adot, bdot, qdot, ct, cn, cm, cc, cl, cyaw, fx, fy, fz, my = res
    y[0] = mach
    y[1] = qbar
    y[2] = nz
    y[3] = -fy / (prm[0] * G)
    y[4] = ct
    y[5] = cn
    y[6] = cm
    y[7] = cc
    y[8] = cl
    y[9] = cyaw
    y[10] = cn * ca - ct * sa
    y[11] = cn * sa + ct * ca
    y[12] = thr[0]
    y[13] = thr[1]
    y[14] = thr[2]
    y[15] = cai
    y[16] = adot
    y[17] = bdot
    y[18] = qdot
    y[19] = np.arcsin(ca * cb * k[5] - (k[7] * sb + k[6] * sa * cb) * k[4])
    y[20] = nz + geo[6] * qdot / G
    p, q, r = x[3], x[4], x[5]
    y[21] = p * ca * cb + (q - adot) * sb + r * sa * cb
    y[22] = -p * ca * sb + (q - adot) * cb - r * sa * sb
    y[23] = -p * sa + r * ca + bdot
    y[24] = fx + thr[0] - prm[0] * G * k[5]
    y[25] = fz + thr[2] + prm[0] * G * k[4] * k[6]
    y[26] = my
    y[27] = h
    y[28] = al_air
    y[29] = be_air
    return iterations


ENVELOPE_TABLE = np.array([  # upper Mach bound of the band, α_min, α_max, β_max [rad]; §11
    [0.5, -30.0, 90.0, 30.0], [0.8, -10.0, 30.0, 15.0], [0.9, -10.0, 25.0, 15.0],
    [1.0, -10.0, 25.0, 10.0], [1.1, -10.0, 20.0, 10.0], [1.3, -10.0, 20.0, 7.5],
    [2.5, -5.0, 15.0, 7.5],
]) * np.array([1.0, deg2rad(1.0), deg2rad(1.0), deg2rad(1.0)])


@jit
def envelope_kernel(mach, alpha, beta, table):
    """True if (Mach, α, β) lies inside ADMIRE's envelope ``table`` (:data:`ENVELOPE_TABLE`)."""
    for i in range(table.shape[0]):
        if mach <= table[i, 0]:
            return table[i, 1] <= alpha <= table[i, 2] and abs(beta) <= table[i, 3]
    return False


def envelope_limits(mach):
    """(α_min, α_max, β_max) [rad] of ADMIRE's flight envelope at ``mach`` (SPEC §11).

    Raises
    ------
    InvalidValueError
        Above Mach 2.5, where ADMIRE defines no envelope.
    """
    for upper, amin, amax, bmax in ENVELOPE_TABLE:
        if mach <= upper:
            return float(amin), float(amax), float(bmax)
    raise InvalidValueError(f"mach {mach:.4g} is above 2.5, outside ADMIRE's envelope")


def check_envelope(mach, alpha, beta, h):
    """Raise :class:`InvalidValueError` naming the violated bound if outside SPEC §11.

    Besides α and β per Mach band, the airspeed must give Mach > 0 and the altitude must be
    ≥ 0.1 m (ADMIRE's simulation stop); altitude is otherwise not limited.
    """
    if not mach > 0:
        raise InvalidValueError(f"airspeed must be > 0 (Mach {mach!r})")
    if h < 0.1:
        raise InvalidValueError(f"altitude {h:.4g} m is below ADMIRE's 0.1 m ground limit")
    amin, amax, bmax = envelope_limits(mach)
    if not amin <= alpha <= amax:
        raise InvalidValueError(
            f"alpha = {rad2deg(alpha):.4g} deg is outside the envelope "
            f"[{rad2deg(amin):.4g}, {rad2deg(amax):.4g}] deg at Mach {mach:.3g}"
        )
    if abs(beta) > bmax:
        raise InvalidValueError(
            f"beta = {rad2deg(beta):.4g} deg is outside the envelope "
            f"±{rad2deg(bmax):.4g} deg at Mach {mach:.3g}"
        )


def _checked(x, u, lagged):
    x = as_vector(x, "x", N_STATES)
    u = as_vector(u, "u", N_INPUTS)
    if x[0] < 1.0:
        raise InvalidValueError(f"x[0] (airspeed V) must be >= 1 m/s, got {x[0]!r}")
    if not abs(x[1]) < np.pi / 2 or not abs(x[2]) < np.pi / 2:
        raise InvalidValueError("x[1], x[2] (alpha, beta) must lie strictly inside ±90 deg")
    if abs(np.cos(x[7])) < 1e-9:
        raise InvalidValueError("x[7] (theta) at ±90 deg: the Euler-angle kinematics are singular")
    if not 0.0 <= u[9] <= 1.0:
        raise InvalidValueError(f"u[9] (tss) must lie in [0, 1], got {u[9]!r}")
    if not 0.0 <= u[8] <= 1.0:
        raise InvalidValueError(f"u[8] (ldg) must lie in [0, 1], got {u[8]!r}")
    lag = np.zeros(4) if lagged is None else as_vector(lagged, "lagged", 4)
    return x, u, lag


def raw_evaluate(x, u, params=NOMINAL, cai_model=CAI_KG_PER_S, lagged=None):
    """:func:`evaluate` without argument checks (for solvers inside this package)."""
    dx = np.empty(N_STATES)
    y = np.empty(N_OUTPUTS)
    lag = np.zeros(4) if lagged is None else lagged
    derivative_kernel(x, u, params.vector(), params.geometry(),
                      lag, lagged is not None, cai_model, dx, y)
    return dx, y


def evaluate(x, u, *, lagged=None, params=NOMINAL, cai_model=CAI_KG_PER_S, envelope=True):
    """State derivative and outputs at (x, u).

    Parameters
    ----------
    x : array_like, shape (12,)
        State, see the module docstring.
    u : array_like, shape (16,)
        Input (surface positions, not commands), see the module docstring.
    lagged : array_like, shape (4,), optional
        ADMIRE's previous-evaluation values [n_z, α̇ (rad/s), β̇ (rad/s), q̇ (rad/s²)]; default
        solve for the current-step values.
    params : Parameters
        Mass, inertia, c.g. and geometry.
    cai_model : int
        :data:`~.engine.CAI_KG_PER_S` (default) or :data:`~.engine.CAI_AS_CODED`.
    envelope : bool
        Check the flight envelope of SPEC §11 (ADMIRE stops outside it).

    Returns
    -------
    dx : ndarray, shape (12,)
        State derivative (eq. (2.6), Tables 2.1–2.2).
    y : ndarray, shape (28,)
        Outputs in the order of :data:`OUTPUT_NAMES`.

    Raises
    ------
    InvalidValueError
        NaN/inf, V < 1 m/s, |α| or |β| ≥ 90°, θ = ±90°, tss or ldg outside [0, 1], or (with
        ``envelope``) a state outside the envelope.
    """
    if not isinstance(params, Parameters):
        raise InvalidValueError("params must be a flightopt.aircraft.admire.Parameters")
    cai_model = check_cai_model(cai_model)
    x, u, lag = _checked(x, u, lagged)
    dx, y = raw_evaluate(x, u, params, cai_model, None if lagged is None else lag)
    if envelope:
        check_envelope(y[0], y[28], y[29], y[27])
    return dx, y


def f(x, u, **options):
    """State derivative ẋ = f(x, u) of the ADMIRE aircraft (eq. (2.6)); see :func:`evaluate`.

    Returns
    -------
    ndarray, shape (12,)
    """
    return evaluate(x, u, **options)[0]


def outputs(x, u, **options):
    """Named outputs at (x, u) as a dict (see :data:`OUTPUT_NAMES` and :func:`evaluate`)."""
    y = evaluate(x, u, **options)[1]
    return dict(zip(OUTPUT_NAMES, y.tolist()))
