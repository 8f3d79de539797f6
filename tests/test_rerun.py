"""The Rerun recording read back: traces, timeline, static facts, 3D geometry and poses,
the stored blueprint, several runs in one file, and live streaming to a viewer."""

import json
import math
import socket

import mujoco
import numpy as np
import pytest
import rerun as rr

from hydromj.cli import EXIT_ERROR, main
from hydromj.logging import RerunRecording, log_result
from hydromj.logging.layout import LABELS
from hydromj.logging.readback import read_rrd
from hydromj.paper.experiments import experiment, run_experiment
from hydromj.sim import load_scene


@pytest.fixture(scope="module")
def wall_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rrd")
    rrd, npz = folder / "wall.rrd", folder / "wall.npz"
    argv = ["run", "torsional_wall", "--duration", "0.5", "--out", str(rrd), "--traces", str(npz)]
    assert main([*argv, "--set", "trajectory.rise_time_s=0.4"]) == 0
    return read_rrd(rrd), np.load(npz)


def test_every_trace_is_in_its_entity_with_the_same_values(wall_run):
    """Each of the paper's traces is its own entity, named in the one vocabulary (the
    ``.npz`` key), labelled with the paper's symbol and unit; the tracking error θ − θ_I is
    derived per joint."""
    recording, traces = wall_run
    aliases = json.loads(str(traces["metadata_json"]))["trace_aliases"]
    checked = 0
    for flat, (label, scale) in LABELS.items():
        name = aliases.get(flat)
        if name not in traces.files:
            continue  # the PD servo's desired velocity, an environment's own signals
        entry = recording[f"/{name}"]
        plotted = traces[name] * scale  # pressures in MPa, the rest as traced
        np.testing.assert_array_equal(entry["Scalars:scalars"][:, 0], plotted, err_msg=name)
        assert entry["static"]["SeriesLines:names"] == [[label]]
        assert "[" in label  # the unit
        np.testing.assert_allclose(entry["time_s"], traces["time_s"], rtol=0, atol=2e-9)
        checked += 1
    assert checked == 17  # the plant's ten traces less time, the impedance controller's seven
    error = recording["/tracking/elbow/error_rad"]["Scalars:scalars"][:, 0]
    expected = traces["joint/elbow/actual_rad"] - traces["joint/elbow/impedance_rad"]
    np.testing.assert_allclose(error, expected, atol=1e-15)
    assert len(traces["time_s"]) == 500


def test_run_facts_are_static(wall_run):
    recording, _ = wall_run
    text = str(recording["/run/metadata"]["static"])
    for fact in ("torsional_wall", "mujoco", "hydromj", "bulk_modulus_pa", "stiffness_nm_rad"):
        assert fact in text, fact
    assert "completed" in str(recording["/run/status"]["static"])


def test_geometry_is_logged_once_and_bodies_move_with_the_joint(wall_run):
    recording, traces = wall_run
    assert "Capsules3D:lengths" in recording["/world/link/forearm"]["static"]
    tip = recording["/world/link/tip"]["static"]
    # Sizes are stored as float32: compare to its resolution.
    np.testing.assert_allclose(tip["Ellipsoids3D:half_sizes"], [[[0.02] * 3]], rtol=1e-7)
    wall = recording["/world/wall/face"]["static"]
    np.testing.assert_allclose(wall["Boxes3D:half_sizes"], [[[0.3] * 3]], rtol=1e-7)
    assert "Cylinders3D:radii" in recording["/world/housing/geom_0"]["static"]
    # The link's pose: a rotation about +y by theta (MuJoCo's hinge axis), xyzw quaternion.
    link = recording["/world/link"]
    quat = link["Transform3D:quaternion"]
    theta = traces["joint/elbow/actual_rad"]
    np.testing.assert_allclose(quat[:, 1], np.sin(theta / 2), atol=1e-6)  # float32 storage
    np.testing.assert_allclose(quat[:, 3], np.cos(theta / 2), atol=1e-6)
    assert np.ptp(theta) > 0.05  # it did swing
    # The vane is drawn on the link (the rotor rides in the actuator; its twist, a few
    # mrad at most, is a trace, not a pose).
    assert "Boxes3D:half_sizes" in recording["/world/link/vane"]["static"]
    assert np.max(np.abs(traces["rotor/valve/angle_rad"] - theta)) < 5e-3


def test_blueprint_is_stored(wall_run):
    recording, _ = wall_run
    views = {p for p in recording["__blueprint__"] if p.startswith("/view/")}
    # Six time-series views (the seventh, a moving environment's, is left out: the wall does
    # not move), the 3D view and the run document (each with its contents).
    assert len({v.split("/")[2] for v in views}) == 8


def test_user_scene_geometry_includes_meshes(tmp_path):
    scene = tmp_path / "mesh_wall.xml"
    elbow = load_scene("free_space").path.parent.parent / "models/sarcos_elbow/elbow.xml"
    scene.write_text(
        f"""<mujoco><compiler angle="radian"/><include file="{elbow}"/>
        <asset><mesh name="wedge" vertex="0 0 0  0.2 0 0  0 0.2 0  0 0 0.2"/></asset>
        <worldbody><body name="rock" pos="0.5 0 -0.4">
        <geom name="rock" type="mesh" mesh="wedge" contype="0" conaffinity="0"/>
        </body></worldbody></mujoco>"""
    )
    rrd = tmp_path / "mesh.rrd"
    assert main(["run", str(scene), "--duration", "0.01", "--out", str(rrd)]) == 0
    rock = read_rrd(rrd)["/world/rock/rock"]["static"]
    assert len(rock["Mesh3D:triangle_indices"][0]) == 4  # the tetrahedron's faces


