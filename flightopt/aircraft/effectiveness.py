"""Control effectiveness of ADMIRE's surfaces about the c.g. (thesis §7.2, eqs. (7.14)–(7.15)).

The moment about the c.g. produced by the aerodynamics is Φ(x, δ) = (Cl_cg, Cm_cg, Cn_cg)
(SPEC §5). Its Jacobian in the surfaces,

    B(x, δ0) = ∂Φ/∂δ (x, δ0),                                       eq. (7.14)

is the control-effectiveness matrix used by linear control allocation. It is computed by finite
differences of the full model with the lagged inputs (n_z, α̇, β̇, q̇) frozen at the operating
point, one surface at a time with the others at δ0: central ``(Φ(δ0 + h e_i) − Φ(δ0 − h e_i))/2h``
or forward ``(Φ(δ0 + h e_i) − Φ(δ0))/h``. The tables are piecewise linear with slope breaks (at 0°
for the elevons), so B depends on h. Central ±1° differences at the Mach 0.5 / 1000 m trim
agree with the thesis's printed B (§9.3) within its rounding outside the elevon columns; the
elevon roll/yaw entries differ by up to 0.17e-2 per rad and the elevon pitch entries by up to
0.9e-2 (the thesis's are closer to a forward 5° secant). A forward 5° secant at Mach 0.22 /
3000 m reproduces QCAT's ``admiredata.B`` to 0.023 rad/s² (SPEC §13).

For nonlinear allocation the model is linearised about δ0 and the virtual control modified,

    B(x, δ0)·δ = v − Φ(x, δ0) + B(x, δ0)·δ0 =: ṽ,                     eq. (7.15)

see :func:`modified_virtual_control`.

``units="coefficient"`` gives B per rad in moment-coefficient units; ``units="acceleration"``
gives the angular accelerations I⁻¹·diag(q̄Sb, q̄Sc̄, q̄Sb)·B in rad/s² per rad.
"""

from dataclasses import dataclass

import numpy as np

from .._validate import as_vector, positive_float
from ..exceptions import InvalidValueError
from ..units import deg2rad
from .admire import SURFACE_NAMES, cg_moment_coefficients
from .eom import OUTPUT_NAMES, raw_evaluate
from .trim import _surface_index, operating_point

__all__ = ["THESIS_SURFACES", "Effectiveness", "control_effectiveness", "moments",
           "modified_virtual_control"]

THESIS_SURFACES = SURFACE_NAMES[:7]
"""Columns of the thesis's B: drc, dlc, droe, drie, dlie, dloe, dr."""

_COEF = [OUTPUT_NAMES.index(n) for n in ("CT", "CN", "Cm", "CC", "Cl", "Cn")]
_LAG = [OUTPUT_NAMES.index(n) for n in ("nz", "alpha_dot", "beta_dot", "qdot")]
_QBAR = OUTPUT_NAMES.index("qbar")


@dataclass(frozen=True)
class Effectiveness:
    """Control effectiveness at an operating point.

    Attributes
    ----------
    B : ndarray, shape (3, k)
        ∂(roll, pitch, yaw)/∂δ for the surfaces in ``surfaces`` (eq. (7.14)).
    moment : ndarray, shape (3,)
        Φ(x, δ0) in the same units (coefficients, or rad/s²).
    surfaces : tuple of str
    units : str
        ``"coefficient"`` (per rad) or ``"acceleration"`` (rad/s² per rad).
    step : float
        Difference step [rad].
    method : str
        ``"central"`` or ``"forward"``.
    delta0 : ndarray, shape (k,)
        The linearisation point of the surfaces [rad].
    """

    B: np.ndarray
    moment: np.ndarray
    surfaces: tuple
    units: str
    step: float
    method: str
    delta0: np.ndarray


def _scale(y, params, units):
    if units == "coefficient":
        return np.eye(3)
    qs = y[_QBAR] * params.S
    return np.linalg.solve(params.inertia(), np.diag([qs * params.b, qs * params.cbar,
                                                      qs * params.b]))


