"""The run description of a model with a hydraulic circuit: the scene, the run's step and
length, the servo, each actuator's waypoints and every hydraulic parameter, edited by
``--set NAME=VALUE`` as the elbow's :class:`~hydromj.spec.RunSpec` is:

- ``run.duration_s``, ``run.timestep_s``, ``run.control_rate_hz``, ``run.fast_path``;
- ``servo.FIELD`` (:class:`~hydromj.control.servo.CylinderServoParams`), every actuator's,
  and ``servo.NAME.FIELD``, one actuator's (over what its model declares,
  ``hydromj:NAME:servo:FIELD``);
- ``waypoints.CYLINDER="t0 x0 t1 x1 ..."`` [s, m];
- ``supply.FIELD`` (:class:`~hydromj.circuit_params.SupplyParams`);
- ``impedance.NAME.…``: the paper's impedance controller on vane ``NAME``
  (:mod:`hydromj.impedance_spec`);
- ``hydraulics.NAME.cylinder.FIELD`` (or ``.vane.FIELD``) and ``hydraulics.NAME.valve.FIELD``
  (:class:`~hydromj.circuit_params.CylinderParams`, :class:`~hydromj.circuit_params.VaneParams`,
  :class:`~hydromj.circuit_params.SpoolValveParams` or, for a jet pipe,
  :class:`~hydromj.circuit_params.JetPipeValveParams`); a folded vane's
  ``hydraulics.NAME.rotor.FIELD`` (:class:`~hydromj.params.RotorParams`).

Every value is checked where it lands, naming the field and its allowed range.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from hydromj import impedance_spec
from hydromj.bridge.circuit_blocks import Branch, CircuitSpec
from hydromj.circuit_params import (
    CylinderParams,
    JetPipeValveParams,
    SpoolValveParams,
    SupplyParams,
    VaneParams,
)
from hydromj.control.servo import CylinderServoParams
from hydromj.errors import ParameterError, did_you_mean
from hydromj.model.catalog import resolve_scene
from hydromj.model.mjcf import scene_digest
from hydromj.params import RotorParams, check_value, field_names, is_flag, replace_checked
from hydromj.sim.circuit_scene import CircuitScene, check_travel, load_circuit_scene
from hydromj.sim.machine_control import JointImpedance
from hydromj.sim.machine_run import MachineRun, check_waypoints
from hydromj.sim.run_config import RunConfig
from hydromj.text_formats import field_comment, parse_json, toml_tables

KIND = "circuit"
"""The ``kind`` of a circuit's run description (the elbow's carry none)."""

_GROUPS = {
    "cylinder": CylinderParams,
    "vane": VaneParams,
    "valve": SpoolValveParams,
    "rotor": RotorParams,
}
"""An actuator's parameter groups under ``hydraulics.NAME.``."""
_VALVES = (SpoolValveParams, JetPipeValveParams)
"""What ``hydraulics.NAME.valve.`` may be: the branch's valve kind is its scene's."""


def group_class(group: str, field: str) -> type | None:
    """The parameter class of ``hydraulics.NAME.GROUP.FIELD``: a valve's field is a spool
    valve's or a jet pipe's, whichever has it (the scene's valve checks it again)."""
    if group == "valve":
        return next((cls for cls in _VALVES if field in field_names(cls)), SpoolValveParams)
    return _GROUPS.get(group)


def canonical_key(key: str) -> str:
    """A ``--set`` key in the grammar every machine shares, as a circuit's spec stores it:
    ``controller.servo.FIELD`` is ``servo.FIELD``; any other key as given."""
    if key.startswith("controller.servo."):
        return "servo." + key[len("controller.servo.") :]
    return key


def json_kind(text: str) -> str | None:
    """The ``kind`` of a JSON run description (``circuit``, ``arm``; None: the elbow's, or
    not one)."""
    try:
        data = json.loads(text)
    except ValueError:
        return None
    return data.get("kind") if isinstance(data, dict) else None


def is_circuit_json(text: str) -> bool:
    """Whether a JSON run description is a circuit scene's (:meth:`MachineSpec.to_json`)."""
    return json_kind(text) == KIND


def kind_article(kind: str) -> str:
    """``a circuit``, ``an arm``."""
    return ("an " if kind[:1] in "aeiou" else "a ") + kind


def relative_scene(scene: str, base_dir: Path) -> str:
    """A relative scene path read from the description file's folder when the file is there
    (a built-in name and an absolute path stay as they are)."""
    path = Path(scene)
    if path.suffix == "" or path.is_absolute() or not (base_dir / path).is_file():
        return scene
    return str(base_dir / path)


