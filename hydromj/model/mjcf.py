"""MJCF files: the include tree and its radians, every file a scene loads and their digest,
the compile with room for the hydraulic blocks, the ``<custom>`` entries read back, the pose
a run starts from."""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import mujoco

from hydromj.bridge import blocks
from hydromj.bridge.hub import python_callback_message, python_callbacks
from hydromj.errors import SceneError

ARM_TEXT = "hydromj:arm"
"""The ``<text>`` that declares an arm: its task site and wrist sensors."""


def include_tree(path: Path) -> tuple[list[tuple[Path, ET.Element]], bool]:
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


def check_radians(files: list[tuple[Path, ET.Element]]) -> None:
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
    tree = include_tree(path)[0]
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


def compile_model(
    path: Path, text: str | None = None, edit: Callable[[mujoco.MjSpec], None] | None = None
) -> mujoco.MjModel:
    """Compile an MJCF file, or ``text`` standing for it, with room for the hydraulic
    actuator's blocks (:func:`hydromj.bridge.blocks.reserve`), ``edit`` first applied to its
    spec (a declaration read in other words); SceneError on failure, or when MuJoCo compiled
    it in degrees (its compiler setting is what counts, whichever file said it)."""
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
        if edit is not None:
            edit(spec)
        blocks.reserve(spec)
        return spec.compile()
    except ValueError as exc:
        message = str(exc).strip().splitlines()
        if "Python exception" in str(exc) and python_callbacks():
            raise SceneError(
                f"scene {path.name} does not compile: {python_callback_message(python_callbacks())}"
            ) from None
        raise SceneError(f"scene {path.name} does not compile: {' '.join(message[:2])}") from None


def custom_text(model: mujoco.MjModel, name: str) -> str | None:
    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, name)
    if index < 0:
        return None
    start = model.text_adr[index]
    return bytes(model.text_data[start : start + model.text_size[index]]).rstrip(b"\0").decode()


def custom_numbers(model: mujoco.MjModel, prefix: str) -> dict[str, float]:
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


START_KEY = "home"
"""A keyframe of this name, if the model has one, gives the pose a run starts from (its
``qpos``, at rest); else MuJoCo's ``qpos0``."""


def posed_scene(path: Path, qpos, out: Path) -> Path:
    """Write ``path``'s scene to ``out`` starting at ``qpos`` (its :data:`START_KEY`
    keyframe, made or replaced), its includes made absolute so it compiles from anywhere;
    returns ``out``. For studies of a scene at other poses than its own."""
    root = ET.parse(path).getroot()
    for include in root.iter("include"):
        include.set("file", str((path.parent / include.get("file", "")).resolve()))
    frames = root.find("keyframe")
    if frames is None:
        frames = ET.SubElement(root, "keyframe")
    for key in frames.findall("key"):
        if key.get("name") == START_KEY:
            frames.remove(key)
    ET.SubElement(frames, "key", name=START_KEY, qpos=" ".join(f"{q:.17g}" for q in qpos))
    ET.ElementTree(root).write(out, encoding="unicode")
    return out


def turned_joints(model: mujoco.MjModel, actuator_id: int) -> list[int]:
    """The joints an actuator moves at the model's pose: its own joint, or those on whose
    dofs its tendon's or site pair's moment is not zero."""
    if model.actuator_trntype[actuator_id] == mujoco.mjtTrn.mjTRN_JOINT:
        return [int(model.actuator_trnid[actuator_id, 0])]
    data = mujoco.MjData(model)
    mujoco.mj_fwdPosition(model, data)
    start, count = int(data.moment_rowadr[actuator_id]), int(data.moment_rownnz[actuator_id])
    return [
        int(model.dof_jntid[data.moment_colind[i]])
        for i in range(start, start + count)
        if data.actuator_moment[i] != 0.0
    ]


def start_pose(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Reset ``data`` to where a run starts: at rest, in the ``home`` keyframe's pose if the
    model has one (:data:`START_KEY`), else at ``qpos0``."""
    mujoco.mj_resetData(model, data)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, START_KEY)
    if key >= 0:
        data.qpos[:] = model.key_qpos[key]


def is_circuit_scene(path: Path) -> bool:
    """Whether the scene file at ``path`` (or a file it includes) declares a circuit's supply
    (``<text name="hydromj:..." data="supply PRESET"/>``)."""
    files, _ = include_tree(path)
    return any(
        (text.get("data") or "").split()[:1] == ["supply"]
        and (text.get("name") or "").startswith("hydromj:")
        for _, root in files
        for text in root.iter("text")
    )


def is_arm_scene(path: Path) -> bool:
    """Whether the scene file at ``path`` (or a file it includes) declares an arm."""
    files, _ = include_tree(path)
    return any(
        (text.get("name") or "") == ARM_TEXT for _, root in files for text in root.iter("text")
    )
