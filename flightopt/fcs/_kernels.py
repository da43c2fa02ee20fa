"""Compiled numeric parts of the FCS step (numba): model, laws, S, box, reference models.

Everything here works on plain float64 arrays so that one call per sample does all the work of
§11.1 except the active-set solve (see :mod:`.allocate`). Conventions:

* ``x`` is the airframe state of :mod:`flightopt.aircraft.eom` (12,);
* ``prm`` = ``Parameters.vector()`` and ``geo`` = ``Parameters.geometry()`` of the *model*
  parameters (what the FCS believes);
* surfaces are the thesis's seven, :data:`~flightopt.aircraft.effectiveness.THESIS_SURFACES`.

The aerodynamic model the FCS evaluates is ADMIRE's build-up (:func:`..aircraft.buildup.
buildup_kernel`) *static* in the lagged inputs (α̇ = β̇ = q̇ = 0, n_z = 1), i.e. the
C(α, β, p, q, r, δ) of (11.1) and §11.1.2, with the capture-air ratio held at its trim value.
"""

import numpy as np

from ..aircraft._jit import jit
from ..aircraft.actuators import LOWER_TABLE, MACH_BANDS, RATE_LIMITS, UPPER_TABLE, limits_kernel
from ..aircraft.atmosphere import G, atmosphere_kernel
from ..aircraft.buildup import N_PARTS, buildup_kernel, force_kernel
from ..aircraft.simulate import sample_kernel
from ..aircraft.tables import new_cache_kernel

# ``forces_only`` of aero_kernel as runtime booleans: a literal True or False would make numba
# compile the build-up once for each
FORCES_ONLY, ALL_PARTS = np.bool_(True), np.bool_(False)

__all__ = ["aero_kernel", "moment_coefficients", "effectiveness_kernel", "effectiveness_into",
           "manoeuvre_law",
           "path_law", "steady_state_kernel", "prepare_kernel", "finish_kernel", "allocation_error",
           "wind_rates", "flight_path_angle", "notify_kernel", "throttle_kernel", "sample_start_kernel",
           "closed_loop_kernel", "NO_FAILURE"]

_R2D = 57.29577951  # ADMIRE's rad->deg constant (as :mod:`..aircraft.eom`)
_R2D_HALF = 28.64788976
N_Z = 22
"""Length of the controller's continuous state vector (see :mod:`.controller`)."""


@jit(nrt=False)
def aero_kernel(x, d, dle, cai, alpha, geo, parts, cache, forces_only):
    """Static build-up ``parts`` at the state x with α replaced by ``alpha`` and surfaces d (7).

    ``cache``: table look-up cache shared by evaluations at the same state
    (:func:`..aircraft.tables.new_cache_kernel`; an empty array: none). ``forces_only``: only
    CT and CN (parts[0], parts[1], :func:`..aircraft.buildup.force_kernel`). Returns
    (q̄ [Pa], Mach).
    """
    vt = x[0]
    h = -x[11]
    rho, a = atmosphere_kernel(h)[2:]
    qbar = 0.5 * rho * vt * vt
    mach = vt / a
    c2v = geo[1] / (2.0 * vt)
    b2v = geo[2] / (2.0 * vt)
    al, be = alpha * _R2D, x[2] * _R2D
    dei, dey = (d[4] + d[3]) * _R2D_HALF, (d[5] + d[2]) * _R2D_HALF
    dai, day = (d[4] - d[3]) * _R2D_HALF, (d[5] - d[2]) * _R2D_HALF
    dne, dna = (d[1] + d[0]) * _R2D_HALF, (d[1] - d[0]) * _R2D_HALF
    pc, qc, rc = x[3] * b2v, x[4] * c2v, x[5] * b2v
    if forces_only:
        force_kernel(mach, h, al, be, dei, dey, dai, day, dne, dna, dle * _R2D, d[6] * _R2D,
                     pc, qc, rc, qbar * 1e-4, cai, 0.0, parts, cache)
    else:
        buildup_kernel(mach, h, al, be, dei, dey, dai, day, dne, dna, dle * _R2D, d[6] * _R2D,
                       pc, qc, rc, qbar * 1e-4, cai, 0.0, parts, cache)
    return qbar, mach


