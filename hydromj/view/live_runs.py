"""What a live session runs: the elbow's :class:`~hydromj.sim.Simulation`, or a circuit's or
an arm's run (:class:`~hydromj.sim.machine_run.MachineRun`,
:class:`~hydromj.sim.arm_run.ArmRun`), behind one small interface: reset, tick, the row's
names, the overlay's lines and what the mouse's push amounts to."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

import mujoco
import numpy as np

from hydromj.hydraulics.circuit import N_POWERS
from hydromj.sim.loop import control_tick, recorded_names
from hydromj.sim.machine_run import MachineRun
from hydromj.sim.machine_traces import flat_names, force_trace, position_trace
from hydromj.sim.measure import applied_torque
from hydromj.sim.simulation import Simulation
from hydromj.view.overlay import elbow_lines, machine_lines

Record = Callable[[Sequence[float]], None]
Push = tuple[tuple[str, float], ...]
"""What the mouse's push amounts to: quantities, each its unit and value (SI)."""


class LiveRun(Protocol):
    """A run a live session can tick by hand."""

    name: str
    names: tuple[str, ...]  # the row's traces
    model: mujoco.MjModel
    data: mujoco.MjData
    period_s: float  # the controller's tick [s]
    where: str  # the scene, its file and what controls it, in words

    def reset(self) -> None:
        """Back to the start, ready to tick."""

    def tick(self, record: Record) -> Sequence[float]:
        """One tick: its row (:attr:`names`) handed to ``record`` before a step that may
        fail, then the plant advanced; the row."""

    def push(self) -> Push:
        """What the mouse's push amounts to now."""

    def lines(self, row: dict[str, float], push: Push) -> list[tuple[str, str]]:
        """The overlay's lines for ``row`` and the push."""

    def metadata(self) -> dict[str, Any]: ...


def live_run(run: Simulation | MachineRun) -> LiveRun:
    """A run behind the live interface: the elbow's simulation or a machine's run (the one
    place the viewer tells them apart, until the elbow runs as a one-vane circuit)."""
    return MachineLive(run) if isinstance(run, MachineRun) else ElbowLive(run)


class ElbowLive:
    """The elbow's simulation: the push is its torque about the joint [N·m]."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.name = sim.plant.name
        self.names, aliases = recorded_names(sim.plant, sim.controller)
        self._flat = flat_names(aliases)  # the overlay reads the paper's names
        self.model, self.data = sim.model, sim.data
        self.period_s = sim.plant.period_s
        self.where = f"{sim.scene.name} ({sim.scene.path.name}), {sim.control_words()}"

    def reset(self) -> None:
        self.sim.reset()

    def tick(self, record: Record) -> Sequence[float]:
        values = control_tick(self.sim.plant, self.sim.controller)
        record(values)
        self.sim.plant.advance()
        return values

    def push(self) -> Push:
        torque = applied_torque(self.model, self.data, self.sim.scene.elbow_dof_adr)
        return (("N·m on the joint", torque),)

    def lines(self, row: dict[str, float], push: Push) -> list[tuple[str, str]]:
        return elbow_lines({self._flat.get(k, k): v for k, v in row.items()}, push[0][1])

    def metadata(self) -> dict[str, Any]:
        return self.sim.metadata()


class MachineLive:
    """A circuit's run (position servos) or an arm's (impedance control): the push is the
    size of the forces [N] and torques [N·m] applied from outside, each body's summed (an
    arm's wrist sensor reads one on its tool as a wrench from outside, and its controller
    yields to it)."""

    def __init__(self, run: MachineRun) -> None:
        self.run = run
        self.name = run.scene.name
        self.names = tuple(run.names)
        self.model, self.data = run.plant.model, run.plant.data
        self.period_s = run.period_s
        path = run.scene.path
        self.where = f"{path.stem} ({path.name}), hydraulic circuit, {run.control_words()}"
        self._energy = np.zeros(N_POWERS)

    def reset(self) -> None:
        self.run.reset()
        self._energy[:] = 0.0

    def tick(self, record: Record) -> Sequence[float]:
        return self.run.tick(self._energy, record)  # the row recorded before the steps

    def push(self) -> Push:
        applied = self.data.xfrc_applied
        force = float(np.linalg.norm(applied[:, :3], axis=1).sum())
        torque = float(np.linalg.norm(applied[:, 3:], axis=1).sum())
        return (("N", force), ("N·m", torque))

    def lines(self, row: dict[str, float], push: Push) -> list[tuple[str, str]]:
        run = self.run
        actuators = [
            (
                name,
                kind,
                row[position_trace(name, kind)],
                row[position_trace(name, kind, "reference")],
                row[f"pressure/{name}/cap_pa"],
                row[f"pressure/{name}/rod_pa"],
                row[f"valve/{name}/current_a"],
                row[force_trace(name, kind)],
            )
            for name, kind in zip(run.cylinders, run.kinds, strict=True)
        ]
        task = run.task_point(row)
        return machine_lines(actuators, row["supply/pressure_pa"], task, push[0][1], push[1][1])

    def metadata(self) -> dict[str, Any]:
        return self.run.metadata()
