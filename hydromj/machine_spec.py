"""The run description of a model with a hydraulic circuit: the scene, the run's step and
length, the servo, each actuator's waypoints and every hydraulic parameter, edited by
``--set NAME=VALUE`` as the elbow's :class:`~hydromj.spec.RunSpec` is:

- ``run.duration_s``, ``run.timestep_s``, ``run.control_rate_hz``;
- ``servo.FIELD`` (:class:`~hydromj.sim.machine_run.CylinderServoParams`);
- ``waypoints.CYLINDER="t0 x0 t1 x1 ..."`` [s, m];
- ``supply.FIELD`` (:class:`~hydromj.circuit_params.SupplyParams`);
- ``hydraulics.NAME.cylinder.FIELD`` (or ``.vane.FIELD``) and ``hydraulics.NAME.valve.FIELD``
  (:class:`~hydromj.circuit_params.CylinderParams`, :class:`~hydromj.circuit_params.VaneParams`,
  :class:`~hydromj.circuit_params.SpoolValveParams`).

Every value is checked where it lands, naming the field and its allowed range.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from hydromj.bridge.circuit_blocks import Branch, CircuitSpec
from hydromj.circuit_params import CylinderParams, SpoolValveParams, SupplyParams, VaneParams
from hydromj.errors import ParameterError
from hydromj.params import check_value, field_names, is_flag, replace_checked
from hydromj.sim.circuit_scene import CircuitScene, check_travel, load_circuit_scene
from hydromj.sim.machine_run import CylinderServoParams, MachineRun, check_waypoints

_GROUPS = {"cylinder": CylinderParams, "vane": VaneParams, "valve": SpoolValveParams}
"""An actuator's parameter groups under ``hydraulics.NAME.``."""


def _number(name: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ParameterError(f"--set {name}={text!r}: expected a number") from None


def _flag(name: str, text: str) -> bool:
    lowered = text.strip().lower()
    if lowered in ("true", "1", "yes"):
        return True
    if lowered in ("false", "0", "no"):
        return False
    raise ParameterError(f"--set {name}={text!r}: expected true or false")


def _typed(cls: type, field: str, name: str, text: str) -> float | bool:
    if field in field_names(cls) and is_flag(cls, field):
        return _flag(name, text)
    value = _number(name, text)
    check_value(cls, field, value)
    return value


@dataclasses.dataclass(frozen=True)
class MachineSpec:
    """One run of a circuit scene, completely."""

    scene: str
    duration_s: float = 3.0
    timestep_s: float | None = None  # None: the scene's <option timestep>
    control_rate_hz: float = 1000.0
    servo: CylinderServoParams = dataclasses.field(default_factory=CylinderServoParams)
    waypoints: tuple[tuple[str, tuple[float, ...]], ...] = ()
    supply: tuple[tuple[str, float | bool], ...] = ()
    hydraulics: tuple[tuple[str, str, str, float], ...] = ()  # actuator, group, field, value

    def with_changes(self, changes: Mapping[str, str]) -> MachineSpec:
        """This spec with ``--set`` style changes applied in order."""
        spec = self
        for name, text in changes.items():
            spec = spec._changed(name, text)
        return spec

    def _changed(self, name: str, text: str) -> MachineSpec:
        group, _, rest = name.partition(".")
        if group == "run" and rest in ("duration_s", "timestep_s", "control_rate_hz"):
            value = _number(name, text)
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(f"{name} = {value!r} must be positive")
            return dataclasses.replace(self, **{rest: value})
        if group == "servo":
            return dataclasses.replace(
                self, servo=replace_checked(self.servo, {rest: _number(name, text)})
            )
        if group == "waypoints" and rest:
            values = tuple(_number(name, word) for word in text.replace(",", " ").split())
            check_waypoints(rest, values)
            kept = tuple(w for w in self.waypoints if w[0] != rest)
            return dataclasses.replace(self, waypoints=(*kept, (rest, values)))
        if group == "supply" and rest:
            value = _typed(SupplyParams, rest, name, text)
            return dataclasses.replace(self, supply=(*self.supply, (rest, value)))
        if group == "hydraulics":
            actuator, _, tail = rest.partition(".")
            kind, _, field = tail.partition(".")
            if actuator and field and kind in _GROUPS:
                value = _typed(_GROUPS[kind], field, name, text)
                return dataclasses.replace(
                    self, hydraulics=(*self.hydraulics, (actuator, kind, field, value))
                )
        raise ParameterError(
            f"--set {name}: unknown; a circuit scene takes run.duration_s, run.timestep_s, "
            "run.control_rate_hz, servo.FIELD, waypoints.CYLINDER, supply.FIELD, "
            "hydraulics.NAME.cylinder.FIELD, hydraulics.NAME.vane.FIELD, "
            "hydraulics.NAME.valve.FIELD"
        )

    def circuit_scene(self) -> CircuitScene:
        """The scene, compiled and checked, with this spec's hydraulic changes (checked
        again against the contract)."""
        scene = load_circuit_scene(self.scene)
        return dataclasses.replace(scene, circuit=self.apply(scene))

    def apply(self, scene: CircuitScene) -> CircuitSpec:
        """The scene's circuit with this spec's supply and actuator changes."""
        circuit = scene.circuit
        kinds = {b.member.name: b.actuator.kind for b in circuit.branches}
        for actuator, group, *_ in self.hydraulics:
            if actuator not in kinds:
                raise ParameterError(
                    f"hydraulics.{actuator}: no such actuator (the model's: {', '.join(kinds)})"
                )
            if group != "valve" and group != kinds[actuator]:
                raise ParameterError(
                    f"hydraulics.{actuator}.{group}: {actuator!r} is a {kinds[actuator]} "
                    f"(hydraulics.{actuator}.{kinds[actuator]}.FIELD)"
                )
        supply = replace_checked(circuit.supply, dict(self.supply))
        branches = []
        for b in circuit.branches:
            mine = [(k, f, v) for c, k, f, v in self.hydraulics if c == b.member.name]
            actuator = replace_checked(b.actuator, {f: v for k, f, v in mine if k != "valve"})
            valve = replace_checked(b.valve, {f: v for k, f, v in mine if k == "valve"})
            branches.append(Branch(b.member, valve, actuator))
        changed = CircuitSpec(circuit.supply_member, supply, tuple(branches))
        check_travel(scene.model, changed)
        return changed

    def build(self) -> MachineRun:
        """The run this spec describes."""
        waypoints = {name: np.reshape(values, (-1, 2)) for name, values in self.waypoints}
        return MachineRun(
            self.circuit_scene(),
            duration_s=self.duration_s,
            servo=self.servo,
            waypoints=waypoints,
            timestep_s=self.timestep_s,
            control_rate_hz=self.control_rate_hz,
        )

    @property
    def scene_name(self) -> str:
        """The scene's name (its file's stem)."""
        return Path(self.scene).stem
