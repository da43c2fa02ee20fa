"""Linear clearance analysis of a sampled loop: eigenvalues and Nichols margins.

The loop is discrete-time with sample time T: a plant

    x_p(k+1) = A_p x_p(k) + B_p u(k),   y(k) = C_p x_p(k)

(strictly proper, as a zero-order-hold sampled plant is) and a controller

    x_c(k+1) = A_c x_c(k) + B_c y(k),   u(k) = C_c x_c(k) + D_c y(k).

Its eigenvalues z map to s = ln z / T; an unstable one (Re s > 0) doubles in ln 2 / Re s.
Broken at actuator i (u_i driven by an external w instead of the controller, every other
channel closed), the loop transfer is L_i(z) = −(controller's u_i)/w, so that the loop is
critical at L_i = −1: the point (−180°, 0 dB) of the Nichols chart. The Nichols margin of a
locus is the least scaling, about that point, of the exclusion polygon that touches it
(1: the locus just touches the polygon; < 1: it enters it).
"""

import numpy as np

from .._validate import as_matrix, positive_float
from ..exceptions import DimensionError, InvalidValueError

__all__ = ["NICHOLS_POLYGON", "NEUTRAL_RATE", "time_to_double", "loop_at_input", "frequency_response",
           "nichols_margin", "broken_loop_margins"]

NICHOLS_POLYGON = np.array([[-145.0, 0.0], [-180.0, 6.0], [-215.0, 0.0], [-180.0, -6.0]])
"""Default Nichols exclusion polygon, vertices (phase [deg], gain [dB]): 6 dB gain and 35° phase
margin, the straight lines between them (docs/clearance.md)."""


NEUTRAL_RATE = 1e-6
"""Re s [1/s] at or below which an eigenvalue counts as neutral, not unstable: a doubling time
over 8 days. Structurally neutral modes (the bank angle φ under a roll-rate command) come out
of a finite-difference linearisation at |z| = 1 ± 1e-11, not at exactly 1."""


def time_to_double(eigenvalues, sample_time=None, neutral=NEUTRAL_RATE):
    """Time to double of the most unstable eigenvalue [s]; inf if none is unstable.

    Parameters
    ----------
    eigenvalues : array_like, complex
        Discrete-time eigenvalues z (with ``sample_time``) or continuous-time s (without).
    sample_time : float, optional
        T [s]; the eigenvalues are then mapped by s = ln z / T.
    neutral : float
        Re s [1/s] up to which an eigenvalue is neutral (:data:`NEUTRAL_RATE`).

    Returns
    -------
    float
        ln 2 / max Re s over Re s > ``neutral``; ``inf`` if every Re s ≤ ``neutral``; a zero
        eigenvalue z (s = −inf) is stable, so it does not count.
    """
    lam = np.asarray(eigenvalues, dtype=complex).ravel()
    if sample_time is not None:
        T = positive_float(sample_time, "sample_time")
        with np.errstate(divide="ignore"):
            re = np.log(np.abs(lam)) / T  # Re(ln z) = ln |z|
    else:
        re = lam.real
    re = re[np.isfinite(re) & (re > neutral)]
    return float(np.log(2.0) / re.max()) if re.size else float("inf")


def _loop(Ap, Bp, Cp, Ac, Bc, Cc, Dc):
    Ap = as_matrix(Ap, "Ap")
    n = Ap.shape[0]
    Bp = as_matrix(Bp, "Bp", rows=n)
    m = Bp.shape[1]
    Cp = as_matrix(Cp, "Cp", cols=n)
    p = Cp.shape[0]
    Ac = np.zeros((0, 0)) if Ac is None else as_matrix(Ac, "Ac")
    nc = Ac.shape[0]
    Bc = np.zeros((nc, p)) if nc == 0 else as_matrix(Bc, "Bc", rows=nc, cols=p)
    Cc = np.zeros((m, nc)) if nc == 0 else as_matrix(Cc, "Cc", rows=m, cols=nc)
    Dc = as_matrix(Dc, "Dc", rows=m, cols=p)
    if Ap.shape != (n, n) or Ac.shape != (nc, nc):
        raise DimensionError("Ap and Ac must be square")
    return Ap, Bp, Cp, Ac, Bc, Cc, Dc


