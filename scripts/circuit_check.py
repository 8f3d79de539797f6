"""The hydraulic circuits' numbers the README quotes: MuJoCo against SciPy's BDF for the sled
(one cylinder on a slide joint), the boom (three cylinders between bodies on one pump), the
arm (three folded vanes, their rotors and shafts in the block) and the jet-pipe wrist (a
jet-pipe vane and two spool-valve cylinders on one pump) at three steps, the energy balance
of a two-cylinder run from the states alone, and the speed of the boom (a MuJoCo step with
the circuit's callbacks, a whole `MachineRun`) and of the wrist model (servos; the paper's
impedance controller on the wrist). Everything into docs/circuits.json.

    python scripts/circuit_check.py [--json docs/circuits.json] [--small]

``--small`` (the test's) runs every part at a size that proves it runs: one step each,
0.1 s references, one short timed run.
"""

from __future__ import annotations

import functools
import json
import math
import statistics
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
from script_help import machine, said, script_parser, table

from hydromj.hydraulics.circuit import (
    POWER_PISTONS,
    POWER_PUMP,
    POWER_PUMP_LEAK,
    POWER_RELIEF,
    POWER_VALVES,
    POWER_WORK,
)
from hydromj.hydraulics.circuit_layout import (
    SPOOL_CAP_PRESSURE,
    SPOOL_ROD_PRESSURE,
    SUPPLY_PRESSURE,
    pack_circuit,
    state_base,
)
from hydromj.hydraulics.fluid import bulk_modulus
from hydromj.hydraulics.supply import supply_capacitance
from hydromj.presets import CYLINDER_PRESETS, SUPPLY_PRESETS, VALVE_PRESETS
from hydromj.resources import MODELS_DIR
from hydromj.sim.circuit_plant import CircuitPlant, sample_open_loop
from hydromj.sim.circuit_reference import RodLoad, simulate_circuit, simulate_machine
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.machine_run import MachineRun

STEPS = (1e-3, 5e-4, 2.5e-4)
PRESSURES = [0, 3, 4, 7, 8, 11, 12]


def sled(steps=STEPS, duration_s: float = 0.5) -> list[dict]:
    """The sled (models/cylinder_examples/slide.xml), sine-modulated current, 0.5 s."""
    scene = load_circuit_scene(MODELS_DIR / "cylinder_examples" / "slide.xml")
    b = scene.circuit.branches[0]
    s = scene.circuit.supply
    level = 0.5 * (s.supply_pressure_pa + s.return_pressure_pa)

    def currents(t):
        return [0.004 * math.sin(2 * math.pi * 2 * t) + 0.002]

    trace = simulate_circuit(
        s,
        [(b.valve, b.actuator)],
        [RodLoad(0.1, 200.0)],
        currents,
        duration_s,
        np.array([s.supply_pressure_pa, 0.0, 0.0, level, level]),
        samples=round(duration_s * 1000) + 1,
        rtol=1e-10,
    )
    rows = []
    for dt in steps:
        plant = CircuitPlant(scene, timestep_s=dt)
        xs, ps = [], []
        for _ in range(round(duration_s * 1000)):
            for _ in range(round(1e-3 / dt)):
                plant.set_currents(currents(plant.time_s))
                plant.step()
            xs.append(plant.extensions_m()[0])
            ps.append(plant.branch_states()[0, 2:])
        plant.close()
        rows.append(
            {
                "timestep_s": dt,
                "extension_error_m": float(np.abs(np.array(xs) - trace.extension_m[1:, 0]).max()),
                "pressure_error_pa": float(np.abs(np.array(ps) - trace.states[1:, 3:5]).max()),
            }
        )
    return rows


def _boom_valves(t):
    return [
        0.002 * math.sin(2 * math.pi * t),
        -0.002 * math.sin(2 * math.pi * 1.5 * t),
        0.002 * math.sin(2 * math.pi * 2 * t),
    ]


def _open_loop_errors(
    scene, valves, steps, duration_s: float, states=None, label: str = "pressure_error_pa"
) -> list[dict]:
    """A circuit model open loop for ``duration_s`` against the continuous-time reference,
    at each step: the joints' largest error [rad] and the circuit states' (``states``: the
    columns compared, all by default) under ``label``."""
    samples = round(duration_s * 200)
    reference = simulate_machine(scene.model, scene.circuit, valves, duration_s, samples + 1)
    rows = []
    for dt in steps:
        run = sample_open_loop(scene, valves, dt, duration_s, samples)
        errors = np.abs(run.states - reference.states[1:])
        rows.append(
            {
                "timestep_s": dt,
                "angle_error_rad": float(np.abs(run.qpos - reference.qpos[1:]).max()),
                label: float((errors if states is None else errors[:, states]).max()),
            }
        )
    return rows


def boom(steps=STEPS, duration_s: float = 1.0) -> list[dict]:
    """The boom open loop for 1 s against the continuous-time reference (its pressures)."""
    scene = load_circuit_scene("boom_free_space")
    return _open_loop_errors(scene, _boom_valves, steps, duration_s, PRESSURES)


WRIST = MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml"


