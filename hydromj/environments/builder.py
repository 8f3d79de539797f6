"""Scenes written from environments: the MJCF text around a model, its contact parameters
computed from the compiled model for the actual pair of bodies, and a probe that the face
really meets the link's tip where it should.

    text = scene_text(Wall(stiffness_nm_rad=300.0, angle_rad=0.15), "wall_300")
    write_scene(Wall(...), Path("w.xml"))        # an MJCF a user can edit and run by path
"""

from __future__ import annotations

import functools
import math
import os
import re
from pathlib import Path
from xml.sax.saxutils import escape

import mujoco
import numpy as np

from hydromj.bridge.blocks import unactuated
from hydromj.environments.base import FACE_GEOM, TIP_GEOM, Environment, Tip, find_tip, number
from hydromj.environments.brittle_roof import BrittleRoof
from hydromj.environments.contact import SOLIMP, torsional_contact_parameters
from hydromj.environments.dressing import dressing
from hydromj.environments.free_space import FreeSpace
from hydromj.environments.registry import declared_environment
from hydromj.environments.spring_paddle import SpringPaddle
from hydromj.environments.swaying_pole import SwayingPole
from hydromj.environments.wall import Wall
from hydromj.errors import SceneError
from hydromj.model.mjcf import compile_model, included_files, scene_digest, scene_files
from hydromj.resources import MODELS_DIR, SCENES_DIR

DEFAULT_MODEL = MODELS_DIR / "sarcos_elbow" / "elbow.xml"
"""The model the built-in scenes include."""
PROBE_RAD = 0.005
"""How far past θ_e the probe turns the link to find the contact [rad]."""

BUILTIN: dict[str, Environment] = {
    "free_space": FreeSpace(),
    "torsional_wall": Wall(),
    "damped_wall": Wall(damping_nm_s_rad=5.0),
    "spring_paddle": SpringPaddle(),
    "swaying_pole": SwayingPole(),
    "brittle_roof": BrittleRoof(),
}
"""The built-in scenes and the environment each is written from (``scenes/NAME.xml``)."""


def _document(
    env: Environment,
    name: str,
    model_part: str,
    tip: Tip,
    solref: tuple[float, float],
    dress: tuple[str, str] = ("", ""),
) -> str:
    numbers = "".join(
        f'\n    <numeric name="hydromj:environment:{field}" data="{number(value)}"/>'
        for field, value in env.fields().items()
    )
    bodies = env.bodies(tip, solref, SOLIMP)
    name = xml_attribute(name)
    return (
        f"<!-- {name.replace('--', '- -')}: {env.describe()}.\n"
        "     Written by hydromj.environments.builder from the parameters below (SI units);\n"
        "     `hydromj scene new KIND` writes your own. The contact solref is computed from the\n"
        "     compiled model for the pair of bodies in contact (both inverse weights). -->\n"
        f'<mujoco model="{name}">\n'
        '  <compiler angle="radian"/>\n'
        f"  {model_part}\n" + dress[0] + "  <custom>\n"
        f'    <text name="hydromj:description" data="{env.describe()}"/>\n'
        f'    <text name="hydromj:environment" data="{env.kind}"/>{numbers}\n'
        "  </custom>\n"
        "  <worldbody>\n"
        + dress[1]
        + (f"    {bodies}\n" if bodies else "")
        + "  </worldbody>\n"
        + "</mujoco>\n"
    )


def xml_attribute(text: str) -> str:
    """``text`` escaped for a double-quoted XML attribute (a file named ``a&b.xml``)."""
    return escape(text, {'"': "&quot;"})


def include_part(include: str | Path) -> str:
    """The model part of a scene that includes the model file ``include``."""
    return f'<include file="{xml_attribute(str(include))}"/>'


INLINE_BEGIN = "<!-- hydromj:model {name}: inlined, so that the scene runs from any folder -->"
INLINE_END = "<!-- hydromj:model end -->"
_INLINED = re.compile(r"<!-- hydromj:model [^ ]+: inlined.*?<!-- hydromj:model end -->", re.S)


