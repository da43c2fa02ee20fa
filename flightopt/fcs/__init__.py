"""The flight control system of thesis ch. 11 on ADMIRE: the §4.3 backstepping laws, nonlinear
dynamic control allocation and integral control.

``fly(mach, altitude, commands, duration, **options)`` trims and flies the aircraft;
:class:`Controller` is the FCS as an explicit discrete-time system (``step``) for analysis.
"""

from .controller import Controller, ControllerState, FcsConfig, StepInfo
from .design_loop import DesignFlight, DesignLoop, design_flight, design_loop
from .fly import (
    THESIS_GAINS,
    THESIS_PATH_GAINS,
    THESIS_TARGETS,
    FlightResult,
    FlyOptions,
    fcs_config,
    fly,
)
from .gains import ManoeuvreGains, PathGains
from .tuning import Slopes, model_slopes, tune

__all__ = ["ManoeuvreGains", "PathGains", "fly", "FlightResult", "FlyOptions", "Controller",
           "ControllerState", "FcsConfig", "StepInfo", "THESIS_GAINS", "THESIS_PATH_GAINS",
           "THESIS_TARGETS", "fcs_config", "tune", "model_slopes", "Slopes", "design_loop",
           "DesignLoop", "design_flight", "DesignFlight"]
