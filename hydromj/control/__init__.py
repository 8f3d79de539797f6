"""Control: trajectories and controllers; pure Python, no MuJoCo import."""

from hydromj.control.base import Controller, ControlOutput, Measurement, saturate
from hydromj.control.pd_servo import PDGains, PDServo
from hydromj.control.trajectories import (
    TRAJECTORIES,
    Cycloid,
    Setpoint,
    Step,
    Trajectory,
)

__all__ = [
    "TRAJECTORIES",
    "ControlOutput",
    "Controller",
    "Cycloid",
    "Measurement",
    "PDGains",
    "PDServo",
    "Setpoint",
    "Step",
    "Trajectory",
    "saturate",
]
