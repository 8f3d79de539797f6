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
import hashlib
import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

from hydromj.bridge import ActuatorSpec, blocks
from hydromj.bridge.hub import python_callback_message, python_callbacks
from hydromj.environments.base import Environment
from hydromj.environments.registry import environment_from
from hydromj.errors import ParameterError, SceneError
from hydromj.hydraulics.layout import N_ROTOR_STATES, N_STATES
from hydromj.params import HydraulicParams, RotorParams, field_names, replace_checked
from hydromj.presets import preset
from hydromj.resources import SCENES_DIR

ELBOW_JOINT = "elbow"
DEFAULT_SCENE = "torsional_wall"
SCENE_CAMERA = "scene"
"""The camera a written scene frames its joint and environment with: renders, the viewer and
the recording's 3D view look through it by default."""


@dataclasses.dataclass(frozen=True)
class SceneInfo:
    """A built-in scene: its name, file, one-line description and kind (``"elbow"``: the
    impedance-controlled elbow; ``"circuit"``: a model with a hydraulic circuit)."""

    name: str
    path: Path
    description: str
    kind: str = "elbow"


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


def _description(path: Path) -> str:
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        return "(malformed XML)"
    for text in root.iter("text"):
        if text.get("name") == "hydromj:description":
            return text.get("data", "")
    return ""


def start_angle(scene: Scene) -> float:
    """The elbow's angle where its runs start [rad]: the ``home`` keyframe's, else qpos0's
    (:meth:`~hydromj.sim.mujoco_plant.MujocoPlant.reset`)."""
    key = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_KEY, "home")
    qpos = scene.model.key_qpos[key] if key >= 0 else scene.model.qpos0
    return float(qpos[scene.elbow_qpos_adr])


def builtin_scenes(kind: str | None = None) -> list[SceneInfo]:
    """The scenes shipped in ``scenes/``, sorted by name (of one ``kind`` if given)."""
    from hydromj.sim.circuit_scene import is_circuit_scene

    found = [
        SceneInfo(p.stem, p, _description(p), "circuit" if is_circuit_scene(p) else "elbow")
        for p in sorted(SCENES_DIR.glob("*.xml"))
    ]
    return [s for s in found if kind is None or s.kind == kind]


def resolve_scene(name_or_path: str | Path) -> Path:
    """A built-in scene name or a path to an MJCF file -> an existing file path."""
    candidate = Path(name_or_path)
    if candidate.suffix == "" and (SCENES_DIR / f"{candidate}.xml").is_file():
        return SCENES_DIR / f"{candidate}.xml"
    if candidate.is_file():
        return candidate.resolve()
    names = ", ".join(s.name for s in builtin_scenes())
    raise SceneError(f"scene {str(name_or_path)!r} not found: not a built-in ({names}) nor a file")


def _include_tree(path: Path) -> tuple[list[tuple[Path, ET.Element]], bool]:
    """Every file of the scene and its parsed root, the main one first, with includes
    resolved as MuJoCo resolves them (relative to the main file's folder, however deeply
    nested), and whether any of them sets ``<option timestep>``."""
    folder = path.parent
    files: list[tuple[Path, ET.Element]] = []
    seen: set[Path] = set()
    pending = [path]
    while pending:
        current = pending.pop(0)
        if current in seen:
            continue
        seen.add(current)
        try:
            root = ET.parse(current).getroot()
        except ET.ParseError as exc:
            raise SceneError(f"scene file {current.name} is not well-formed XML: {exc}") from None
        except OSError as exc:
            raise SceneError(f"scene file {current} cannot be read: {exc.strerror}") from None
        files.append((current, root))
        pending += [(folder / i.get("file", "")).resolve() for i in root.iter("include")]
    declared = any(o.get("timestep") is not None for _, root in files for o in root.iter("option"))
    return files, declared


def _check_radians(files: list[tuple[Path, ET.Element]]) -> None:
    """Every file declares radians and none degrees: a file written for degrees and included
    into a radian scene would be read wrongly (MuJoCo's compiler setting is global)."""
    for path, root in files:
        for compiler in root.iter("compiler"):
            angle = compiler.get("angle", "degree")
            if angle != "radian":
                raise SceneError(
                    f'{path.name}: <compiler angle="{angle}"> found; hydromj scenes use '
                    '<compiler angle="radian"/> in every file'
                )
        if not any(c.get("angle") == "radian" for c in root.iter("compiler")):
            raise SceneError(
                f'{path.name}: missing <compiler angle="radian"/> (MJCF defaults to degrees)'
            )