def table_items(data: Mapping[str, Any], group: str) -> list[tuple[str, Any]]:
    """The ``NAME = VALUE`` pairs of one group of a description, refused unless a table."""
    table = data.get(group, {})
    if not isinstance(table, Mapping):
        raise ParameterError(f"[{group}] must be a table of NAME = VALUE")
    return [(str(name), value) for name, value in table.items()]


def as_text(key: str, value: Any) -> str:
    """A description's value as ``--set`` text: a flag, a number, a series of numbers (a
    waypoint table), a word; anything else refused by its key."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int | float):
        return repr(float(value))
    if isinstance(value, list | tuple) and all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in value
    ):
        return " ".join(repr(float(v)) for v in value)
    if isinstance(value, str):
        return value
    raise ParameterError(f"{key} = {value!r}: expected a number, true/false or a list of numbers")


def nested_hydraulics(items: list) -> dict[str, dict[str, dict[str, Any]]]:
    """``[[NAME, GROUP, FIELD, VALUE], ...]`` as tables ``{NAME: {GROUP: {FIELD: VALUE}}}``."""
    tables: dict[str, dict[str, dict[str, Any]]] = {}
    for actuator, group, name, value in items:
        tables.setdefault(actuator, {}).setdefault(group, {})[name] = value
    return tables


def hydraulics_items(hydraulics: Any) -> list[tuple[str, str, str, Any]]:
    """A description's actuator changes as ``(NAME, GROUP, FIELD, VALUE)``: JSON's list of
    four or TOML's tables ``[hydraulics.NAME.GROUP]``; any other shape refused."""
    shape = ParameterError(
        "hydraulics must be tables [hydraulics.NAME.GROUP] of FIELD = VALUE (GROUP: "
        f"{', '.join(_GROUPS)}), or a list of [NAME, GROUP, FIELD, VALUE]"
    )
    if isinstance(hydraulics, Mapping):
        items = []
        for actuator, groups in hydraulics.items():
            if not isinstance(groups, Mapping):
                raise shape
            for group, fields in groups.items():
                if not isinstance(fields, Mapping):
                    raise shape
                items += [(str(actuator), str(group), str(f), v) for f, v in fields.items()]
        return items
    if not isinstance(hydraulics, list | tuple) or not all(
        isinstance(item, list | tuple) and len(item) == 4 for item in hydraulics
    ):
        raise shape
    return [(str(a), str(g), str(f), v) for a, g, f, v in hydraulics]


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
    try:
        check_value(cls, field, value)
    except ParameterError as exc:
        raise ParameterError(f"--set {name}: {exc}") from None
    return value