def inline_part(model: Path) -> str:
    """The model part of a self-contained scene: the model file's own elements, marked.
    A model that includes or loads other files cannot be moved so, and is refused."""
    if len(scene_files(model)) > 1:
        raise SceneError(
            f"model {model.name} includes or loads other files, so a scene cannot carry it "
            "inline: write the scene next to the model"
        )
    found = re.search(r"<mujoco\b[^>]*>(.*)</mujoco>", model.read_text(encoding="utf-8"), re.S)
    if found is None:
        raise SceneError(f"model {model.name} has no <mujoco> element")
    return f"{INLINE_BEGIN.format(name=model.stem)}{found.group(1)}{INLINE_END}"


def model_part_of(path: Path) -> str:
    """The model part of the written scene at ``path``: its inlined model, or its one
    include (as an absolute path)."""
    inlined = _INLINED.search(path.read_text(encoding="utf-8"))
    if inlined is not None:
        return inlined.group(0)
    models = included_files(path)
    if len(models) != 1:
        raise SceneError(
            f"scene {path.name} must include exactly one model, or carry one inline, to be rebuilt"
        )
    return include_part(models[0])


def _bare(model_part: str) -> str:
    return f'<mujoco><compiler angle="radian"/>{model_part}</mujoco>'


def _compile(text: str, name: str) -> mujoco.MjModel:
    return compile_model(Path(f"{name}.xml"), text)


def _solref(env: Environment, model: mujoco.MjModel) -> tuple[float, float]:
    """``(-k, -b)`` that give the environment's face stiffness and damping about the axis."""
    if env.face_body is None:
        return (0.0, 0.0)
    tip = find_tip(model)
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, env.face_body)
    params = torsional_contact_parameters(
        model,
        tip.body,
        body,
        env.face_stiffness_nm_rad(),
        tip.lever_m,
        env.face_damping_nm_s_rad(),
    )
    return params.solref


def _penetration(model: mujoco.MjModel, env: Environment, angle_rad: float) -> float | None:
    """The tip's penetration into the face [m] with the link at ``angle_rad``, the rest at
    the home keyframe (None: no contact)."""
    model = unactuated(model)
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key >= 0:
        mujoco.mj_resetDataKeyframe(model, data, key)
    elbow = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "elbow")
    data.qpos[model.jnt_qposadr[elbow]] = angle_rad
    mujoco.mj_forward(model, data)
    tip = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TIP_GEOM)
    face = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FACE_GEOM)
    for c in data.contact[: data.ncon]:
        if {int(c.geom1), int(c.geom2)} == {tip, face}:
            return -float(c.dist)
    return None


def _probe(model: mujoco.MjModel, env: Environment) -> None:
    """The face must be clear of the tip just before θ_e and meet it just after."""
    if env.face_body is None:
        return
    angle = env.contact_angle_rad
    lever = find_tip(model).lever_m
    before = _penetration(model, env, angle - PROBE_RAD)
    after = _penetration(model, env, angle + PROBE_RAD)
    expected = lever * math.sin(PROBE_RAD)
    if before is not None or after is None or abs(after - expected) > 0.05 * expected:
        fields = ", ".join(f"environment.{k}={v:g}" for k, v in env.fields().items())
        raise SceneError(
            f"the {env.kind} ({fields}) does not meet the link's tip at angle_rad = {angle:g} "
            "rad as built (the face must stand clear of the link's home pose and of every "
            "other body)"
        )


def scene_text(
    env: Environment,
    name: str,
    include: str | Path = DEFAULT_MODEL,
    base_dir: Path | None = None,
) -> str:
    """The MJCF of a scene: ``include`` (a model file, written as given: a relative path is
    relative to ``base_dir``, the folder the scene file will be in) plus ``env``."""
    include = str(include)
    absolute = include if Path(include).is_absolute() else str((base_dir or Path.cwd()) / include)
    return _scene_text(env, name, include_part(include), include_part(absolute))


