"""The paper's impedance controller for an arm of N joints as an object: its parameters and
waypoints packed once into the arrays the tick reads (:mod:`hydromj.bridge.arm_tick`), its
state between ticks in them, and the protocol every controller has (reset, update, the
state for the design rule). The plain path calls the tick here; the compiled loop calls the
very same function on the very same arrays."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hydromj.bridge import arm_tick
from hydromj.bridge.arm_tick import JOINT_CYLINDER, JOINT_VANE, SIGNALS_PER_JOINT, TASK_SIGNALS
from hydromj.control.arm_controller import (
    SIGNALS_PER_AXIS,
    TASK_AXES,
    ArmMeasurement,
    TaskImpedanceParams,
    check_force_source,
    check_space,
)
from hydromj.control.arm_controller import SIGNALS_PER_JOINT as JOINT_SIGNAL_NAMES
from hydromj.control.cylinder_model import C_SIZE, CylinderReducedModel
from hydromj.control.feedback import FeedbackGains
from hydromj.control.impedance_controller import check_variant
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.control.impedance_tick import P_SIZE, S_SIZE, S_STARTED, parameter_row
from hydromj.control.reduced_model import M_SIZE, ReducedModel
from hydromj.control.task_space import KinematicsParams
from hydromj.errors import ParameterError
from hydromj.sim.arm_model import NominalArm, kinematics_numbers

REACH_TOLERANCE_M = 1e-3
"""How far [m; the pitch scaled by the kinematics' length] the joints may miss a task pose
before the reference counts as out of the arm's reach."""


class ArmImpedanceController:
    """``i_j = sat(i_ff,j + i_fb,j)`` for every joint of an arm (:mod:`hydromj.bridge.
    arm_tick`).

    ``joints`` are the reduced models of what turns each joint, in the nominal model's joint
    order: a vane's and its valve's (eqs. 9-10: their displacement, compliance, leakage,
    supply drop, flow gain, and their seals' viscous (``damping``) and Coulomb friction;
    their inertia and gravity fields are not used: ``M(q)`` and ``g(q)`` come from
    ``nominal``), or a cylinder's and its valve's (:class:`~hydromj.control.cylinder_model.
    CylinderReducedModel`, through the nominal model's lever arm); ``origins`` each vane's
    hinge angle at its travel's origin [rad] (its reference along its travel);
    ``force_source`` what the filters react to (:data:`~hydromj.control.arm_controller.
    FORCE_SOURCES`: the wrist sensor's wrench, or the pressures' estimate of it). The
    setpoints are waypoint tables (``(t, value)`` rows, minimum-jerk between them): one per
    joint, per task axis and per task force (or torque); ``follows_task`` makes a joint-space
    run follow the task tables by inverse kinematics from ``start_q``."""

    def __init__(
        self,
        nominal: NominalArm,
        joints: Sequence[ReducedModel | CylinderReducedModel],
        gains: Sequence[FeedbackGains],
        joint_tables: Sequence[np.ndarray],
        task_tables: Sequence[np.ndarray],
        force_tables: Sequence[np.ndarray],
        start_q: np.ndarray,
        space: str = "joint",
        joint_impedance: ImpedanceParams | None = None,
        task_impedance: TaskImpedanceParams | None = None,
        follows_task: bool = False,
        kinematics: KinematicsParams | None = None,
        pressure_step_s: float = 1e-4,
        variant: str = "paper",
        origins: Sequence[float] | None = None,
        force_source: str = "sensor",
    ) -> None:
        check_space(space)
        check_force_source(force_source)
        check_variant(variant)
        n = nominal.dof_count
        if len(joints) != n or len(gains) != n or len(joint_tables) != n:
            raise ParameterError(
                f"the arm's controller needs a reduced model, gains and waypoints per joint "
                f"({n}), got {len(joints)}, {len(gains)} and {len(joint_tables)}"
            )
        if len(task_tables) != 3 or len(force_tables) != 3:
            raise ParameterError("the arm's controller needs waypoints per task axis (x, z, pitch)")
        if n != 3 and force_source == "pressures":
            raise ParameterError(
                f"controller.force_source=pressures solves the tool's wrench from three joints' "
                f"torques (x, z, pitch); this arm has {n}"
            )
        self.force_source = force_source
        if n < 3 and (space == "task" or follows_task):
            raise ParameterError(
                f"task-space control (x, z and pitch) needs at least 3 joints; this arm has {n} "
                "(controller.space=joint with joint.JOINT waypoints)"
            )
        self.nominal, self.space, self.n, self.variant = nominal, space, n, variant
        self.joints, self.gains = tuple(joints), tuple(gains)
        self.joint_impedance = joint_impedance or ImpedanceParams()
        self.task_impedance = task_impedance or TaskImpedanceParams()
        self.kinematics = kinematics or KinematicsParams()
        self.follows_task = follows_task and space == "joint"
        self.pressure_step_s = pressure_step_s
        self.start_q = np.array(start_q, dtype=float)
        self.origins = np.zeros(n) if origins is None else np.array(origins, dtype=float)
        tables = [*joint_tables, *task_tables, *force_tables]
        self._points = np.ascontiguousarray(np.concatenate(tables), dtype=float)
        self._starts = np.cumsum([0] + [len(t) for t in tables]).astype(np.int64)
        self.signal_names = tuple(
            f"{name}/{k}" for k in range(n) for name in JOINT_SIGNAL_NAMES
        ) + tuple(f"task/{name}/{axis}" for name in SIGNALS_PER_AXIS for axis in TASK_AXES)
        self.period_s = 0.0
        self.arrays: tuple | None = None

    def reset(self, period_s: float) -> None:
        """Prepare to run every ``period_s`` [s]; the filters start at the first reading,
        the inverse kinematics from the start pose."""
        if not period_s > 0:
            raise ParameterError(f"ArmImpedanceController: period_s = {period_s!r} must be > 0")
        self.period_s = period_s
        robust = self.variant == "robust"
        joint_rows = np.array(
            [parameter_row(self.joint_impedance, g, period_s, robust) for g in self.gains]
        ).reshape(self.n, P_SIZE)
        axes = self.task_impedance.axes()
        task_rows = np.array([parameter_row(a, self.gains[0], period_s, robust) for a in axes])
        memory = np.zeros((3, self.n))
        memory[arm_tick.PATH_LAST] = self.start_q
        numbers = np.array(
            [
                period_s,
                self.pressure_step_s,
                *kinematics_numbers(self.kinematics),
                REACH_TOLERANCE_M,
            ]
        )
        flags = np.array(
            [
                0 if self.space == "joint" else 1,
                int(self.follows_task),
                arm_tick.FROM_PRESSURES if self.force_source == "pressures" else 0,
            ],
            np.int64,
        )
        self.arrays = (
            flags,
            numbers,
            joint_rows,
            task_rows,
            np.array([_vane_row(j) for j in self.joints], dtype=float),
            np.zeros((self.n, S_SIZE)),
            np.zeros((3, S_SIZE)),
            memory,
            np.zeros(3),
            self._points,
            self._starts,
            np.array([_kind(j) for j in self.joints], dtype=np.int64),
            np.array([_cylinder_row(j) for j in self.joints], dtype=float).reshape(self.n, C_SIZE),
            np.zeros((self.n, 2)),
            self.origins.copy(),
            np.zeros(self.n + 1),
        )

    def _arrays(self) -> tuple:
        if self.arrays is None:
            raise ParameterError("ArmImpedanceController used before reset(period_s)")
        return self.arrays

    def state_vector(self) -> np.ndarray:
        """Everything the controller carries between ticks, flat (the filters' rows, joint
        then task axes, the task space's last joint solution, NaN before the first, and,
        where the wrench comes from the pressures, the joints' rates a tick ago and whether
        they are set): for the full-loop rule, which differences the tick map through
        :meth:`set_state_vector`."""
        arrays = self._arrays()
        rows = np.concatenate(
            [arrays[arm_tick.C_JOINT_STATES].ravel(), arrays[arm_tick.C_TASK_STATES].ravel()]
        )
        q_ref = arrays[arm_tick.C_MEMORY][arm_tick.Q_REF]
        if arrays[arm_tick.C_MEMORY_SET][arm_tick.Q_REF] == 0.0:
            q_ref = np.full(self.n, np.nan)
        if self.force_source != "pressures":
            return np.concatenate([rows, q_ref])
        return np.concatenate([rows, q_ref, arrays[arm_tick.C_LAST_RATES]])

    def set_state_vector(self, values: np.ndarray) -> None:
        """Continue from a :meth:`state_vector` (as if running)."""
        arrays = self._arrays()
        k = S_SIZE * (self.n + 3)
        rows = np.asarray(values[:k], dtype=float).reshape(self.n + 3, S_SIZE)
        arrays[arm_tick.C_JOINT_STATES][:] = rows[: self.n]
        arrays[arm_tick.C_TASK_STATES][:] = rows[self.n :]
        q_ref = np.asarray(values[k : k + self.n], dtype=float)
        if self.force_source == "pressures":
            arrays[arm_tick.C_LAST_RATES][:] = values[k + self.n :]
        known = not np.isnan(q_ref).any()
        arrays[arm_tick.C_MEMORY_SET][arm_tick.Q_REF] = 1.0 if known else 0.0
        if known:
            arrays[arm_tick.C_MEMORY][arm_tick.Q_REF] = q_ref

    def state_steps(self) -> np.ndarray:
        """The central differences' step for each of :meth:`state_vector` (the full-loop
        rule's): 1e-6 for every filter state and last rate, 0 for the started flags
        (constants)."""
        steps = np.full(len(self.state_vector()), 1e-6)
        steps[S_STARTED : (self.n + 3) * S_SIZE : S_SIZE] = 0.0
        if self.force_source == "pressures":
            steps[-1] = 0.0  # the last rates' set flag
        return steps

    def update(self, m: ArmMeasurement) -> tuple[np.ndarray, np.ndarray]:
        """The valve currents [A] per joint and the tick's signals (:attr:`signal_names`)."""
        arrays = self._arrays()
        currents = np.empty(self.n)
        signals = np.empty(SIGNALS_PER_JOINT * self.n + TASK_SIGNALS)
        arm_tick.arm_update(
            self.nominal.arrays,
            arrays,
            float(m.time_s),
            _floats(m.q),
            _floats(m.v),
            _floats(m.p1_pa),
            _floats(m.p2_pa),
            _floats(m.wrench),
            float(m.supply_pa),
            currents,
            signals,
        )
        return currents, signals


def _kind(joint: ReducedModel | CylinderReducedModel) -> int:
    """What turns a joint, as the tick reads it."""
    return JOINT_CYLINDER if isinstance(joint, CylinderReducedModel) else JOINT_VANE


def _vane_row(joint: ReducedModel | CylinderReducedModel) -> tuple[float, ...]:
    """A vane joint's reduced-model row (a cylinder joint's: zeros, unread)."""
    return (0.0,) * M_SIZE if isinstance(joint, CylinderReducedModel) else joint.vector


def _cylinder_row(joint: ReducedModel | CylinderReducedModel) -> tuple[float, ...]:
    """A cylinder joint's reduced-cylinder row (a vane joint's: zeros, unread)."""
    return joint.vector if isinstance(joint, CylinderReducedModel) else (0.0,) * C_SIZE


def _floats(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=float)