def scene_files(path: Path, _seen: frozenset[Path] = frozenset()) -> list[Path]:
    """The scene file, every file it includes, every asset file they name (meshes, height
    fields, textures, skins) and every sub-model ``<asset><model file=...>`` loads for an
    ``<attach>``, with that model's own files, as MuJoCo finds them (main file first)."""
    tree = _include_tree(path)[0]
    folders = {"meshdir": "", "texturedir": ""}
    for _, root in tree:
        for compiler in root.iter("compiler"):
            asset = compiler.get("assetdir")
            for name in folders:
                folders[name] = compiler.get(name, asset if asset is not None else folders[name])
    assets = []
    for _, root in tree:
        for element in root.iter():
            file = element.get("file")
            if element.tag in ASSET_TAGS and file:
                kind = "texturedir" if element.tag == "texture" else "meshdir"
                assets.append((path.parent / folders[kind] / file).resolve())
    models = []
    for _, root in tree:
        for asset in root.iter("asset"):
            for model in asset.iter("model"):
                file = (path.parent / model.get("file", "")).resolve()
                if model.get("file") and file not in _seen and file.is_file():
                    models += scene_files(file, _seen | {path.resolve(), file})
    return [p for p, _ in tree] + assets + models


ASSET_TAGS = ("mesh", "hfield", "texture", "skin")
"""MJCF elements whose ``file`` names an asset the compiled model is made of."""


def scene_digest(path: Path) -> str:
    """A hash of the content of a scene file and of everything it includes or loads (hex):
    an edit to any of them changes it; moving the files does not."""
    digest = hashlib.sha256()
    for file in scene_files(path):
        try:
            content = file.read_bytes()
        except OSError:
            content = b"<missing>"
        digest.update(len(content).to_bytes(8, "little") + content)
    return digest.hexdigest()


def included_files(path: Path) -> list[Path]:
    """The files a scene file includes directly, as absolute paths (as MuJoCo finds them)."""
    root = ET.parse(path).getroot()
    return [(path.parent / i.get("file", "")).resolve() for i in root.iter("include")]


def compile_model(path: Path, text: str | None = None) -> mujoco.MjModel:
    """Compile an MJCF file, or ``text`` standing for it, with room for the hydraulic
    actuator's blocks (:func:`hydromj.bridge.blocks.reserve`); SceneError on failure, or
    when MuJoCo compiled it in degrees (its compiler setting is what counts, whichever file
    said it)."""
    try:
        if text is not None:
            spec = mujoco.MjSpec.from_string(text)
        else:
            spec = mujoco.MjSpec.from_file(str(path))
        if spec.compiler.degree:
            raise SceneError(
                f"scene {path.name}: MuJoCo compiles it in degrees (a file it includes says "
                '<compiler angle="degree">, or none says radian); hydromj scenes use '
                '<compiler angle="radian"/>'
            )
        blocks.reserve(spec)
        return spec.compile()
    except ValueError as exc:
        message = str(exc).strip().splitlines()
        if "Python exception" in str(exc) and python_callbacks():
            raise SceneError(
                f"scene {path.name} does not compile: {python_callback_message(python_callbacks())}"
            ) from None
        raise SceneError(f"scene {path.name} does not compile: {' '.join(message[:2])}") from None


def default_camera(model: mujoco.MjModel) -> int:
    """The camera a scene is seen through unless another is asked: :data:`SCENE_CAMERA`, else
    the first camera, else -1 (none: a free camera framing the model)."""
    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, SCENE_CAMERA)
    if index >= 0:
        return index
    return 0 if model.ncam else -1


def camera_view(
    model: mujoco.MjModel, data: mujoco.MjData, camera: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """How ``camera`` looks at the data's pose (its kinematics and cameras computed): its
    position, the point of its line of sight nearest the model's centre, and its up
    direction [m, world frame]."""
    eye = data.cam_xpos[camera].copy()
    axes = data.cam_xmat[camera].reshape(3, 3)
    forward = -axes[:, 2]  # a camera looks along its -z
    distance = max(float(forward @ (model.stat.center - eye)), 0.1)
    return eye, eye + distance * forward, axes[:, 1].copy()


def _custom_text(model: mujoco.MjModel, name: str) -> str | None:
    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, name)
    if index < 0:
        return None
    start = model.text_adr[index]
    return bytes(model.text_data[start : start + model.text_size[index]]).rstrip(b"\0").decode()


def _custom_numbers(model: mujoco.MjModel, prefix: str) -> dict[str, float]:
    """The one-valued ``<numeric>`` entries named ``prefix``KEY, by KEY; one holding another
    number of values is refused (its first was taken, the rest dropped)."""
    numbers = {}
    for i in range(model.nnumeric):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_NUMERIC, i) or ""
        if name.startswith(prefix):
            if model.numeric_size[i] != 1:
                raise SceneError(
                    f'<numeric name="{name}"> holds {model.numeric_size[i]} values where one '
                    "number is meant"
                )
            numbers[name[len(prefix) :]] = float(model.numeric_data[model.numeric_adr[i]])
    return numbers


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
                readable = ", ".join(claim.replace("[^:]+", "FIELD") for claim in claims)
                raise SceneError(
                    f'scene {scene}: <{tag} name="{name}"> names nothing hydromj reads here '
                    f"(this scene takes {readable})"
                )


