"""python-control interop: the LQ tools of ch. 10 on continuous-time ``control.StateSpace``.

Optional (``pip install 'flightopt[control]'``; python-control 0.10 or newer, tested with
0.10.2). Every function takes a continuous-time :class:`control.StateSpace` (``dt = 0``) where
the plain functions take ``A, B, C`` matrices, and :func:`to_statespace` /
:func:`closed_loop_statespace` give one back. A feedthrough ``D`` must be zero (the thesis's
models have none). The weight conversions :func:`~flightopt.lq.lq2ca` and
:func:`~flightopt.lq.ca2lq` act on ``B`` and the weights only and need no adapter.

Example (Design 1 of §10.4 from a StateSpace)::

    import control
    from flightopt.lq.statespace import lq_design_statespace, closed_loop_statespace

    sys = control.ss(A, B_u, C, 0)
    gains = lq_design_statespace(sys, Q, R)         # gains.K equals control.lqr(sys, Q, R)[0]
    cl = closed_loop_statespace(sys, gains)         # r -> y, a control.StateSpace
"""

import numpy as np

from .._validate import as_matrix
from ..exceptions import ArgumentTypeError, InvalidValueError, MissingDependencyError
from .design import allocated_lq_design, lq_design
from .model import LinearAircraftModel

__all__ = ["state_space_matrices", "model_from_statespace", "to_statespace",
           "lq_design_statespace", "allocated_lq_design_statespace", "closed_loop_statespace"]


def _control():
    try:
        import control
    except ImportError:
        raise MissingDependencyError("python-control is not installed: pip install "
                                     "'flightopt[control]'") from None
    return control


def state_space_matrices(sys, name="sys"):
    """``(A, B, C)`` of a continuous-time StateSpace with zero feedthrough.

    Raises
    ------
    ArgumentTypeError
        When ``sys`` is not a ``control.StateSpace``.
    InvalidValueError
        When it is discrete-time or has a nonzero D.
    """
    control = _control()
    if not isinstance(sys, control.StateSpace):
        raise ArgumentTypeError(f"{name} must be a control.StateSpace, got {type(sys).__name__}")
    if sys.dt not in (0, None):
        raise InvalidValueError(f"{name} must be continuous-time (dt = 0), got dt = {sys.dt}")
    if np.any(np.asarray(sys.D) != 0):
        raise InvalidValueError(f"{name} must have D = 0 (no feedthrough)")
    return (as_matrix(sys.A, f"{name}.A"), as_matrix(sys.B, f"{name}.B"),
            as_matrix(sys.C, f"{name}.C"))


def model_from_statespace(sys, bandwidth=None, umin=None, umax=None):
    """A :class:`LinearAircraftModel` from ``x' = A x + B d, y = C x`` (d the actuator
    positions), with optional actuator bandwidths [rad/s] and position limits [rad]."""
    A, B, C = state_space_matrices(sys)
    return LinearAircraftModel(A, B, C, bandwidth, umin, umax)


def to_statespace(model):
    """The model from the command u to y as a ``control.StateSpace`` (actuator positions as
    states when the model has actuator dynamics; see ``LinearAircraftModel.augmented``)."""
    A, B, C = model.augmented()
    return _control().ss(A, B, C, np.zeros((C.shape[0], B.shape[1])))


def lq_design_statespace(sys, Q, R):
    """Design 1 (Thm. 10.1) for ``sys = (A, B_u, C)``: :func:`~flightopt.lq.lq_design`
    with the outputs of ``sys`` tracking the reference."""
    A, B_u, C = state_space_matrices(sys)
    return lq_design(A, B_u, Q, R, C)


def allocated_lq_design_statespace(sys, B, Q, R2, W):
    """Design 2 (Thm. 10.2) for ``sys = (A, B_v, C)`` driven by the virtual control v, with the
    control effectiveness ``v = B u``: :func:`~flightopt.lq.allocated_lq_design`."""
    A, B_v, C = state_space_matrices(sys)
    return allocated_lq_design(A, B_v, B, Q, R2, W, C)


def closed_loop_statespace(sys, design):
    """The closed loop from r to y, ``x' = (A - B K) x + B L_r r``, ``y = C x``, as a
    ``control.StateSpace``.

    Parameters
    ----------
    sys : control.StateSpace
        The plant from u (the actuator commands) to y.
    design : LQGains or AllocatedLQDesign
        Anything with ``K`` (m x n) and ``L_r`` (m x p), e.g. Design 2's equivalent
        ``P K_v``, ``P L_v`` (Thm. 10.3).
    """
    A, B, C = state_space_matrices(sys)
    K = as_matrix(design.K, "design.K", B.shape[1], A.shape[0])
    L = as_matrix(design.L_r, "design.L_r", B.shape[1], None)
    return _control().ss(A - B @ K, B @ L, C, np.zeros((C.shape[0], L.shape[1])))
