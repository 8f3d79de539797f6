"""Scenes: find them, compile them, and check the contract the simulation relies on.

The scene contract (README, "Scenes"):
- every MJCF file of the scene declares ``<compiler angle="radian"/>`` and none says degree;
- a hinge joint named ``elbow``: the link angle theta;
- exactly one hydraulic actuator: ``dyntype="user" gaintype="user" biastype="user"``,
  on a limited hinge with gear 1, whose parameter preset is named by ``<text
  name="hydromj:ACTUATOR" data="PRESET"/>`` and optionally overridden by ``<numeric
  name="hydromj:ACTUATOR:FIELD" data="VALUE"/>``; ``actdim`` 9 (the hydraulic states: the
  hinge is the vane) or 11, a *folded* actuator whose vane rotor and shaft ride in its
  implicit block, declared by ``<numeric name="hydromj:ACTUATOR:rotor:FIELD"/>`` for every
  :class:`~hydromj.params.RotorParams` field (the hinge is then the link it drives);
- the vane's range keeps both chamber volumes positive (for the scene's parameters and for
  any that a run sets instead: :func:`check_actuator_params`);
- a run's MuJoCo step is the scene's ``<option timestep>`` unless the run sets its own; a
  scene that declares none is refused rather than run at MuJoCo's 2 ms default.
Everything else is free: the interaction torque tau_e is read from MuJoCo's constraint forces
on the elbow, so an environment made of plain bodies and geoms needs no extra names.
"""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from hydromj.bridge import ActuatorSpec
from hydromj.environments.base import Environment
from hydromj.environments.builder import check_environment, rebuilt_text
from hydromj.environments.registry import declared_environment
from hydromj.errors import ParameterError, SceneError
from hydromj.hydraulics.layout import N_ROTOR_STATES, N_STATES
from hydromj.hydraulics.step_limits import shaft_step_problem
from hydromj.model.catalog import resolve_scene
from hydromj.model.mjcf import (
    check_radians,
    compile_model,
    custom_numbers,
    custom_text,
    include_tree,
)
from hydromj.model.vocabulary import check_custom_names, elbow_claims
from hydromj.params import HydraulicParams, RotorParams, field_names, replace_checked
from hydromj.presets import preset

ELBOW_JOINT = "elbow"
DEFAULT_SCENE = "torsional_wall"


@dataclasses.dataclass(frozen=True)
class Scene:
    """A compiled scene that satisfies the contract."""

    name: str
    path: Path
    model: mujoco.MjModel
    elbow_qpos_adr: int
    elbow_dof_adr: int
    actuator: ActuatorSpec
    timestep_declared: bool = True  # some file of the scene sets <option timestep>
    environment: Environment | None = None  # what it was built from (None: hand-made)


def start_angle(scene: Scene) -> float:
    """The elbow's angle where its runs start [rad]: the ``home`` keyframe's, else qpos0's
    (:meth:`~hydromj.sim.mujoco_plant.MujocoPlant.reset`)."""
    key = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_KEY, "home")
    qpos = scene.model.key_qpos[key] if key >= 0 else scene.model.qpos0
    return float(qpos[scene.elbow_qpos_adr])


def environment_numbers(scene: Scene) -> dict[str, float]:
    """What a scene declares about its environment in ``<numeric
    name="hydromj:environment:KEY">`` (e.g. ``angle_rad``, ``stiffness_nm_rad``); empty if
    nothing. These feed analytic references, not the physics."""
    return custom_numbers(scene.model, "hydromj:environment:")


def actuator_params(model: mujoco.MjModel, actuator_name: str) -> HydraulicParams:
    """The preset named by the model for this actuator, with the model's numeric overrides."""
    preset_name = custom_text(model, f"hydromj:{actuator_name}")
    if preset_name is None:
        raise SceneError(
            f"actuator {actuator_name!r} names no parameter preset: add <custom><text "
            f'name="hydromj:{actuator_name}" data="sarcos_elbow"/></custom>'
        )
    overrides = {
        key: value
        for key, value in custom_numbers(model, f"hydromj:{actuator_name}:").items()
        if not key.startswith(ROTOR_KEY)
    }
    try:
        return replace_checked(preset(preset_name), overrides)
    except ParameterError as exc:
        raise SceneError(f"actuator {actuator_name!r}: {exc}") from None


