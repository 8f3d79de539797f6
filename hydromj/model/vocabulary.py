"""The ``<custom>`` vocabulary: the ``hydromj:...`` names each loader reads, and the check that
a scene names nothing else (a misspelled name is refused, never dropped in silence)."""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

import mujoco

from hydromj.control.arm_controller import TASK_AXES
from hydromj.errors import SceneError, did_you_mean
from hydromj.model.mjcf import ARM_TEXT, turned_joints

CONTROLLER_GROUPS = ("joint", "task", "feedback", "kinematics")
"""The arm controller's groups a scene may set fields of (``hydromj:controller:GROUP:FIELD``,
the run description's ``controller.GROUP.FIELD``)."""

if TYPE_CHECKING:
    from hydromj.bridge.circuit_blocks import CircuitSpec


CUSTOM_PREFIX = "hydromj:"
"""What every ``<custom>`` entry hydromj reads is named after."""


def check_custom_names(model: mujoco.MjModel, claims: Sequence[str], scene: str) -> None:
    """Every ``<numeric>`` and ``<text>`` named ``hydromj:...`` is one the scene's loader
    reads (``claims``: regular expressions a whole name must match); one that matches none
    is refused, with what the scene takes (a misspelled name was dropped in silence, where a
    misspelled field is refused)."""
    patterns = [re.compile(claim) for claim in claims]
    for kind in (mujoco.mjtObj.mjOBJ_NUMERIC, mujoco.mjtObj.mjOBJ_TEXT):
        count = model.nnumeric if kind == mujoco.mjtObj.mjOBJ_NUMERIC else model.ntext
        for i in range(count):
            name = mujoco.mj_id2name(model, kind, i) or ""
            if name.startswith(CUSTOM_PREFIX) and not any(p.fullmatch(name) for p in patterns):
                tag = "numeric" if kind == mujoco.mjtObj.mjOBJ_NUMERIC else "text"
                readable = [claim.replace("[^:]+", "FIELD") for claim in claims]
                plain = [claim for claim in claims if re.escape(claim) == claim]
                raise SceneError(
                    f'scene {scene}: <{tag} name="{name}"> names nothing hydromj reads here; '
                    f"{did_you_mean(name, plain)}(this scene takes {', '.join(readable)})"
                )


ENVIRONMENT_CLAIMS = ("hydromj:environment", "hydromj:environment:[^:]+")
"""The names of the environment a scene was written from (its kind and its numbers), any
scene's: the elbow's, a circuit's, an arm's."""


def elbow_claims(actuator_name: str) -> list[str]:
    """The ``<custom>`` names an elbow scene's loader reads (:func:`check_custom_names`)."""
    name = re.escape(actuator_name)
    return [
        "hydromj:description",
        *ENVIRONMENT_CLAIMS,
        f"hydromj:{name}",
        f"hydromj:{name}:[^:]+",
        f"hydromj:{name}:rotor:[^:]+",
    ]


def circuit_claims(circuit: CircuitSpec, servos: bool = True) -> list[str]:
    """The ``<custom>`` names a circuit scene's loader reads
    (:func:`~hydromj.model.vocabulary.check_custom_names`): the supply's kind and fields, each
    branch's kind, its actuator's, valve's and rotor's fields, its waypoints and (``servos``:
    not an arm's, whose controller drives every joint) its servo's fields."""
    supply = re.escape(circuit.supply_member.name)
    claims = ["hydromj:description", f"hydromj:{supply}", f"hydromj:{supply}:[^:]+"]
    for b in circuit.branches:
        name = re.escape(b.member.name)
        claims += [
            f"hydromj:{name}",
            f"hydromj:{name}:{b.actuator.kind}:[^:]+",
            f"hydromj:{name}:valve:[^:]+",
            f"hydromj:{name}:rotor:[^:]+",
            f"hydromj:waypoints:{name}",
        ]
        if servos:
            claims.append(f"hydromj:{name}:servo:[^:]+")
    return claims


def declares_arm(model: mujoco.MjModel) -> bool:
    """Whether ``model`` declares an arm (``<text name="hydromj:arm">``)."""
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, ARM_TEXT) >= 0


def arm_claims(model: mujoco.MjModel, circuit) -> list[str]:
    """The ``<custom>`` names an arm's loader reads beyond its circuit's
    (:func:`~hydromj.model.vocabulary.check_custom_names`): the arm's sensors and space, its
    controller's settings the scene chooses (``hydromj:controller:GROUP:FIELD``) and its
    run's length (``hydromj:run:duration_s``), the task
    path and forces per axis, the joints' paths, the surface and its fields, or its ground's."""
    axes = "|".join(TASK_AXES)
    joints = []
    for b in circuit.branches:
        for joint in turned_joints(model, b.member.actuator_id):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint) or ""
            joints.append(re.escape(name))
    return [
        ARM_TEXT,
        f"{ARM_TEXT}:space",
        f"hydromj:controller:({'|'.join(CONTROLLER_GROUPS)}):[^:]+",
        "hydromj:run:duration_s",
        f"hydromj:task:({axes})",
        f"hydromj:force:({axes})",
        f"hydromj:joint:({'|'.join(joints)})",
        "hydromj:surface",
        "hydromj:surface:[^:]+",
        "hydromj:ground",
        "hydromj:ground:[^:]+",
    ]