def _scene_text(env: Environment, name: str, written: str, absolute: str) -> str:
    """A scene's MJCF around the model part ``written`` (``absolute``: the same, compiled
    from anywhere)."""
    tip = find_tip(_compile(_bare(absolute), name))
    # The inverse weights and the contacts are the geometry's: a draft with any solref
    # gives the contact parameters and is probed as the scene itself.
    draft = _compile(_document(env, name, absolute, tip, (-1.0, 0.0)), name)
    _probe(draft, env)
    return _document(env, name, written, tip, _solref(env, draft), dressing(draft))


def write_scene(
    env: Environment,
    path: Path | str,
    name: str | None = None,
    model: Path = DEFAULT_MODEL,
    inline: bool = True,
) -> Path:
    """Write ``env`` around ``model`` into ``path``: the model inline (``inline``, the file
    then runs from any folder), or included by a path relative to the scene file."""
    path = Path(path)
    folder = path.resolve().parent
    if inline:
        part = inline_part(Path(model))
        text = _scene_text(env, name or path.stem, part, part)
    else:
        include = Path(os.path.relpath(Path(model).resolve(), folder)).as_posix()
        text = scene_text(env, name or path.stem, include, folder)
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise SceneError(f"cannot write scene {path}: {exc.strerror}") from None
    return path


def rebuilt_text(env: Environment, name: str, path: Path) -> str:
    """The MJCF of the scene file ``path`` (named ``name``) with ``env`` in place of its
    environment, around the same model part (never written)."""
    part = model_part_of(path)
    return _scene_text(env, name, part, part)


def builtin_scene_texts(folder: Path = SCENES_DIR) -> dict[str, str]:
    """``{file name: MJCF text}`` of every built-in scene as written into ``folder`` (the
    model included by its path relative to that folder)."""
    include = Path(os.path.relpath(DEFAULT_MODEL.resolve(), folder.resolve())).as_posix()
    return {
        f"{name}.xml": scene_text(env, name, include, folder.resolve())
        for name, env in BUILTIN.items()
    }


def write_builtin_scenes(folder: Path = SCENES_DIR) -> list[Path]:
    """Rewrite every built-in scene from its environment."""
    return [write_scene(env, folder / f"{name}.xml", inline=False) for name, env in BUILTIN.items()]


_BODY_FIELDS = ("body_pos", "body_quat", "body_ipos", "body_iquat", "body_mass", "body_inertia")
_GEOM_FIELDS = (
    "geom_type",
    "geom_size",
    "geom_pos",
    "geom_quat",
    "geom_solref",
    "geom_solimp",
    # Every attribute that decides whether, where and how hard the face touches: an edit of
    # one (priority 0 settled at 8.29 N·m instead of 2.0; margin 0.01 touched at 0.080 rad
    # instead of 0.1) is as much an edit of the environment as of its stiffness.
    "geom_contype",
    "geom_conaffinity",
    "geom_condim",
    "geom_priority",
    "geom_margin",
    "geom_gap",
    "geom_friction",
)
_CONTACT_SIZES = ("npair", "nexclude")
"""Explicit contact pairs and exclusions: the written scene has none but what it builds."""
_JOINT_FIELDS = ("jnt_type", "jnt_axis", "jnt_stiffness", "jnt_range", "qpos_spring")
_DOF_FIELDS = ("dof_damping", "dof_armature", "dof_frictionloss")
CONSISTENCY_RTOL = 1e-9
"""How closely a written scene's environment bodies must match a rebuild from its numbers:
both are compiled from the same values, so only an edit separates them (MJCF round-trips
floats exactly; 1e-9 leaves room for the quaternion of an ``euler``)."""


