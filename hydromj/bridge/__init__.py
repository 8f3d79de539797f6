"""The MuJoCo bridge: the hydraulic actuator as MuJoCo's process-global actuator callbacks.

- :mod:`~hydromj.bridge.actuator`: one actuator of one simulation (its place, parameters, step);
- :mod:`~hydromj.bridge.hub`: the one owner of the callbacks (installed once, never swapped);
- :mod:`~hydromj.bridge.structs`: the struct fields the callbacks read, found in this build;
- :mod:`~hydromj.bridge.blocks`: what an actuator carries in the model and data for them;
- :mod:`~hydromj.bridge.native_callbacks`: the numba ``cfunc``s MuJoCo calls as C functions.
"""

from hydromj.bridge.actuator import ActuatorSpec, HydraulicActuator
from hydromj.bridge.hub import HUB, CallbackHub

__all__ = ["HUB", "ActuatorSpec", "CallbackHub", "HydraulicActuator"]