ROTOR_KEY = "rotor:"
"""``<numeric name="hydromj:ACTUATOR:rotor:FIELD">``: a folded actuator's rotor and shaft."""


def actuator_rotor(
    model: mujoco.MjModel,
    actuator_name: str,
    actdim: int,
    plain_states: int = N_STATES,
    folded_states: int = N_ROTOR_STATES,
) -> RotorParams | None:
    """The rotor and shaft a folded actuator declares (every :class:`RotorParams` field, with
    ``actdim`` = ``folded_states``), or None for an actuator on its vane (``actdim`` =
    ``plain_states``, no rotor numbers); anything between is refused by name. The defaults
    are the elbow's (:data:`N_STATES`, :data:`N_ROTOR_STATES`); a circuit's vane passes its
    own."""
    prefix = f"hydromj:{actuator_name}:{ROTOR_KEY}"
    numbers = custom_numbers(model, prefix)
    fields = field_names(RotorParams)
    where = f'<numeric name="{prefix}FIELD" data="..."/>'
    if actdim == plain_states:
        if numbers:
            raise SceneError(
                f"actuator {actuator_name!r} declares a rotor ({where}) but has actdim={actdim}: "
                f"a folded actuator carries its rotor in actdim={folded_states}"
            )
        return None
    if actdim != folded_states:
        raise SceneError(
            f"actuator {actuator_name!r} has actdim={actdim}, the hydraulic model needs "
            f"actdim={plain_states} (on the vane) or {folded_states} (folded: its rotor and "
            f"shaft declared by {where})"
        )
    unknown = sorted(set(numbers) - set(fields))
    missing = [f for f in fields if f not in numbers]
    if unknown or missing:
        problem = f"unknown {', '.join(unknown)}" if unknown else f"missing {', '.join(missing)}"
        raise SceneError(
            f"actuator {actuator_name!r} (actdim={actdim}, folded) must declare its rotor by "
            f"{where} for each of {', '.join(fields)}: {problem}"
        )
    try:
        return RotorParams(**numbers)
    except ParameterError as exc:
        raise SceneError(f"actuator {actuator_name!r}: {exc}") from None


def _hydraulic_actuator(model: mujoco.MjModel) -> ActuatorSpec:
    user = mujoco.mjtDyn.mjDYN_USER
    ids = [i for i in range(model.nactuator) if model.actuator_dyntype[i] == user]
    if len(ids) != 1:
        raise SceneError(
            f'the scene must have exactly one hydraulic actuator (dyntype="user"), found {len(ids)}'
        )
    i = ids[0]
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) or f"#{i}"
    if (
        model.actuator_gaintype[i] != mujoco.mjtGain.mjGAIN_USER
        or model.actuator_biastype[i] != mujoco.mjtBias.mjBIAS_USER
    ):
        raise SceneError(f'actuator {name!r} needs gaintype="user" and biastype="user"')
    rotor = actuator_rotor(model, name, int(model.actuator_actnum[i]))
    if model.actuator_ctrlnum[i] != 1:
        raise SceneError(
            f"actuator {name!r} takes {model.actuator_ctrlnum[i]} controls; the valve takes "
            "exactly one, its current [A]"
        )
    joint = int(model.actuator_trnid[i, 0])
    if (
        model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT
        or model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_HINGE
    ):
        raise SceneError(f"actuator {name!r} must drive a hinge joint (the vane)")
    if model.actuator_gear[i, 0] != 1.0:
        raise SceneError(f"actuator {name!r} must have gear 1 (torque is D_v (P1 - P2))")
    params = actuator_params(model, name)
    ctrl_adr = int(model.actuator_ctrladr[i])
    check_valve_settings(model, i, ctrl_adr, name, params.rated_current_a)
    _check_vane_travel(model, joint, params, f"the preset of actuator {name!r}")
    return ActuatorSpec(
        actuator_id=i,
        name=name,
        joint_id=joint,
        qpos_adr=int(model.jnt_qposadr[joint]),
        dof_adr=int(model.jnt_dofadr[joint]),
        act_adr=int(model.actuator_actadr[i]),
        ctrl_adr=ctrl_adr,
        params=params,
        rotor=rotor,
    )