@functools.lru_cache(maxsize=64)
def _consistency(digest: str, path: Path) -> str | None:
    """What disagrees between the scene at ``path`` (content ``digest``) and the rebuild of
    its environment from its own numbers; None when nothing does."""
    scene_model = compile_model(path)
    env = declared_environment(scene_model, path.name)
    if env is None:
        return None
    part = model_part_of(path)
    rebuilt = compile_model(path, _scene_text(env, path.stem, part, part))
    problem = _contact_settings(scene_model, rebuilt)
    if problem is not None:
        return problem
    bare = _compile(_bare(part), path.stem)
    own = {mujoco.mj_id2name(bare, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(bare.nbody)}
    for b in range(rebuilt.nbody):
        name = mujoco.mj_id2name(rebuilt, mujoco.mjtObj.mjOBJ_BODY, b)
        if name in own:
            continue
        mine = mujoco.mj_name2id(scene_model, mujoco.mjtObj.mjOBJ_BODY, name or "")
        if mine < 0:
            return f"body {name!r} is missing"
        pairs = [(f, b, mine) for f in _BODY_FIELDS]
        for kind, start, count, fields in (
            ("geom", "body_geomadr", "body_geomnum", _GEOM_FIELDS),
            ("jnt", "body_jntadr", "body_jntnum", _JOINT_FIELDS),
            ("dof", "body_dofadr", "body_dofnum", _DOF_FIELDS),
        ):
            n = getattr(rebuilt, count)[b]
            if n != getattr(scene_model, count)[mine]:
                return f"body {name!r} has another number of {kind}s"
            first, first_mine = getattr(rebuilt, start)[b], getattr(scene_model, start)[mine]
            pairs += [(f, first + k, first_mine + k) for f in fields for k in range(n)]
        for field, theirs, ours in pairs:
            expected = np.asarray(getattr(rebuilt, field)[theirs], dtype=float)
            found = np.asarray(getattr(scene_model, field)[ours], dtype=float)
            if not np.allclose(found, expected, rtol=CONSISTENCY_RTOL, atol=1e-12):
                return (
                    f"body {name!r}: {field} is {found.tolist()}, its numbers give "
                    f"{expected.tolist()}"
                )
    return None


def _contact_settings(scene_model: mujoco.MjModel, rebuilt: mujoco.MjModel) -> str | None:
    """What of the model-wide contact settings (explicit pairs and exclusions, the contact
    override and its margin, solref and solimp, contacts switched off) disagrees between a
    written scene and the rebuild of its environment; None when nothing does."""
    for size in _CONTACT_SIZES:
        if getattr(scene_model, size) != getattr(rebuilt, size):
            return f"the scene has {getattr(scene_model, size)} {size[1:]}s, its numbers none"
    override = mujoco.mjtEnableBit.mjENBL_OVERRIDE
    contact_off = mujoco.mjtDisableBit.mjDSBL_CONTACT
    mine, theirs = scene_model.opt, rebuilt.opt
    if (mine.enableflags & override) != (theirs.enableflags & override):
        return "the scene overrides the contacts' parameters (<flag override>)"
    if (mine.disableflags & contact_off) != (theirs.disableflags & contact_off):
        return "the scene switches contacts off (<flag contact>)"
    if mine.enableflags & override:
        for field in ("o_margin", "o_solref", "o_solimp"):
            if not np.allclose(getattr(mine, field), getattr(theirs, field)):
                return f"the scene's contact override {field} differs from its numbers'"
    return None


def check_environment(path: Path, environment: Environment) -> None:
    """A scene written from an environment must be what its ``hydromj:environment`` numbers
    build: an edit of a number alone (the contact's solref, a spring, the face's place not
    following) is refused, naming what disagrees."""
    problem = _consistency(scene_digest(path), path)
    if problem is not None:
        fields = ", ".join(f"{k}={v:g}" for k, v in environment.fields().items())
        raise SceneError(
            f"scene {path.name} says it was written from a {environment.kind} "
            f"({fields}), but it is not what those numbers build: {problem}. Write "
            f"it again (hydromj scene new {environment.kind} --set ...), or remove its "
            '<text name="hydromj:environment"> to make it a hand-made scene'
        )
