"""The run description of an arm under its impedance controller: a circuit's run
description (:class:`~hydromj.machine_spec.MachineSpec`: the run, the supply, every vane
and valve) and the controller's, edited by ``--set NAME=VALUE``:

- ``controller=impedance|servos``: ``servos`` turns the description into a circuit's
  (:class:`~hydromj.machine_spec.MachineSpec` of the same scene, run, supply and
  hydraulics): position servos on the joints, ``servo.*`` and ``waypoints.*`` then taken;
- ``controller.space=joint|task``, ``controller.variant=paper|robust``,
  ``controller.force_source=sensor|pressures`` (the wrist sensor's wrench, or the
  pressures' estimate of it);
- ``controller.joint.FIELD`` (:class:`~hydromj.control.ImpedanceParams`, per joint),
  ``controller.task.FIELD`` (:class:`~hydromj.control.arm_controller.TaskImpedanceParams`),
  ``controller.feedback.FIELD`` (:class:`~hydromj.control.arm_controller.ArmLoopGains`),
  ``controller.kinematics.FIELD`` (:class:`~hydromj.control.task_space.KinematicsParams`);
- ``task.AXIS``, ``force.AXIS`` (x, z, pitch) and ``joint.JOINT`` = ``"t0 v0 t1 v1 ..."``;
- ``nominal.FIELD``, ``payload.FIELD``, ``surface.FIELD``
  (:mod:`hydromj.arm_params`).

Every value is checked where it lands, naming the field and its allowed range.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from hydromj.arm_params import NominalModelParams, PayloadParams, SurfaceParams
from hydromj.control.arm_controller import (
    TASK_AXES,
    ArmLoopGains,
    TaskImpedanceParams,
    check_force_source,
    check_space,
)
from hydromj.control.impedance_controller import check_variant
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.control.task_space import KinematicsParams
from hydromj.errors import ParameterError, SceneError
from hydromj.machine_spec import MachineSpec, _number, as_text, json_kind, table_items
from hydromj.params import check_value, field_names, replace_checked
from hydromj.sim.arm_run import ArmRun
from hydromj.sim.arm_scene import ArmScene, arm_from_circuit
from hydromj.sim.machine_run import check_waypoints

KIND = "arm"
"""The ``kind`` of an arm's run description."""


def is_arm_json(text: str) -> bool:
    """Whether a JSON run description is an arm's (:meth:`ArmSpec.to_json`)."""
    return json_kind(text) == KIND


_CONTROLLER_GROUPS = {
    "joint": ("joint_impedance", ImpedanceParams),
    "task": ("task_impedance", TaskImpedanceParams),
    "feedback": ("loop_gains", ArmLoopGains),
    "kinematics": ("kinematics", KinematicsParams),
}
_PLAIN_GROUPS = {
    "nominal": ("nominal", NominalModelParams),
    "payload": ("payload", PayloadParams),
}
_SERIES = {"task": "task_waypoints", "force": "force_waypoints", "joint": "joint_waypoints"}


