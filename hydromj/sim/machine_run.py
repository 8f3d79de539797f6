"""A run of a model with a hydraulic circuit (a boom, a sled, a lever): a position servo per
cylinder tracking its waypoints, stepped in MuJoCo, one row of traces per controller tick
(every pressure, valve, flow, force, the supply and the energy it delivered) handed to
sinks (Rerun, ``.npz``) in chunks. A run that fails or is interrupted still closes its sinks
with every tick computed, and the exception carries the :class:`~hydromj.sim.recorder.Result`.

Waypoints are ``(time [s], position)`` pairs per actuator (a cylinder's extension [m], a
vane's angle along its travel [rad]), joined by minimum-jerk
segments and held after the last; a scene declares them as ``<numeric
name="hydromj:waypoints:CYLINDER" data="t0 x0 t1 x1 ..."/>`` (none: hold where it starts).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from functools import cache
from typing import Any

import mujoco
import numpy as np

from hydromj.bridge import blocks
from hydromj.control.servo import CylinderServoParams, PositionServos
from hydromj.control.trajectories import moves_until_s
from hydromj.errors import CallbackError, ParameterError
from hydromj.hydraulics.circuit import N_POWERS
from hydromj.hydraulics.circuit_step import READING_BRANCH, READING_SUPPLY, readings_size
from hydromj.hydraulics.compiled import compiled_circuit_readings
from hydromj.model.mjcf import custom_numbers
from hydromj.params import replace_checked
from hydromj.sim.circuit_plant import CircuitPlant
from hydromj.sim.circuit_scene import CircuitScene
from hydromj.sim.compiled_loop import COMPILED
from hydromj.sim.machine_control import JointImpedance, MachineControllers
from hydromj.sim.machine_report import actuator_lines, actuator_pairs, scene_line, supply_line
from hydromj.sim.machine_traces import joint_aliases, trace_names
from hydromj.sim.recorder import Recorder, Result, Sink
from hydromj.sim.summary import RunReport, TraceStats


def waypoints_from_model(model: mujoco.MjModel, names: Sequence[str]) -> dict[str, np.ndarray]:
    """The waypoints a model declares per cylinder, ``(n, 2)`` arrays of time and extension."""
    found = {}
    for name in names:
        key = f"hydromj:waypoints:{name}"
        index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, key)
        if index < 0:
            continue
        start, size = model.numeric_adr[index], model.numeric_size[index]
        found[name] = check_waypoints(name, model.numeric_data[start : start + size])
    return found


def servo_overrides_from_model(
    model: mujoco.MjModel, names: Sequence[str]
) -> dict[str, dict[str, float]]:
    """The servo gains a model declares per actuator (``<numeric
    name="hydromj:NAME:servo:FIELD">``, :class:`~hydromj.control.servo.CylinderServoParams`'s
    fields), by actuator; an unknown field or a value out of range is refused by name."""
    found = {}
    for name in names:
        own = custom_numbers(model, f"hydromj:{name}:servo:")
        if own:
            check_servo(name, own)
            found[name] = own
    return found


def check_servo(name: str, changes: Mapping[str, float]) -> CylinderServoParams:
    """The servo of actuator ``name``: the default one with ``changes``, each checked."""
    try:
        return replace_checked(CylinderServoParams(), dict(changes))
    except ParameterError as exc:
        raise ParameterError(f"servo of {name!r}: {exc}") from None


def check_waypoints(name: str, values: Sequence[float]) -> np.ndarray:
    """``t0 x0 t1 x1 ...`` as an ``(n, 2)`` array: finite, times from 0 rising."""
    array = np.asarray(values, dtype=float)
    if array.size < 2 or array.size % 2 or not np.all(np.isfinite(array)):
        raise ParameterError(
            f"waypoints of {name!r}: expected finite pairs 't0 x0 t1 x1 ...', got "
            f"{' '.join(f'{float(v):g}' for v in values) or 'none'}"
        )
    points = array.reshape(-1, 2)
    if points[0, 0] < 0.0 or np.any(np.diff(points[:, 0]) <= 0.0):
        raise ParameterError(f"waypoints of {name!r}: times must start at 0 or later and rise")
    return points


Record = Callable[[list[float]], None]
"""Takes a tick's row as soon as it is made, before the steps that may fail."""