def check_valve_settings(
    model: mujoco.MjModel, i: int, ctrl_adr: int, name: str, rated_current_a: float
) -> None:
    """MuJoCo actuator settings the hydraulic callbacks would not honour are refused, each
    by name: the callbacks read the current and write the state themselves."""
    ignored = []
    if model.actuator_ctrllimited[ctrl_adr]:  # per control, like ctrlrange
        low, high = model.actuator_ctrlrange[ctrl_adr]
        rated = rated_current_a
        if low > -rated or high < rated:
            ignored.append(
                f'ctrlrange="{low:g} {high:g}" is narrower than the valve\'s rated current '
                f"±{rated:g} A (the callbacks read the current unclamped); widen it or drop it"
            )
    check_callback_settings(model, i, name, ignored)


def check_callback_settings(
    model: mujoco.MjModel, i: int, name: str, ignored: list[str] | None = None
) -> None:
    """The settings of any hydraulic actuator, a valve's or a supply's, that MuJoCo would
    apply over its callbacks (or that would skip them) are refused, each by name, with
    ``ignored``'s (what the caller found already)."""
    ignored = list(ignored or ())
    if model.actuator_actlimited[i]:
        ignored.append("actlimited (MuJoCo would clamp the hydraulic state: drop actrange)")
    if model.actuator_actearly[i]:
        ignored.append("actearly (the callbacks choose the state the force is taken from)")
    if model.actuator_delay[i] > 0 or model.actuator_history[i, 0] > 0:
        ignored.append("delay/nsample (the valve's own dynamics carry its lag)")
    if model.actuator_forcelimited[i]:
        ignored.append("forcelimited (the force comes from the pressures, limited by the supply)")
    if model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ACTUATION:
        ignored.append('<flag actuation="disable"/> (the valve would drive nothing)')
    group = int(model.actuator_group[i])
    if 0 <= group < 31 and model.opt.disableactuator & (1 << group):
        ignored.append(
            f"actuatorgroupdisable covers its group {group} (MuJoCo would skip its callbacks: "
            "its hydraulics frozen, or a whole circuit's if it is the one that integrates it)"
        )
    if ignored:
        raise SceneError(f"actuator {name!r}: {'; '.join(ignored)}")


def _check_vane_travel(
    model: mujoco.MjModel, joint: int, params: HydraulicParams, whose: str
) -> None:
    joint_name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    travel = params.chamber_volume_m3 / params.displacement_m3_per_rad
    if not model.jnt_limited[joint] or max(abs(model.jnt_range[joint])) >= travel:
        reach = (
            f"the joint's range reaches ±{max(abs(model.jnt_range[joint])):.3g} rad"
            if model.jnt_limited[joint]
            else "the joint is not limited"
        )
        raise SceneError(
            f"vane joint {joint_name!r} must be limited within ±{travel:.3g} rad, where a chamber "
            f"volume V_0 - D_v |theta| would reach zero with {whose} (chamber_volume_m3 = "
            f"{params.chamber_volume_m3:g}, displacement_m3_per_rad = "
            f"{params.displacement_m3_per_rad:g}); {reach}"
        )


