"""A machine's controllers per actuator: the position servo on every actuator by default,
the paper's impedance controller (:class:`~hydromj.control.impedance_controller.
ImpedanceController`, eqs. 19-23, one joint) on the vanes a run names. Each vane's
controller reads its hinge's angle and rate, its two chamber pressures and the torque the
environment applies to the hinge (MuJoCo's constraint forces on it,
:func:`~hydromj.sim.measure.environment_torque`), and believes its own reduced model
(:func:`~hydromj.sim.joint_model.hinge_reduced_model`: the circuit's numbers for the vane
and its valve, the hinge's mechanics as MuJoCo has them at the start pose, the elbow's way)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from hydromj.bridge.vane_index import V_BRANCH, V_DOF, V_QPOS, V_SIZE, V_TORQUE, V_TRAJECTORY
from hydromj.control.base import Measurement
from hydromj.control.feedback import FeedbackGains
from hydromj.control.impedance_controller import ImpedanceController, check_variant
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.control.servo import PositionServos
from hydromj.control.trajectories import (
    TORQUE_CODES,
    TRAJECTORY_CODES,
    ConstantTorque,
    Cycloid,
    TorqueProfile,
    Trajectory,
)
from hydromj.errors import ParameterError
from hydromj.sim.joint_model import hinge_reduced_model
from hydromj.sim.machine_traces import joint_signal_trace
from hydromj.sim.measure import environment_torque


@dataclasses.dataclass(frozen=True)
class JointImpedance:
    """The paper's impedance controller on one vane: the desired hinge angle over time (its
    angle from the hinge's zero [rad], as the elbow's), the desired impedance (eq. 19), the
    feedback gains and current limit (eq. 23: the limit is the valve's rated current where
    it is lower), the desired contact torque and the variant."""

    trajectory: Trajectory = dataclasses.field(default_factory=Cycloid)
    impedance: ImpedanceParams = dataclasses.field(default_factory=ImpedanceParams)
    gains: FeedbackGains = dataclasses.field(default_factory=FeedbackGains)
    contact_torque: TorqueProfile = dataclasses.field(default_factory=ConstantTorque)
    variant: str = "paper"

    def __post_init__(self) -> None:
        check_variant(self.variant)

    @classmethod
    def like(cls, controller: ImpedanceController) -> JointImpedance:
        """The setup of ``controller`` (an elbow's run's, say): its trajectory, impedance,
        gains, contact torque and variant, for a vane of a circuit."""
        return cls(
            controller.trajectory,
            controller.impedance,
            controller.gains,
            controller.contact_torque,
            controller.variant,
        )


FORMER_TRACES = (*ImpedanceController.signal_names, "contact_torque_nm")
"""What a run recorded of each impedance-controlled vane under ``control/NAME/`` before the one
vocabulary (:meth:`MachineControllers.former_names`)."""

IMPEDANCE_TRACES = (*FORMER_TRACES, "theta_rad", "omega_rad_s")
"""What a run records of each impedance-controlled vane, in the one vocabulary under its
joint's name (:data:`~hydromj.sim.machine_traces.JOINT_SIGNALS`: ``joint/JOINT/impedance_rad``,
``current/JOINT/feedforward_a``, ``torque/JOINT/environment_nm``, ...)."""


@dataclasses.dataclass(frozen=True)
class _Joint:
    """Where an impedance-controlled vane's hinge sits in MuJoCo, and its travel's origin."""

    branch: int
    qpos_adr: int
    dof_adr: int
    retracted_rad: float  # the hinge's angle at the vane's travel's end
    name: str  # the hinge's MJCF name: its traces' (``joint/NAME/...``)


class MachineControllers:
    """The currents of a machine's valves each tick: ``servos`` on every actuator, replaced
    on the vanes of ``impedance`` (name -> :class:`JointImpedance`) by their impedance
    controllers."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        spec,
        servos: PositionServos,
        impedance: Mapping[str, JointImpedance] | None = None,
    ) -> None:
        """``spec`` is the machine's :class:`~hydromj.bridge.circuit_blocks.CircuitSpec`;
        ``data`` at the run's start pose (the reduced models' inertia is ``M(q)``'s there)."""
        self.servos = servos
        self.model = model
        names = [b.member.name for b in spec.branches]
        self.joints: list[_Joint] = []
        self.controllers: list[ImpedanceController] = []
        self.names: list[str] = []
        for name, setup in (impedance or {}).items():
            if name not in names:
                raise ParameterError(
                    f"impedance on {name!r}: no such actuator (the model's: {', '.join(names)})"
                )
            k = names.index(name)
            branch = spec.branches[k]
            if branch.actuator.kind != "vane":
                raise ParameterError(
                    f"impedance on {name!r}: the paper's controller drives a vane's hinge; "
                    f"{name!r} is a {branch.actuator.kind} (its position servo drives it)"
                )
            joint = int(model.actuator_trnid[branch.member.actuator_id, 0])
            dof = int(model.jnt_dofadr[joint])
            reduced = hinge_reduced_model(model, data, branch, spec.supply)
            gains = setup.gains
            rated = branch.valve.rated_current_a
            if gains.current_limit_a > rated:
                gains = dataclasses.replace(gains, current_limit_a=rated)
            self.controllers.append(
                ImpedanceController(
                    setup.trajectory,
                    reduced,
                    setup.impedance,
                    gains,
                    setup.contact_torque,
                    setup.variant,
                )
            )
            retracted = branch.actuator.branch_values()["retracted_length"]
            hinge = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint) or name
            self.joints.append(_Joint(k, int(model.jnt_qposadr[joint]), dof, retracted, hinge))
            self.names.append(name)

    def set_friction_aside(self, model: mujoco.MjModel) -> None:
        """Each impedance controller believes no more of its hinge's ``frictionloss`` (a relay
        a design rule takes out of the plant, :meth:`~hydromj.sim.machine_run.MachineRun.
        set_relays_aside`); its seal's smooth friction it keeps."""
        for joint, controller in zip(self.joints, self.controllers, strict=True):
            believed = controller.model.friction_torque_nm
            kept = max(believed - float(model.dof_frictionloss[joint.dof_adr]), 0.0)
            controller.model = dataclasses.replace(controller.model, friction_torque_nm=kept)

    def reset(self, period_s: float) -> None:
        """Ready to tick every ``period_s`` [s]: each impedance filter starts at its joint."""
        self.servos.reset(period_s)
        for controller in self.controllers:
            controller.reset(period_s)

    def trace_names(self) -> list[str]:
        """The traces the impedance controllers add to a run's rows (:data:`IMPEDANCE_TRACES`
        per vane)."""
        return [
            joint_signal_trace(signal, joint.name)
            for joint in self.joints
            for signal in IMPEDANCE_TRACES
        ]

    def former_names(self) -> dict[str, str]:
        """The names these traces had before the one vocabulary (``control/ACTUATOR/SIGNAL``),
        each to its present name, so code and recordings of then still read."""
        return {
            f"control/{name}/{signal}": joint_signal_trace(signal, joint.name)
            for name, joint in zip(self.names, self.joints, strict=True)
            for signal in FORMER_TRACES
        }

    def update(
        self,
        time_s: float,
        data: mujoco.MjData,
        positions: Sequence[float],
        rates: Sequence[float],
        pressures: Sequence[tuple[float, float]],
    ) -> tuple[list[float], list[tuple[float, float]], list[float]]:
        """The currents [A] at ``time_s`` [s] from each actuator's position and rate along its
        travel and its cap and rod pressures [Pa]; each one's reference and rate along its
        travel (an impedance-controlled vane's: its desired angle's); the impedance traces."""
        currents, refs = self.servos.update(time_s, positions, rates)
        extra: list[float] = []
        for joint, controller in zip(self.joints, self.controllers, strict=True):
            k = joint.branch
            cap, rod = pressures[k]
            torque = environment_torque(self.model, data, joint.dof_adr)
            angle, rate = float(data.qpos[joint.qpos_adr]), float(data.qvel[joint.dof_adr])
            out = controller.update(Measurement(time_s, angle, rate, cap, rod, torque))
            currents[k] = out.current_a
            desired = controller.trajectory(time_s)
            refs[k] = (desired.angle_rad - joint.retracted_rad, desired.velocity_rad_s)
            extra += [*out.signals, torque, angle, rate]
        return currents, refs, extra

    def loop_refusal(self) -> str | None:
        """Why the compiled loop cannot run these controllers (a setpoint of the user's own
        type, which only Python can call), or None where it can."""
        for name, controller in zip(self.names, self.controllers, strict=True):
            if type(controller.trajectory) not in TRAJECTORY_CODES:
                kind = type(controller.trajectory).__name__
                return f"the trajectory of {name!r} is of its own ({kind}) and runs in Python"
            if type(controller.contact_torque) not in TORQUE_CODES:
                kind = type(controller.contact_torque).__name__
                return f"the desired torque of {name!r} is of its own ({kind}) and runs in Python"
        return None

    def vane_rows(self) -> tuple[np.ndarray, ...]:
        """The impedance-controlled vanes as the compiled loop takes them
        (:class:`~hydromj.bridge.machine_ticks.ServoContext`'s ``vanes``): index rows
        (branch, hinge's qpos and dof addresses, trajectory and torque codes), parameter rows,
        reduced-model rows, state rows (copies: :meth:`set_state_rows` hands them back),
        setpoint rows (padded) and each hinge's angle at its travel's origin [rad]."""
        count = len(self.controllers)
        index = np.zeros((count, V_SIZE), dtype=np.int64)
        rows = [controller.rows() for controller in self.controllers]
        for j, (joint, controller) in enumerate(zip(self.joints, self.controllers, strict=True)):
            index[j, V_BRANCH] = joint.branch
            index[j, V_QPOS], index[j, V_DOF] = joint.qpos_adr, joint.dof_adr
            index[j, V_TRAJECTORY] = TRAJECTORY_CODES[type(controller.trajectory)]
            index[j, V_TORQUE] = TORQUE_CODES[type(controller.contact_torque)]

        def table(values: list) -> np.ndarray:
            """The rows padded with zeros to the longest, one column at least (a setpoint of
            no numbers still passes the compiled loop a 2-D array)."""
            out = np.zeros((count, max([1, *(len(v) for v in values)])))
            for j, value in enumerate(values):
                out[j, : len(value)] = value
            return out

        return (
            index,
            table([r[0] for r in rows]),
            table([r[1] for r in rows]),
            table([r[2] for r in rows]),
            table([c.trajectory.row for c in self.controllers]),
            table([c.contact_torque.row for c in self.controllers]),
            np.array([joint.retracted_rad for joint in self.joints], dtype=np.float64),
        )

    def set_state_rows(self, states: np.ndarray) -> None:
        """Continue from the state rows the compiled loop advanced (:meth:`vane_rows`)."""
        for controller, row in zip(self.controllers, states, strict=True):
            controller.set_state_row(row)

    def state_vector(self) -> np.ndarray:
        """What the controllers carry between ticks, flat: each impedance controller's state
        (the servos carry none)."""
        parts = [np.asarray(c.state(), dtype=np.float64) for c in self.controllers]
        return np.concatenate([self.servos.state_vector(), *parts])

    def set_state_vector(self, values: np.ndarray) -> None:
        """Continue from a :meth:`state_vector`."""
        start = 0
        for controller in self.controllers:
            size = len(controller.state())
            controller.set_state(tuple(values[start : start + size]))
            start += size

    def state_steps(self) -> np.ndarray:
        """The central differences' step of each state (the impedance controller's own)."""
        steps = [
            np.asarray(c.STATE_STEPS[: len(c.state())], dtype=np.float64) for c in self.controllers
        ]
        return np.concatenate([self.servos.state_steps(), *steps])
