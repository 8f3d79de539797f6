"""The plant simulated by MuJoCo: a scene's own model and data, its hydraulic actuator served
by the callback hub, stepped one controller period at a time and checked after each."""

from __future__ import annotations

import copy
import math
import weakref
from typing import Any

import mujoco
import numpy as np

from hydromj.bridge import HUB, HydraulicActuator, blocks
from hydromj.bridge.readings import pressure_problem, proof_problem, state_ok
from hydromj.control.base import Measurement
from hydromj.errors import CallbackError, DivergenceError
from hydromj.hydraulics import N_STATES, STATE_NAMES
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    PRESSURE_STATES,
    ROTOR_ANGLE,
    ROTOR_SPEED,
    ROTOR_STATE_NAMES,
    TIP_POSITION,
)
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.params import HydraulicParams
from hydromj.sim.machine_traces import joint_name
from hydromj.sim.measure import applied_torque, environment_torque
from hydromj.sim.run_config import RunConfig
from hydromj.sim.scene import Scene, check_actuator_params, check_rotor_step


class MujocoPlant:
    """One scene with a private copy of its compiled model, its data and its hydraulic
    actuator (``hydraulics`` overrides what the scene names, checked against the scene's
    contract). ``close`` unregisters from the callback hub at once (else the garbage
    collector does)."""

    def __init__(self, scene: Scene, config: RunConfig, hydraulics: HydraulicParams) -> None:
        check_actuator_params(scene, hydraulics)
        check_rotor_step(scene, config.timestep_s)
        self.scene = scene
        self.name = scene.name
        self.config = config
        self.period_s = 1.0 / config.control_rate_hz
        self.model = copy.copy(scene.model)  # the scene's compiled model stays untouched
        self.model.opt.timestep = config.timestep_s
        self.data = mujoco.MjData(self.model)
        self.params = hydraulics
        self.actuator = HydraulicActuator(scene.actuator, hydraulics, config.max_substep_s)
        mode = blocks.MODE_COMPILED if config.fast_path else blocks.MODE_HANDED
        HUB.register(self.model, self.data, self.actuator, mode)
        self._unregister = weakref.finalize(
            self, HUB.unregister, self.model, self.actuator.actuator_id
        )
        self.pose_names = tuple(f"qpos_{k}" for k in range(self.model.nq))
        self.joint_name = joint_name(self.model, scene.elbow_qpos_adr)
        self.actuator_name = scene.actuator.name
        env = scene.environment
        self.driver = env.driver(self.model) if env is not None else None
        self.signal_names = self.driver.signal_names if self.driver is not None else ()
        self._steps = config.steps_per_tick
        self._home = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, "home")
        # At rest with no current: the null-point pressures (a root solve, done once).
        self._null_state = held_vane_state(hydraulics, 0.0)
        d = self.data
        # Live views into MjData (its buffers never move) for the per-tick check; reading
        # the warning counters one struct at a time cost ~80 µs.
        self._warning_numbers = d.warning.number
        self._qpos, self._qvel = d.qpos, d.qvel
        adr = self.actuator.act_adr
        self._hydraulic = d.act[adr : adr + self.actuator.size]
        # the hydraulic step's failure flag (nonzero: it failed)
        self.failed_flag = blocks.data_block(self.model, d)[blocks.D_FAILED :]
        self.reset()

    @property
    def closed(self) -> bool:
        return not self._unregister.alive

    def close(self) -> None:
        """Stop being served by the callback hub (idempotent); the model copy is then spent:
        stepped anyway, it fails loudly (a NaN torque: MuJoCo warns of a bad acceleration)."""
        self._unregister()

    def reset(self) -> None:
        """The ``home`` keyframe (or qpos0), at rest, hydraulics at the null-point pressures."""
        m, d = self.model, self.data
        if self._home >= 0:
            mujoco.mj_resetDataKeyframe(m, d, self._home)
        else:
            mujoco.mj_resetData(m, d)
        a = self.actuator
        d.act[a.act_adr : a.act_adr + N_STATES] = self._null_state
        a.align_rotor(d)  # a folded actuator's rotor with the link, the shaft holding the torque
        if self.driver is not None:
            self.driver.reset(m, d)
        self.require_served()
        try:
            mujoco.mj_forward(m, d)
        except mujoco.FatalError as exc:
            message = f"the initial state fails: MuJoCo: {str(exc).strip()}"
            raise DivergenceError(message, 0.0) from None
        self.warnings_at_start = tuple(self._warning_numbers.tolist())

    def require_served(self) -> None:
        if self.closed:
            raise CallbackError("this simulation was closed; build a new one")
        if self.model.opt.timestep != self.config.timestep_s:
            raise CallbackError(
                f"the model's timestep was changed to {self.model.opt.timestep:g} s behind the "
                f"simulation's back (its run steps {self.config.timestep_s:g} s): set "
                "run.timestep_s instead"
            )
        HUB.require_installed()

    def measure(self) -> Measurement:
        """The sensor readings of the current state (the environment's driver, if any, sees
        them: a roof decides here whether it breaks). The contact torque is the constraints'
        and the forces applied from outside (``xfrc_applied``: the viewer's push) together, as
        a torque sensor in the joint would read them."""
        d = self.data
        dof = self.scene.elbow_dof_adr
        adr = self.actuator.act_adr
        torque = environment_torque(self.model, d, dof)
        if d.xfrc_applied.any():  # only then: the plain sum stays the compiled loop's bits
            torque += applied_torque(self.model, d, dof)
        meas = Measurement(
            time_s=d.time,
            angle_rad=float(d.qpos[self.scene.elbow_qpos_adr]),
            velocity_rad_s=float(d.qvel[self.scene.elbow_dof_adr]),
            p1_pa=float(d.act[adr + CHAMBER1_PRESSURE]),
            p2_pa=float(d.act[adr + CHAMBER2_PRESSURE]),
            contact_torque_nm=torque,
        )
        if self.driver is not None:
            self.driver.tick(self.model, d, meas)
        return meas

    def apply(self, current_a: float) -> None:
        self.data.ctrl[self.actuator.ctrl_adr] = current_a

    def actuator_state(self) -> tuple[float, float, float]:
        """Vane angle [rad] and speed [rad/s] (a folded actuator's rotor), tip position [m]."""
        d = self.data
        a = self.actuator
        tip = float(d.act[a.act_adr + TIP_POSITION])
        if a.rotor is not None:
            return float(d.act[a.act_adr + ROTOR_ANGLE]), float(d.act[a.act_adr + ROTOR_SPEED]), tip
        return float(d.qpos[a.qpos_adr]), float(d.qvel[a.dof_adr]), tip

    def pose(self) -> tuple[float, ...]:
        return tuple(self._qpos.tolist())

    def signals(self) -> tuple[float, ...]:
        """The environment's own traces (``signal_names``)."""
        return self.driver.signals() if self.driver is not None else ()

    def advance(self) -> None:
        """One controller period of MuJoCo steps, then the state check."""
        m, d = self.model, self.data
        start = d.time
        self.require_served()
        per_step = self.driver is not None and self.driver.per_step
        try:
            if self.config.fast_path and not per_step:
                mujoco.mj_step(m, d, self._steps)
            else:
                for _ in range(self._steps):
                    if per_step:  # a moving environment is posed before every step
                        self.driver.step(m, d)
                    if self.config.fast_path:
                        mujoco.mj_step(m, d)
                    else:  # the plain path: Python computes each hydraulic step
                        mujoco.mj_step1(m, d)
                        self.actuator.hand_step(m, d)
                        mujoco.mj_step2(m, d)
        except mujoco.FatalError as exc:  # e.g. the arena overflowing: this run's failure
            raise DivergenceError(
                f"simulation failed at t = {start:.6g} s: MuJoCo: {str(exc).strip()}", start
            ) from None
        # The tick's end time, not d.time: MuJoCo answers a bad acceleration by resetting
        # the data, time too (the failure is then placed within a tick).
        self.check(start + self._steps * self.config.timestep_s)

    def check(self, time_s: float, what: str = "simulation diverged") -> None:
        """Stop loudly on a non-finite or non-physical state or a MuJoCo warning (the
        message starts with ``what``, then the time).

        Once a tick: a sum over the state (finite exactly when every entry is, short of an
        overflow that only a runaway state reaches) and the warning counters first; only a
        failing state is looked at entry by entry, to name the culprit.
        """
        a = self.actuator
        # Python lists: the shared check (bridge.readings, the compiled loop's too) then runs
        # on floats; numpy's element access would cost more than the check.
        hydraulic = self._hydraulic.tolist()
        if state_ok(
            self._qpos.tolist(),
            self._qvel.tolist(),
            hydraulic,
            self._warning_numbers.tolist(),
            self.warnings_at_start,
            self.failed_flag[0],
            self.params.proof_pressure_pa,
        ):
            return
        d = self.data
        at = f"{what} at t = {time_s:.6g} s"
        failure = a.failure(self.model, d)
        if failure is not None:
            raise DivergenceError(f"{at}: {failure}", time_s)
        for label, values in (("qpos", d.qpos), ("qvel", d.qvel)):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise DivergenceError(f"{at}: {label}[{bad[0]}] is not finite", time_s)
        names = STATE_NAMES + ROTOR_STATE_NAMES
        for k, value in enumerate(hydraulic):
            if not math.isfinite(value):
                raise DivergenceError(f"{at}: hydraulic state {names[k]} = {value:.6g}", time_s)
        pressures = [hydraulic[k] for k in PRESSURE_STATES]
        named = [names[k] for k in PRESSURE_STATES]
        if not all(p > 0.0 for p in pressures):
            raise DivergenceError(f"{at}: {pressure_problem(pressures, named)}", time_s)
        proof = self.params.proof_pressure_pa
        part = f"actuator {self.scene.actuator.name!r} (hydraulics.proof_pressure_pa)"
        problem = proof_problem(pressures, named, [(proof, part)] * len(pressures))
        if problem is not None:
            raise DivergenceError(f"{at}: {problem}", time_s)
        if tuple(self._warning_numbers.tolist()) != self.warnings_at_start:
            names = [
                mujoco.mjtWarning(i).name for i in range(len(d.warning)) if d.warning[i].number
            ]
            raise DivergenceError(f"{at}: MuJoCo warning {', '.join(names)}", time_s)
        # Every entry finite, yet their sum not: a runaway past 1e308.
        raise DivergenceError(f"{at}: the state overflows (its sum is not finite)", time_s)

    def metadata(self) -> dict[str, Any]:
        return {"scene": self.scene.name, "scene_path": self.scene.path.name}
