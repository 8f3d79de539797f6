"""One loop for every plant: a fixed-rate controller on a plant, traces to the sinks.

A plant is anything with the small interface of :class:`Plant`: the MuJoCo simulation
(:class:`~hydromj.sim.mujoco_plant.MujocoPlant`) and SciPy's integration of the same equations
(:class:`~hydromj.sim.reference.ReferencePlant`) both are, so the benchmark and the tests run
the very loop that users run.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

from hydromj.control.base import Controller, Measurement
from hydromj.sim.machine_traces import elbow_names
from hydromj.sim.recorder import Recorder, Result, Sink

PLANT_TRACES = (
    "time_s",
    "theta_rad",
    "omega_rad_s",
    "vane_angle_rad",
    "vane_speed_rad_s",
    "current_a",
    "p1_pa",
    "p2_pa",
    "load_pressure_pa",
    "contact_torque_nm",
    "valve_tip_m",
)
"""The plant's columns of a tick's row, the first of every run (SI units in the names); the
recorder names them in the one vocabulary (:func:`~hydromj.sim.machine_traces.elbow_names`:
``theta_rad`` is kept as ``joint/JOINT/actual_rad`` and read by both)."""


class Plant(Protocol):
    """What the loop needs of a plant. ``period_s`` is the controller period [s]."""

    name: str
    period_s: float
    signal_names: tuple[str, ...]  # the environment's own traces (may be empty)
    pose_names: tuple[str, ...]  # trailing traces: generalised coordinates (may be empty)
    joint_name: str  # the joint's and the actuator's names, the traces' (``joint/NAME/...``)
    actuator_name: str

    def reset(self) -> None:
        """Back to the initial state (at rest, hydraulics at their null point)."""

    def measure(self) -> Measurement:
        """The controller's sensor readings now."""

    def apply(self, current_a: float) -> None:
        """Hold this valve current [A] over the next tick."""

    def actuator_state(self) -> tuple[float, float, float]:
        """Vane angle [rad], vane speed [rad/s] and valve tip position [m] now."""

    def signals(self) -> tuple[float, ...]:
        """The values of ``signal_names`` now."""

    def pose(self) -> tuple[float, ...]:
        """The values of ``pose_names`` now."""

    def advance(self) -> None:
        """Integrate one controller period; :class:`~hydromj.errors.DivergenceError` if the
        state turns non-finite or non-physical."""

    def metadata(self) -> dict[str, Any]:
        """Static facts about the plant for the sinks."""


def run_loop(
    plant: Plant,
    controller: Controller,
    ticks: int,
    sinks: Sequence[Sink] = (),
    metadata: Mapping[str, Any] | None = None,
    chunk_ticks: int = 100,
    keep_traces: bool = True,
    reset: bool = True,
    compiled: Callable[[Recorder, int], int] | None = None,
) -> Result:
    """Run ``controller`` on ``plant`` for ``ticks`` periods, both reset first (``reset``
    False: from their present state, to continue a run). ``compiled`` runs the ticks
    first, rows to the recorder (:func:`~hydromj.sim.compiled_loop.compiled_ticks`: the
    same rows, bit for bit), and returns how many it ran; the Python loop runs the rest.

    Rows go to the sinks in chunks of ``chunk_ticks`` while the run goes; ``keep_traces``
    False keeps none in memory (the Result then holds only the count), so memory stays
    bounded whatever the length. On failure the sinks still get every tick computed, and
    the error carries the partial result as ``.result``.
    """
    if reset:
        plant.reset()
        controller.reset(plant.period_s)
    names, aliases = recorded_names(plant, controller)
    metadata = dict(metadata or {})
    metadata["trace_aliases"] = {**aliases, **metadata.get("trace_aliases", {})}
    recorder = Recorder(names, sinks, metadata, chunk_ticks, keep_traces)
    error: BaseException | None = None
    try:
        if compiled is not None:
            ticks -= compiled(recorder, ticks)
        for _ in range(ticks):
            recorder.append(control_tick(plant, controller))
            plant.advance()  # after the row is kept: a failing step loses no tick
    except BaseException as exc:
        error = exc
        raise
    finally:
        message = None if error is None else (str(error) or type(error).__name__)
        result = recorder.result(plant.name, message)
        recorder.close(result)
        if error is not None:
            error.result = result  # type: ignore[attr-defined]
    return result


def trace_names(plant: Plant, controller: Controller) -> tuple[str, ...]:
    """The names of a row of :func:`control_tick`: the plant's traces, the controller's
    signals, the environment's signals, the poses."""
    return (
        PLANT_TRACES
        + tuple(controller.signal_names)
        + tuple(plant.signal_names)
        + tuple(plant.pose_names)
    )


def recorded_names(plant: Plant, controller: Controller) -> tuple[tuple[str, ...], dict[str, str]]:
    """The names the recorder keeps a row's traces by (:func:`trace_names` in the one
    vocabulary, :func:`~hydromj.sim.machine_traces.elbow_names`) and the flat names they are
    also read by."""
    return elbow_names(trace_names(plant, controller), plant.joint_name, plant.actuator_name)


def control_tick(plant: Plant, controller: Controller) -> tuple[float, ...]:
    """A tick's control in Python: measure, control, set the current to hold; the row of
    the tick's start (:func:`trace_names`). The caller then advances the plant."""
    meas = plant.measure()
    out = controller.update(meas)
    plant.apply(out.current_a)
    vane, vane_speed, tip = plant.actuator_state()
    row = (
        meas.time_s,
        meas.angle_rad,
        meas.velocity_rad_s,
        vane,
        vane_speed,
        out.current_a,
        meas.p1_pa,
        meas.p2_pa,
        meas.p1_pa - meas.p2_pa,
        meas.contact_torque_nm,
        tip,
    )  # PLANT_TRACES
    return row + tuple(out.signals) + plant.signals() + plant.pose()
