"""What a sweep measures of each run of a circuit scene (one row of its table): tracking,
pressures, saturation and the supply's sag and energy, named with their units; NaN where a
failed run has nothing to say."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hydromj.sim.machine_run import force_trace, position_trace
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
    "diverged": "the run stopped: a non-finite state, a failed step, a pressure past proof",
    "error": "why the run stopped early (empty when it completed)",
}
"""Each metric's name and meaning (the columns of a circuit sweep's table)."""


def circuit_metrics(actuators: list[tuple[str, str, float]], result: Result) -> dict[str, Any]:
    """The metrics of one run: ``actuators`` are each one's name, kind and rated current
    [A]."""
    row: dict[str, Any] = dict.fromkeys(CIRCUIT_METRICS, math.nan)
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
    return row
