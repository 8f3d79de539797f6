"""The MuJoCo bridge: the hydraulic actuator as MuJoCo's process-global actuator callbacks.

- :mod:`~hydromj.bridge.actuator`: one actuator of one simulation (its place, parameters, step);
- :mod:`~hydromj.bridge.hub`: the one owner of the callbacks, dispatching per model;
- :mod:`~hydromj.bridge.slots`: the registry through which the native callbacks find their data;
- :mod:`~hydromj.bridge.native_callbacks`: the numba ``cfunc``s MuJoCo calls as C functions.
"""

from hydromj.bridge.actuator import ActuatorSpec, HydraulicActuator
from hydromj.bridge.hub import HUB, CallbackHub

__all__ = ["HUB", "ActuatorSpec", "CallbackHub", "HydraulicActuator"]