def _wrist_valves(t):
    return [0.002 * math.sin(2 * math.pi * t), -0.001, 0.3 * math.sin(4 * math.pi * t)]


def jet_pipe_wrist(steps=(*STEPS[1:], 1.25e-4), duration_s: float = 0.5) -> list[dict]:
    """The jet-pipe wrist among two spool-valve cylinders on one pump, open loop for 0.5 s,
    against the continuous-time reference: the joints and every state of the circuit (the
    jet pipe's torque motor, tip, ports and lines included, each in its unit; the largest is
    a pressure's)."""
    scene = load_circuit_scene(WRIST)
    return _open_loop_errors(scene, _wrist_valves, steps, duration_s, label="state_error")


def wrist_speed(repeats: int = 3, run_s: float = 3.0) -> dict:
    """A 3 s run of the wrist model at its 0.5 ms step, the median of three each: position
    servos on all three, and the paper's impedance controller on the wrist, each in the
    compiled loop and in the Python one (the hydraulics compiled in MuJoCo's callbacks)."""
    from hydromj.control.trajectories import Cycloid
    from hydromj.sim.machine_control import JointImpedance

    scene = load_circuit_scene(WRIST)
    impedance = {"wrist": JointImpedance(trajectory=Cycloid(amplitude_rad=0.4))}
    MachineRun(scene, duration_s=0.1).run(keep_traces=False)  # the compiled loop loaded
    runs = {}
    cases = (
        ("servos_compiled", None, True),
        ("servos_python", None, False),
        ("impedance_compiled", impedance, True),
        ("impedance_python", impedance, False),
    )
    for label, given, fast in cases:
        runs[label] = _timed(
            functools.partial(MachineRun, scene, duration_s=run_s, impedance=given, fast_path=fast),
            repeats,
            run_s,
        )
    return runs


def _timed(build, repeats: int, run_s: float) -> dict:
    """The median wall time [s] of ``repeats`` runs of ``build()`` (each built anew, its
    build not timed) and its real-time factor over ``run_s`` [s] of simulated time."""
    walls = []
    for _ in range(repeats):
        run = build()
        start = time.perf_counter()
        run.run(keep_traces=False)
        walls.append(time.perf_counter() - start)
    wall = statistics.median(walls)
    return {"wall_s": wall, "real_time": run_s / wall}


ARM_STEPS = (2.5e-4, 1.25e-4, 6.25e-5)
"""The arm's own step and two finer: its wrist's shaft refuses 0.5 ms."""


def _arm_valves(t):
    return [
        1e-3 * math.sin(2 * math.pi * t),
        -1e-3 * math.sin(2 * math.pi * 1.5 * t),
        1e-3 * math.sin(2 * math.pi * 2 * t),
    ]


def folded_arm(steps=ARM_STEPS, duration_s: float = 1.0) -> list[dict]:
    """The arm's three folded vanes open loop for 1 s, gravity off (it would drop from equal
    chambers), against the continuous-time reference: joints, chambers and each shaft's
    twist (tests/test_circuit_rotor.py's run)."""
    import copy
    import dataclasses

    from hydromj.hydraulics.circuit_layout import SPOOL_ROTOR_POSITION

    scene = load_circuit_scene("arm_free_space")
    model = copy.copy(scene.model)
    model.opt.gravity[:] = 0.0
    scene = dataclasses.replace(scene, model=model)
    samples = round(duration_s * 200)
    reference = simulate_machine(
        scene.model, scene.circuit, _arm_valves, duration_s, samples=samples + 1
    )
    retracted = np.array(
        [b.actuator.branch_values()["retracted_length"] for b in scene.circuit.branches]
    )
    twist_reference = reference.rotors[1:, 0::2] - (reference.qpos[1:] - retracted)
    chambers = [1 + 4 * k + i for k in range(3) for i in (SPOOL_CAP_PRESSURE, SPOOL_ROD_PRESSURE)]
    rotors = [b.member.act_adr + SPOOL_ROTOR_POSITION for b in scene.circuit.branches]
    rows = []
    for dt in steps:
        run = sample_open_loop(scene, _arm_valves, dt, duration_s, samples)
        twists = run.act[:, rotors] - (run.qpos - retracted)
        rows.append(
            {
                "timestep_s": dt,
                "angle_error_rad": float(np.abs(run.qpos - reference.qpos[1:]).max()),
                "pressure_error_pa": float(
                    np.abs(run.states - reference.states[1:])[:, chambers].max()
                ),
                "twist_error_rad": float(np.abs(twists - twist_reference).max()),
                "largest_twist_rad": float(np.abs(twist_reference).max()),
            }
        )
    return rows


