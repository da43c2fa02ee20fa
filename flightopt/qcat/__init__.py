"""QCAT's functions with QCAT's signatures, defaults and returns, over flightopt's solvers.

For porting MATLAB scripts written against QCAT 1.2.1 (Härkegård 2004) line by line::

    [u, W, iter] = wls_alloc(B, v, umin, umax, Wv, Wu, ud, gam, u0, W0, imax)   % MATLAB
    u, W, iterations = wls_alloc(B, v, umin, umax, Wv, Wu, ud, gam, u0, W0, imax)  # here

Differences from the main API (:mod:`flightopt.allocation`), whose defaults stay the thesis's:

=============  ==========================================  ================================
function       QCAT default here                           main API default
=============  ==========================================  ================================
wls_alloc      gamma = 1e6                                 gamma by eq. (8.5), gamma0 = 100
fxp_alloc      gamma = 1e3, 100 iterations                 gamma by eq. (8.5)
ip_alloc       gamma = 1e4, tol = 1e-4                     gamma by eq. (8.5), tol = 1e-6
all            a tuple of arrays (W as a float vector)     an :class:`AllocationResult`
dir_alloc      ``(u, a)``; QCAT's LP as is, any box        0 in the box, min-norm maximiser
=============  ==========================================  ================================

Starting points are QCAT's everywhere: u0 = the box midpoint, W0 = 0. A complex ``B`` (QCAT's
flag asking SLS for its coplanar-safe mode, ``sls_alloc(B + 1i, ...)``) is accepted: the real
part is used, with one :class:`QcatCompatibilityWarning`, because flightopt's SLS is exact for
coplanar B anyway (the main API rejects complex input). Vectors are 1-D (QCAT's columns);
iteration counts are ints.
"""

import warnings

import numpy as np

from .. import allocation as _alloc
from .._validate import as_matrix, as_vector, check_bounds

__all__ = ["QcatCompatibilityWarning", "wls_alloc", "sls_alloc", "mls_alloc", "ip_alloc",
           "cgi_alloc", "fxp_alloc", "dir_alloc", "qp_sim", "dir_sim", "vview"]


class QcatCompatibilityWarning(UserWarning):
    """A QCAT convention flightopt accepts but treats its own way (complex B)."""


def _real(B):
    """B as a real matrix; a complex B (QCAT's coplanar flag) warns once and loses its
    imaginary part."""
    B = np.asarray(B)
    if np.iscomplexobj(B):
        warnings.warn("complex B (QCAT's coplanar flag): the real part is used; flightopt's SLS "
                      "is exact for coplanar B", QcatCompatibilityWarning, stacklevel=3)
        B = B.real
    return B


def _start(umin, umax, u0, W0, m):
    """QCAT's starting point: the box midpoint and an empty working set."""
    lo, hi = check_bounds(umin, umax, m)
    u0 = 0.5 * (lo + hi) if u0 is None else u0
    W0 = np.zeros(m) if W0 is None else W0
    return u0, W0


def _m(B):
    return as_matrix(B, "B").shape[1]


def _active_set(solver, B, v, umin, umax, Wv, Wu, ud, u0, W0, imax, **kw):
    B = _real(B)
    u0, W0 = _start(umin, umax, u0, W0, _m(B))
    r = solver(B, v, umin, umax, Wv, Wu, ud, u0=u0, W0=W0, imax=imax, **kw)
    return r.u, r.W.astype(float), int(r.iterations)


def wls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, gam=1e6, u=None, W=None, imax=100):
    """QCAT's ``[u, W, iter] = wls_alloc(B, v, umin, umax, Wv, Wu, ud, gam, u, W, imax)``.

    Weighted least squares (thesis Alg. 8.3, eq. (8.4)) with QCAT's defaults: ``gam = 1e6``,
    ``u`` (the start) = box midpoint, ``W`` = 0, ``imax = 100``; Wv, Wu = I, ud = 0.

    Returns
    -------
    u : ndarray, shape (m,)
    W : ndarray of float, shape (m,)
        Final working set: +1 at umax, -1 at umin, 0 free.
    iterations : int
    """
    return _active_set(_alloc.wls_alloc, B, v, umin, umax, Wv, Wu, ud, u, W, imax, gamma=gam)


def sls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u=None, W=None, imax=100):
    """QCAT's ``[u, W, iter] = sls_alloc(B, v, umin, umax, Wv, Wu, ud, u, W, imax)``
    (sequential least squares, thesis Alg. 8.2); defaults as in :func:`wls_alloc`. A complex
    B is QCAT's coplanar flag (see the module notes)."""
    return _active_set(_alloc.sls_alloc, B, v, umin, umax, Wv, Wu, ud, u, W, imax)