@jit(nrt=False)
def moment_coefficients(parts, geo, prm, out):
    """C_M = (C_l, C_m, C_n) about the c.g. from static build-up parts (SPEC §5), into ``out``."""
    ct, cn, cm, cc, cl, cyaw = parts[0], parts[1], parts[2], parts[3], parts[4], parts[5]
    xcg, ycg, zcg = prm[1], prm[2], prm[3]
    cbar, b = geo[1], geo[2]
    out[0] = cl + (zcg / b) * cc - (ycg / b) * cn
    out[1] = cm + (xcg / cbar) * cn - (zcg / cbar) * ct
    out[2] = cyaw - (xcg / b) * cc + (ycg / b) * ct


@jit
def effectiveness_kernel(x, d0, dle, cai, geo, prm, step, central, B, cm):
    """B = ∂C_M/∂δ (x, δ0) of (7.14) by differences of step ``step`` [rad] into B (3, 7), and
    C_M(x, δ0) into cm (3,); ``central`` selects central (else forward) differences.

    The evaluations share one table look-up cache: each perturbs one surface, so only the
    look-ups depending on that surface are computed again (results bit-identical)."""
    effectiveness_into(x, d0, dle, cai, geo, prm, step, central, B, cm, new_cache_kernel())


@jit
def effectiveness_into(x, d0, dle, cai, geo, prm, step, central, B, cm, cache):
    """:func:`effectiveness_kernel` with the look-up cache given (a fresh
    :func:`..aircraft.tables.new_cache_kernel`), for further evaluations at the same state."""
    parts = np.empty(N_PARTS)
    plus = np.empty(3)
    minus = np.empty(3)
    d = d0.copy()
    aero_kernel(x, d, dle, cai, x[1], geo, parts, cache, ALL_PARTS)
    moment_coefficients(parts, geo, prm, cm)
    for j in range(7):
        d[j] = d0[j] + step
        aero_kernel(x, d, dle, cai, x[1], geo, parts, cache, ALL_PARTS)
        moment_coefficients(parts, geo, prm, plus)
        if central:
            d[j] = d0[j] - step
            aero_kernel(x, d, dle, cai, x[1], geo, parts, cache, ALL_PARTS)
            moment_coefficients(parts, geo, prm, minus)
            for i in range(3):
                B[i, j] = (plus[i] - minus[i]) / (2.0 * step)
        else:
            for i in range(3):
                B[i, j] = (plus[i] - cm[i]) / step
        d[j] = d0[j]


@jit(nrt=False)
def wind_rates(x):
    """(p_w, q_w, r_w) = T_wb(α, β) ω of (2.2) (α̇, β̇ not included)."""
    ca, sa, cb, sb = np.cos(x[1]), np.sin(x[1]), np.cos(x[2]), np.sin(x[2])
    p, q, r = x[3], x[4], x[5]
    return (ca * cb * p + sb * q + sa * cb * r, -ca * sb * p + cb * q - sa * sb * r,
            -sa * p + ca * r)


@jit(nrt=False)
def flight_path_angle(x):
    """γ = asin(cαcβ sθ − (sφ sβ + cφ sα cβ) cθ) [rad]."""
    ca, sa, cb, sb = np.cos(x[1]), np.sin(x[1]), np.cos(x[2]), np.sin(x[2])
    cth, sth, cph, sph = np.cos(x[7]), np.sin(x[7]), np.cos(x[8]), np.sin(x[8])
    return np.arcsin(ca * cb * sth - (sph * sb + cph * sa * cb) * cth)