def energy_balance() -> dict:
    """Two cylinders on the pumped supply, relief cracking: the pump's energy against heat,
    work and what the states say was stored (tests/test_circuit.py's run)."""
    valve = VALVE_PRESETS["proportional_60lpm"]
    supply = SUPPLY_PRESETS["excavator_pump"]
    branches = [(valve, CYLINDER_PRESETS["boom_70_40"]), (valve, CYLINDER_PRESETS["stick_63_35"])]
    y0 = np.zeros(9)
    y0[SUPPLY_PRESSURE] = supply.supply_pressure_pa
    y0[[3, 4, 7, 8]] = 5e6

    def currents(t):
        if t < 0.3:
            return [0.0, 0.0]
        t -= 0.3
        return [0.006 if t < 0.5 else -0.004, 0.008 if 0.2 < t < 0.6 else -0.003]

    loads = [RodLoad(0.1, 500.0, 5000.0), RodLoad(0.1, 300.0, 3000.0)]
    trace = simulate_circuit(supply, branches, loads, currents, 1.2, y0, samples=6001)
    p = pack_circuit(supply, branches)
    tank = supply.return_pressure_pa
    stored = 0.0
    y = trace.states
    for i in range(len(y) - 1):
        mid = 0.5 * (y[i] + y[i + 1])
        step = y[i + 1] - y[i]
        s = mid[SUPPLY_PRESSURE]
        stored += (s - tank) * supply_capacitance(s, p) * step[SUPPLY_PRESSURE]
        for k, (_, c) in enumerate(branches):
            x = 0.5 * (trace.extension_m[i, k] + trace.extension_m[i + 1, k])
            for index, volume in (
                (SPOOL_CAP_PRESSURE, c.cap_dead_volume_m3 + c.cap_area_m2 * x),
                (SPOOL_ROD_PRESSURE, c.rod_dead_volume_m3 + c.rod_area_m2 * (c.stroke_m - x)),
            ):
                pressure = mid[state_base(p, k) + index]
                beta = bulk_modulus(pressure, supply.bulk_modulus_pa, supply.entrained_air_fraction)
                stored += (pressure - tank) * volume / beta * step[state_base(p, k) + index]
    e = trace.energy_j[-1]
    heat_and_work = e[
        [POWER_RELIEF, POWER_PUMP_LEAK, POWER_VALVES, POWER_PISTONS, POWER_WORK]
    ].sum()
    return {
        "pump_j": float(e[POWER_PUMP]),
        "relief_j": float(e[POWER_RELIEF]),
        "valves_j": float(e[POWER_VALVES]),
        "work_j": float(e[POWER_WORK]),
        "stored_from_states_j": stored,
        "relative_error": float(abs(heat_and_work + stored - e[POWER_PUMP]) / e[POWER_PUMP]),
    }


def speed(repeats: int = 3, run_s: float = 3.0) -> dict:
    """The boom's cost: a MuJoCo step with the circuit's callbacks (``mj_step`` alone, open
    loop, the median of five 2000-step runs) and a whole 3 s `MachineRun` at 0.5 and 1 ms,
    its ticks in the compiled loop and in the Python one (the median of three)."""
    scene = load_circuit_scene("boom_free_space")
    plant = CircuitPlant(scene)
    plant.set_currents([0.001, -0.001, 0.001])
    plant.step(200)
    times = []
    for _ in range(repeats + 2):
        start = time.perf_counter()
        for _ in range(2000):
            mujoco.mj_step(plant.model, plant.data)
        times.append((time.perf_counter() - start) / 2000)
    plant.check()
    plant.close()
    runs = {}
    MachineRun(scene, duration_s=0.1).run(keep_traces=False)  # the compiled loop loaded
    for loop, fast in (("compiled", True), ("python", False)):
        for dt in (5e-4, 1e-3):
            runs[f"{loop}_{dt:g}"] = _timed(
                functools.partial(
                    MachineRun, scene, duration_s=run_s, timestep_s=dt, fast_path=fast
                ),
                repeats,
                run_s,
            )
    return {"step_us": statistics.median(times) * 1e6, "machine_run": runs}


def main() -> int:
    parser = script_parser(__doc__)
    parser.add_argument("--json", default="docs/circuits.json", help="where to write")
    parser.add_argument("--small", action="store_true", help="every part, small")
    args = parser.parse_args()
    small = args.small
    reference_s = 0.1 if small else None
    parts = {
        "sled": lambda: sled(STEPS[:1], reference_s or 0.5) if small else sled(),
        "boom": lambda: boom(STEPS[:1], reference_s) if small else boom(),
        "folded_arm": lambda: folded_arm(ARM_STEPS[:1], reference_s) if small else folded_arm(),
        "jet_pipe_wrist": (
            lambda: jet_pipe_wrist(STEPS[1:2], reference_s) if small else jet_pipe_wrist()
        ),
        "wrist_speed": lambda: wrist_speed(1, 0.3) if small else wrist_speed(),
        "energy_balance": energy_balance,
        "speed": lambda: speed(1, 0.3) if small else speed(),
    }
    report = {"machine": machine()}
    for name, part in parts.items():
        report[name] = said(name, part)
    titles = {
        "sled": "the sled against SciPy's BDF, per step",
        "boom": "the boom against SciPy's BDF, per step",
        "folded_arm": "the folded arm against SciPy's BDF, per step",
        "jet_pipe_wrist": "the jet-pipe wrist against SciPy's BDF, per step",
        "wrist_speed": "the wrist's speed",
        "energy_balance": "the energy balance [J]",
        "speed": "speed",
    }
    for name, title in titles.items():
        print(table(title, report[name]) + "\n")
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