def elbow_claims(actuator_name: str) -> list[str]:
    """The ``<custom>`` names an elbow scene's loader reads (:func:`check_custom_names`)."""
    name = re.escape(actuator_name)
    return [
        "hydromj:description",
        "hydromj:environment",
        "hydromj:environment:[^:]+",
        f"hydromj:{name}",
        f"hydromj:{name}:[^:]+",
        f"hydromj:{name}:rotor:[^:]+",
    ]


def environment_numbers(scene: Scene) -> dict[str, float]:
    """What a scene declares about its environment in ``<numeric
    name="hydromj:environment:KEY">`` (e.g. ``angle_rad``, ``stiffness_nm_rad``); empty if
    nothing. These feed analytic references, not the physics."""
    return _custom_numbers(scene.model, "hydromj:environment:")


def actuator_params(model: mujoco.MjModel, actuator_name: str) -> HydraulicParams:
    """The preset named by the model for this actuator, with the model's numeric overrides."""
    preset_name = _custom_text(model, f"hydromj:{actuator_name}")
    if preset_name is None:
        raise SceneError(
            f"actuator {actuator_name!r} names no parameter preset: add <custom><text "
            f'name="hydromj:{actuator_name}" data="sarcos_elbow"/></custom>'
        )
    overrides = {
        key: value
        for key, value in _custom_numbers(model, f"hydromj:{actuator_name}:").items()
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
    numbers = _custom_numbers(model, prefix)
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


ROTOR_STEP_LIMIT = 0.5
"""Largest ``sqrt(K_s / J) · dt`` a folded actuator's shaft may take against the link it
turns (``J``: the link's inertia at its hinge): MuJoCo steps the link with the shaft torque
of each step's start, an explicit coupling. Measured on the wall's contact spec with the
shaft stiffened, the angle against a 0.1 ms run: 7e-5 rad at 0.21, 4.2e-4 at 0.42, 9.5e-4 at
0.72, 2.5e-3 at 0.83 (past the 1 mrad bound), diverging at 1.3 and beyond. The elbow at its
0.25 ms default: 0.07; at 1 ms: 0.26."""


def check_rotor_step(scene: Scene, timestep_s: float) -> None:
    """A folded actuator's shaft against the MuJoCo step ``timestep_s`` [s] of a run:
    :class:`~hydromj.errors.ParameterError` naming both when ``sqrt(K_s / J) · dt`` reaches
    :data:`ROTOR_STEP_LIMIT` (nothing for an actuator on its vane)."""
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
    number = math.sqrt(rotor.shaft_stiffness_nm_rad / inertia) * timestep_s
    if number >= ROTOR_STEP_LIMIT:
        longest = ROTOR_STEP_LIMIT / math.sqrt(rotor.shaft_stiffness_nm_rad / inertia)
        raise ParameterError(
            f"run.timestep_s = {timestep_s:g} s is too long for the shaft of actuator "
            f"{scene.actuator.name!r}: sqrt(K_s / J) · dt = {number:.3g} with K_s = "
            f"{rotor.shaft_stiffness_nm_rad:g} N·m/rad and the link's J = {inertia:.4g} kg·m^2 "
            f"must stay below {ROTOR_STEP_LIMIT:g} (MuJoCo takes the shaft torque of each "
            f"step's start): a step under {longest:.3g} s"
        )


def check_actuator_params(scene: Scene, params: HydraulicParams) -> None:
    """The contract checks that depend on the hydraulic parameters, for parameters a run
    sets instead of the scene's (``--set hydraulics.*``): :class:`SceneError` if they fail."""
    _check_vane_travel(scene.model, scene.actuator.joint_id, params, "these hydraulics")


def declared_environment(model: mujoco.MjModel, name: str) -> Environment | None:
    """The environment a scene says it was built from (``hydromj:environment``), or None
    for a hand-made one."""
    kind = _custom_text(model, "hydromj:environment")
    if kind is None:
        return None
    try:
        return environment_from(kind, _custom_numbers(model, "hydromj:environment:"))
    except ParameterError as exc:
        raise SceneError(f"scene {name}: environment: {exc}") from None


def load_scene(name_or_path: str | Path) -> Scene:
    """Find, compile and check a scene; :class:`SceneError` names what is wrong."""
    path = resolve_scene(name_or_path)
    files, declared = _include_tree(path)
    _check_radians(files)
    scene = _checked(path, compile_model(path), declared)
    if scene.environment is not None:
        from hydromj.environments.builder import check_environment

        check_environment(scene)
    return scene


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
        tree, found = _include_tree((path.parent / include.get("file", "")).resolve())
        files += tree
        declared |= found
    declared |= any(o.get("timestep") is not None for o in root.iter("option"))
    _check_radians(files)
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