@dataclasses.dataclass(frozen=True)
class ArmSpec(MachineSpec):
    """One run of an arm's scene, completely (the circuit's part as :class:`MachineSpec`)."""

    fast_path: bool = True  # the compiled tick loop (False: the Python loop, the same rows)
    space: str | None = None  # None: the scene's
    variant: str = "paper"  # or "robust": the elbow's contact-robust feed-forward
    force_source: str = "sensor"  # or "pressures": the wrench from the chambers, no sensor
    joint_impedance: ImpedanceParams = dataclasses.field(default_factory=ImpedanceParams)
    task_impedance: TaskImpedanceParams = dataclasses.field(default_factory=TaskImpedanceParams)
    loop_gains: ArmLoopGains = dataclasses.field(default_factory=ArmLoopGains)
    kinematics: KinematicsParams = dataclasses.field(default_factory=KinematicsParams)
    nominal: NominalModelParams = dataclasses.field(default_factory=NominalModelParams)
    payload: PayloadParams = dataclasses.field(default_factory=PayloadParams)
    surface: tuple[tuple[str, float], ...] = ()
    task_waypoints: tuple[tuple[str, tuple[float, ...]], ...] = ()
    force_waypoints: tuple[tuple[str, tuple[float, ...]], ...] = ()
    joint_waypoints: tuple[tuple[str, tuple[float, ...]], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        data = super().to_dict()
        data["kind"] = KIND
        del data["servo"], data["waypoints"], data["impedance"]  # they follow its controller
        data["controller"] = {
            "space": self.space,
            "variant": self.variant,
            "force_source": self.force_source,
            **{
                group: dataclasses.asdict(getattr(self, attr))
                for group, (attr, _) in _CONTROLLER_GROUPS.items()
            },
        }
        for group, (attr, _) in _PLAIN_GROUPS.items():
            data[group] = dataclasses.asdict(getattr(self, attr))
        data["surface"] = dict(self.surface)
        for group, attr in _SERIES.items():
            data[f"{group}_waypoints"] = {k: list(v) for k, v in getattr(self, attr)}
        return data

    RUN_WORDS: ClassVar[str] = "an arm's run"
    SCENE_WORDS: ClassVar[str] = (
        "an arm (impedance control of its vanes in joint or task space, or position servos: "
        "controller=servos)"
    )
    SET_GROUPS: ClassVar[str] = (
        "controller, run.*, controller.*, surface.*, nominal.*, payload.*, task.*, force.*, "
        "joint.*, supply.*, hydraulics.*"
    )

    TABLES: ClassVar[tuple[str, ...]] = (
        "run",
        "controller",
        "supply",
        "hydraulics",
        *_PLAIN_GROUPS,
        "surface",
        *(f"{group}_waypoints" for group in _SERIES),
    )

    @classmethod
    def kind_name(cls) -> str:
        return KIND

    @classmethod
    def of_scene(cls, scene: str) -> ArmSpec:
        """The run of ``scene`` as it stands: its controller's and its run's settings the
        scene chooses (``hydromj:controller:GROUP:FIELD``, ``hydromj:run:FIELD``) over the
        defaults; on a machine without a wrist sensor the wrench from the pressures."""
        spec = cls(scene=scene)
        arm = spec.arm_scene()
        if not arm.has_wrist_sensor:  # no sensor: the pressures' estimate is its wrench
            spec = dataclasses.replace(spec, force_source="pressures")
        try:
            return spec.with_changes(dict(arm.settings))
        except ParameterError as exc:
            raise SceneError(f"scene {scene}: {exc}") from None

    def field_classes(self) -> dict[tuple[str, ...], type]:
        classes = super().field_classes()
        del classes[("servo",)]
        classes |= {("controller", g): cls for g, (_, cls) in _CONTROLLER_GROUPS.items()}
        classes |= {(g,): cls for g, (_, cls) in _PLAIN_GROUPS.items()}
        return classes | {("surface",): SurfaceParams}

    @staticmethod
    def _changes_from(data: Mapping[str, Any]) -> dict[str, str]:
        changes = MachineSpec._changes_from(data)
        controller = data.get("controller", {})
        if not isinstance(controller, Mapping):
            raise ParameterError("[controller] must be a table (space, variant and its groups)")
        for name, value in controller.items():
            if isinstance(value, Mapping):
                for field, number in table_items(controller, name):
                    key = f"controller.{name}.{field}"
                    changes[key] = as_text(key, number)
            elif value is not None:
                changes[f"controller.{name}"] = as_text(f"controller.{name}", value)
        for group in (*_PLAIN_GROUPS, "surface"):
            for name, value in table_items(data, group):
                changes[f"{group}.{name}"] = as_text(f"{group}.{name}", value)
        for group in _SERIES:
            for name, values in table_items(data, f"{group}_waypoints"):
                changes[f"{group}.{name}"] = as_text(f"{group}.{name}", values)
        return changes

    def value(self, key: str) -> Any:
        if key == "controller":
            return "impedance"
        group, _, rest = key.partition(".")
        if group == "controller":
            if rest == "space":
                return self.space or self.arm_scene().space
            if rest == "variant":
                return self.variant
            if rest == "force_source":
                return self.force_source
            sub, _, field = rest.partition(".")
            if sub in _CONTROLLER_GROUPS:
                attr, cls = _CONTROLLER_GROUPS[sub]
                if field in field_names(cls):
                    return getattr(getattr(self, attr), field)
        if group in _PLAIN_GROUPS and rest in field_names(_PLAIN_GROUPS[group][1]):
            return getattr(getattr(self, _PLAIN_GROUPS[group][0]), rest)
        if group == "surface" and rest in field_names(SurfaceParams):
            return getattr(self.surface_params(), rest)
        return super().value(key)

    def _changed(self, name: str, text: Any) -> MachineSpec:
        text = str(text)
        group, _, rest = name.partition(".")
        if name == "controller":
            return self._with_controller(text.strip())
        if group == "controller":
            if rest == "space":
                check_space(text.strip())
                return dataclasses.replace(self, space=text.strip())
            if rest == "variant":
                check_variant(text.strip())
                return dataclasses.replace(self, variant=text.strip())
            if rest == "force_source":
                check_force_source(text.strip())
                return dataclasses.replace(self, force_source=text.strip())
            sub, _, field = rest.partition(".")
            if sub in _CONTROLLER_GROUPS and field:
                attr, _ = _CONTROLLER_GROUPS[sub]
                changed = _replaced(getattr(self, attr), field, name, text)
                return dataclasses.replace(self, **{attr: changed})
            raise ParameterError(
                f"--set {name}: unknown; the controller takes controller.space, "
                "controller.variant, controller.force_source, "
                + ", ".join(f"controller.{g}.FIELD" for g in _CONTROLLER_GROUPS)
            )
        if group in _PLAIN_GROUPS and rest:
            attr, _ = _PLAIN_GROUPS[group]
            return dataclasses.replace(
                self, **{attr: _replaced(getattr(self, attr), rest, name, text)}
            )
        if group == "surface" and rest:
            value = _number(name, text)
            try:
                check_value(SurfaceParams, rest, value)
            except ParameterError as exc:
                raise ParameterError(f"--set {name}: {exc}") from None
            kept = tuple(item for item in self.surface if item[0] != rest)
            return dataclasses.replace(self, surface=(*kept, (rest, value)))
        if group in _SERIES and rest:
            if group != "joint" and rest not in TASK_AXES:
                raise ParameterError(
                    f"--set {name}: unknown axis {rest!r}; known: {', '.join(TASK_AXES)}"
                )
            values = tuple(_number(name, word) for word in text.replace(",", " ").split())
            check_waypoints(name, values)
            attr = _SERIES[group]
            kept = tuple(w for w in getattr(self, attr) if w[0] != rest)
            return dataclasses.replace(self, **{attr: (*kept, (rest, values))})
        if group in ("servo", "waypoints", "impedance"):
            raise ParameterError(
                f"--set {name}: an arm's joints follow its impedance controller, not position "
                "servos or a vane's own (controller.*, task.AXIS, force.AXIS, joint.JOINT); "
                "--set controller=servos first puts position servos on them"
            )
        return super()._changed(name, text)

    def _with_controller(self, controller: str) -> MachineSpec:
        """``controller=impedance`` (its own: this spec) or ``servos``: the circuit's
        description of the same scene, run, supply and hydraulics, position servos on every
        joint (the arm's controller settings, which servos do not read, left behind)."""
        if controller == "impedance":
            return self
        if controller != "servos":
            raise ParameterError(
                f"--set controller={controller}: an arm takes impedance (its own controller, "
                "in joint or task space) or servos (a position servo on each joint)"
            )
        return MachineSpec(
            **{f.name: getattr(self, f.name) for f in dataclasses.fields(MachineSpec)}
        )

    def arm_scene(self) -> ArmScene:
        """The arm's scene, compiled and checked, with this spec's hydraulic changes."""
        return arm_from_circuit(self.circuit_scene())

    def surface_params(self) -> SurfaceParams:
        """The surface's contact: the scene's, with this spec's changes."""
        return replace_checked(self.arm_scene().surface, dict(self.surface))

    def build(self) -> ArmRun:
        arm = self.arm_scene()

        def tables(items):
            return {name: np.reshape(values, (-1, 2)) for name, values in items}

        return ArmRun(
            arm,
            duration_s=self.duration_s,
            space=self.space,
            joint_impedance=self.joint_impedance,
            task_impedance=self.task_impedance,
            loop_gains=self.loop_gains,
            kinematics=self.kinematics,
            nominal=self.nominal,
            payload=self.payload,
            surface=replace_checked(arm.surface, dict(self.surface)),
            task_waypoints=tables(self.task_waypoints),
            force_waypoints=tables(self.force_waypoints),
            joint_waypoints=tables(self.joint_waypoints),
            timestep_s=self.timestep_s,
            control_rate_hz=self.control_rate_hz,
            variant=self.variant,
            fast_path=self.fast_path,
            force_source=self.force_source,
        )


def _replaced(params: Any, field: str, name: str, text: str) -> Any:
    """``params`` with ``field`` set from ``text``, checked against its range."""
    try:
        return replace_checked(params, {field: _number(name, text)})
    except ParameterError as exc:
        raise ParameterError(f"--set {name}: {exc}") from None
