"""Arms: circuit scenes whose vanes or cylinders the arm's impedance controller drives, each
turning one hinge of the pitch plane (a vane on its hinge; a cylinder through a tendon or a
site pair, its lever arm MuJoCo's moment), with a task point, a wrist force/torque sensor
and, perhaps, a surface to press.

Declared through ``<custom>`` beside the circuit's declarations
(:mod:`hydromj.sim.circuit_scene`):

- ``<text name="hydromj:arm" data="TASK_SITE FORCE_SENSOR TORQUE_SENSOR [ACCELEROMETER
  [ANGULAR_ACCELERATION]]"/>``: the task point (a site on the tool), the MuJoCo ``force`` and
  ``torque`` sensors at the wrist (one site, on the tool's body: they measure what the wrist
  exerts on the tool) and, if given, an ``accelerometer`` at the tool's centre of mass, which
  lets the controller take the tool's own inertial force out of the sensor's reading, and a
  ``frameangacc`` on the tool, which takes its spin's inertial moment out too; or
  ``data="TASK_SITE"`` alone, a machine without a wrist sensor: its tool the site's body,
  the wrench its controller reacts to the pressures' estimate
  (``controller.force_source=pressures``, the only one it takes), none measured;
- ``<text name="hydromj:arm:space" data="joint|task"/>``: where the impedance acts (default
  ``joint``);
- ``<numeric name="hydromj:task:AXIS" data="t0 x0 t1 x1 ..."/>``: the task point's path per
  axis (``x``, ``z`` [m], ``pitch`` [rad]); ``hydromj:force:AXIS``: the force [N] (torque
  [N·m]) the tool should apply to the environment; ``hydromj:joint:JOINT``: a joint's path
  [rad]; each held at its start if not given;
- ``<numeric name="hydromj:controller:GROUP:FIELD" data="VALUE"/>``: the scene's own
  setting of one of the controller's fields (``GROUP`` joint, task, feedback or kinematics),
  the run description's ``controller.GROUP.FIELD`` before any change a run makes to it (a
  machine of its own scale: a boom's desired inertia is not a wrist's); likewise
  ``hydromj:run:FIELD`` (``duration_s``: a scene whose paths outlast the default 3 s);
- ``<text name="hydromj:surface" data="GEOM"/>`` with ``hydromj:surface:stiffness_n_m`` and
  ``hydromj:surface:damping_n_s_m``: the geom the tip meets, its contact set in physical
  units when the run is built; or, in place of the two numbers, the ground's own physical
  parameters (:mod:`hydromj.environments.ground`): ``<text name="hydromj:ground"
  data="loose_soil|compacted_soil|concrete_slab"/>`` and any of its fields as
  ``hydromj:ground:FIELD`` (a subgrade modulus, density, shear-wave speed, Poisson's ratio
  and bearing area), the contact's stiffness and damping computed from them.

The task space is the arm's pitch plane: every hinge turns about ±y.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np

from hydromj.arm_params import SurfaceParams
from hydromj.control.arm_controller import TASK_AXES, check_space
from hydromj.environments.ground import GROUNDS, Ground
from hydromj.errors import ParameterError, SceneError, unknown_choice
from hydromj.model.catalog import resolve_scene
from hydromj.model.mjcf import custom_numbers, custom_text, turned_joints
from hydromj.model.vocabulary import ARM_TEXT
from hydromj.params import replace_checked
from hydromj.sim.circuit_scene import CircuitScene, load_circuit_scene
from hydromj.sim.machine_run import check_waypoints


@dataclasses.dataclass(frozen=True)
class ArmScene:
    """A circuit scene with what the arm's controller needs, found and checked."""

    circuit: CircuitScene
    task_site: int
    force_adr: int  # sensordata address of the wrist's force (3, in the site's frame); -1: none
    torque_adr: int  # -1: none
    sensor_site: int  # -1: no wrist sensor
    tool_body: int
    accelerometer_adr: int  # -1: none (the tool taken at rest when reading the wrench)
    accelerometer_site: int
    angular_acceleration_adr: int  # -1: none (the tool's spin left in the moment read)
    joint_names: tuple[str, ...]  # the hinges the vanes or cylinders turn, in branch order
    dofs: tuple[int, ...]
    qpos_adrs: tuple[int, ...]
    space: str
    task_waypoints: dict[str, np.ndarray]
    force_waypoints: dict[str, np.ndarray]
    joint_waypoints: dict[str, np.ndarray]
    surface_geom: int  # -1: none
    surface: SurfaceParams
    settings: tuple[tuple[str, float], ...] = ()  # the run's controller.* and run.* keys
    ground: Ground | None = None  # the ground the surface's contact was computed from

    @property
    def name(self) -> str:
        return self.circuit.name

    @property
    def has_wrist_sensor(self) -> bool:
        """Whether the scene declares the wrist's force and torque sensors."""
        return self.force_adr >= 0

    @property
    def model(self) -> mujoco.MjModel:
        return self.circuit.model