@jit(nrt=False)
def manoeuvre_law(x, rbar, gains, lift_coeff, qbar, geo, prm, coupling, v):
    """Virtual control v = (C_l, C_m, C_n) of the manoeuvring laws into ``v`` (3,).

    ``rbar`` = modified references (p_w, α, β); ``gains`` = (k_p, k_q, k_α, k_r, k_β);
    ``lift_coeff`` = C_L at α = ᾱ with the current β, rates and δ0. Steps: (11.1) with (4.41),
    (4.42), (4.46) (β replaced by β − β̄); torque (11.2), whose pitch component of ω × Iω is
    dropped unless ``coupling``; coefficients by (2.12). Returns (a1, a2, a3).
    """
    m, ix, iy, iz, ixz = prm[0], prm[4], prm[5], prm[6], prm[7]
    s, cbar, b = geo[0], geo[1], geo[2]
    vt, al, be = x[0], x[1], x[2]
    p, q, r = x[3], x[4], x[5]
    th, ph = x[7], x[8]
    k_p, k_q, k_a, k_r, k_b = gains[0], gains[1], gains[2], gains[3], gains[4]
    pw, qw, rw = wind_rates(x)
    a_ref = rbar[1]
    lift = qbar * s * lift_coeff
    g3 = G * (np.sin(a_ref) * np.sin(th) + np.cos(a_ref) * np.cos(ph) * np.cos(th))
    a1 = k_p * (rbar[0] - pw)
    a2 = -k_q * (qw + k_a * np.cos(be) * (al - a_ref) + (-lift + m * g3) / (m * vt))
    a3 = k_r * (-rw + k_b * (be - rbar[2]) + G * np.cos(th) * np.sin(ph) / vt)
    ca, sa, cb, sb = np.cos(al), np.sin(al), np.cos(be), np.sin(be)
    # body angular acceleration T_bw a, T_bw = T_wb^T of (2.2)
    wd0 = ca * cb * a1 - ca * sb * a2 - sa * a3
    wd1 = sb * a1 + cb * a2
    wd2 = sa * cb * a1 - sa * sb * a2 + ca * a3
    # I T_bw a + omega x I omega, I = [[Ix, 0, -Ixz], [0, Iy, 0], [-Ixz, 0, Iz]]
    tx = ix * wd0 - ixz * wd2 + q * (iz * r - ixz * p) - r * iy * q
    ty = iy * wd1
    if coupling:
        ty += (ix - iz) * p * r + ixz * (p * p - r * r)
    tz = -ixz * wd0 + iz * wd2 + p * iy * q - q * (ix * p - ixz * r)
    qs = qbar * s
    v[0] = tx / (qs * b)
    v[1] = ty / (qs * cbar)
    v[2] = tz / (qs * b)
    return a1, a2, a3


@jit(nrt=False)
def path_law(x, gamma_bar, alpha0, k1, k2, k3, qbar, geo, prm, v):
    """Virtual control of the flight-path law: a of (4.48), M = I_y a (4.49, thrust neglected),
    v = (0, M/(q̄ S c̄), 0). Returns a."""
    gam = flight_path_angle(x)
    a = -k3 * (x[4] + k2 * (x[1] - alpha0 + (1.0 + k1) * (gam - gamma_bar)))
    v[0] = 0.0
    v[1] = prm[5] * a / (qbar * geo[0] * geo[1])
    v[2] = 0.0
    return a


