"""The tick loop compiled: :func:`compiled_ticks` runs a MuJoCo plant's ticks in chunks of
compiled code (:mod:`hydromj.bridge.tick_loop`) that releases the GIL, with Python between
chunks for the sinks, signals and errors. Same rows, bit for bit, as the Python loop
(:func:`hydromj.sim.loop.run_loop`): the tests hold the two equal.

It takes the built-in controllers (:class:`~hydromj.control.ImpedanceController`,
:class:`~hydromj.control.PDServo`) with built-in trajectories and torque profiles, on a
scene without a Python driver (a breaking roof decides in Python, a swaying pole is posed
there). Anything else runs the Python loop; :func:`refusal` says why, and the run's metadata
records which loop ran.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import mujoco
import numpy as np

from hydromj.control.impedance_controller import ImpedanceController
from hydromj.control.pd_servo import PDServo
from hydromj.control.trajectories import TORQUE_CODES, TRAJECTORY_CODES, ConstantTorque
from hydromj.errors import CallbackError
from hydromj.sim.loop import PLANT_TRACES
from hydromj.sim.mujoco_plant import MujocoPlant
from hydromj.sim.recorder import Recorder

COMPILED = "compiled"
"""The metadata's ``loop`` for a run of the compiled loop (else ``python: <why>``)."""
ARENA_SHARE = 0.5
"""The share of MuJoCo's arena (``<size memory>``) that the stack and the arena may have
used, together at their highest, before the compiled loop hands the rest of the run to the
Python loop: an overflowing stack is a MuJoCo error, which Python catches (a clear message,
the ticks kept) and compiled code cannot. The two loops' rows are the same."""


def refusal(plant: MujocoPlant, controller: object) -> str | None:
    """Why this plant and controller cannot run the compiled loop, or None if they can."""
    if not plant.config.fast_path:
        return "the plain path (run.fast_path = false) steps the hydraulics in Python"
    if plant.driver is not None:
        return f"the environment's driver ({type(plant.driver).__name__}) runs in Python"
    if plant.data.xfrc_applied.any():
        return "forces applied from outside (xfrc_applied) are read by the Python loop"
    if type(controller) not in (ImpedanceController, PDServo):
        return f"a controller of its own ({type(controller).__name__}) runs in Python"
    if type(controller.trajectory) not in TRAJECTORY_CODES:
        return f"a trajectory of its own ({type(controller.trajectory).__name__})"
    torque = getattr(controller, "contact_torque", ConstantTorque())
    if type(torque) not in TORQUE_CODES:
        return f"a desired-torque profile of its own ({type(torque).__name__})"
    from hydromj.bridge.hub import python_callbacks
    from hydromj.bridge.structs import loop_layout

    callbacks = python_callbacks()
    if callbacks:
        return f"a Python callback is installed ({', '.join(callbacks)})"
    layout = loop_layout()
    if layout is None:
        return f"this MuJoCo build's ({mujoco.__version__}) mjData layout is not recognised"
    if not layout.matches(plant.data):
        return "this simulation's mjData does not read back at the probed offsets"
    return None


def _cache_is_fresh() -> bool:
    """Whether the compiled loop will load from numba's cache (no compile)."""
    from hydromj.bridge.compile_cache import cache_is_fresh, loop_cache_stamp

    return cache_is_fresh("tick_loop.py", ("run_ticks",), loop_cache_stamp())


@cache
def tick_kernel():
    """The compiled loop's module (compiled the first time, then from numba's disk cache)."""
    from hydromj.bridge.hub import compiling

    with compiling(_cache_is_fresh):
        from hydromj.bridge import tick_loop
    return tick_loop


def compiled_ticks(
    plant: MujocoPlant, controller: ImpedanceController | PDServo
) -> Callable[[Recorder, int], int]:
    """The ticks of ``plant`` under ``controller`` as :func:`~hydromj.sim.loop.run_loop`
    runs them (``refusal`` must have found nothing): rows to the recorder a chunk at a time,
    the controller's state handed back after every chunk, a failing state named by the
    plant's own check. It returns the ticks it ran: fewer than asked when the arena passed
    :data:`ARENA_SHARE` (the Python loop runs the rest)."""
    kernel = tick_kernel()
    model, data = plant.model, plant.data
    actuator, scene = plant.actuator, plant.scene
    impedance = isinstance(controller, ImpedanceController)
    index = np.zeros(kernel.I_SIZE, np.int64)
    index[kernel.I_ELBOW_QPOS] = scene.elbow_qpos_adr
    index[kernel.I_ELBOW_DOF] = scene.elbow_dof_adr
    index[kernel.I_VANE_QPOS] = actuator.qpos_adr
    index[kernel.I_VANE_DOF] = actuator.dof_adr
    index[kernel.I_ACT] = actuator.act_adr
    index[kernel.I_CTRL] = actuator.ctrl_adr
    index[kernel.I_ACT_SIZE] = actuator.size
    index[kernel.I_NV] = model.nv
    index[kernel.I_SPARSE] = int(mujoco.mj_isSparse(model))
    index[kernel.I_STEPS] = plant.config.steps_per_tick
    index[kernel.I_CONTROLLER] = kernel.IMPEDANCE if impedance else kernel.PD
    index[kernel.I_TRAJECTORY] = TRAJECTORY_CODES[type(controller.trajectory)]
    trajectory_row = np.array(controller.trajectory.row)
    if impedance:
        torque = controller.contact_torque
        index[kernel.I_TORQUE] = TORQUE_CODES[type(torque)]
        torque_row = np.array(torque.row)
    else:
        torque_row = np.zeros(1)

    def ticks(recorder: Recorder, count: int) -> int:
        if impedance:
            parameters, model_row, state = (np.array(row) for row in controller.rows())
        else:
            parameters, model_row, state = np.array(controller.row), np.zeros(1), np.zeros(1)
        written = len(PLANT_TRACES) + len(controller.signal_names) + model.nq
        if len(recorder.names) != written:  # the kernel's row: plant, controller, qpos
            raise CallbackError(
                f"the compiled loop writes {written} traces a tick, the run records "
                f"{len(recorder.names)}: please report it"
            )
        warnings_at_start = np.array(plant.warnings_at_start, np.int32)
        index[kernel.I_ARENA_LIMIT] = int(ARENA_SHARE * data.narena)
        block = np.empty((min(count, recorder.chunk_ticks), len(recorder.names)))
        done = 0
        try:
            while done < count:
                rows = block[: min(len(block), count - done)]
                plant.require_served()
                ran, status = kernel.run_ticks(
                    model._address,
                    data._address,
                    data.qpos,
                    data.qvel,
                    data.act,
                    data.ctrl,
                    data.qfrc_constraint,
                    data.warning.number,
                    warnings_at_start,
                    plant.failed_flag,
                    plant.params.proof_pressure_pa,
                    index,
                    parameters,
                    model_row,
                    state,
                    trajectory_row,
                    torque_row,
                    rows,
                )
                recorder.extend(rows[:ran])
                done += ran
                if status == kernel.ARENA:
                    return done
                if status != kernel.OK:
                    end_s = rows[ran - 1, 0] + plant.config.steps_per_tick * model.opt.timestep
                    plant.check(end_s)
                    raise CallbackError(
                        f"the compiled loop stopped at t = {end_s:.6g} s on a state the "
                        "plant's check passes: please report it"
                    )
        finally:
            if impedance:
                controller.set_state_row(state)
        return done

    return ticks
