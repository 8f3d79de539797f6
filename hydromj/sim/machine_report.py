"""What ``hydromj run`` says of a machine's run (:meth:`MachineRun.report
<hydromj.sim.machine_run.MachineRun.report>`; an arm's adds its task point): per actuator
its largest tracking error, peak pressure and largest force or torque; the supply's range,
the pump's energy and the work on the actuators."""

from __future__ import annotations

from collections.abc import Sequence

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
            f"{name:10s} max |error| {error * 1e3:.1f} {'mm' if linear else 'mrad'}, "
            f"peak pressure {peak / 1e5:.1f} bar, max |{'force' if linear else 'torque'}| "
            + (f"{force / 1e3:.2f} kN" if linear else f"{force:.1f} N·m")
        )
    return lines


def supply_line(stats: TraceStats) -> str:
    """The supply's pressure range, the pump's energy and the work on the actuators."""
    low, high = stats.low["supply/pressure_pa"], stats.high["supply/pressure_pa"]
    pump, work = stats.last["energy/pump_j"], stats.last["energy/work_j"]
    return (
        f"supply     {low / 1e5:.1f} to {high / 1e5:.1f} bar; pump "
        f"{pump / 1e3:.2f} kJ, work on the actuators {work / 1e3:.2f} kJ"
    )
