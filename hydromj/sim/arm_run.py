"""A run of an arm under the paper's impedance controller for N joints
(:class:`~hydromj.sim.arm_control.ArmImpedanceController`), in joint or task space:
the circuit's plant stepped in MuJoCo, the controller fed each tick with the joints, the
vanes' pressures and the wrist sensor's wrench, its nominal rigid-body model a copy of the
scene's (perturbed if asked), a payload and the surface's contact applied to the plant only.

The ticks run in a compiled loop that frees the GIL (:mod:`hydromj.bridge.machine_ticks`: the
controller's inverse dynamics and kinematics are MuJoCo's C functions on the nominal model),
or in Python (``fast_path=False``), the very functions in the very order, the same rows: a
run records every trace of a circuit's run (:mod:`.machine_run`) and the controller's own,
per joint (``joint/``, ``load_pressure/``, ``current/``) and per task axis (``task/pose/``,
``task/force/``).
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from hydromj.arm_params import NominalModelParams, PayloadParams, SurfaceParams
from hydromj.bridge.arm_tick import (
    C_REFERENCES,
    REACH_JOINT,
    REACH_OK,
    arm_measure,
    arm_reach,
    arm_row_tail,
    first_unreachable,
)
from hydromj.control import cylinder_model
from hydromj.control.arm_controller import (
    TASK_AXES,
    ArmLoopGains,
    ArmMeasurement,
    TaskImpedanceParams,
    check_space,
)
from hydromj.control.cylinder_model import CylinderReducedModel
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.control.reduced_model import ReducedModel
from hydromj.control.task_space import KinematicsParams
from hydromj.control.waypoints import minimum_jerk_derivatives
from hydromj.environments.contact import contact_inverse_weight, contact_parameters
from hydromj.errors import ParameterError, ReachError, SceneError
from hydromj.sim.arm_control import REACH_TOLERANCE_M, ArmImpedanceController
from hydromj.sim.arm_model import NominalArm, kinematics_numbers
from hydromj.sim.arm_scene import ArmScene
from hydromj.sim.circuit_plant import valve_current_refusal
from hydromj.sim.joint_model import joint_reduced_model
from hydromj.sim.machine_run import PLAIN_LOOP, MachineRun, Record, machine_kernel, noticed
from hydromj.sim.summary import TraceStats

POSE_UNITS = {"x": "m", "z": "m", "pitch": "rad"}
FORCE_UNITS = {"x": "n", "z": "n", "pitch": "nm"}


def arm_trace_names(joints: tuple[str, ...]) -> list[str]:
    """The controller's traces of an arm's run, per joint and per task axis."""
    names = []
    for j in joints:
        names += [f"joint/{j}/desired_rad", f"joint/{j}/impedance_rad", f"joint/{j}/actual_rad"]
        names += [f"load_pressure/{j}/reference_pa", f"load_pressure/{j}/actual_pa"]
        names += [f"current/{j}/feedforward_a", f"current/{j}/feedback_a"]
        names += [f"current/{j}/unsaturated_a", f"current/{j}/applied_a"]
    for which in ("desired", "impedance", "actual"):
        names += [f"task/pose/{which}_{a}_{POSE_UNITS[a]}" for a in TASK_AXES]
    names += [f"task/force/wrench_{a}_{FORCE_UNITS[a]}" for a in TASK_AXES]
    names += [f"task/force/asked_{a}_{FORCE_UNITS[a]}" for a in TASK_AXES]
    names += [f"task/force/reacted_{a}_{FORCE_UNITS[a]}" for a in TASK_AXES]
    return names


def task_markers() -> dict[str, tuple[tuple[str | None, str | None, str | None], tuple]]:
    """The task point and its references as points in a recording's 3D view (the pitch
    plane's x and z; y is 0): actual white, impedance orange, desired green."""
    colours = {"actual": (255, 255, 255), "impedance": (255, 140, 0), "desired": (0, 200, 80)}
    return {
        f"task_{which}": ((pose_trace("x", which), None, pose_trace("z", which)), colour)
        for which, colour in colours.items()
    }


