"""Index layout of the hydraulic state vector and of the packed parameter vector.

The right-hand side works on flat float64 arrays (no Python objects in the inner loop), so
that SciPy, the MuJoCo callback and a compiled fast path all call the very same function.
"""

from __future__ import annotations

import numpy as np

from hydromj.hydraulics.jit import jitable
from hydromj.params import HydraulicParams, RotorParams, field_names

# Hydraulic state (MuJoCo activation block of the actuator), SI units.
MOTOR_CURRENT = 0  # torque-motor effective current after hysteresis and lag [A]
TIP_POSITION = 1  # jet-pipe tip deflection [m]
TIP_VELOCITY = 2  # jet-pipe tip velocity [m/s]
PORT1_PRESSURE = 3  # receiver/port pressure, side 1 [Pa]
PORT2_PRESSURE = 4  # receiver/port pressure, side 2 [Pa]
LINE1_FLOW = 5  # line flow port 1 -> chamber 1 [m^3/s]
LINE2_FLOW = 6  # line flow port 2 -> chamber 2 [m^3/s]
CHAMBER1_PRESSURE = 7  # chamber 1 pressure P1 [Pa]
CHAMBER2_PRESSURE = 8  # chamber 2 pressure P2 [Pa]
N_STATES = 9
"""The hydraulic states: the whole activation of an actuator that drives its joint directly."""

# A folded actuator (:class:`~hydromj.params.RotorParams`) carries its vane rotor too.
ROTOR_ANGLE = 9  # vane rotor angle theta_v [rad]
ROTOR_SPEED = 10  # vane rotor speed omega_v [rad/s]
N_ROTOR_STATES = 11
"""The activation of a folded actuator: the hydraulic states, then the rotor's two."""
LINK_ANGLE = 11  # inside the implicit block only: the link's angle, moving at its step-start speed
N_BLOCK_STATES = 12
"""The states of a folded actuator's implicit block: its activation and the link's angle."""

PRESSURE_STATES = (PORT1_PRESSURE, PORT2_PRESSURE, CHAMBER1_PRESSURE, CHAMBER2_PRESSURE)
"""The absolute pressures among the states: never negative."""

STATE_NAMES = (
    "motor_current_a",
    "tip_position_m",
    "tip_velocity_m_s",
    "port1_pressure_pa",
    "port2_pressure_pa",
    "line1_flow_m3_s",
    "line2_flow_m3_s",
    "chamber1_pressure_pa",
    "chamber2_pressure_pa",
)

ROTOR_STATE_NAMES = ("rotor_angle_rad", "rotor_speed_rad_s")
"""A folded actuator's two activation states after the hydraulic ones."""

# Inputs: valve current and the vane's mechanical state.
CURRENT = 0  # commanded valve current [A]
VANE_ANGLE = 1  # [rad]
VANE_SPEED = 2  # [rad/s]
N_INPUTS = 3

# Packed parameters: the HydraulicParams fields in declaration order, then derived values.
_FIELDS = (
    "supply_pressure_pa",
    "return_pressure_pa",
    "bulk_modulus_pa",
    "entrained_air_fraction",
    "oil_density_kg_m3",
    "discharge_coefficient",
    "laminar_transition_pa",
    "rated_current_a",
    "hysteresis_half_width_a",
    "torque_motor_lag_s",
    "valve_natural_frequency_rad_s",
    "valve_damping_ratio",
    "tip_gain_m_per_a",
    "flow_force_m_per_pa",
    "jet_radius_m",
    "receiver_offset_m",
    "spill_ratio",
    "clearance_area_m2",
    "port_volume_m3",
    "chamber_volume_m3",
    "displacement_m3_per_rad",
    "leakage_m3_per_s_pa",
)
(
    P_SUPPLY,
    P_RETURN,
    P_BULK,
    P_AIR,
    P_RHO,
    P_CD,
    P_PLAM,
    P_IRATED,
    P_HYST,
    P_LAG,
    P_WN,
    P_ZETA,
    P_TIPGAIN,
    P_FLOWFORCE,
    P_RADIUS,
    P_OFFSET,
    P_SPILL,
    P_CLEAR,
    P_VPORT,
    P_VCHAMBER,
    P_DV,
    P_LEAK,
) = range(len(_FIELDS))
P_LINE_R = len(_FIELDS)  # laminar line resistance [Pa·s/m^3]
P_LINE_I = P_LINE_R + 1  # line inertance [kg/m^4]
# The rotor of a folded actuator (RotorParams, in its field order); zeros: none.
P_ROTOR_INERTIA = P_LINE_I + 1  # J_v [kg·m^2]
P_ROTOR_DAMPING = P_ROTOR_INERTIA + 1  # [N·m·s/rad]
P_SHAFT_STIFFNESS = P_ROTOR_DAMPING + 1  # K_s [N·m/rad]
P_SHAFT_DAMPING = P_SHAFT_STIFFNESS + 1  # c_s [N·m·s/rad]
N_PARAMS = P_SHAFT_DAMPING + 1


def pack_parameters(params: HydraulicParams, rotor: RotorParams | None = None) -> np.ndarray:
    """Flat float64 parameter vector for the right-hand side (see the ``P_*`` indices)."""
    values = [float(getattr(params, name)) for name in _FIELDS]
    values += [params.line_resistance_pa_s_m3, params.line_inertance_kg_m4]
    values += (
        [float(getattr(rotor, name)) for name in field_names(RotorParams)] if rotor else [0.0] * 4
    )
    return np.array(values, dtype=np.float64)


@jitable
def activation_size(p: np.ndarray) -> int:
    """How many activation states the actuator of packed parameters ``p`` has:
    :data:`N_ROTOR_STATES` when it carries a rotor, else :data:`N_STATES`."""
    return N_ROTOR_STATES if p[P_ROTOR_INERTIA] > 0.0 else N_STATES


def state_scale(params: HydraulicParams) -> np.ndarray:
    """Typical magnitude of each state [its unit], for scaled Newton solves and tolerances."""
    flow = params.displacement_m3_per_rad * 10.0  # a fast vane motion [m^3/s]
    scale = np.empty(N_STATES)
    scale[MOTOR_CURRENT] = params.rated_current_a
    scale[TIP_POSITION] = params.jet_radius_m
    scale[TIP_VELOCITY] = params.jet_radius_m * params.valve_natural_frequency_rad_s
    scale[PORT1_PRESSURE] = scale[PORT2_PRESSURE] = params.supply_pressure_pa
    scale[LINE1_FLOW] = scale[LINE2_FLOW] = flow
    scale[CHAMBER1_PRESSURE] = scale[CHAMBER2_PRESSURE] = params.supply_pressure_pa
    return scale


def block_scale(params: HydraulicParams) -> np.ndarray:
    """:func:`state_scale` for every state an implicit block may carry (the first
    :data:`N_STATES`, or all :data:`N_BLOCK_STATES` with a rotor): angles 1 rad, the rotor's
    speed 10 rad/s (a fast vane motion, as the flows' scale)."""
    scale = np.ones(N_BLOCK_STATES)
    scale[:N_STATES] = state_scale(params)
    scale[ROTOR_SPEED] = 10.0
    return scale