@jit
def steady_state_kernel(Bz, wz, fixed, fixed_val, v, us):
    """u_s of (9.9) generalised: min Σ (w_i u_i)² s.t. Bz u = v, u_i = fixed_val_i (i fixed).

    Lemma B.1: u_f = H⁻¹ B_fᵀ (B_f H⁻¹ B_fᵀ)⁻¹ (v − Σ_fixed b_i u_i), H = diag(w_f²); a tiny
    ridge (1e-12 of the trace) keeps a rank-deficient B_f finite (then B_f u_s ≈ v only).
    """
    k, n = Bz.shape
    rhs = v.copy()
    for i in range(n):
        if fixed[i]:
            us[i] = fixed_val[i]
            for r in range(k):
                rhs[r] -= Bz[r, i] * fixed_val[i]
    M = np.zeros((k, k))
    for i in range(n):
        if not fixed[i]:
            h = 1.0 / (wz[i] * wz[i])
            for r in range(k):
                for c in range(k):
                    M[r, c] += Bz[r, i] * h * Bz[c, i]
    tr = 0.0
    for r in range(k):
        tr += M[r, r]
    for r in range(k):
        M[r, r] += 1e-12 * tr + 1e-300
    y = np.linalg.solve(M, rhs)
    for i in range(n):
        if not fixed[i]:
            s = 0.0
            for r in range(k):
                s += Bz[r, i] * y[r]
            us[i] = s / (wz[i] * wz[i])