def pose_trace(axis: str, which: str = "actual") -> str:
    """The trace of the task point's pose along ``axis`` (desired, impedance or actual)."""
    return f"task/pose/{which}_{axis}_{POSE_UNITS[axis]}"


def wrench_trace(axis: str) -> str:
    """The trace of the wrench from outside on the tool along ``axis`` (the wrist sensor's;
    NaN without one)."""
    return f"task/force/wrench_{axis}_{FORCE_UNITS[axis]}"


def reacted_trace(axis: str) -> str:
    """The trace of the wrench the controller's filters reacted to along ``axis``."""
    return f"task/force/reacted_{axis}_{FORCE_UNITS[axis]}"


def apply_payload(model: mujoco.MjModel, body: int, payload: PayloadParams) -> None:
    """Add a point mass at a body's centre of mass (its inertia about the centre unchanged)
    and recompute MuJoCo's derived constants."""
    if payload.mass_kg > 0.0:
        model.body_mass[body] += payload.mass_kg
        mujoco.mj_setConst(model, mujoco.MjData(model))


def _joint_model(
    branch, supply, inertia_kg_m2: float, friction_scale: float
) -> ReducedModel | CylinderReducedModel:
    """What the controller believes of the actuator turning one joint: a vane's reduced
    model (:func:`~hydromj.sim.joint_model.joint_reduced_model`) or a cylinder's, its seal's
    friction scaled as a vane's."""
    if branch.actuator.kind == "vane":
        return joint_reduced_model(branch, supply, inertia_kg_m2, friction_scale)
    model = CylinderReducedModel.from_circuit(branch.actuator, branch.valve, supply)
    return dataclasses.replace(
        model,
        coulomb_friction_n=model.coulomb_friction_n * friction_scale,
        viscous_friction_n_s_m=model.viscous_friction_n_s_m * friction_scale,
    )


def _held_chambers(model: CylinderReducedModel, force_n: float) -> tuple[float, float]:
    """Chamber pressures [Pa] that push a resting rod with ``force_n`` [N]: midway between
    the valve's steady splits of ``p_L = F / A1`` extending and retracting (both push with
    it, so their mean does)."""
    load = force_n / model.cap_area_m2
    out_cap, out_rod = cylinder_model.steady_pressures(model.vector, load, True)
    in_cap, in_rod = cylinder_model.steady_pressures(model.vector, load, False)
    return 0.5 * (out_cap + in_cap), 0.5 * (out_rod + in_rod)


def cylinder_hinge_travel(
    nominal: NominalArm, arm: ArmScene, k: int, q0: np.ndarray, branch
) -> tuple[float, float]:
    """The angles [rad] of joint ``k``, the others at ``q0``, between which its cylinder's rod
    stays within its stroke (``0 <= length - retracted <= stroke``), found about ``q0`` over
    the joint's range (or a turn either way) to 1e-9 rad (the circuit's loader has refused
    a rod outside its stroke at ``q0``)."""
    values = branch.actuator.branch_values()
    retracted, stroke = values["retracted_length"], values["stroke"]
    joint = int(arm.model.dof_jntid[arm.dofs[k]])

    def inside(angle: float) -> float:
        """How far within the stroke the rod is at ``angle`` [m] (negative: outside)."""
        q = q0.copy()
        q[k] = angle
        extension = nominal.levers(q)[1][k] - retracted
        return min(extension, stroke - extension)

    if arm.model.jnt_limited[joint]:
        bounds = (float(arm.model.jnt_range[joint, 0]), float(arm.model.jnt_range[joint, 1]))
    else:
        bounds = (q0[k] - np.pi, q0[k] + np.pi)
    ends = []
    for bound in bounds:
        if inside(bound) >= 0.0:
            ends.append(bound)
            continue
        good, bad = float(q0[k]), bound
        while abs(bad - good) > 1e-9:
            middle = 0.5 * (good + bad)
            good, bad = (middle, bad) if inside(middle) >= 0.0 else (good, middle)
        ends.append(good)
    return ends[0], ends[1]