def mls_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, u=None, W=None, imax=100):
    """QCAT's ``[u, W, iter] = mls_alloc(B, v, umin, umax, Wv, Wu, ud, u, W, imax)``
    (minimal least squares, thesis §8.4); defaults as in :func:`wls_alloc`. u and W are
    QCAT's; the iteration count is that of flightopt's one-phase (Lötstedt) method, which can
    be lower than QCAT's two-phase count."""
    return _active_set(_alloc.mls_alloc, B, v, umin, umax, Wv, Wu, ud, u, W, imax)


def ip_alloc(B, v, umin, umax, ud=None, gam=1e4, tol=1e-4, imax=100):
    """QCAT's ``[u, iter] = ip_alloc(B, v, umin, umax, ud, gam, tol, imax)`` (primal-dual
    interior point for eq. (7.26)) with QCAT's defaults ``gam = 1e4``, ``tol = 1e-4``."""
    r = _alloc.ip_alloc(_real(B), v, umin, umax, ud, gamma=gam, tol=tol, imax=imax)
    return r.u, int(r.iterations)


def cgi_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, imax=100):
    """QCAT's ``[u, iter] = cgi_alloc(B, v, umin, umax, Wv, Wu, ud, imax)`` (cascaded
    generalized inverse, thesis §7.4.3)."""
    r = _alloc.cgi_alloc(_real(B), v, umin, umax, Wv, Wu, ud, imax)
    return r.u, int(r.iterations)


def fxp_alloc(B, v, umin, umax, Wv=None, Wu=None, ud=None, gam=1e3, u=None, imax=100):
    """QCAT's ``[u, iter] = fxp_alloc(B, v, umin, umax, Wv, Wu, ud, gam, u, imax)`` (fixed
    point iteration, thesis §7.4.3) with QCAT's defaults ``gam = 1e3``, start at the box
    midpoint, ``imax = 100``."""
    B = _real(B)
    u, _ = _start(umin, umax, u, None, _m(B))
    r = _alloc.fxp_alloc(B, v, umin, umax, Wv, Wu, ud, gamma=gam, u0=u, imax=imax)
    return r.u, int(r.iterations)


def dir_alloc(B, v, umin, umax):
    """QCAT's ``[u, a] = dir_alloc(B, v, umin, umax)``: direct allocation (eq. (7.20)-(7.21)).

    QCAT's linear program as it states it, ``max a s.t. B u = a v, umin <= u <= umax,
    0 <= a <= 1e4`` (solved with HiGHS), and u scaled down by ``a`` when ``a > 1``. Unlike
    :func:`flightopt.allocation.dir_alloc` the box need not contain 0 (QCAT does not check;
    then u/a may leave the box) and a maximiser that is not unique is whichever HiGHS returns
    (the main API takes the minimum-norm one).

    Returns
    -------
    u : ndarray, shape (m,)
    a : float
        The LP's optimal scale.
    """
    from scipy.optimize import linprog

    from ..exceptions import SolverError

    B = as_matrix(_real(B), "B")
    k, m = B.shape
    v = as_vector(v, "v", k)
    lo, hi = check_bounds(umin, umax, m)
    res = linprog(np.r_[np.zeros(m), -1.0], A_eq=np.column_stack([B, -v]), b_eq=np.zeros(k),
                  bounds=list(zip(lo, hi, strict=True)) + [(0.0, 1e4)], method="highs")
    if res.status != 0:
        raise SolverError(f"dir_alloc: the direct-allocation LP failed: {res.message}")
    u, a = res.x[:m], float(res.x[m])
    return (u / a if a > 1 else u), a


def _weights(Wv, Wu, ud, k, m):
    return (np.eye(k) if Wv is None else Wv, np.eye(m) if Wu is None else Wu,
            np.zeros(m) if ud is None else ud)