def test_several_runs_in_one_recording(tmp_path):
    exp = experiment("contact_cycloid")
    scene = load_scene(exp.scene)
    prefixes = ["runs/impedance", "runs/pd"]
    results = {
        "runs/impedance": run_experiment(exp, duration_s=0.05),
        "runs/pd": run_experiment(experiment("contact_cycloid_pd"), duration_s=0.05),
    }
    recording = RerunRecording(tmp_path / "both.rrd", prefixes)
    for prefix, result in results.items():
        log_result(recording, prefix, result, scene.model)
    recording.close()
    back = read_rrd(tmp_path / "both.rrd")
    for prefix, result in results.items():
        np.testing.assert_array_equal(
            back[f"/{prefix}/joint/elbow/actual_rad"]["Scalars:scalars"][:, 0], result["theta_rad"]
        )
        assert f"/{prefix}/world/link/forearm" in back
    assert "/runs/impedance/joint/elbow/impedance_rad" in back
    assert "/runs/pd/joint/elbow/impedance_rad" not in back
    # Side by side in 3D: each run's world is offset along +y.
    offsets = [back[f"/{p}/world"]["static"]["Transform3D:translation"][0][0] for p in prefixes]
    assert offsets[1][1] - offsets[0][1] == pytest.approx(0.8)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_connect_streams_to_a_running_viewer_and_still_writes_the_file(tmp_path):
    server = rr.RecordingStream("viewer_stand_in")
    url = server.serve_relay(grpc_port=free_port())
    rrd = tmp_path / "live.rrd"
    assert (
        main(["run", "free_space", "--duration", "0.05", "--out", str(rrd), "--connect", url]) == 0
    )
    assert len(read_rrd(rrd)["/joint/elbow/actual_rad"]["time_s"]) == 50


def test_connect_to_nothing_is_one_clear_line(tmp_path, capsys):
    url = f"rerun+http://127.0.0.1:{free_port()}/proxy"
    code = main(["run", "free_space", "--out", str(tmp_path / "x.rrd"), "--connect", url])
    err = capsys.readouterr().err.strip()
    assert code == EXIT_ERROR and len(err.splitlines()) == 1
    assert "no Rerun viewer listening" in err


def test_mujoco_quaternion_convention_is_converted():
    # A body turned 90° about +z: MuJoCo wxyz (cos 45°, 0, 0, sin 45°) -> Rerun xyzw.
    from hydromj.logging.geometry import PoseLogger

    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body name="b"><joint type="hinge" axis="0 0 1"/>'
        '<geom type="box" size="0.1 0.2 0.3"/></body></worldbody></mujoco>'
    )
    poses = PoseLogger(model)
    poses.data.qpos[0] = math.pi / 2
    mujoco.mj_kinematics(model, poses.data)
    xyzw = np.concatenate([poses.data.xquat[1][1:], poses.data.xquat[1][:1]])
    np.testing.assert_allclose(xyzw, [0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)])


def test_the_compiled_poses_are_mujocos_row_by_row():
    """One compiled call for a chunk's poses gives what mj_kinematics gives row by row."""
    from hydromj.logging.geometry import pose_kernel

    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body name="a"><joint type="hinge" axis="0 1 0"/>'
        '<geom size=".1"/><body name="b" pos="0 0 -.3"><joint type="slide" axis="1 0 0"/>'
        '<geom size=".1"/></body></body><body name="c" pos="1 0 0"><freejoint/>'
        '<geom size=".1"/></body></worldbody></mujoco>'
    )
    data = mujoco.MjData(model)
    rng = np.random.default_rng(5)
    rows = rng.normal(size=(50, model.nq))
    rows[:, 5:9] /= np.linalg.norm(rows[:, 5:9], axis=1, keepdims=True)  # unit quaternions
    positions = np.empty((50, model.nbody, 3))
    quats = np.empty((50, model.nbody, 4))
    pose_kernel().body_poses(
        model._address, data._address, data.qpos, data.xpos, data.xquat, rows, positions, quats
    )
    check = mujoco.MjData(model)
    for r in range(50):
        check.qpos[:] = rows[r]
        mujoco.mj_kinematics(model, check)
        np.testing.assert_array_equal(positions[r], check.xpos)
        np.testing.assert_array_equal(quats[r], check.xquat)


def test_the_run_panel_is_tables_not_a_json_dump(wall_run):
    """The Run panel reads as tables, one per section, numbers to 6 digits; only the run
    description stays JSON (to copy into ``--spec``)."""
    recording, _ = wall_run
    text = recording["/run/metadata"]["static"]["TextDocument:text"][0]
    text = text[0] if isinstance(text, list) else text
    assert text.startswith("## Run")
    assert "| parameter | value |" in text and "### hydraulics" in text
    assert "| supply_pressure_pa | 2.06843e+07 |" in text
    assert text.count("```json") == 1 and "The run description" in text


def test_the_run_panel_writes_every_kind_of_value():
    from hydromj.logging.run_panel import run_panel

    text = run_panel(
        {
            "scene": "a|b",
            "flag": True,
            "missing": None,
            "group": {"nan": float("nan"), "table": list(range(20)), "inner": {"x_m": 0.1234567}},
        }
    )
    assert "| scene | a\\|b |" in text and "| flag | true |" in text and "| missing | — |" in text
    assert "### group" in text and "| nan | nan |" in text and "| inner.x_m | 0.123457 |" in text
    assert "[0, 1, 2, … 20 values …, 18, 19]" in text