def apply_surface(model: mujoco.MjModel, geom: int, tool: int, surface: SurfaceParams) -> None:
    """Set the surface geom's contact with the tool to ``K pen + B pen_rate`` (its solref,
    solimp and a priority above the tip's, so its own values are the contact's)."""
    if geom < 0:
        return
    params = contact_parameters(
        model, tool, int(model.geom_bodyid[geom]), surface.stiffness_n_m, surface.damping_n_s_m
    )
    model.geom_solref[geom] = params.solref
    model.geom_solimp[geom] = params.solimp
    model.geom_priority[geom] = max(int(model.geom_priority.max()), 0) + 1


def check_surface_resolved(
    model: mujoco.MjModel, geom: int, tool: int, surface: SurfaceParams, timestep_s: float
) -> None:
    """Refuse a surface whose contact the step cannot resolve. MuJoCo computes the contact's
    force from the state at the step's start, so over a step ``h`` the tool's velocity into
    the surface changes by ``B A h`` of itself and its penetration's spring turns it at
    ``ω h = h sqrt(K A)`` (``A`` the contact's inverse weight [1/kg]): past ``B A h = 1``
    the dashpot reverses the velocity it should only stop (past 2 it grows), and past
    ``K A h² = 1`` the spring's step is a sixth of its period. The dashpot is held to 1/2
    (measured on boom_press_slab at a 0.5 ms step: at 0.92 the contact chatters at a
    quarter of the step's rate, at 0.45 it does not), the spring to 1."""
    if geom < 0:
        return
    weight = contact_inverse_weight(model, tool, int(model.geom_bodyid[geom]))
    limits = {
        "damping_n_s_m": (surface.damping_n_s_m, 0.5 / (weight * timestep_s), "N·s/m"),
        "stiffness_n_m": (surface.stiffness_n_m, 1.0 / (weight * timestep_s**2), "N/m"),
    }
    for field, (value, most, unit) in limits.items():
        if value > most:
            raise ParameterError(
                f"surface.{field} = {value:.4g} {unit} is more than a {timestep_s * 1e3:g} ms "
                f"step resolves on this tool ({1.0 / weight:.4g} kg at the contact): at most "
                f"{most:.4g} {unit}; shorten the step (run.timestep_s) or soften the ground"
            )


