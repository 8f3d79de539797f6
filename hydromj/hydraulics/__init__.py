"""Hydraulics: the detailed truth model of the servovalve and vane actuator, and its integrator.

No MuJoCo import here, so SciPy can integrate the very same right-hand side.
"""

from hydromj.hydraulics.integrator import advance, sdirk2_step
from hydromj.hydraulics.layout import (
    N_STATES,
    STATE_NAMES,
    pack_parameters,
    state_scale,
)
from hydromj.hydraulics.truth_model import actuator_torque, rhs

__all__ = [
    "N_STATES",
    "STATE_NAMES",
    "actuator_torque",
    "advance",
    "pack_parameters",
    "rhs",
    "sdirk2_step",
    "state_scale",
]
