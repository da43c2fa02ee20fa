"""The flight control system of thesis ch. 11 on ADMIRE: the §4.3 backstepping laws, nonlinear
dynamic control allocation and integral control."""

from .gains import ManoeuvreGains, PathGains

__all__ = ["ManoeuvreGains", "PathGains"]