def _sensor(model: mujoco.MjModel, name: str, kind: int, what: str) -> int:
    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
    if index < 0 or model.sensor_type[index] != kind:
        raise SceneError(f"{ARM_TEXT}: no {what} sensor named {name!r}")
    if model.sensor_objtype[index] != mujoco.mjtObj.mjOBJ_SITE:
        raise SceneError(f"{ARM_TEXT}: the {what} sensor {name!r} must sit at a site")
    if model.sensor_cutoff[index] > 0:  # the controller would read the clipped wrench
        raise SceneError(
            f"{ARM_TEXT}: the {what} sensor {name!r} has cutoff="
            f"{model.sensor_cutoff[index]:g}: MuJoCo clips its reading there, and the "
            "controller would take the clipped value for the whole (drop cutoff)"
        )
    return index


def _check_tool_body(model: mujoco.MjModel, tool: int, site_name: str) -> None:
    """The wrist sensor's body must have no joint of its own: on a body a joint turns (the
    hand), the sensor reads that joint's torque with the tool's push."""
    if model.body_jntnum[tool] > 0:
        body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, tool)
        joint = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, model.body_jntadr[tool])
        raise SceneError(
            f"{ARM_TEXT}: the wrist sensor's site {site_name!r} sits on body {body!r}, which "
            f"its own joint {joint!r} turns: the sensor would read that joint's torque with the "
            "push from outside; put the site on a body welded below the last joint (the tool)"
        )


def _check_tool_below(model: mujoco.MjModel, tool: int, joints: list[int]) -> None:
    """The wrist sensor's body hangs below every arm joint, so it feels what the tool meets."""
    ancestors = set()
    b = tool
    while b > 0:
        ancestors.add(b)
        b = int(model.body_parentid[b])
    for joint in joints:
        if int(model.jnt_bodyid[joint]) not in ancestors:
            body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, tool)
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
            raise SceneError(
                f"{ARM_TEXT}: the wrist sensor's body {body!r} does not hang below the arm's "
                f"joint {name!r}: it would not feel what the tool meets"
            )


def _turned_joint(model: mujoco.MjModel, branch) -> int:
    """The hinge a branch turns: a vane's own joint, or the one joint a cylinder's tendon or
    site pair moves (:func:`~hydromj.model.mjcf.turned_joints`)."""
    moved = turned_joints(model, branch.member.actuator_id)
    if len(moved) != 1:
        turned = ", ".join(
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or str(j) for j in moved
        )
        raise SceneError(
            f"{ARM_TEXT}: the arm's controller turns each joint by one actuator; "
            f"{branch.member.name!r} moves {len(moved)} joints ({turned or 'none'}) at the "
            "model's pose, not one"
        )
    return moved[0]


def _series(model: mujoco.MjModel, key: str) -> np.ndarray | None:
    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, key)
    if index < 0:
        return None
    start, size = model.numeric_adr[index], model.numeric_size[index]
    return check_waypoints(key, model.numeric_data[start : start + size])