PLAIN_LOOP = "the plain path (run.fast_path = false) ticks in Python"
"""Why a run on the plain path ticks in Python (its metadata's ``loop``: ``python: ...``)."""


@cache
def machine_kernel():
    """The one compiled machine loop's module (:mod:`hydromj.bridge.machine_ticks`: its loop
    compiles, or loads from numba's disk cache, for each kind of controller on its first
    call, inside the hub's notice: :func:`noticed`)."""
    from hydromj.bridge.hub import compiling

    with compiling(lambda: False):
        from hydromj.bridge import machine_ticks
    return machine_ticks


def noticed(loop: Any, call: Callable[..., Any], fresh: Callable[[], bool]) -> Callable[..., Any]:
    """``call`` (which runs the compiled ``loop``, a numba dispatcher) inside
    :func:`~hydromj.bridge.hub.compiling` until numba has compiled or loaded the loop's code
    in this process (``fresh``: whether its disk cache will load): the stderr notice when
    the first call is a long compile, and an interrupt held until it ends. (It asks the
    dispatcher's ``overloads``, a dict: its ``signatures`` builds a list, 14 µs a call.)"""
    from hydromj.bridge.hub import compiling

    def first(*args: Any) -> Any:
        if loop.overloads:
            return call(*args)
        with compiling(fresh):
            return call(*args)

    return first