@jit
def prepare_kernel(z, x, r, mode, fp, gains, prm, geo, G7, w1sq, w2sq, fixed0, fixed_pos,
                   notified, Bz, vt, lo, hi, wz, udz, u0z, diag):
    """All of one FCS sample up to the active-set solve (see :mod:`.controller` for the layout).

    Fills Bz (3, n), the modified virtual control vt (7.15), the ganged box lo/hi (7.7), the
    merged weight wz and u_d of Lemma 9.1, a hot start u0z, and ``diag`` = [(γ, set later), q̄, Mach,
    C_L(ᾱ), a1, a2, a3, v0, v1, v2, r̄0, r̄1, r̄2, y_nom0, y_nom1, y_nom2, y0, y1, y2, ok].
    Advances the integrators and reference models in z (forward Euler at T). ``notified[i]``
    holds surface i at ``fixed_pos[i]``. Returns False if the position limits are undefined.
    """
    T, k_i, dle, cai, step = fp[0], fp[1], fp[2], fp[3], fp[4]
    central, coupling, eff = fp[5] > 0.5, fp[6] > 0.5, fp[7]
    tau, zsp, wsp, zdr, wdr = fp[9], fp[10], fp[11], fp[12], fp[13]
    alpha0, k1, k2, k3 = fp[14], fp[15], fp[16], fp[17]
    delta0_fixed, us_mode = fp[18] > 0.5, int(fp[19])
    n = G7.shape[1]
    # --- reference models and integral action (11.3), §11.1.3
    rbar = np.empty(3)
    ynom = np.empty(3)
    y = np.empty(3)
    if mode == 0:
        pw, qw, rw = wind_rates(x)
        y[0], y[1], y[2] = pw, x[1], x[2]
        ynom[0], ynom[1], ynom[2] = z[3], z[4], z[6]
    else:
        y[0], y[1], y[2] = flight_path_angle(x), 0.0, 0.0
        ynom[0] = fp[20] + fp[27] * z[3] + fp[28] * z[4] + fp[29] * z[5]
        ynom[1], ynom[2] = 0.0, 0.0
    for i in range(3):
        rbar[i] = r[i] + k_i * z[i]
    # --- model: B and C_M about delta0 (7.14), lift at alpha_ref
    d0 = np.zeros(7)
    if not delta0_fixed:
        for i in range(7):
            d0[i] = z[8 + i]
    B = np.empty((3, 7))
    cm = np.empty(3)
    cache = new_cache_kernel()
    effectiveness_into(x, d0, dle, cai, geo, prm, step, central, B, cm, cache)
    parts = np.empty(N_PARTS)
    v = np.empty(3)
    if mode == 0:
        qbar, mach = aero_kernel(x, d0, dle, cai, rbar[1], geo, parts, cache, FORCES_ONLY)
        cl_ref = parts[1] * np.cos(rbar[1]) - parts[0] * np.sin(rbar[1])
        a1, a2, a3 = manoeuvre_law(x, rbar, gains, cl_ref, qbar, geo, prm, coupling, v)
    else:
        rho, a_snd = atmosphere_kernel(-x[11])[2:]
        qbar = 0.5 * rho * x[0] * x[0]
        mach = x[0] / a_snd
        cl_ref = 0.0
        a1, a3 = 0.0, 0.0
        a2 = path_law(x, rbar[0], alpha0, k1, k2, k3, qbar, geo, prm, v)
    for i in range(3):
        cm[i] *= eff
        for j in range(7):
            B[i, j] *= eff
    # (7.15): v~ = v - C_M(x, delta0) + B delta0
    for i in range(3):
        s = v[i] - cm[i]
        for j in range(7):
            s += B[i, j] * d0[j]
        vt[i] = s
    # --- ganged effectiveness, weights, box
    for i in range(3):
        for c in range(n):
            s = 0.0
            for j in range(7):
                s += B[i, j] * G7[j, c]
            Bz[i, c] = s
    plo = np.empty(8)
    phi = np.empty(8)
    ok = limits_kernel(mach, LOWER_TABLE, UPPER_TABLE, MACH_BANDS, plo, phi)
    lo7 = np.empty(7)
    hi7 = np.empty(7)
    for j in range(7):
        up = z[15 + j]
        lo7[j] = max(plo[j], up - T * RATE_LIMITS[j])
        hi7[j] = min(phi[j], up + T * RATE_LIMITS[j])
        if lo7[j] > hi7[j]:  # the position band shrank below a previous command
            c = min(max(up, plo[j]), phi[j])
            lo7[j], hi7[j] = c, c
        if notified[j]:
            lo7[j], hi7[j] = fixed_pos[j], fixed_pos[j]
    fixedz = np.zeros(n, dtype=np.bool_)
    fvalz = np.zeros(n)
    wsz = np.zeros(n)
    uprevz = np.zeros(n)
    for c in range(n):
        lo[c] = -1e300
        hi[c] = 1e300
        w1 = 0.0
        w2 = 0.0
        cnt = 0.0
        for j in range(7):
            if G7[j, c] != 0.0:
                lo[c] = max(lo[c], lo7[j])
                hi[c] = min(hi[c], hi7[j])
                w1 += w1sq[j]
                w2 += w2sq[j]
                cnt += 1.0
                uprevz[c] = z[15 + j]
                if notified[j]:
                    fixedz[c] = True
                    fvalz[c] = fixed_pos[j]
                elif fixed0[j]:
                    fixedz[c] = True
        if lo[c] > hi[c]:
            hi[c] = lo[c]
        wz[c] = np.sqrt(w1 + w2)
        wsz[c] = np.sqrt(cnt)
        udz[c] = w2  # temporarily the rate weight sum
        u0z[c] = min(max(uprevz[c], lo[c]), hi[c])
    # --- u_s of (9.9) and u_d of Lemma 9.1
    us = np.zeros(n)
    if us_mode == 1:
        steady_state_kernel(Bz, wsz, fixedz, fvalz, vt, us)
    for c in range(n):
        w2 = udz[c]
        wsq = wz[c] * wz[c]
        udz[c] = ((wsq - w2) * us[c] + w2 * uprevz[c]) / wsq
    diag[1], diag[2], diag[3] = qbar, mach, cl_ref
    diag[4], diag[5], diag[6] = a1, a2, a3
    for i in range(3):
        diag[7 + i] = v[i]
        diag[10 + i] = rbar[i]
        diag[13 + i] = ynom[i]
        diag[16 + i] = y[i]
    diag[19] = 1.0 if ok else 0.0
    # --- advance the integrators and reference models to the next sample
    for i in range(3):
        z[i] += T * (ynom[i] - y[i])
    if mode == 0:
        p_n, a_n, ad_n, b_n, bd_n = z[3], z[4], z[5], z[6], z[7]
        z[3] = p_n + T * (r[0] - p_n) / tau
        z[4] = a_n + T * ad_n
        z[5] = ad_n + T * (wsp * wsp * (r[1] - a_n) - 2.0 * zsp * wsp * ad_n)
        z[6] = b_n + T * bd_n
        z[7] = bd_n + T * (wdr * wdr * (r[2] - b_n) - 2.0 * zdr * wdr * bd_n)
    else:  # discrete gamma model: s+ = Ad s + Bd (r - gamma0), Ad = fp[30:39], Bd = fp[21:24]
        s0, s1, s2 = z[3], z[4], z[5]
        dr = r[0] - fp[20]
        for i in range(3):
            z[3 + i] = (fp[30 + 3 * i] * s0 + fp[31 + 3 * i] * s1 + fp[32 + 3 * i] * s2
                        + fp[21 + i] * dr)
    return ok


