"""Run descriptions of any machine, from a scene, a JSON text or a file: the one place that
tells which description a scene takes, from what its MJCF declares: the elbow's
:class:`~hydromj.spec.RunSpec` (a jet-pipe vane and the paper's controller), a circuit's
:class:`~hydromj.machine_spec.MachineSpec` (a supply and its branches, position servos) or
an arm's :class:`~hydromj.arm_spec.ArmSpec` (a circuit with the impedance controller for
its joints). Every one of them takes ``with_changes``, ``to_json``/``from_json``, ``key()``
and ``build()``, and :func:`hydromj.run_batch` runs them mixed."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hydromj.arm_spec import KIND as ARM_KIND
from hydromj.arm_spec import ArmSpec
from hydromj.errors import ParameterError
from hydromj.machine_spec import KIND as CIRCUIT_KIND
from hydromj.machine_spec import MachineSpec
from hydromj.model.catalog import resolve_scene
from hydromj.model.mjcf import is_arm_scene, is_circuit_scene
from hydromj.sim.scene import DEFAULT_SCENE
from hydromj.spec import RunSpec
from hydromj.text_formats import parse_json, parse_toml, read_description

RunDescription = RunSpec | MachineSpec
"""A run of any machine, described completely (an :class:`~hydromj.arm_spec.ArmSpec` is a
:class:`~hydromj.machine_spec.MachineSpec`)."""
KINDS: dict[str | None, type] = {None: RunSpec, CIRCUIT_KIND: MachineSpec, ARM_KIND: ArmSpec}
"""Each JSON description's ``kind`` (the elbow's carries none) and its class."""


def description_class(scene: str | Path) -> type:
    """The description a scene (a built-in name or an MJCF path) takes: a circuit's where
    it declares a supply, an arm's where it also declares an arm, else the elbow's."""
    path = resolve_scene(scene)
    if not is_circuit_scene(path):
        return RunSpec
    return ArmSpec if is_arm_scene(path) else MachineSpec


def describe(
    scene: str | Path = DEFAULT_SCENE, changes: Mapping[str, Any] | None = None
) -> RunDescription:
    """The run of ``scene`` with ``changes`` (``--set``'s keys and values), in the
    description the scene takes (:func:`description_class`)."""
    spec = description_class(scene).of_scene(str(scene))
    return spec.with_changes(changes) if changes else spec


def description_from_json(text: str, base_dir: Path | None = None) -> RunDescription:
    """The description a JSON text holds, by its ``kind`` (``base_dir``: the folder a
    relative scene path is relative to)."""
    return description_from_dict(parse_json(text), base_dir)


def description_from_dict(data: Any, base_dir: Path | None = None) -> RunDescription:
    """The description of JSON's or TOML's data, by its ``kind`` (none: the elbow's)."""
    if not isinstance(data, Mapping):
        raise ParameterError("a run description is a table of groups")
    kind = data.get("kind")
    if kind not in KINDS:
        known = ", ".join(k for k in KINDS if k)
        raise ParameterError(f"run description: kind {kind!r} unknown; known: {known} or none")
    return KINDS[kind].from_dict(data, base_dir)


def description_from_file(path: str | Path) -> RunDescription:
    """The description in a ``.toml`` or ``.json`` file, any machine's (its ``kind``)."""
    path = Path(path)
    text = read_description(path)
    try:
        if path.suffix == ".json":
            spec = description_from_json(text, path.parent)
        else:
            spec = description_from_dict(parse_toml(text), path.parent)
        if isinstance(spec, MachineSpec):  # its changes against the scene's actuators, now
            spec.circuit_scene()
        return spec
    except ParameterError as exc:
        raise ParameterError(f"{path.name}: {exc}") from None


def description_text(spec: RunDescription, as_json: bool = False) -> str:
    """The whole description as a file's text: TOML, commented (or JSON), any machine's;
    :func:`description_from_file` reads either back to the same run."""
    if not as_json:
        return spec.to_toml()
    if isinstance(spec, RunSpec):
        return spec.to_json()
    return json.dumps(spec.to_dict(), indent=2, sort_keys=True) + "\n"