def loop_at_input(Ap, Bp, Cp, Ac, Bc, Cc, Dc, i=None):
    """The closed loop, or the loop broken at actuator ``i``, as (A, b, c) or A.

    Parameters
    ----------
    Ap, Bp, Cp : array_like, shapes (n, n), (n, m), (p, n)
        Sampled plant.
    Ac, Bc, Cc, Dc : array_like, shapes (nc, nc), (nc, p), (m, nc), (m, p)
        Controller; ``Ac = None`` for a static gain ``u = Dc y``.
    i : int, optional
        Actuator at which the loop is broken.

    Returns
    -------
    A : ndarray, shape (n + nc, n + nc)
        Closed-loop matrix (``i`` None).
    (A, b, c) : tuple
        With ``i``: L_i(z) = −c (zI − A)⁻¹ b, the loop broken at actuator i.
    """
    Ap, Bp, Cp, Ac, Bc, Cc, Dc = _loop(Ap, Bp, Cp, Ac, Bc, Cc, Dc)
    m, nc = Bp.shape[1], Ac.shape[0]
    E = np.eye(m)
    if i is not None:
        if not 0 <= i < m:
            raise InvalidValueError(f"i must lie in [0, {m}), got {i}")
        E[i, i] = 0.0
    A = np.block([[Ap + Bp @ E @ Dc @ Cp, Bp @ E @ Cc], [Bc @ Cp, Ac]])
    if i is None:
        return A
    b = np.concatenate([Bp[:, i], np.zeros(nc)])
    c = np.concatenate([Dc[i] @ Cp, Cc[i]])
    return A, b, c


def frequency_response(A, b, c, sample_time, omega):
    """L(e^{jωT}) = −c (e^{jωT} I − A)⁻¹ b at the frequencies ``omega`` [rad/s], shape (K,)."""
    z = np.exp(1j * np.asarray(omega, dtype=float) * sample_time)
    eye = np.eye(A.shape[0])
    return np.array([-(c @ np.linalg.solve(zk * eye - A, b)) for zk in z])


def nichols_margin(response, polygon=NICHOLS_POLYGON):
    """Least scaling, about (−180°, 0 dB), of a convex exclusion polygon touching a locus.

    Parameters
    ----------
    response : array_like, complex, shape (K,)
        Loop transfer values L(e^{jωT}).
    polygon : array_like, shape (V, 2)
        Convex polygon, vertices (phase [deg], gain [dB]) in order, containing (−180°, 0 dB)
        in its interior.

    Returns
    -------
    float
        min over the locus of the polygon's gauge at (phase + 180° wrapped to ±180°, gain):
        < 1 inside the polygon, 1 on it; inf if the locus is empty or |L| is 0 everywhere.
    """
    P = as_matrix(polygon, "polygon", cols=2) - np.array([-180.0, 0.0])
    L = np.asarray(response, dtype=complex).ravel()
    L = L[np.abs(L) > 0]
    if L.size == 0:
        return float("inf")
    nxt = np.roll(P, -1, axis=0)
    normal = np.column_stack([nxt[:, 1] - P[:, 1], P[:, 0] - nxt[:, 0]])
    offset = np.einsum("ij,ij->i", normal, P)
    if np.any(offset > 0) and np.any(offset < 0) or np.any(offset == 0):
        raise InvalidValueError("polygon must be convex and contain (-180 deg, 0 dB) inside")
    normal, offset = (normal, offset) if offset[0] > 0 else (-normal, -offset)
    phase = np.mod(np.degrees(np.angle(L)) + 360.0, 360.0) - 180.0  # offset from -180 deg
    gain = 20.0 * np.log10(np.abs(L))
    pts = np.column_stack([phase, gain])
    gauge = (pts @ normal.T / offset).max(axis=1)
    return float(gauge.min())


def broken_loop_margins(Ap, Bp, Cp, Ac, Bc, Cc, Dc, sample_time, polygon=NICHOLS_POLYGON,
                        n_freq=600):
    """Nichols margin of the loop broken at each actuator, shape (m,).

    The locus is sampled at ``n_freq`` frequencies log-spaced from 0.01 rad/s to the Nyquist
    frequency π/T.
    """
    T = positive_float(sample_time, "sample_time")
    omega = np.logspace(-2.0, np.log10(np.pi / T), n_freq)
    m = as_matrix(Bp, "Bp").shape[1]
    out = np.empty(m)
    for i in range(m):
        A, b, c = loop_at_input(Ap, Bp, Cp, Ac, Bc, Cc, Dc, i)
        out[i] = nichols_margin(frequency_response(A, b, c, T, omega), polygon)
    return out
