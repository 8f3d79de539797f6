"""The 3D view: the compiled MuJoCo model's geoms as static Rerun shapes, one entity per
body, and the bodies' poses over time from the recorded ``qpos``."""

from __future__ import annotations

from functools import cache

import mujoco
import numpy as np
import rerun as rr

from hydromj.logging.layout import join
from hydromj.model.camera import camera_view, default_camera

WORLD = "world"


def camera_eye(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """How the scene's default camera (:func:`~hydromj.model.camera.default_camera`) looks at
    the model's rest pose (:func:`~hydromj.model.camera.camera_view`); None: it has none."""
    camera = default_camera(model)
    if camera < 0:
        return None
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    return camera_view(model, data, camera)


def body_entity(model: mujoco.MjModel, body: int, prefix: str = "") -> str:
    """Entity path of a body: ``<prefix>/world/<body name or body_<id>>``."""
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body_{body}"
    return join(prefix, f"{WORLD}/{name}")


def _wxyz_to_xyzw(quat: np.ndarray) -> np.ndarray:
    return np.concatenate([quat[..., 1:], quat[..., :1]], axis=-1)


def _rotate(quat_wxyz: np.ndarray, vector: np.ndarray) -> np.ndarray:
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, vector, quat_wxyz)
    return out


def _shape(model: mujoco.MjModel, g: int):
    """The Rerun archetype of geom ``g`` in its body's frame, or None (planes, hfields)."""
    kind = mujoco.mjtGeom(int(model.geom_type[g]))
    size, pos, quat = model.geom_size[g], model.geom_pos[g], model.geom_quat[g]
    color = (np.clip(model.geom_rgba[g], 0, 1) * 255).astype(np.uint8)
    q = _wxyz_to_xyzw(quat)
    geom = mujoco.mjtGeom
    if kind == geom.mjGEOM_BOX:
        return rr.Boxes3D(
            half_sizes=[size], centers=[pos], quaternions=[q], colors=[color], fill_mode="solid"
        )
    if kind in (geom.mjGEOM_SPHERE, geom.mjGEOM_ELLIPSOID):
        radii = [size[0]] * 3 if kind == geom.mjGEOM_SPHERE else size[:3]
        return rr.Ellipsoids3D(
            half_sizes=[radii], centers=[pos], quaternions=[q], colors=[color], fill_mode="solid"
        )
    if kind == geom.mjGEOM_CAPSULE:
        # Rerun's capsule runs from its origin along +z; MuJoCo's is centred on the geom.
        start = pos - _rotate(quat, np.array([0.0, 0.0, size[1]]))
        return rr.Capsules3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            translations=[start],
            quaternions=[q],
            colors=[color],
        )
    if kind == geom.mjGEOM_CYLINDER:
        return rr.Cylinders3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            centers=[pos],
            quaternions=[q],
            colors=[color],
            fill_mode="solid",
        )
    if kind == geom.mjGEOM_MESH:
        mesh = model.geom_dataid[g]
        v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        f0, nf = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
        vertices = model.mesh_vert[v0 : v0 + nv]
        world = np.array([_rotate(quat, v) for v in vertices]) + pos
        return rr.Mesh3D(
            vertex_positions=world,
            triangle_indices=model.mesh_face[f0 : f0 + nf],
            albedo_factor=color,
        )
    return None


def log_geometry(stream: rr.RecordingStream, model: mujoco.MjModel, prefix: str = "") -> int:
    """Log every geom once, statically, under its body's entity (an unnamed one as
    ``geom_<k>``, its place among its body's geoms, so a geom added elsewhere renames none);
    returns how many."""
    count = 0
    stream.log(join(prefix, WORLD), rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for g in range(model.ngeom):
        shape = _shape(model, g)
        if shape is None:
            continue
        body = model.geom_bodyid[g]
        own = f"geom_{g - model.body_geomadr[body]}"
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or own
        stream.log(f"{body_entity(model, body, prefix)}/{name}", shape, static=True)
        count += 1
    return count


def _has_joint_chain(model: mujoco.MjModel, body: int) -> bool:
    while body > 0:
        if model.body_jntnum[body] > 0:
            return True
        body = int(model.body_parentid[body])
    return False


@cache
def pose_kernel():
    """The compiled pose kernel (compiled the first time, then from numba's disk cache)."""
    from hydromj.bridge import hub
    from hydromj.bridge.compile_cache import cache_is_fresh, kinematics_cache_stamp

    def fresh() -> bool:
        return cache_is_fresh("kinematics.py", ("body_poses",), kinematics_cache_stamp())

    with hub.compiling(fresh):
        from hydromj.bridge import kinematics
    return kinematics


class PoseLogger:
    """Turns rows of ``qpos`` into per-body ``Transform3D`` columns (forward kinematics on a
    private ``MjData``, so the simulation's own data is never touched)."""

    def __init__(self, model: mujoco.MjModel, prefix: str = "") -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.entities = [body_entity(model, b, prefix) for b in range(model.nbody)]
        # Bodies that can move: a joint on them or on an ancestor (others are logged once).
        self.moving = [b for b in range(1, model.nbody) if _has_joint_chain(model, b)]
        self.fixed = [b for b in range(1, model.nbody) if b not in self.moving]

    def send_fixed(self, stream: rr.RecordingStream) -> None:
        """The poses of bodies that never move, once, statically."""
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        for b in self.fixed:
            stream.log(
                self.entities[b],
                rr.Transform3D(translation=d.xpos[b], quaternion=_wxyz_to_xyzw(d.xquat[b])),
                static=True,
            )

    def send(self, stream: rr.RecordingStream, times: rr.TimeColumn, qpos: np.ndarray) -> None:
        """``qpos``: one row per tick, ``model.nq`` columns (the poses computed in one
        compiled call, :mod:`hydromj.bridge.kinematics`)."""
        m, d = self.model, self.data
        rows = np.ascontiguousarray(qpos, dtype=float)
        positions = np.empty((rows.shape[0], m.nbody, 3))
        quats = np.empty((rows.shape[0], m.nbody, 4))
        pose_kernel().body_poses(
            m._address, d._address, d.qpos, d.xpos, d.xquat, rows, positions, quats
        )
        for b in self.moving:
            stream.send_columns(
                self.entities[b],
                indexes=[times],
                columns=rr.Transform3D.columns(
                    translation=positions[:, b], quaternion=_wxyz_to_xyzw(quats[:, b])
                ),
            )
