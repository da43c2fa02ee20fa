"""The ADMIRE aircraft: a 6-DOF model of FOI/Saab's delta-canard fighter (thesis §2.3, ch. 10–11).

An independent Python implementation of ADMIRE 4.1 from an equation-level specification, with
the GAM aerodata and engine tables shipped in ``data/`` (Saab's terms in ``data/NOTICE``).

Modules, bottom-up:

:mod:`.tables`         ragged, clamped piecewise-linear table look-up
:mod:`.buildup`        the aerodynamic coefficient build-up (degrees inside)
:mod:`.admire`         aircraft data and ``coefficients(inputs)``, the public (N, 22) -> (N, 6) entry
:mod:`.atmosphere`, :mod:`.engine`   ISA and the engine (thrust, capture-air ratio, nozzle)
:mod:`.eom`            rigid-body equations ``f(x, u)`` and named outputs
:mod:`.actuators`      position/rate limits, servos, failures
:mod:`.trim`, :mod:`.linearize`, :mod:`.effectiveness`   trim points, A/B, B(x, δ0) of (7.14)
:mod:`.simulate`, :mod:`.plot`      RK4 + zero-order-hold simulation and its standard plot

Typical use, e.g. the thesis's two design points::

    from flightopt.aircraft import trim, linearize, control_effectiveness
    t = trim(0.5, 1000.0)                  # Mach 0.5, 1000 m, level, canards 0, elevons ganged
    lin = linearize(t)                     # A (12x12), B (12x16)
    B = control_effectiveness(t).B         # 3x7, per rad, about the c.g.
    t2 = trim(0.22, 3000.0)
"""

from .actuators import Failure, position_limits
from .admire import NOMINAL, AeroUncertainty, Parameters, coefficients
from .effectiveness import control_effectiveness, modified_virtual_control
from .eom import evaluate, f, outputs
from .linearize import linearize
from .simulate import Simulation, integrate, simulate
from .trim import Trim, trim

__all__ = [
    "Failure", "position_limits", "NOMINAL", "Parameters", "coefficients",
    "control_effectiveness", "modified_virtual_control", "evaluate", "f", "outputs",
    "linearize", "Simulation", "integrate", "simulate", "Trim", "trim", "AeroUncertainty",
]