def arm_from_circuit(scene: CircuitScene) -> ArmScene:
    """The arm a checked circuit scene declares; :class:`SceneError` names what is missing."""
    model = scene.model
    declared = (custom_text(model, ARM_TEXT) or "").split()
    if len(declared) not in (1, 3, 4, 5):
        raise SceneError(
            f'scene {scene.name}: <text name="{ARM_TEXT}"> must give "TASK_SITE [FORCE_SENSOR '
            'TORQUE_SENSOR [ACCELEROMETER [ANGULAR_ACCELERATION]]]", got '
            f"{' '.join(declared)!r}"
        )
    site_name = declared[0]
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site_name)
    if site < 0:
        raise SceneError(f"{ARM_TEXT}: no site named {site_name!r} for the task point")
    force_adr = torque_adr = sensor_site = -1
    if len(declared) == 1:  # no sensor to read a joint's torque: the site's body is the tool
        tool = int(model.site_bodyid[site])
    else:
        force_name, torque_name = declared[1:3]
        force = _sensor(model, force_name, mujoco.mjtSensor.mjSENS_FORCE, "force")
        torque = _sensor(model, torque_name, mujoco.mjtSensor.mjSENS_TORQUE, "torque")
        sensor_site = int(model.sensor_objid[force])
        if int(model.sensor_objid[torque]) != sensor_site:
            raise SceneError(f"{ARM_TEXT}: {force_name!r} and {torque_name!r} must share a site")
        force_adr, torque_adr = int(model.sensor_adr[force]), int(model.sensor_adr[torque])
        tool = int(model.site_bodyid[sensor_site])
        sensor_name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SITE, sensor_site)
        _check_tool_body(model, tool, sensor_name)
    accelerometer_adr, accelerometer_site = -1, -1
    if len(declared) >= 4:
        index = _sensor(model, declared[3], mujoco.mjtSensor.mjSENS_ACCELEROMETER, "accelerometer")
        accelerometer_adr = int(model.sensor_adr[index])
        accelerometer_site = int(model.sensor_objid[index])
        if int(model.site_bodyid[accelerometer_site]) != tool:
            raise SceneError(
                f"{ARM_TEXT}: the accelerometer {declared[3]!r} must sit on the tool's body, "
                "the force sensor's"
            )
    angular_acceleration_adr = -1
    if len(declared) == 5:
        kind = mujoco.mjtSensor.mjSENS_FRAMEANGACC
        index = _sensor(model, declared[4], kind, "frameangacc")
        angular_acceleration_adr = int(model.sensor_adr[index])
        if int(model.site_bodyid[int(model.sensor_objid[index])]) != tool:
            raise SceneError(
                f"{ARM_TEXT}: the frameangacc {declared[4]!r} must sit on the tool's body, "
                "the force sensor's"
            )
    names, joints, dofs, qadrs = [], [], [], []
    for b in scene.circuit.branches:
        joint = _turned_joint(model, b)
        axis = model.jnt_axis[joint]
        if model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_HINGE:
            kind = mujoco.mjtJoint(model.jnt_type[joint]).name.removeprefix("mjJNT_").lower()
            raise SceneError(
                f"{ARM_TEXT}: the arm's controller turns hinges; {b.member.name!r} moves "
                f"{mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint)!r}, a {kind}"
            )
        if not np.allclose(np.abs(axis), (0.0, 1.0, 0.0)):
            raise SceneError(
                f"{ARM_TEXT}: the task space is the pitch plane; the hinge of "
                f"{b.member.name!r} turns about {axis.tolist()}, not ±y"
            )
        names.append(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint))
        joints.append(joint)
        dofs.append(int(model.jnt_dofadr[joint]))
        qadrs.append(int(model.jnt_qposadr[joint]))
    _check_tool_below(model, tool, joints)
    space = (custom_text(model, f"{ARM_TEXT}:space") or "joint").strip()
    try:
        check_space(space)
        task = {a: w for a in TASK_AXES if (w := _series(model, f"hydromj:task:{a}")) is not None}
        forces = {
            a: w for a in TASK_AXES if (w := _series(model, f"hydromj:force:{a}")) is not None
        }
        joints = {j: w for j in names if (w := _series(model, f"hydromj:joint:{j}")) is not None}
    except ParameterError as exc:
        raise SceneError(f"scene {scene.name}: {exc}") from None
    surface_geom, surface, ground = -1, SurfaceParams(), None
    surface_name = (custom_text(model, "hydromj:surface") or "").strip()
    if surface_name:
        surface_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, surface_name)
        if surface_geom < 0:
            raise SceneError(f"hydromj:surface: no geom named {surface_name!r}")
        if int(model.geom_condim[surface_geom]) != 1:
            raise SceneError(
                f"hydromj:surface {surface_name!r}: condim {int(model.geom_condim[surface_geom])}"
                '; its stated stiffness holds only frictionless (condim="1"): with MuJoCo\'s '
                "friction rows the normal force is no longer K pen"
            )
        ground = _ground(model, scene.name)
        numbers = custom_numbers(model, "hydromj:surface:")
        if ground is not None and numbers:
            raise SceneError(
                f"scene {scene.name}: hydromj:ground and hydromj:surface:"
                f"{next(iter(numbers))} both set the surface's contact; give one"
            )
        try:
            surface = replace_checked(surface, numbers) if ground is None else ground.surface()
        except ParameterError as exc:
            raise SceneError(f"scene {scene.name}: {exc}") from None
    elif custom_text(model, "hydromj:ground") is not None:
        raise SceneError(
            f"scene {scene.name}: hydromj:ground without hydromj:surface (the geom it is)"
        )
    return ArmScene(
        scene,
        site,
        force_adr,
        torque_adr,
        sensor_site,
        tool,
        accelerometer_adr,
        accelerometer_site,
        angular_acceleration_adr,
        tuple(names),
        tuple(dofs),
        tuple(qadrs),
        space,
        task,
        forces,
        joints,
        surface_geom,
        surface,
        tuple(
            (f"{group}.{key.replace(':', '.')}", value)
            for group in ("controller", "run")
            for key, value in custom_numbers(model, f"hydromj:{group}:").items()
        ),
        ground,
    )


def _ground(model: mujoco.MjModel, scene_name: str) -> Ground | None:
    """The scene's ground (``hydromj:ground``, a named ground and its fields), or None."""
    name = custom_text(model, "hydromj:ground")
    if name is None:
        return None
    name = name.strip()
    if name not in GROUNDS:
        raise SceneError(f"scene {scene_name}: {unknown_choice('hydromj:ground', name, GROUNDS)}")
    try:
        return replace_checked(GROUNDS[name], custom_numbers(model, "hydromj:ground:"))
    except ParameterError as exc:
        raise SceneError(f"scene {scene_name}: {exc}") from None


def load_arm_scene(name_or_path: str | Path) -> ArmScene:
    """Find, compile and check an arm's scene (its circuit, then the arm)."""
    return arm_from_circuit(load_circuit_scene(resolve_scene(name_or_path)))
