"""Control: trajectories, the impedance controller and its parts, the PD servo; pure Python,
no MuJoCo import."""

from hydromj.control.base import Controller, ControlOutput, Measurement, saturate
from hydromj.control.design import ContactDesign, design_contact, settled_contact_torque
from hydromj.control.feedback import Feedback, FeedbackGains
from hydromj.control.impedance_controller import ImpedanceController
from hydromj.control.impedance_filter import ImpedanceFilter, ImpedanceParams
from hydromj.control.open_loop import OpenLoop
from hydromj.control.pd_servo import PDGains, PDServo
from hydromj.control.reduced_model import ReducedModel
from hydromj.control.trajectories import (
    TORQUE_PROFILES,
    TRAJECTORIES,
    ConstantTorque,
    Cycloid,
    InOut,
    Ramp,
    RampTorque,
    Setpoint,
    Sine,
    Step,
    TorqueSetpoint,
    Trajectory,
)

__all__ = [
    "TORQUE_PROFILES",
    "TRAJECTORIES",
    "ConstantTorque",
    "ContactDesign",
    "ControlOutput",
    "Controller",
    "Cycloid",
    "Feedback",
    "FeedbackGains",
    "ImpedanceController",
    "ImpedanceFilter",
    "ImpedanceParams",
    "InOut",
    "Measurement",
    "OpenLoop",
    "PDGains",
    "PDServo",
    "Ramp",
    "RampTorque",
    "ReducedModel",
    "Setpoint",
    "Sine",
    "Step",
    "TorqueSetpoint",
    "Trajectory",
    "design_contact",
    "saturate",
    "settled_contact_torque",
]
