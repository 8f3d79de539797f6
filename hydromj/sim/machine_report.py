"""What ``hydromj run`` says of a machine's run (:meth:`MachineRun.report
<hydromj.sim.machine_run.MachineRun.report>`; an arm's adds its task point): per actuator
its largest tracking error, peak pressure and largest force or torque; the supply's range,
the pump's energy and the work on the actuators."""

from __future__ import annotations

from collections.abc import Sequence

from hydromj.display import scale, shown
from hydromj.sim.machine_traces import force_trace, position_trace
from hydromj.sim.summary import TraceStats


def actuator_pairs(names: Sequence[str], kinds: Sequence[str]) -> dict[str, tuple[str, str]]:
    """Each actuator's (actual, reference) position traces, by its name."""
    return {
        name: (position_trace(name, kind), position_trace(name, kind, "reference"))
        for name, kind in zip(names, kinds, strict=True)
    }


def scene_line(scene, control: str, compiled: bool) -> str:
    """The report's first line: the scene, its controllers and the loop that ticked."""
    loop = "compiled" if compiled else "Python"
    return f"scene      {scene.name} ({scene.path.name}), hydraulic circuit, {control}, {loop} loop"


def actuator_lines(names: Sequence[str], kinds: Sequence[str], stats: TraceStats) -> list[str]:
    """A line per actuator: its largest tracking error, peak pressure, largest force or
    torque."""
    lines = []
    for name, kind in zip(names, kinds, strict=True):
        error = stats.largest_difference[name]
        peak = max(stats.high[f"pressure/{name}/cap_pa"], stats.high[f"pressure/{name}/rod_pa"])
        force = stats.largest[force_trace(name, kind)]
        linear = kind == "cylinder"
        lines.append(
            f"{name:10s} max |error| "
            f"{shown('length error' if linear else 'angle error', error, '.1f')}, "
            f"peak pressure {shown('pressure', peak, '.1f')}, "
            f"max |{'force' if linear else 'torque'}| "
            + (shown("force", force, ".0f") if linear else shown("torque", force, ".1f"))
        )
    return lines


def supply_line(stats: TraceStats) -> str:
    """The supply's pressure range, the pump's energy and the work on the actuators."""
    low, high = stats.low["supply/pressure_pa"], stats.high["supply/pressure_pa"]
    pump, work = stats.last["energy/pump_j"], stats.last["energy/work_j"]
    return (
        f"supply     {low * scale('pressure'):.1f} to {shown('pressure', high, '.1f')}; pump "
        f"{shown('energy', pump, '.2f')}, work on the actuators {shown('energy', work, '.2f')}"
    )