@jit
def allocation_error(Bz, uz, vt, qbar, geo, prm):
    """‖I⁻¹ q̄ S diag(b, c̄, b) (B_z u_z − ṽ)‖₂ [rad/s²]: the allocation error B u − ṽ of (7.15)
    (unweighted) as the body angular acceleration the allocator failed to produce, by (2.12)
    and the inertia I = [[I_x, 0, −I_xz], [0, I_y, 0], [−I_xz, 0, I_z]] of the model."""
    e = np.empty(3)
    for i in range(3):
        s = -vt[i]
        for c in range(Bz.shape[1]):
            s += Bz[i, c] * uz[c]
        e[i] = s
    qs = qbar * geo[0]
    tx, ty, tz = qs * geo[2] * e[0], qs * geo[1] * e[1], qs * geo[2] * e[2]
    ix, iy, iz, ixz = prm[4], prm[5], prm[6], prm[7]
    det = ix * iz - ixz * ixz
    ax = (iz * tx + ixz * tz) / det
    ay = ty / iy
    az = (ixz * tx + ix * tz) / det
    return np.sqrt(ax * ax + ay * ay + az * az)


@jit
def finish_kernel(z, uz, G7, notified, fixed_pos, T, mach, Bz, vt, qbar, geo, prm, u):
    """Surface commands u (7) = G uz; then the internal actuator model (position limits and the
    servo 1/(0.05 s + 1), exact at T for the held input) and the previous command in z.

    Returns the allocation error of :func:`allocation_error` [rad/s²]."""
    plo = np.empty(8)
    phi = np.empty(8)
    limits_kernel(mach, LOWER_TABLE, UPPER_TABLE, MACH_BANDS, plo, phi)
    decay = np.exp(-T / 0.05)
    n = G7.shape[1]
    for j in range(7):
        s = 0.0
        for c in range(n):
            s += G7[j, c] * uz[c]
        u[j] = s
        z[15 + j] = s
        if notified[j]:
            z[8 + j] = fixed_pos[j]
        else:
            rin = min(max(s, plo[j]), phi[j])
            z[8 + j] = rin + decay * (z[8 + j] - rin)
    return allocation_error(Bz, uz, vt, qbar, geo, prm)


NO_FAILURE = np.inf
"""``notify_at`` of :func:`notify_kernel` when the allocator is never notified."""


@jit(nrt=False)
def notify_kernel(t, notify_at, failed, failed_pos, delta, notified, fixed_pos):
    """From ``t`` >= ``notify_at`` the allocator knows the surfaces ``failed`` (indices) are
    failed: ``notified`` set, held at ``failed_pos`` (NaN: the measured δ at notification)."""
    if t >= notify_at - 1e-9:
        for m in range(failed.size):
            i = failed[m]
            if not notified[i]:
                notified[i] = True
                fixed_pos[i] = delta[i] if np.isnan(failed_pos[m]) else failed_pos[m]


