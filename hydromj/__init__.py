"""hydromj: hydraulic actuators and model-based impedance control in MuJoCo."""

__version__ = "0.1.0"