def qp_sim(B, v, plim, rlim, T, Wv=None, Wu=None, ud=None, *, alg="sls", imax=100, hot=True,
           ui=None, Wi=None, gam=1e6, rep=1):
    """QCAT's ``[u, W, time, iter] = qp_sim(B, v, plim, rlim, T, Wv, Wu, ud, 'alg', ...)``.

    Allocates every column of ``v`` with QCAT's ``alloc_sim`` semantics: the first state is
    ``wls_alloc`` against the position limits (QCAT does this for every ``alg``) unless ``ui``
    / ``Wi`` are given; each sample's box is eq. (7.7) around the previous u; hot start (u and
    the solver's working set) unless ``hot=False``. QCAT's name-value options are keywords:
    ``alg`` in sls, wls, mls, ip, cgi, fxp; ``imax``; ``hot``; ``ui``, ``Wi``; ``gam`` (wls);
    ``rep`` (QCAT's timing repetitions; accepted, one solve per sample here).

    Returns
    -------
    u : ndarray, shape (m, N)
    W : ndarray of float, shape (m, N)
        +1/-1 at the upper/lower position limit, +2/-2 at a rate limit, 0 free.
    time : ndarray, shape (N,)
        Solve time per sample [s].
    iterations : ndarray of float, shape (N,)
        As QCAT returns it: all zeros for cgi, whose count QCAT's qp_sim does not read.
    """
    from ..exceptions import InvalidValueError

    # each solver at its QCAT function's defaults
    algs = {"sls": {}, "wls": {"gamma": gam}, "mls": {}, "ip": {"gamma": 1e4, "tol": 1e-4},
            "cgi": {}, "fxp": {"gamma": 1e3}}
    if alg not in algs:
        raise InvalidValueError(f"alg: {alg!r} is not one of {', '.join(algs)}")
    B = as_matrix(_real(B), "B")
    k, m = B.shape
    plim = as_matrix(plim, "plim", m, 2)
    Wv, Wu, ud = _weights(Wv, Wu, ud, k, m)
    if ui is None:
        ui, W0, _ = wls_alloc(B, np.asarray(v, dtype=float)[:, 0], plim[:, 0], plim[:, 1], Wv,
                              Wu, ud)
        Wi = W0 if Wi is None else Wi
    tr = _alloc.simulate_allocation(B, v, plim, rlim, T, method=alg, hot_start=hot, Wv=Wv,
                                    Wu=Wu, ud=ud, imax=imax, u_init=ui, W_init=Wi, **algs[alg])
    iterations = np.zeros(tr.u.shape[1]) if alg == "cgi" else tr.iterations.astype(float)
    return tr.u, tr.saturation.astype(float), tr.time, iterations


def dir_sim(B, v, plim, rlim, T, *, rep=1):
    """QCAT's ``[u, W, time] = dir_sim(B, v, plim, rlim, T)``: :func:`dir_alloc` against the
    position limits at every sample, then clipped into the rate-limited box of eq. (7.7)
    around the previous u (the first sample's box is the position box). ``rep`` (QCAT's timing
    repetitions) is accepted; one solve per sample here.

    Returns
    -------
    u : ndarray, shape (m, N)
    W : ndarray of float, shape (m, N)
        Saturation codes as in :func:`qp_sim`.
    time : ndarray, shape (N,)
        Solve time per sample [s].
    """
    import time as _time

    B = as_matrix(_real(B), "B")
    k, m = B.shape
    V = as_matrix(v, "v", k, None)
    plim = as_matrix(plim, "plim", m, 2)
    rlim = as_matrix(rlim, "rlim", m, 2)
    n = V.shape[1]
    u, W, seconds = np.zeros((m, n)), np.zeros((m, n)), np.zeros(n)
    prev = None
    for j in range(n):
        lo, hi = plim[:, 0], plim[:, 1]
        if prev is not None:
            lo, hi = np.maximum(lo, prev + rlim[:, 0] * T), np.minimum(hi, prev + rlim[:, 1] * T)
        t0 = _time.perf_counter()
        uj = np.clip(dir_alloc(B, V[:, j], plim[:, 0], plim[:, 1])[0], lo, hi)
        seconds[j] = _time.perf_counter() - t0
        u[:, j], W[:, j], prev = uj, _alloc.saturation_codes(uj, lo, hi, plim), uj
    return u, W, seconds


def vview(B, P, umin, umax):
    """QCAT's ``vview(B, P, umin, umax)``: how much of the attainable set the linear
    allocation u = P v reaches (thesis §7.4.3).

    Returns the ratio of the two volumes (areas, lengths); like QCAT, draws both sets (the
    attainable set in blue, the reach of P in red) in a new pyplot figure, when matplotlib is
    installed. ``B P = I``.
    """
    B = as_matrix(_real(B), "B")
    ratio = _alloc.volume_ratio(B, umin, umax, P)
    try:
        import matplotlib.pyplot as plt
    except ImportError:
        return ratio
    ax = plt.figure().add_subplot(projection="3d" if B.shape[0] == 3 else None)
    _alloc.plot_attainable_set(B, umin, umax, P, ax=ax)
    return ratio