@dataclasses.dataclass(frozen=True)
class MachineSpec:
    """One run of a circuit scene, completely."""

    scene: str
    duration_s: float = 3.0
    timestep_s: float | None = None  # None: the scene's <option timestep>
    control_rate_hz: float = 1000.0
    fast_path: bool = True  # the compiled tick loop (False: the Python loop, the same rows)
    servo: CylinderServoParams = dataclasses.field(default_factory=CylinderServoParams)
    actuator_servos: tuple[tuple[str, str, float], ...] = ()  # actuator, field, value
    waypoints: tuple[tuple[str, tuple[float, ...]], ...] = ()
    supply: tuple[tuple[str, float | bool], ...] = ()
    hydraulics: tuple[tuple[str, str, str, float], ...] = ()  # actuator, group, field, value
    impedance: tuple[
        tuple[str, JointImpedance], ...
    ] = ()  # the vanes the paper's controller drives

    @classmethod
    def of_scene(cls, scene: str) -> MachineSpec:
        """The run of ``scene`` as it stands, before any change."""
        return cls(scene=scene)

    def with_changes(self, changes: Mapping[str, Any]) -> MachineSpec:
        """This spec with ``--set`` style changes applied in order (text, or numbers as a
        sweep's points give them)."""
        spec = self
        for name, text in changes.items():
            spec = spec._changed(name, text)
        return spec

    def to_dict(self) -> dict[str, Any]:
        """The whole spec as plain data (JSON's), ``kind`` marking it a circuit's."""
        return {
            "kind": KIND,
            "scene": self.scene,
            "run": {
                "duration_s": self.duration_s,
                "timestep_s": self.timestep_s,
                "control_rate_hz": self.control_rate_hz,
                "fast_path": self.fast_path,
            },
            "servo": {**dataclasses.asdict(self.servo), **self._actuator_servo_tables()},
            "waypoints": {name: list(values) for name, values in self.waypoints},
            "supply": dict(self.supply),
            "hydraulics": [list(item) for item in self.hydraulics],
            "impedance": impedance_spec.to_dict(self.impedance),
        }

    def _actuator_servo_tables(self) -> dict[str, dict[str, float]]:
        """Each actuator's own servo changes, as ``[servo.NAME]`` tables."""
        tables: dict[str, dict[str, float]] = {}
        for name, field, value in self.actuator_servos:
            tables.setdefault(name, {})[field] = value
        return tables

    RUN_WORDS: ClassVar[str] = "a circuit's run"
    """What it describes, in a refusal's words."""
    SCENE_WORDS: ClassVar[str] = (
        "a hydraulic circuit (position servos on its actuators along their waypoints, the "
        "paper's impedance controller on the vanes impedance.NAME.* names)"
    )
    """What its scene is, in a refusal's words."""
    SET_GROUPS: ClassVar[str] = (
        "controller=servos, run.*, servo.*, waypoints.*, impedance.*, supply.*, hydraulics.*"
    )
    """The ``--set`` groups it takes."""
    FLAG_KEYS: ClassVar[dict[str, str | None]] = {}
    """The command line's own flags it takes: none (the elbow's ``--controller``,
    ``--trajectory`` and ``--pin-model`` are refused, naming what it takes)."""
    DESIGN_RULE: ClassVar[str] = "loop"
    """What ``hydromj design`` judges of it: its loop where it holds still
    (:func:`hydromj.design.machine_loop.machine_loop_verdict`)."""

    TABLES: ClassVar[tuple[str, ...]] = (
        "run",
        "servo",
        "waypoints",
        "supply",
        "hydraulics",
        "impedance",
    )
    """The groups of :meth:`to_dict` beside ``kind`` and ``scene``."""

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], base_dir: Path | None = None) -> MachineSpec:
        """The spec :meth:`to_dict` wrote, or a partial one (a group may list only some
        fields; the rest: the scene's and the defaults), every value checked again. A
        relative scene path is taken from ``base_dir`` (the description file's folder)
        when the file is there."""
        if not isinstance(data, Mapping):
            raise ParameterError("a run description is a table of groups")
        kind = cls.kind_name()
        if data.get("kind") != kind:
            raise ParameterError(
                f"not {kind_article(kind)} run description (kind {data.get('kind')!r})"
            )
        unknown = sorted(set(data) - {"kind", "scene", *cls.TABLES})
        if unknown:
            raise ParameterError(
                f"{kind} run description: unknown key(s) {', '.join(unknown)}; "
                f"{did_you_mean(unknown[0], ('kind', 'scene', *cls.TABLES))}known: kind, "
                f"scene, {', '.join(cls.TABLES)}"
            )
        if not isinstance(data.get("scene"), str):
            raise ParameterError(f"{kind} run description: scene must be a name or a path")
        scene = data["scene"]
        if base_dir is not None:
            scene = relative_scene(scene, base_dir)
        return cls.of_scene(scene).with_changes(cls._changes_from(data))

    @classmethod
    def kind_name(cls) -> str:
        """The ``kind`` its descriptions carry."""
        return KIND

    @staticmethod
    def _changes_from(data: Mapping[str, Any]) -> dict[str, str]:
        """The ``--set`` changes that rebuild the circuit's part of :meth:`to_dict`: every
        name it holds, so an unknown one is refused by name."""
        changes: dict[str, str] = {}
        for group in ("run", "servo", "waypoints", "supply"):
            for name, value in table_items(data, group):
                if group == "servo" and isinstance(value, Mapping):  # [servo.NAME]
                    for field, number in table_items(data["servo"], name):
                        key = f"servo.{name}.{field}"
                        changes[key] = as_text(key, number)
                elif value is not None:
                    changes[f"{group}.{name}"] = as_text(f"{group}.{name}", value)
        for actuator, group, name, value in hydraulics_items(data.get("hydraulics", [])):
            key = f"hydraulics.{actuator}.{group}.{name}"
            changes[key] = as_text(key, value)
        changes |= impedance_spec.changes_from(data.get("impedance", {}), as_text)
        return changes

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON."""
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_json(cls, text: str, base_dir: Path | None = None) -> MachineSpec:
        """The spec :meth:`to_json` wrote."""
        return cls.from_dict(parse_json(text), base_dir)

    def parameter_lines(self) -> list[str]:
        """``hydromj params``: the supply, each actuator's cylinder or vane and its valve and
        the controllers, with what ``--set`` names (headers start with ``#``)."""
        from hydromj.params_table import circuit_parameter_table

        return circuit_parameter_table(self)

    def to_toml(self) -> str:
        """TOML of :meth:`to_dict` (every value reads back exactly), each field commented
        with its unit, allowed range and source; the actuators' changes as tables
        ``[hydraulics.NAME.GROUP]``."""
        data = self.to_dict()
        data["hydraulics"] = nested_hydraulics(data["hydraulics"])
        classes = self.field_classes()

        def comment(path: tuple[str, ...], name: str) -> str:
            if len(path) == 3 and path[0] == "hydraulics":
                return field_comment(group_class(path[2], name), name)
            if path and path[0] == "impedance":
                return impedance_spec.comment(path, name, self.impedance)
            if len(path) == 2 and path[0] == "servo":  # one actuator's [servo.NAME]
                return field_comment(CylinderServoParams, name, source=False)
            if path and path[-1].endswith("waypoints"):
                return "  # t0 v0 t1 v1 ... [s, and m, rad, N or N·m]"
            return field_comment(classes.get(path), name, source=path != ("run",))

        lines = [
            f"# hydromj run description ({self.kind_name()}): `hydromj run --spec THIS_FILE` "
            "runs it. SI units.",
            "# [supply] and [hydraulics] list what this run changes from the scene's",
            "# (`hydromj params SCENE` lists every field); a group may list only some fields.",
        ]
        return "\n".join(lines + toml_tables(data, comment)) + "\n"

    def field_classes(self) -> dict[tuple[str, ...], type]:
        """The parameter class behind each table of :meth:`to_dict` (its comments' source)."""
        return {("run",): RunConfig, ("servo",): CylinderServoParams, ("supply",): SupplyParams}

    def key(self) -> str:
        """A stable hash of the content and of the scene's files (hex, 20 digits), as
        :meth:`hydromj.spec.RunSpec.key`."""
        canonical = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        scene = scene_digest(resolve_scene(self.scene))
        return hashlib.sha256(f"{canonical}\n{scene}".encode()).hexdigest()[:20]

    def value(self, key: str) -> Any:
        """The present value of a ``--set`` key (what a sweep's table shows)."""
        key = canonical_key(key)
        if key == "controller":
            return "servos"
        group, _, rest = key.partition(".")
        if group == "run" and rest in ("duration_s", "timestep_s", "control_rate_hz", "fast_path"):
            return getattr(self, rest)
        if group == "servo" and rest in field_names(CylinderServoParams):
            return getattr(self.servo, rest)
        if group == "servo" and "." in rest:
            actuator, _, field = rest.partition(".")
            own = {(a, f): v for a, f, v in self.actuator_servos}
            if (actuator, field) in own:
                return own[(actuator, field)]
            if field in field_names(CylinderServoParams):
                with self.build() as run:
                    if actuator in run.actuator_servos:
                        return getattr(run.actuator_servos[actuator], field)
        if group == "impedance":
            return impedance_spec.value(self.impedance, key)
        # A value this spec sets is its own: read without building the circuit, so that a
        # point whose fields clash (a bore below its rod) still shows what it was.
        own = {f"supply.{k}": v for k, v in self.supply}
        own |= {f"hydraulics.{a}.{g}.{f}": v for a, g, f, v in self.hydraulics}
        if key in own:
            return own[key]
        circuit = self.circuit_scene().circuit
        if group == "supply" and rest in field_names(SupplyParams):
            return getattr(circuit.supply, rest)
        if group == "hydraulics":
            actuator, _, tail = rest.partition(".")
            kind, _, field = tail.partition(".")
            for b in circuit.branches:
                if b.member.name == actuator:
                    owners = {"valve": b.valve, "rotor": b.rotor}
                    owner = owners.get(kind, b.actuator)
                    if owner is not None and field in field_names(type(owner)):
                        return getattr(owner, field)
        if group == "waypoints":
            for name, values in self.waypoints:
                if name == rest:
                    return " ".join(f"{v:g}" for v in values)
        raise ParameterError(f"{key}: not a parameter of this circuit run")

    def _changed(self, name: str, text: Any) -> MachineSpec:
        text = str(text).lower() if isinstance(text, bool) else str(text)
        name = canonical_key(name)
        if name == "controller":
            if text.strip() != "servos":
                raise ParameterError(
                    f"--set controller={text.strip()}: a circuit's actuators take position "
                    "servos (servos); the paper's controller goes on a vane by "
                    "impedance.NAME.*, and an arm's scene described afresh takes its own"
                )
            return self
        group, _, rest = name.partition(".")
        if group == "run" and rest == "fast_path":
            return dataclasses.replace(self, fast_path=_flag(name, text))
        if group == "run" and rest in ("duration_s", "timestep_s", "control_rate_hz"):
            value = _typed(RunConfig, rest, name, text)  # the elbow's run's ranges
            return dataclasses.replace(self, **{rest: value})
        if group == "servo" and "." in rest:  # servo.NAME.FIELD: one actuator's
            actuator, _, field = rest.partition(".")
            value = _typed(CylinderServoParams, field, name, text)
            kept = tuple(a for a in self.actuator_servos if a[:2] != (actuator, field))
            return dataclasses.replace(self, actuator_servos=(*kept, (actuator, field, value)))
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
            kept = tuple(item for item in self.supply if item[0] != rest)
            return dataclasses.replace(self, supply=(*kept, (rest, value)))
        if group == "impedance":
            changed = impedance_spec.changed(self.impedance, name, text, _number)
            return dataclasses.replace(self, impedance=changed)
        if group == "hydraulics":
            actuator, _, tail = rest.partition(".")
            kind, _, field = tail.partition(".")
            if actuator and field and kind in _GROUPS:
                value = _typed(group_class(kind, field), field, name, text)
                kept = tuple(h for h in self.hydraulics if h[:3] != (actuator, kind, field))
                return dataclasses.replace(self, hydraulics=(*kept, (actuator, kind, field, value)))
        raise ParameterError(
            f"--set {name}: unknown; a circuit scene takes run.duration_s, run.timestep_s, "
            "run.control_rate_hz, servo.FIELD, servo.NAME.FIELD, waypoints.CYLINDER, supply.FIELD, "
            "hydraulics.NAME.cylinder.FIELD, hydraulics.NAME.vane.FIELD, "
            "hydraulics.NAME.valve.FIELD, hydraulics.NAME.rotor.FIELD, "
            f"{impedance_spec.KEYS}"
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
        folded = {b.member.name for b in circuit.branches if b.rotor is not None}
        for actuator, group, *_ in self.hydraulics:
            if actuator not in kinds:
                raise ParameterError(
                    f"hydraulics.{actuator}: no such actuator (the model's: {', '.join(kinds)})"
                )
            if group == "rotor" and actuator not in folded:
                raise ParameterError(
                    f"hydraulics.{actuator}.rotor: {actuator!r} is not a folded vane (it "
                    "declares no rotor in its scene)"
                )
            if group not in ("valve", "rotor") and group != kinds[actuator]:
                raise ParameterError(
                    f"hydraulics.{actuator}.{group}: {actuator!r} is a {kinds[actuator]} "
                    f"(hydraulics.{actuator}.{kinds[actuator]}.FIELD)"
                )
        supply = replace_checked(circuit.supply, dict(self.supply))
        branches = []
        for b in circuit.branches:
            mine = [(k, f, v) for c, k, f, v in self.hydraulics if c == b.member.name]
            own = {f: v for k, f, v in mine if k == b.actuator.kind}
            actuator = replace_checked(b.actuator, own)
            try:
                valve = replace_checked(b.valve, {f: v for k, f, v in mine if k == "valve"})
            except ParameterError as exc:
                kind = "jet pipe" if b.valve.kind == "jet_pipe" else "spool valve"
                raise ParameterError(
                    f"hydraulics.{b.member.name}.valve ({b.member.name!r} has a {kind}): {exc}"
                ) from None
            rotor = b.rotor
            if rotor is not None:
                rotor = replace_checked(rotor, {f: v for k, f, v in mine if k == "rotor"})
            branches.append(Branch(b.member, valve, actuator, rotor))
        changed = CircuitSpec(circuit.supply_member, supply, tuple(branches))
        check_travel(scene.model, changed)
        return changed

    def ticks_compiled(self) -> bool:
        """Whether this run takes the compiled machine loop, read without building it: the
        fast path on (an arm's too: its controller's tick is compiled with it; an impedance
        vane's too: its setpoints are built-in kinds) and no Python MuJoCo callback."""
        from hydromj.bridge.hub import python_callbacks

        return self.fast_path and not python_callbacks()

    def build(self) -> MachineRun:
        """The run this spec describes."""
        waypoints = {name: np.reshape(values, (-1, 2)) for name, values in self.waypoints}
        return MachineRun(
            self.circuit_scene(),
            duration_s=self.duration_s,
            servo=self.servo,
            waypoints=waypoints,
            timestep_s=self.timestep_s,
            servos=self._actuator_servo_tables(),
            control_rate_hz=self.control_rate_hz,
            fast_path=self.fast_path,
            impedance=dict(self.impedance),
        )

    @property
    def scene_name(self) -> str:
        """The scene's name (its file's stem)."""
        return Path(self.scene).stem