class MachineRun:
    """One run of a circuit scene: ``duration_s`` of simulated time, the servo ticking at
    ``control_rate_hz`` (MuJoCo's step divides its period), waypoints per cylinder (a
    cylinder without any holds its start)."""

    def __init__(
        self,
        scene: CircuitScene,
        duration_s: float = 3.0,
        servo: CylinderServoParams | None = None,
        waypoints: Mapping[str, np.ndarray] | None = None,
        timestep_s: float | None = None,
        servos: Mapping[str, Mapping[str, float]] | None = None,
        control_rate_hz: float = 1000.0,
        fast_path: bool = True,
        impedance: Mapping[str, JointImpedance] | None = None,
    ) -> None:
        self.fast_path = fast_path
        if not (math.isfinite(duration_s) and duration_s > 0):
            raise ParameterError(f"run.duration_s = {duration_s!r} must be positive")
        self.plant = CircuitPlant(scene, timestep_s=timestep_s)
        dt = self.plant.model.opt.timestep
        per_tick = (1.0 / control_rate_hz) / dt
        if not (control_rate_hz > 0 and per_tick >= 1 and abs(per_tick - round(per_tick)) < 1e-9):
            self.plant.close()
            raise ParameterError(
                f"run.control_rate_hz = {control_rate_hz:g}: its period must be a whole number "
                f"of MuJoCo steps ({dt:g} s)"
            )
        self.scene = scene
        self.steps_per_tick = round(per_tick)
        self.period_s = self.steps_per_tick * dt
        self.ticks = round(duration_s / self.period_s)
        if self.ticks < 1 or abs(self.ticks * self.period_s - duration_s) > 1e-9 * duration_s:
            self.plant.close()
            raise ParameterError(
                f"run.duration_s = {duration_s:g} s is not a whole number (at least one) of "
                f"controller ticks of {self.period_s:g} s"
            )
        self.servo = servo or CylinderServoParams()
        self.cylinders = self.plant.names
        given = dict(waypoints_from_model(scene.model, self.cylinders))
        given.update(waypoints or {})
        unknown = sorted(set(given) - set(self.cylinders))
        if unknown:
            self.plant.close()
            raise ParameterError(
                f"waypoints for {', '.join(unknown)}: no such actuator "
                f"(the model's: {', '.join(self.cylinders)})"
            )
        start = self.plant.extensions_m()
        self.waypoints = {
            name: given.get(name, np.array([[0.0, start[k]]]))
            for k, name in enumerate(self.cylinders)
        }
        for b in self.plant.spec.branches:
            travel = b.actuator.branch_values()["stroke"]
            unit = "m" if b.actuator.kind == "cylinder" else "rad"
            outside = [x for x in self.waypoints[b.member.name][:, 1] if not 0.0 <= x <= travel]
            if outside:
                self.plant.close()
                raise ParameterError(
                    f"waypoints of {b.member.name!r}: {outside[0]:g} {unit} is outside its "
                    f"travel [0, {travel:g}] {unit}"
                )
        self.kinds = tuple(b.actuator.kind for b in self.plant.spec.branches)
        self.names = trace_names(
            self.plant.model, list(zip(self.cylinders, self.kinds, strict=True))
        )
        spec = self.plant.spec
        self._packed = spec.packed()
        self._supply_adr = spec.supply_member.act_adr
        self._act_adrs = np.array([b.member.act_adr for b in spec.branches], dtype=np.int64)
        self._ctrl_adrs = np.array([b.member.ctrl_adr for b in spec.branches], dtype=np.int64)
        self._ids = np.array([b.member.actuator_id for b in spec.branches], dtype=np.int64)
        self._readings = np.empty(readings_size(len(spec.branches)))
        self._readings_fn = compiled_circuit_readings()
        try:
            self.actuator_servos = self._actuator_servos(scene, servos or {})
        except ParameterError:
            self.plant.close()
            raise
        servos = PositionServos(
            [self.waypoints[b.member.name] for b in spec.branches],
            [
                self.actuator_servos[b.member.name].gains(kind)
                for b, kind in zip(spec.branches, self.kinds, strict=True)
            ],
            [b.valve.rated_current_a for b in spec.branches],
        )
        try:
            self.controller = MachineControllers(
                self.plant.model, self.plant.data, spec, servos, impedance
            )
        except ParameterError:
            self.plant.close()
            raise
        self.impedance = dict(impedance or {})
        self.names += self.controller.trace_names()
        self.names += self.plant.environment_names  # last: the row's end (:meth:`_tick`)
        self.controller.reset(self.period_s)

    def _actuator_servos(
        self, scene: CircuitScene, servos: Mapping[str, Mapping[str, float]]
    ) -> dict[str, CylinderServoParams]:
        """Each actuator's servo: the run's, then what its model declares, then ``servos``'s
        changes (by actuator), each checked by name."""
        own = servo_overrides_from_model(scene.model, self.cylinders)
        for name, changes in servos.items():
            if name not in self.cylinders:
                raise ParameterError(
                    f"servo.{name}: no such actuator (the model's: {', '.join(self.cylinders)})"
                )
            own[name] = {**own.get(name, {}), **changes}
        return {name: replace_checked(self.servo, own.get(name, {})) for name in self.cylinders}

    def trace_aliases(self) -> dict[str, str]:
        """Other names of this run's traces, each to the name it keeps (:attr:`Result.aliases`):
        a joint's angle (``joint/JOINT/actual_rad``) for its ``qpos_k`` where the run keeps
        none of its own, the impedance traces' former names."""
        kept = set(self.names)
        aliases = {a: n for a, n in joint_aliases(self.plant.model).items() if a not in kept}
        return {**aliases, **self.former_names()}

    def former_names(self) -> dict[str, str]:
        """The names the impedance traces had before the one vocabulary, each to its present
        name (:meth:`MachineControllers.former_names`)."""
        return self.controller.former_names()

    def metadata(self) -> dict[str, Any]:
        """What the recording shows of the run."""
        refusal = self.loop_refusal()
        return {
            "scene": self.scene.name,
            "loop": COMPILED if refusal is None else f"python: {refusal}",
            "trace_aliases": self.trace_aliases(),
            "timestep_s": self.plant.model.opt.timestep,
            "control_period_s": self.period_s,
            "servo": dataclasses.asdict(self.servo),
            "supply": dataclasses.asdict(self.plant.spec.supply),
            "cylinders": {
                b.member.name: {
                    b.actuator.kind: dataclasses.asdict(b.actuator),
                    "valve": dataclasses.asdict(b.valve),
                    "servo": dataclasses.asdict(self.actuator_servos[b.member.name]),
                    "waypoints": self.waypoints[b.member.name].tolist(),
                }
                for b in self.plant.spec.branches
            },
        }

    # What the commands above a run ask of every machine's -------------------------------
    @property
    def recording_views(self) -> str:
        """The recording's views (:data:`hydromj.logging.blueprint.VIEWS`): positions,
        pressures, valves, forces, flows, the supply, the energies, MuJoCo's sensors; first
        the joints, load pressures, currents and environment torques of the vanes under the
        paper's controller, if any."""
        return "circuit_impedance" if self.controller.joints else "circuit"

    @property
    def model(self) -> mujoco.MjModel:
        """The run's MuJoCo model."""
        return self.plant.model

    def markers(self) -> dict[str, Any]:
        """Points the recording's 3D view draws beside the model: none."""
        return {}

    def control_words(self) -> str:
        """What drives the actuators, in words (the report's and the viewer's)."""
        control = "position servos"
        if self.impedance:
            control += f", the paper's impedance controller on {', '.join(self.impedance)}"
        return control

    def report(self) -> RunReport:
        """What ``hydromj run`` says of this run (:mod:`hydromj.sim.machine_report`): the
        scene, controllers and loop, then :meth:`_task_lines`, a line per actuator and the
        supply's."""
        names, kinds, compiled = self.cylinders, self.kinds, self.compiled_loop

        def describe(stats: TraceStats, wall_s: float) -> list[str]:
            return [
                scene_line(self.scene, self.control_words(), compiled),
                f"simulated  {stats.last['time_s'] + self.period_s:.3f} s in {wall_s:.2f} s",
                *self._task_lines(stats),
                *actuator_lines(names, kinds, stats),
                supply_line(stats),
            ]

        return RunReport(TraceStats(self._report_pairs()), describe)

    def task_point(self, row: Mapping[str, float]) -> tuple[float, ...] | None:
        """A tool point's pose and the wrench on it in a row, for the viewer's lines (x, z
        [m], F_x, F_z [N]); None: a circuit's run has no task point."""
        return None

    def _report_pairs(self) -> dict[str, tuple[str, str]]:
        """The (actual, reference) traces whose largest difference the report gives."""
        return actuator_pairs(self.cylinders, self.kinds)

    def _task_lines(self, stats: TraceStats) -> list[str]:
        """The report's lines between the time and the actuators': none here."""
        return []

    def run(self, sinks: Sequence[Sink] = (), keep_traces: bool = True) -> Result:
        """Simulate, handing the rows to ``sinks``; a failure or an interrupt closes them
        with every tick so far and re-raises, carrying the result as ``exc.result``."""
        recorder = Recorder(self.names, sinks, self.metadata(), keep=keep_traces)
        energy = np.zeros(N_POWERS)
        try:
            done = self._compiled_ticks(recorder, energy) if self.compiled_loop else 0
            self._read()  # where the Python ticks start (all of them, or the arena's rest)
            for _ in range(done, self.ticks):
                self._tick(energy, recorder.append)  # each row kept before its steps
        except BaseException as exc:  # a failure or an interrupt: keep what was computed
            result = recorder.result(self.scene.name, error=str(exc) or type(exc).__name__)
            recorder.close(result)
            self.plant.close()
            exc.result = result  # type: ignore[attr-defined]
            raise
        result = recorder.result(self.scene.name)
        recorder.close(result)
        self.plant.close()
        return result

    @property
    def compiled_loop(self) -> bool:
        """Whether the ticks run in the compiled loop (:meth:`loop_refusal` finds nothing);
        the hydraulics are compiled in MuJoCo's callbacks either way."""
        return self.loop_refusal() is None

    def loop_refusal(self) -> str | None:
        """Why the ticks run in Python, or None where the compiled loop runs them: the plain
        path, an environment that moves by a driver (as the elbow's compiled loop, the
        compiled machine loop runs none), or an impedance-controlled vane's setpoint of the
        user's own type."""
        if not self.fast_path:
            return PLAIN_LOOP
        if self.plant.driver is not None:
            return f"the environment's driver ({type(self.plant.driver).__name__}) runs in Python"
        return self.controller.loop_refusal()

    def last_setpoint(self) -> tuple[str, float]:
        """The setpoints that move last and when they stop [s]: ``("waypoints of 'NAME'",
        t)`` of the servo whose last waypoint is latest, or an impedance-controlled vane's
        trajectory and desired torque (``inf``: they may never stop,
        :func:`~hydromj.control.trajectories.moves_until_s`)."""
        last = [
            (f"waypoints of {name!r}", float(table[-1, 0]))
            for name, table in self.waypoints.items()
            if name not in self.impedance
        ]
        last += [
            (
                f"the impedance setpoints of {name!r}",
                max(moves_until_s(setup.trajectory), moves_until_s(setup.contact_torque)),
            )
            for name, setup in self.impedance.items()
        ]
        return max(last, key=lambda item: item[1])

    def pressing_plateau(self) -> tuple[float, float] | None:
        """The last interval [s] over which the force the controller asks is at its largest
        and held; None: it asks none (servos hold positions; an impedance vane's torque is
        its joint's, not a contact's)."""
        return None

    def wrench_from_outside(self) -> tuple[float, float, float] | None:
        """The wrench on the tool from outside now [N, N, N·m]; None: no wrist sensor reads
        one."""
        return None

    def loop_fields(self) -> list[tuple[str, float | None]]:
        """The MuJoCo data a tick reads (:mod:`hydromj.design.machine_loop`), each with the
        central difference's step in its units (None: per activation): the joints, the
        activations, and what lags the state by a step (the actuators' lengths and rates,
        which the servos read; with an impedance-controlled vane, the constraint forces,
        whose torque on its hinge it reads as the environment's). Not the sensors: no
        servo and no vane's controller reads them (the boom's wrist and bucket sensors, in the
        state a step late, kept Newton from settling its servos' loop: residual 0.0102)."""
        fields: list[tuple[str, float | None]] = [
            ("qpos", 1e-7),
            ("qvel", 1e-5),
            ("act", None),
            ("actuator_length", 1e-7),
            ("actuator_velocity", 1e-5),
        ]
        return fields + ([("qfrc_constraint", 1e-4)] if self.impedance else [])

    def set_relays_aside(self) -> None:
        """The relays with no linear twin taken out, as the elbow's design rule takes them
        out (:mod:`hydromj.design.linearise`): every jet pipe's play, the joints'
        ``frictionloss``, and what a controller believed of it. The run is then the rule's."""
        self.plant.set_play_aside()
        self._packed = self.plant.spec.packed()
        self._controller_friction_aside()
        self.plant.model.dof_frictionloss[:] = 0.0

    def hold_environment(self) -> None:
        """An environment that moves by a driver held as it stands now, its traces gone from
        the rows (:meth:`~hydromj.sim.circuit_plant.CircuitPlant.hold_environment`: a design
        rule's, once its run has settled)."""
        held = len(self.plant.environment_names)
        if held:
            self.names = self.names[:-held]
        self.plant.hold_environment()

    def _controller_friction_aside(self) -> None:
        """The impedance-controlled vanes' belief in their hinges' ``frictionloss``, out."""
        self.controller.set_friction_aside(self.plant.model)

    def controller_state(self) -> np.ndarray:
        """What the controller carries between ticks, flat (its ``state_vector``)."""
        return self.controller.state_vector()

    def set_controller_state(self, values: np.ndarray) -> None:
        """Continue from a :meth:`controller_state` (as if running)."""
        self.controller.set_state_vector(values)

    def controller_steps(self) -> np.ndarray:
        """The central differences' step for each of :meth:`controller_state` (0: a
        constant), the controller's own (``state_steps``)."""
        return self.controller.state_steps()

    def close(self) -> None:
        """Stop serving the model (a run closes it when it ends; closing again does
        nothing)."""
        self.plant.close()

    def __enter__(self) -> MachineRun:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def start(self) -> None:
        """Ready to :meth:`tick` by hand from the state as it is (the readings it starts
        from)."""
        self._read()

    def reset(self) -> None:
        """Back to the run's start, ready to :meth:`tick` by hand: the plant, and an
        impedance controller's filters (the servos have no state: their references follow
        the time)."""
        self.plant.reset()
        self.controller.reset(self.period_s)
        self.start()

    def tick(self, energy: np.ndarray | None = None, record: Record | None = None) -> list[float]:
        """One tick by hand (after :meth:`reset`): the row it makes (the tick's start: the
        state it read, what it set), also handed to ``record`` before the steps, so a failing
        one is kept; ``energy`` (the pump's, the relief's... [J], :data:`N_POWERS` of them)
        sums the tick's in place. On the fast path the compiled loop runs it (the same row as
        the Python tick's)."""
        energy = np.zeros(N_POWERS) if energy is None else energy
        if not self.compiled_loop:
            return self._tick(energy, record)
        kernel, run_chunk = self._loop(energy)
        rows = np.empty((1, len(self.names)))
        start_s = self.plant.time_s
        ran, status = run_chunk(rows)
        if status == kernel.ARENA:  # MuJoCo's arena past its share: the Python tick
            return self._tick(energy, record)
        self._read()  # the readings the next tick starts from
        if ran and record is not None:
            record(list(rows[0]))
        if status == kernel.FAILED:
            self.plant.check(start_s + self.period_s)
            raise CallbackError(
                f"the compiled loop stopped at t = {self.plant.time_s:.6g} s on a state the "
                "plant's check passes: please report it"
            )
        if status != kernel.OK:
            self._loop_stopped(status)
        return list(rows[0])

    def _compiled_ticks(self, recorder: Recorder, energy: np.ndarray) -> int:
        """Run the ticks in the compiled loop, a chunk at a time into the recorder; the ticks
        it ran (fewer than all when MuJoCo's arena filled past
        :data:`~hydromj.sim.compiled_loop.ARENA_SHARE`: the Python loop runs the rest, the
        same rows). A failing state is named by the plant's own check, any other stop by
        :meth:`_loop_stopped`."""
        kernel, run_chunk = self._loop(energy)
        plant = self.plant
        block = np.empty((recorder.chunk_ticks, len(self.names)))
        done, start_s = 0, plant.time_s
        while done < self.ticks:
            rows = block[: min(len(block), self.ticks - done)]
            ran, status = run_chunk(rows)
            if status == kernel.FAILED:
                # The failing tick's row is its start, kept as the Python loop keeps it.
                recorder.extend(rows[:ran])
                plant.check(start_s + (done + ran) * self.period_s)
                raise CallbackError(
                    f"the compiled machine loop stopped at t = {plant.time_s:.6g} s on a state "
                    "the plant's check passes: please report it"
                )
            recorder.extend(rows[:ran])
            done += ran
            if status == kernel.ARENA:
                return done
            if status != kernel.OK:
                self._loop_stopped(status)
        return done

    def _loop_arguments(self) -> tuple:
        """The plant as every compiled machine loop takes it (:mod:`hydromj.bridge.
        machine_tick`'s tuple): the model and data, their arrays, the state check's, the
        index row and the branches' addresses."""
        from hydromj.bridge import machine_tick as tick
        from hydromj.sim.compiled_loop import ARENA_SHARE

        plant = self.plant
        m, d = plant.model, plant.data
        index = np.zeros(tick.I_SIZE, np.int64)
        index[tick.I_SUPPLY_ADR] = self._supply_adr
        index[tick.I_BRANCHES] = len(plant.spec.branches)
        index[tick.I_STEPS] = self.steps_per_tick
        index[tick.I_ARENA_LIMIT] = int(ARENA_SHARE * d.narena)
        index[tick.I_FAILED_ADR] = blocks.userdata_adr(m) + blocks.D_FAILED
        index[tick.I_NV] = m.nv
        index[tick.I_SPARSE] = int(mujoco.mj_isSparse(m))
        return (
            m._address,
            d._address,
            d.qpos,
            d.qvel,
            d.act,
            d.ctrl,
            d.actuator_length,
            d.actuator_velocity,
            d.actuator_force,
            d.sensordata,
            d.userdata,
            d.warning.number,
            np.array(plant.warnings_at_start, dtype=np.int32),
            plant.pressure_adrs,
            plant.proof_pa,
            index,
            self._act_adrs,
            self._ctrl_adrs,
            self._ids,
            d.qfrc_constraint,
        )

    def _loop(self, energy: np.ndarray):
        """The compiled loop's module and a function of a chunk's rows that runs them
        (the ticks run and the loop's status): every actuator's servo, the impedance
        controller on the vanes it drives (:class:`~hydromj.bridge.machine_ticks.ServoContext`)."""
        kernel = machine_kernel()
        plant = self._loop_arguments()
        servos = self.controller.servos
        starts = np.cumsum([0] + [len(t) for t in servos.tables]).astype(np.int64)
        points = np.ascontiguousarray(np.concatenate(servos.tables), dtype=np.float64)
        controllers = self.controller

        def run_chunk(rows: np.ndarray) -> tuple[int, int]:
            vanes = controllers.vane_rows()  # the controllers' state as it is now
            try:
                return kernel.run_servo_ticks(
                    servos.gains,
                    servos.limits,
                    points,
                    starts,
                    vanes,
                    plant,
                    self._packed,
                    self.period_s,
                    energy,
                    rows,
                )
            finally:  # where the chunk left them, a failure's tick included
                controllers.set_state_rows(vanes[3])

        entry = kernel.run_servo_ticks
        return kernel, noticed(entry, run_chunk, lambda: kernel.cache_fresh(entry.__name__))

    def _loop_stopped(self, status: int) -> None:
        """A compiled loop's stop other than a failing state or a full arena (none here)."""
        raise CallbackError(f"the compiled machine loop stopped with status {status}")

    def _tick(self, energy: np.ndarray, record: Record | None = None) -> list[float]:
        """One servo tick from the readings of the state it starts at (:meth:`_read` after
        the last tick): the currents; the row, the tick's start (handed to ``record`` before
        the steps, which may fail); the energy over the tick (the powers do not depend on the
        currents); the steps; the readings after them for the next tick. The compiled loop's
        order exactly."""
        plant = self.plant
        before = self._readings
        n = len(plant.spec.branches)
        positions = [before[READING_BRANCH * k] for k in range(n)]
        rates = [before[READING_BRANCH * k + 1] for k in range(n)]
        pressures = [
            (before[READING_BRANCH * k + 2], before[READING_BRANCH * k + 3]) for k in range(n)
        ]
        plant.tick_environment()  # as the elbow's plant: before the controller reads
        currents, refs, extra = self.controller.update(
            plant.time_s, plant.data, positions, rates, pressures
        )
        plant.set_currents(currents)
        row = self._row(refs, currents, energy) + extra + plant.environment_signals()
        return self._advance(row, energy, record)

    def _advance(self, row: list[float], energy: np.ndarray, record: Record | None) -> list[float]:
        """The rest of a tick whose ``row`` (its start) is made: handed to ``record``, the
        energy over the tick summed, the steps, the readings after them (the next tick's
        start)."""
        if record is not None:
            record(row)
        energy += self._readings[-N_POWERS:] * self.period_s
        self.plant.step(self.steps_per_tick, check_each=False)
        self._read()
        return row

    def _read(self) -> np.ndarray:
        """The circuit's readings now (:func:`~hydromj.hydraulics.circuit_step.circuit_readings`,
        compiled: one call a tick)."""
        d = self.plant.data
        self._readings_fn(
            d.act,
            d.ctrl,
            d.actuator_length,
            d.actuator_velocity,
            self._supply_adr,
            self._act_adrs,
            self._ctrl_adrs,
            self._ids,
            self._packed,
            self._readings,
        )
        return self._readings

    def _row(self, refs, currents, energy) -> list[float]:
        """The row of the tick's start: the state the controller read, the references and
        currents it set for the tick, the energies so far (:func:`~hydromj.bridge.
        machine_tick.circuit_row`'s layout)."""
        plant = self.plant
        now = self._readings
        forces = plant.forces_n()
        row = [plant.time_s, *plant.data.qpos]
        for k in range(len(plant.spec.branches)):
            x, rate, cap, rod, spool, cap_in, rod_in = now[
                READING_BRANCH * k : READING_BRANCH * (k + 1)
            ]
            row += [x, refs[k][0], rate, refs[k][1], cap, rod, currents[k], spool, forces[k]]
            row += [cap_in, rod_in]
        base = READING_BRANCH * len(plant.spec.branches)
        row += list(now[base : base + READING_SUPPLY])
        row += list(energy)
        row += list(plant.data.sensordata)
        return row