def check_rotor_step(scene: Scene, timestep_s: float) -> None:
    """A folded actuator's shaft against the MuJoCo step ``timestep_s`` [s] of a run:
    :class:`~hydromj.errors.ParameterError` naming both where the shaft cannot take it
    (:func:`~hydromj.hydraulics.step_limits.shaft_step_problem`; nothing for an actuator on
    its vane)."""
    rotor = scene.actuator.rotor
    if rotor is None:
        return
    model = scene.model
    data = mujoco.MjData(model)
    mujoco.mj_fwdPosition(model, data)  # the mass matrix at qpos0 (no callbacks)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    dof = scene.actuator.dof_adr
    inertia = float(full[dof, dof])
    problem = shaft_step_problem(
        rotor.shaft_stiffness_nm_rad, rotor.shaft_damping_nm_s_rad, inertia, timestep_s
    )
    if problem is not None:
        raise ParameterError(
            f"run.timestep_s = {timestep_s:g} s is too long for the shaft of actuator "
            f"{scene.actuator.name!r}: {problem}"
        )


def check_actuator_params(scene: Scene, params: HydraulicParams) -> None:
    """The contract checks that depend on the hydraulic parameters, for parameters a run
    sets instead of the scene's (``--set hydraulics.*``): :class:`SceneError` if they fail."""
    _check_vane_travel(scene.model, scene.actuator.joint_id, params, "these hydraulics")


def load_scene(name_or_path: str | Path) -> Scene:
    """Find, compile and check a scene; :class:`SceneError` names what is wrong."""
    path = resolve_scene(name_or_path)
    files, declared = include_tree(path)
    check_radians(files)
    scene = _checked(path, compile_model(path), declared)
    if scene.environment is not None:
        check_environment(scene.path, scene.environment)
    return scene


def rebuilt_scene(scene: Scene, env: Environment) -> Scene:
    """``scene`` with ``env`` in place of the environment it was written from, around the
    same model (compiled from text, never written; named as the scene)."""
    if scene.environment is None or type(env) is not type(scene.environment):
        raise SceneError(
            f"scene {scene.name} was not written from a {env.kind} environment, so its "
            "environment cannot be rebuilt"
        )
    return load_scene_text(rebuilt_text(env, scene.name, scene.path), scene.path)


def load_scene_text(text: str, path: Path) -> Scene:
    """A scene from MJCF ``text`` (its includes absolute), standing for the file ``path``
    (its name and folder); checked as :func:`load_scene` checks a file."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise SceneError(f"scene {path.name} is not well-formed XML: {exc}") from None
    files = [(path, root)]
    declared = False
    for include in root.iter("include"):
        tree, found = include_tree((path.parent / include.get("file", "")).resolve())
        files += tree
        declared |= found
    declared |= any(o.get("timestep") is not None for o in root.iter("option"))
    check_radians(files)
    return _checked(path, compile_model(path, text), declared)


def _checked(path: Path, model: mujoco.MjModel, declared: bool) -> Scene:
    elbow = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, ELBOW_JOINT)
    if elbow < 0 or model.jnt_type[elbow] != mujoco.mjtJoint.mjJNT_HINGE:
        raise SceneError(f"scene {path.name} has no hinge joint named {ELBOW_JOINT!r}")
    actuator = _hydraulic_actuator(model)
    if actuator.rotor is not None and actuator.joint_id != elbow:
        joint = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, actuator.joint_id)
        raise SceneError(
            f"actuator {actuator.name!r} is folded (its rotor declared) but drives joint "
            f"{joint!r}: a folded actuator's shaft turns the link, so it must drive the hinge "
            f"{ELBOW_JOINT!r}"
        )
    if not math.isfinite(model.opt.timestep) or model.opt.timestep <= 0:
        raise SceneError(f"scene {path.name}: timestep must be positive")
    check_custom_names(model, elbow_claims(actuator.name), path.name)
    return Scene(
        name=path.stem,
        path=path,
        model=model,
        elbow_qpos_adr=int(model.jnt_qposadr[elbow]),
        elbow_dof_adr=int(model.jnt_dofadr[elbow]),
        actuator=actuator,
        timestep_declared=declared,
        environment=declared_environment(model, path.name),
    )