def _phi(x, u, lag, params, cai_model):
    y = raw_evaluate(x, u, params, cai_model, lagged=lag)[1]
    return cg_moment_coefficients(y[_COEF], params)[0], y


def _setup(point, u, params, cai_model, units):
    x, u0, params, cai_model = operating_point(point, u, params, cai_model)
    if units not in ("coefficient", "acceleration"):
        raise InvalidValueError(f"units must be 'coefficient' or 'acceleration', got {units!r}")
    y = raw_evaluate(x, u0, params, cai_model)[1]
    return x, u0, params, cai_model, y[_LAG].copy()


def moments(point, u=None, *, units="coefficient", params=None, cai_model=None):
    """Φ(x, δ) = (Cl_cg, Cm_cg, Cn_cg) at (x, u), or its angular acceleration, shape (3,)."""
    x, u0, params, cai_model, lag = _setup(point, u, params, cai_model, units)
    phi, y = _phi(x, u0, lag, params, cai_model)
    return _scale(y, params, units) @ phi


def control_effectiveness(point, u=None, *, surfaces=THESIS_SURFACES, step=deg2rad(1.0),
                          method="central", units="coefficient", params=None, cai_model=None):
    """Control-effectiveness matrix B(x, δ0) of eq. (7.14).

    Parameters
    ----------
    point : Trim or array_like, shape (12,)
        Operating point (a trim, or a state with ``u``).
    u : array_like, shape (16,), optional
        Input when ``point`` is a state; its surfaces are δ0.
    surfaces : sequence of str
        Columns of B (default the thesis's seven).
    step : float
        Difference step [rad] (default 1°).
    method : {"central", "forward"}
    units : {"coefficient", "acceleration"}
    params, cai_model : optional
        Default those of the Trim, else nominal.

    Returns
    -------
    Effectiveness
    """
    step = positive_float(step, "step")
    if method not in ("central", "forward"):
        raise InvalidValueError(f"method must be 'central' or 'forward', got {method!r}")
    cols = _surface_index(surfaces, "surfaces")
    x, u0, params, cai_model, lag = _setup(point, u, params, cai_model, units)
    phi0, y0 = _phi(x, u0, lag, params, cai_model)
    B = np.empty((3, len(cols)))
    for j, i in enumerate(cols):
        up = u0.copy()
        up[i] += step
        if method == "central":
            um = u0.copy()
            um[i] -= step
            B[:, j] = (_phi(x, up, lag, params, cai_model)[0]
                       - _phi(x, um, lag, params, cai_model)[0]) / (2.0 * step)
        else:
            B[:, j] = (_phi(x, up, lag, params, cai_model)[0] - phi0) / step
    S = _scale(y0, params, units)
    return Effectiveness(S @ B, S @ phi0, tuple(SURFACE_NAMES[i] for i in cols), units, step,
                         method, u0[cols].copy())


def modified_virtual_control(v, effectiveness):
    """ṽ = v − Φ(x, δ0) + B(x, δ0)·δ0 of eq. (7.15), in the units of ``effectiveness``.

    Parameters
    ----------
    v : array_like, shape (3,) or (3, N)
        Demanded moments (coefficients or angular accelerations, matching ``effectiveness``).
    effectiveness : Effectiveness
        B and Φ at the linearisation point δ0.

    Returns
    -------
    ndarray, shape like ``v``
        The virtual control for the linear allocation problem B·δ = ṽ.
    """
    if not isinstance(effectiveness, Effectiveness):
        raise InvalidValueError("effectiveness must be an Effectiveness result")
    e = effectiveness
    offset = e.B @ e.delta0 - e.moment
    arr = np.asarray(v, dtype=float)
    if arr.ndim == 2:
        if arr.shape[0] != 3:
            raise InvalidValueError(f"v must have 3 rows, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InvalidValueError("v contains NaN or inf")
        return arr + offset[:, None]
    return as_vector(v, "v", 3) + offset