@jit(nrt=False)
def throttle_kernel(mode, throttle, vt):
    """Throttle command: tss0 held (manoeuvring mode 0), or tss0 + k_V (V_ref − V) in [0, 1]
    (flight-path mode); ``throttle`` = (tss0, V_ref [m/s], k_V [1/(m/s)])."""
    if mode == 0:
        return throttle[0]
    return min(max(throttle[0] + throttle[2] * (throttle[1] - vt), 0.0), 1.0)


@jit
def sample_start_kernel(k, z, x, delta, r, mode, fp, gains, prm, geo, G7, w1sq, w2sq, fixed0,
                        fixed_pos, notified, failed, failed_pos, notify_at, Bz, vt, lo, hi, wz,
                        udz, u0z, diag):
    """FCS sample k up to the allocation: :func:`notify_kernel` at t = kT, then
    :func:`prepare_kernel`. Returns False if the position limits are undefined."""
    notify_kernel(k * fp[0], notify_at, failed, failed_pos, delta, notified, fixed_pos)
    return prepare_kernel(z, x, r, mode, fp, gains, prm, geo, G7, w1sq, w2sq, fixed0, fixed_pos,
                          notified, Bz, vt, lo, hi, wz, udz, u0z, diag)


@jit
def closed_loop_kernel(k, uz, iterations, optimal, z, mode, fp, gains, prm, geo, G7, w1sq, w2sq,
                       fixed0, fixed_pos, notified, failed, failed_pos, notify_at, throttle, R,
                       Bz, vt, lo, hi, wz, udz, u0z, rec_u, rec_diag, rec_opt, rec_it, cmd,
                       pprm, pgeo, cai_model, pz, pr, base_u, fkind, ftime, fpos, feff, scale,
                       stuck, k1, dt, sub, nsteps, rec_z, rec_r, rec_y, rec_lo, rec_hi,
                       commands, scratch, done):
    """The rest of FCS sample k after the allocator's answer ``uz`` (:func:`finish_kernel`,
    the throttle), the plant over the sample (:func:`..aircraft.simulate.sample_kernel` with
    ``cmd`` = (u, δ_le, throttle), from RK4 step ``done``), then sample k + 1 up to its
    allocation (:func:`sample_start_kernel`, commands ``R[k + 1]``) unless the run ended.

    Per sample k it records u in ``rec_u[k]``, the diagnostics in ``rec_diag[k]``, ``optimal``
    and ``iterations``. The FCS arguments are those of :class:`.controller.Controller`, the
    plant's (``pprm`` ... ``commands``) those of :class:`..aircraft.simulate.PlantRun`.

    Returns (steps done in all, plant status, next): next is 1 when sample k + 1 is prepared,
    0 when the run ended, -1 when the position limits are undefined at sample k + 1.
    """
    diag = rec_diag[k]
    rec_opt[k] = optimal
    rec_it[k] = iterations
    u = rec_u[k]
    diag[20] = finish_kernel(z, uz, G7, notified, fixed_pos, fp[0], diag[2], Bz, vt, diag[1],
                             geo, prm, u)
    for j in range(7):
        cmd[j] = u[j]
    cmd[8] = throttle_kernel(mode, throttle, pz[0])
    steps, status = sample_kernel(pprm, pgeo, cai_model, pz, pr, base_u, fkind, ftime, fpos,
                                  feff, scale, stuck, k1, dt, sub, nsteps, rec_z, rec_r, rec_y,
                                  rec_lo, rec_hi, commands, scratch, cmd, done)
    done += steps
    if status != 0 or k + 1 >= R.shape[0]:
        return done, status, 0
    ok = sample_start_kernel(k + 1, z, pz[:12], pz[12:20], R[k + 1], mode, fp, gains, prm, geo,
                             G7, w1sq, w2sq, fixed0, fixed_pos, notified, failed, failed_pos,
                             notify_at, Bz, vt, lo, hi, wz, udz, u0z, rec_diag[k + 1])
    return done, status, 1 if ok else -1
