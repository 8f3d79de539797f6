"""What a sweep measures of each run of a circuit scene (one row of its table): tracking,
pressures, saturation, the supply's sag and energy, whether the actuators still swing at the
end, and the design rule's verdict beside it, named with their units; NaN where a failed run
has nothing to say."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hydromj.sim.machine_traces import force_trace, position_trace
from hydromj.sim.recorder import Result

CAVITATION_PA = 1e5
"""A chamber below this absolute pressure [Pa] counts as cavitating (the oil's air comes out
of solution near atmospheric pressure)."""

CIRCUIT_METRICS = {
    "max_tracking_error": "largest |position - reference| of any actuator [m or rad]",
    "final_tracking_error": "largest |position - reference| at the end [m or rad]",
    "peak_pressure_pa": "highest chamber pressure of any actuator [Pa]",
    "min_pressure_pa": "lowest chamber pressure of any actuator [Pa]",
    "cavitating": "a chamber fell below 1 bar absolute",
    "saturated_fraction": "share of ticks where some valve ran at its rated current [1]",
    "peak_force": "largest |force| (cylinder) or |torque| (vane) of any actuator [N or N·m]",
    "supply_min_pa": "lowest supply pressure [Pa]",
    "supply_sag_pa": "the supply's start less its lowest [Pa]",
    "pump_energy_j": "what the supply delivered above tank pressure [J]",
    "relief_energy_j": "heat in the relief valve [J]",
    "work_j": "the pressures' work on the actuators [J]",
    "final_swing": "largest peak-to-peak position of any actuator over the run's last second "
    "[m or rad]",
    "oscillating": "still swinging over the last second, every waypoint behind it (more than "
    "0.1 mm or 0.1 mrad peak to peak); None where a waypoint moves then",
    "rule": "the design rule's verdict where the run holds still, at its end (smooth, "
    "oscillatory, unstable; none: no held state; empty: not judged)",
    "rule_smooth": "the rule's verdict is smooth (1) or not (0)",
    "rule_stable": "the rule's loop is stable (1) or not (0)",
    "rule_frequency_hz": "the rule's least damped mode [Hz]",
    "rule_damping_ratio": "that mode's damping ratio [1]",
    "diverged": "the run stopped: a non-finite state, a failed step, a pressure past proof",
    "error": "why the run stopped early (empty when it completed)",
}
"""Each metric's name and meaning (the columns of a circuit sweep's table)."""
SWING_LIMIT = 1e-4
"""The peak-to-peak swing over a run's last second [m or rad] above which its actuators are
still moving: the boom's servos held still to under 1e-6 m where the design rule said
smooth, and swung 9-13 mm where it said oscillatory, unstable or found no held state
(docs/servo_design.json)."""
SWING_WINDOW_S = 1.0
"""The final stretch of a run the swing is measured over [s]."""


def circuit_metrics(
    actuators: list[tuple[str, str, float]], result: Result, last_waypoint_s: float = 0.0
) -> dict[str, Any]:
    """The metrics of one run (the rule's columns empty: :func:`rule_metrics` fills them):
    ``actuators`` are each one's name, kind and rated current [A]; ``last_waypoint_s`` [s]
    the latest waypoint of any (the swing judges the run after it)."""
    row: dict[str, Any] = dict.fromkeys(CIRCUIT_METRICS, math.nan)
    row["rule"] = ""
    row["oscillating"] = None
    row["error"] = result.error or ""
    row["diverged"] = bool(result.error)
    row["cavitating"] = False
    if not result.traces or len(result.traces["time_s"]) == 0:
        return row
    errors, finals, pressures, forces, saturated = [], [], [], [], []
    for name, kind, rated in actuators:
        error = np.abs(
            result[position_trace(name, kind)] - result[position_trace(name, kind, "reference")]
        )
        errors.append(error.max())
        finals.append(error[-1])
        pressures += [result[f"pressure/{name}/cap_pa"], result[f"pressure/{name}/rod_pa"]]
        forces.append(np.abs(result[force_trace(name, kind)]).max())
        saturated.append(np.abs(result[f"valve/{name}/current_a"]) >= rated * (1 - 1e-12))
    chambers = np.concatenate(pressures)
    supply = result["supply/pressure_pa"]
    row |= {
        "max_tracking_error": float(max(errors)),
        "final_tracking_error": float(max(finals)),
        "peak_pressure_pa": float(chambers.max()),
        "min_pressure_pa": float(chambers.min()),
        "cavitating": bool(chambers.min() < CAVITATION_PA),
        "saturated_fraction": float(np.any(saturated, axis=0).mean()),
        "peak_force": float(max(forces)),
        "supply_min_pa": float(supply.min()),
        "supply_sag_pa": float(supply[0] - supply.min()),
        "pump_energy_j": float(result["energy/pump_j"][-1]),
        "relief_energy_j": float(result["energy/relief_j"][-1]),
        "work_j": float(result["energy/work_j"][-1]),
    }
    time_s = result["time_s"]
    # the run's end: its last row is its last tick's start
    end_s = time_s[-1] + float(result.metadata["control_period_s"])
    window = time_s >= end_s - SWING_WINDOW_S
    swing = max(
        float(np.ptp(result[position_trace(name, kind)][window])) for name, kind, _ in actuators
    )
    row["final_swing"] = swing
    if not result.error and end_s - SWING_WINDOW_S >= last_waypoint_s:
        row["oscillating"] = bool(swing > SWING_LIMIT)
    return row


def machine_metrics(run, result: Result) -> dict[str, Any]:
    """:func:`circuit_metrics` of a finished (or failed) :class:`~hydromj.sim.machine_run.
    MachineRun`: its actuators, and the time its last setpoint comes to rest (its servos'
    last waypoint, an impedance vane's trajectory and desired torque: one that never stops
    leaves the swing unjudged)."""
    actuators = [
        (b.member.name, b.actuator.kind, b.valve.rated_current_a) for b in run.plant.spec.branches
    ]
    return circuit_metrics(actuators, result, run.last_setpoint()[1])