class ArmRun(MachineRun):
    """One run of an arm's scene under its impedance controller (``space`` joint or task;
    default the scene's); the rest as :class:`~hydromj.sim.machine_run.MachineRun`."""

    def __init__(
        self,
        arm: ArmScene,
        duration_s: float = 3.0,
        space: str | None = None,
        joint_impedance: ImpedanceParams | None = None,
        task_impedance: TaskImpedanceParams | None = None,
        loop_gains: ArmLoopGains | None = None,
        kinematics: KinematicsParams | None = None,
        nominal: NominalModelParams | None = None,
        payload: PayloadParams | None = None,
        surface: SurfaceParams | None = None,
        task_waypoints: Mapping[str, np.ndarray] | None = None,
        force_waypoints: Mapping[str, np.ndarray] | None = None,
        joint_waypoints: Mapping[str, np.ndarray] | None = None,
        timestep_s: float | None = None,
        control_rate_hz: float = 1000.0,
        variant: str = "paper",
        fast_path: bool = True,
        force_source: str = "sensor",
    ) -> None:
        self.arm = arm
        self.space = space or arm.space
        check_space(self.space)
        if force_source == "sensor" and not arm.has_wrist_sensor:
            raise ParameterError(
                f"controller.force_source=sensor: scene {arm.circuit.path.name} declares no "
                "wrist sensor (its hydromj:arm gives the task site alone); its wrench comes "
                "from the pressures (controller.force_source=pressures)"
            )
        self.payload = payload or PayloadParams()
        self.surface = surface or arm.surface
        self.loop_gains = loop_gains or ArmLoopGains()
        model = copy.copy(arm.model)
        apply_payload(model, arm.tool_body, self.payload)
        apply_surface(model, arm.surface_geom, arm.tool_body, self.surface)
        plant_scene = dataclasses.replace(arm.circuit, model=model)
        check_surface_resolved(
            model, arm.surface_geom, arm.tool_body, self.surface, timestep_s or model.opt.timestep
        )
        super().__init__(
            plant_scene,
            duration_s=duration_s,
            timestep_s=timestep_s,
            control_rate_hz=control_rate_hz,
            fast_path=fast_path,
        )
        if self.plant.driver is not None:
            self.plant.close()
            raise SceneError(
                f"scene {arm.circuit.path.name}: an arm's run runs no environment that moves by "
                f"a driver (its {arm.circuit.environment.kind}); a machine's run does"
            )
        self.nominal_params = nominal or NominalModelParams()
        self.nominal = NominalArm(arm, self.nominal_params)
        spec = self.plant.spec
        q0 = self.plant.data.qpos[list(arm.qpos_adrs)].copy()
        inertias = self.nominal.joint_inertias(q0)
        friction = self.nominal_params.friction_scale
        levers, _ = self.nominal.levers(q0)
        self.joint_models = [
            _joint_model(b, spec.supply, inertia, friction)
            for b, inertia in zip(spec.branches, inertias, strict=True)
        ]
        gains = [
            self.loop_gains.for_joint(r, b.valve.rated_current_a, lever)
            for r, b, lever in zip(self.joint_models, spec.branches, levers, strict=True)
        ]
        self.retracted, self.travel = self._joint_travels(q0)
        self.task_waypoints = self._tables(
            arm.task_waypoints, task_waypoints, TASK_AXES, self.nominal.task_pose(q0), "task"
        )
        self.force_waypoints = self._tables(
            arm.force_waypoints, force_waypoints, TASK_AXES, np.zeros(3), "force"
        )
        self.joint_waypoints = self._tables(
            arm.joint_waypoints, joint_waypoints, arm.joint_names, q0, "joint"
        )
        given_joints = set(arm.joint_waypoints) | set(joint_waypoints or {})
        given_task = set(arm.task_waypoints) | set(task_waypoints or {})
        # a joint-space run of a path given in task space follows it by inverse kinematics
        self.joints_follow_task = self.space == "joint" and bool(given_task) and not given_joints
        self.controller = ArmImpedanceController(
            self.nominal,
            self.joint_models,
            gains,
            list(self.joint_waypoints.values()),
            list(self.task_waypoints.values()),
            list(self.force_waypoints.values()),
            q0,
            space=self.space,
            joint_impedance=joint_impedance,
            task_impedance=task_impedance,
            follows_task=self.joints_follow_task,
            kinematics=kinematics,
            variant=variant,
            force_source=force_source,
            origins=[
                r if b.actuator.kind == "vane" else 0.0
                for r, b in zip(self.retracted, spec.branches, strict=True)
            ],
        )
        self.controller.reset(self.period_s)
        self._plant_scene = plant_scene
        self._hold_start(plant_scene)
        self.names = self.names + arm_trace_names(arm.joint_names)
        self._measured: ArmMeasurement | None = None  # the last tick's end, measured
        sensors = [arm.force_adr, arm.torque_adr, arm.accelerometer_adr]
        sensors.append(arm.angular_acceleration_adr)
        self._sensors = np.array([*arm.qpos_adrs, *arm.dofs, *sensors], dtype=np.int64)
        try:
            self._check_waypoints_reach()
        except ParameterError:
            self.plant.close()
            raise

    def _joint_travels(self, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each joint's angle at its actuator's travel's origin [rad] and the travel's span
        [rad]: a vane's own (its retracted angle, its sweep); for a cylinder the hinge's
        angles, the other joints at ``q0``, between which its rod stays within its stroke
        (:func:`cylinder_hinge_travel`)."""
        origins, spans = [], []
        for k, b in enumerate(self.plant.spec.branches):
            values = b.actuator.branch_values()
            if b.actuator.kind == "vane":
                origins.append(values["retracted_length"])
                spans.append(values["stroke"])
                continue
            low, high = cylinder_hinge_travel(self.nominal, self.arm, k, q0, b)
            origins.append(low)
            spans.append(high - low)
        return np.array(origins), np.array(spans)

    def _hold_start(self, plant_scene) -> None:
        """Start each vane's chambers at the load pressure that holds the plant still against
        gravity at its start pose (``P_L = g(q) / D_v``, split about the mid pressure), as an
        arm held by its valves would be: without it the arm drops from equal chambers. A
        folded vane's shaft starts wound by what it carries, ``g(q) / K_s``. A cylinder's
        chambers push with ``g(q) / ρ(q)`` (:func:`_held_chambers`)."""
        plant, arm = self.plant, self.arm
        held = NominalArm(dataclasses.replace(arm, circuit=plant_scene))
        q = plant.data.qpos[list(arm.qpos_adrs)].copy()
        torque = held.inverse_dynamics(q, np.zeros_like(q), np.zeros_like(q))
        supply = plant.spec.supply
        middle = 0.5 * (supply.supply_pressure_pa + supply.return_pressure_pa)
        links = plant.extensions_m()
        levers, _ = held.levers(q)
        for k, b in enumerate(plant.spec.branches):
            cap = b.member.act_adr + b.cap_offset
            if b.actuator.kind == "cylinder":
                plant.data.act[cap], plant.data.act[cap + 1] = _held_chambers(
                    self.joint_models[k], torque[k] / levers[k]
                )
                continue
            load = torque[k] / b.actuator.displacement_m3_per_rad
            plant.data.act[cap] = middle + 0.5 * load
            plant.data.act[cap + 1] = middle - 0.5 * load
            if b.rotor is not None:
                twist = torque[k] / b.rotor.shaft_stiffness_nm_rad
                plant.data.act[b.member.act_adr + b.rotor_offset] = links[k] + twist
                plant.data.act[b.member.act_adr + b.rotor_offset + 1] = 0.0
        mujoco.mj_forward(plant.model, plant.data)

    def _tables(self, declared, given, keys, start, what) -> dict[str, np.ndarray]:
        tables = dict(declared)
        tables.update(given or {})
        unknown = sorted(set(tables) - set(keys))
        if unknown:
            self.plant.close()
            raise ParameterError(
                f"{what} waypoints for {', '.join(unknown)}: unknown (known: {', '.join(keys)})"
            )
        return {k: tables.get(k, np.array([[0.0, start[i]]])) for i, k in enumerate(keys)}

    def former_names(self) -> dict[str, str]:
        """None: the arm's traces had these names from the start."""
        return {}

    def metadata(self) -> dict[str, Any]:
        data = super().metadata()
        c = self.controller
        data["controller"] = {
            "space": self.space,
            "variant": c.variant,
            "force_source": c.force_source,
            "joint_impedance": dataclasses.asdict(c.joint_impedance),
            "task_impedance": dataclasses.asdict(c.task_impedance),
            "loop_gains": dataclasses.asdict(self.loop_gains),
            "kinematics": dataclasses.asdict(c.kinematics),
            "nominal": dataclasses.asdict(self.nominal_params),
            "payload": dataclasses.asdict(self.payload),
            "surface": dataclasses.asdict(self.surface),
            "task_waypoints": {k: v.tolist() for k, v in self.task_waypoints.items()},
            "force_waypoints": {k: v.tolist() for k, v in self.force_waypoints.items()},
            "joint_waypoints": {k: v.tolist() for k, v in self.joint_waypoints.items()},
        }
        return data

    def start(self) -> None:
        """Ready to :meth:`tick` by hand (the readings of the state the ticks start from)."""
        self._read()
        self._measured = None

    def reset(self) -> None:
        """Back to the run's start as built: the plant held against gravity at its start pose,
        the controller's filters and the inverse kinematics' warm start at their beginning;
        ready to :meth:`tick` by hand."""
        self.plant.reset()
        self._hold_start(self._plant_scene)
        self.controller.reset(self.period_s)
        self.start()

    recording_views = "arm"
    """The recording's views (:data:`hydromj.logging.blueprint.VIEWS`): the task point, the
    wrench, the joints, the load pressures, the currents, the chambers, the supply."""

    def markers(self) -> dict[str, Any]:
        """The task point's desired, impedance and actual poses (:func:`task_markers`)."""
        return task_markers()

    def pressing_plateau(self) -> tuple[float, float] | None:
        """The last interval [s] over which the asked force is at its largest and held (the
        force waypoints' last flat stretch at the peak), within the run; None if none."""
        best = None
        forces = self.force_waypoints.values()
        peak = max((np.abs(w[:, 1]).max() for w in forces), default=0.0)
        if peak <= 0.0:
            return None
        times = sorted({t for w in forces for t in w[:, 0]})
        end_of_run = self.ticks * self.period_s
        for start, end in itertools.pairwise(times):
            mid = 0.5 * (start + end)
            values = [np.interp(mid, w[:, 0], w[:, 1]) for w in forces]
            at_ends = [
                (np.interp(start, w[:, 0], w[:, 1]), np.interp(end, w[:, 0], w[:, 1]))
                for w in forces
            ]
            held = all(abs(a - b) < 1e-12 for a, b in at_ends)
            if held and max(abs(v) for v in values) >= peak * (1 - 1e-12) and end <= end_of_run:
                best = (start, end)
        return best

    def wrench_from_outside(self) -> tuple[float, float, float] | None:
        """The wrist sensor's wrench on the tool from outside now [N, N, N·m]; None without
        a sensor."""
        if not self.arm.has_wrist_sensor:
            return None
        fx, fz, moment = (float(v) for v in self.measurement().wrench)
        return fx, fz, moment

    def felt_wrench_trace(self, axis: str) -> str:
        """The trace of the wrench from outside the run knows along ``axis``: the wrist
        sensor's, or without one the pressures' estimate the controller reacted to."""
        return wrench_trace(axis) if self.arm.has_wrist_sensor else reacted_trace(axis)

    def control_words(self) -> str:
        robust = ", contact-robust" if self.controller.variant == "robust" else ""
        sensorless = (
            ", the wrench from the pressures" if self.controller.force_source == "pressures" else ""
        )
        return f"impedance control in {self.space} space{robust}{sensorless}"

    def task_point(self, row: Mapping[str, float]) -> tuple[float, ...]:
        """The task point's x, z [m] and the wrench from outside, F_x, F_z [N], in a row
        (:meth:`felt_wrench_trace`'s)."""
        poses = tuple(row[pose_trace(a)] for a in "xz")
        return poses + tuple(row[self.felt_wrench_trace(a)] for a in "xz")

    def _report_pairs(self) -> dict[str, tuple[str, str]]:
        pairs = super()._report_pairs()
        return pairs | {f"task {a}": (pose_trace(a), pose_trace(a, "impedance")) for a in "xz"}

    def _task_lines(self, stats: TraceStats) -> list[str]:
        """The task point's largest error from its impedance pose, the largest wrench."""
        errors = [stats.largest_difference[f"task {a}"] for a in "xz"]
        wrench = [stats.largest[self.felt_wrench_trace(a)] for a in "xz"]
        source = "from outside" if self.arm.has_wrist_sensor else "estimated from the pressures"
        return [
            f"task point max |x - x_I| {errors[0] * 1e3:.2f} mm, |z - z_I| "
            f"{errors[1] * 1e3:.2f} mm; peak |F_x| {wrench[0]:.1f} N, |F_z| {wrench[1]:.1f} N "
            f"{source}"
        ]

    def loop_refusal(self) -> str | None:
        """Why the ticks run in Python (the plain path), or None: the arm's controller runs
        in the compiled machine loop (:mod:`hydromj.bridge.machine_ticks`)."""
        return None if self.fast_path else PLAIN_LOOP

    def last_setpoint(self) -> tuple[str, float]:
        """The path that moves last and when it stops [s]: a task axis's, a force's or a
        joint's waypoints (``("task.x waypoints", t)``)."""
        paths = [
            (f"{group}.{name} waypoints", float(table[-1, 0]))
            for group, tables in (
                ("task", self.task_waypoints),
                ("force", self.force_waypoints),
                ("joint", self.joint_waypoints),
            )
            for name, table in tables.items()
        ]
        return max(paths, key=lambda path: path[1])

    def _controller_friction_aside(self) -> None:
        """Nothing: the arm's controller believes its seals' friction alone (smooth, kept)."""

    def loop_fields(self) -> list[tuple[str, float | None]]:
        """As a servo run's, less the actuators' lengths and rates: the arm's controller
        reads the joints and the wrist sensor."""
        return [("qpos", 1e-7), ("qvel", 1e-5), ("act", None), ("sensordata", 1e-4)]

    def _read(self) -> np.ndarray:
        self._measured = None  # the state may have changed: measure it afresh
        return super()._read()

    def measurement(self) -> ArmMeasurement:
        """What the controller reads now (the readings after the last tick)."""
        d = self.plant.data
        n = len(self.arm.dofs)
        q, qd, p1, p2, wrench = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(3)
        supply = np.empty(1)
        arm_measure(
            self.nominal.arrays,
            d.qpos,
            d.qvel,
            d.sensordata,
            self._readings,
            self._sensors,
            q,
            qd,
            p1,
            p2,
            wrench,
            supply,
        )
        return ArmMeasurement(self.plant.time_s, q, qd, p1, p2, wrench, float(supply[0]))

    def _reach_error(self, code: int, found: np.ndarray, time_s: float) -> ReachError:
        """The error of :func:`~hydromj.bridge.arm_tick.arm_reach`'s finding ``code``."""
        if code == REACH_JOINT:
            k, q = int(found[0]), found[1]
            low, high = self.retracted[k], self.retracted[k] + self.travel[k]
            return ReachError(
                f"t = {time_s:.4g} s: the impedance trajectory asks {self.arm.joint_names[k]} "
                f"at {q:.4g} rad, outside its actuator's travel [{low:.4g}, {high:.4g}] rad (a "
                "force asked, or a path, beyond what the arm can do)"
            )
        return ReachError(
            f"t = {time_s:.4g} s: the task impedance's trajectory left the arm's reach (its "
            f"joints meet it only to {found[1] * 1e3:.3g} mm: a force asked, or a path, beyond "
            "the workspace)"
        )

    def _task_target(self, t: float) -> np.ndarray:
        """The desired task pose at ``t`` (the task waypoints')."""
        return np.array(
            [minimum_jerk_derivatives(table, t)[0] for table in self.task_waypoints.values()]
        )

    def _check_waypoints_reach(self) -> None:
        """Refuse a task path whose waypoints the arm cannot reach, or a joint path beyond a
        vane's or cylinder's travel, before any step."""
        for name, low, high in zip(
            self.arm.joint_names, self.retracted, self.retracted + self.travel, strict=True
        ):
            for q in self.joint_waypoints[name][:, 1]:
                if not low <= q <= high:
                    raise ParameterError(
                        f"joint waypoints of {name!r}: {q:.4g} rad is outside its actuator's "
                        f"travel [{low:.4g}, {high:.4g}] rad"
                    )
        if self.space != "task" and not self.joints_follow_task:
            return
        # the path itself, every 10 ticks and at every waypoint (minimum-jerk between them)
        times = sorted(
            {t for w in self.task_waypoints.values() for t in w[:, 0]}
            | set(np.arange(0.0, self.ticks * self.period_s, 10 * self.period_s))
        )
        targets = np.array([self._task_target(t) for t in times])
        q = self.plant.data.qpos[list(self.arm.qpos_adrs)].copy()
        found = np.zeros(1 + len(q))
        check = first_unreachable
        if self.fast_path:
            kernel = machine_kernel()
            compiled = kernel.first_unreachable_compiled
            check = noticed(compiled, compiled, lambda: kernel.cache_fresh(compiled.__name__))
        row = check(
            self.nominal.arrays,
            targets,
            q,
            kinematics_numbers(self.controller.kinematics),
            np.ascontiguousarray(self.retracted, dtype=float),
            np.ascontiguousarray(self.retracted + self.travel, dtype=float),
            REACH_TOLERANCE_M,
            found,
        )
        if row < 0:
            return
        t, target, miss, q = times[row], targets[row], found[0], found[1:]
        outside = [
            name
            for name, value, low, high in zip(
                self.arm.joint_names, q, self.retracted, self.retracted + self.travel, strict=True
            )
            if not low <= value <= high
        ]
        why = (
            f"the nearest pose is {miss * 1e3:.3g} mm away"
            if not outside
            else f"it needs {', '.join(outside)} beyond its actuator's travel"
        )
        raise ParameterError(
            f"the task path at t = {t:.4g} s (x {target[0]:.4g} m, z {target[1]:.4g} m, "
            f"pitch {target[2]:.4g} rad) is out of the arm's reach ({why})"
        )

    def _tick(self, energy: np.ndarray, record: Record | None = None) -> list[float]:
        """One controller tick: measure, the currents, the reach check, the row (the tick's
        start: what the controller measured and set), the steps; the compiled loop's order
        exactly."""
        plant = self.plant
        measured = self._measured if self._measured is not None else self.measurement()
        currents, signals = self.controller.update(measured)
        found = np.zeros(3)
        code = arm_reach(
            self.nominal.arrays,
            self.controller.arrays,
            signals,
            self.retracted,
            self.retracted + self.travel,
            found,
        )
        if code != REACH_OK:
            raise self._reach_error(code, found, measured.time_s)
        plant.set_currents(currents)
        n = len(self.arm.dofs)
        references = self.controller.arrays[C_REFERENCES]
        refs = [(references[k, 0], references[k, 1]) for k in range(n)]
        row = self._row(refs, list(currents), energy)
        tail = np.empty(9 * n + 18)
        arm_row_tail(
            self.nominal.arrays,
            self.controller.arrays,
            signals,
            currents,
            measured.q,
            measured.p1_pa,
            measured.p2_pa,
            measured.wrench,
            tail,
            0,
        )
        row = self._advance(row + list(tail), energy, record)
        self._measured = self.measurement()  # the next tick's start
        return row

    def _loop(self, energy: np.ndarray):
        """The compiled machine loop (:mod:`hydromj.bridge.machine_ticks`) on this run's arrays,
        the arm's controller its context (:class:`~hydromj.bridge.machine_ticks.ArmContext`)."""
        kernel = machine_kernel()
        plant = self._loop_arguments()
        low = np.ascontiguousarray(self.retracted, dtype=float)
        high = np.ascontiguousarray(self.retracted + self.travel, dtype=float)
        self._found = np.zeros(4)  # arm_reach's finding, the time, its code
        nom, ctl, sensors, found = (
            self.nominal.arrays,
            self.controller.arrays,
            self._sensors,
            self._found,
        )

        def run_chunk(rows: np.ndarray) -> tuple[int, int]:
            return kernel.run_arm_ticks(
                nom,
                ctl,
                sensors,
                low,
                high,
                found,
                plant,
                self._packed,
                self.period_s,
                energy,
                rows,
            )

        entry = kernel.run_arm_ticks
        return kernel, noticed(entry, run_chunk, lambda: kernel.cache_fresh(entry.__name__))

    def _loop_stopped(self, status: int) -> None:
        """The compiled loop stopped before a tick whose trajectory leaves the arm's reach or
        whose valve current is not finite: the error the Python loop raises there."""
        kernel = machine_kernel()
        if status == kernel.NONFINITE:
            k = int(self._found[0])
            raise ParameterError(valve_current_refusal(self.plant.names[k], self._found[1]))
        if status != kernel.REACH:
            super()._loop_stopped(status)
        raise self._reach_error(int(self._found[3]), self._found, self._found[2])
