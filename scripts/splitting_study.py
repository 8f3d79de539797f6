"""What bounds the MuJoCo step: the coupling of the stiff hydraulic block to the joint it drives.

    python scripts/splitting_study.py [--json docs/splitting.json]

The rigid elbow (one hinge, `models/sarcos_elbow/elbow_rigid.xml`) in free space, friction
off, the open-loop 0.3 A sine for 1 s at a 1 kHz hold, against SciPy BDF (rtol 1e-10) on the
same equations (`hydromj.sim.reference.PlantODE`). Three couplings of the hydraulics to the
joint, each at 1, 0.5 and 0.25 ms steps, written here in plain Python from the package's own
right-hand side and integrator:

- ``held``: what the MuJoCo bridge does. The hydraulics are integrated over the step with
  the joint's angle and speed held (SDIRK2, `hydraulics.integrator.advance`), and the joint
  is stepped with the torque of the step's start: semi-implicit Euler, damping implicit.
  The ``mujoco`` rows run the real simulation with the same steps, to show that this
  emulation is MuJoCo's coupling.
- ``mean torque``: the hydraulics and the joint's motion integrated together in one
  implicit block (gravity at the step's start held), the joint then stepped as MuJoCo
  steps it with the block's mean torque.
- ``joint follows the block``: the same block, the joint taking the block's end state.

The hydraulic block runs in plain NumPy (finite-difference Jacobian): the study takes a minute
or two.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from script_help import script_parser

import hydromj
from hydromj.cli import model_file
from hydromj.control.open_loop import OpenLoop
from hydromj.environments.builder import write_scene
from hydromj.hydraulics.integrator import GAMMA, advance
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    N_STATES,
    pack_parameters,
    state_scale,
)
from hydromj.hydraulics.truth_model import rhs
from hydromj.sim import RunConfig, Simulation, load_scene, run_loop
from hydromj.sim.mechanics import link_mechanics
from hydromj.sim.reference import PlantODE, ReferencePlant, frictionless

PERIOD_S = 1e-3
DURATION_S = 1.0
STEPS = ((1e-3, 2), (5e-4, 1), (2.5e-4, 1))
"""(MuJoCo step [s], hydraulic sub-steps per step)."""
SCHEMES = ("mujoco", "held", "mean torque", "joint follows the block")


def current_a(time_s: float) -> float:
    return 0.3 * math.sin(2 * math.pi * time_s)


def rigid_free_space(folder: Path):
    """The rigid elbow in free space, its joint's Coulomb friction off."""
    env = load_scene("free_space").environment
    rigid = write_scene(env, folder / "rigid.xml", model=model_file("elbow_rigid"))
    return frictionless(load_scene(rigid))


def reference_angles(scene) -> np.ndarray:
    ode = PlantODE(scene)
    atol = ode.atol(1e-10)

    def solve(f, span, x, args):
        return solve_ivp(f, span, x, method="BDF", args=args, rtol=1e-10, atol=atol)

    plant = ReferencePlant(ode, solve, PERIOD_S, scene.name)
    return run_loop(plant, OpenLoop(current_a), round(DURATION_S / PERIOD_S))["theta_rad"]


def mujoco_angles(scene, step_s: float, substeps: int) -> np.ndarray:
    config = RunConfig(duration_s=DURATION_S, timestep_s=step_s, max_substep_s=step_s / substeps)
    with Simulation(scene, OpenLoop(current_a), config) as sim:
        return sim.run()["theta_rad"]


def sdirk2_block(f, z: np.ndarray, h: float, scale: np.ndarray) -> np.ndarray:
    """One SDIRK2 step (Alexander's, as the package's) of ``dz/dt = f(z)``: simplified Newton
    on a forward-difference Jacobian, to 1e-10 of each state's scale."""
    n = len(z)
    f0 = f(z)
    jacobian = np.empty((n, n))
    for j in range(n):
        dz = 1e-7 * max(1.0, abs(z[j] / scale[j])) * scale[j]
        shifted = z.copy()
        shifted[j] += dz
        jacobian[:, j] = (f(shifted) - f0) / dz
    iteration = np.eye(n) - h * GAMMA * jacobian

    def stage(base: np.ndarray, guess: np.ndarray) -> np.ndarray:
        y = guess.copy()
        for _ in range(20):
            delta = np.linalg.solve(iteration, base + h * GAMMA * f(y) - y)
            y += delta
            if np.max(np.abs(delta / scale)) < 1e-10:
                break
        return y

    first = stage(z, z)
    return stage(z + h * (1.0 - GAMMA) * f(first), first)


def split_angles(scene, scheme: str, step_s: float, substeps: int) -> np.ndarray:
    """The angles at the ticks of one coupling (module docstring), in plain Python."""
    hp = scene.actuator.params
    p, scale = pack_parameters(hp), state_scale(hp)
    block_scale = np.concatenate([scale, [1.0, 1.0]])
    mech = link_mechanics(scene)
    inertia, damping = mech.link_inertia_kg_m2, mech.vane_damping_nm_s_rad
    gravity, displacement = mech.gravity_torque_nm, hp.displacement_m3_per_rad
    y = PlantODE(scene).initial_state()[:N_STATES]
    angle = speed = 0.0
    angles = []
    for tick in range(round(DURATION_S / PERIOD_S)):
        angles.append(angle)
        current = current_a(tick * PERIOD_S)
        for _ in range(round(PERIOD_S / step_s)):
            start_angle = angle
            if scheme == "held":
                torque = displacement * (y[CHAMBER1_PRESSURE] - y[CHAMBER2_PRESSURE])
                following = np.empty(N_STATES)
                held = np.array([current, angle, speed])
                advance(y, held, p, scale, step_s, step_s / substeps, following)
                y = following
            else:

                def f(z: np.ndarray, current=current, start_angle=start_angle) -> np.ndarray:
                    out = np.empty(N_STATES + 2)
                    rhs(z[:N_STATES], np.array([current, z[-2], z[-1]]), p, out[:N_STATES])
                    load = z[CHAMBER1_PRESSURE] - z[CHAMBER2_PRESSURE]
                    out[-2] = z[-1]
                    hold = gravity * math.sin(start_angle)
                    out[-1] = (displacement * load - damping * z[-1] - hold) / inertia
                    return out

                z = np.concatenate([y, [angle, speed]])
                for _ in range(substeps):
                    z = sdirk2_block(f, z, step_s / substeps, block_scale)
                y = z[:N_STATES]
                if scheme == "joint follows the block":
                    angle, speed = float(z[-2]), float(z[-1])
                    continue
                # the mean torque that takes the speed where the block took it
                torque = inertia * (z[-1] - speed) / step_s + damping * z[-1]
                torque += gravity * math.sin(start_angle)
            # the joint as MuJoCo steps it: semi-implicit Euler, damping implicit
            force = torque - gravity * math.sin(angle)
            speed = (speed + step_s * force / inertia) / (1.0 + step_s * damping / inertia)
            angle = angle + step_s * speed
    return np.array(angles)


def main() -> None:
    parser = script_parser(__doc__)
    default = Path(__file__).resolve().parents[1] / "docs" / "splitting.json"
    parser.add_argument("--json", default=str(default), help="where to write the numbers")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        scene = rigid_free_space(Path(tmp))
        reference = reference_angles(scene)
        for scheme in SCHEMES:
            for step_s, substeps in STEPS:
                if scheme == "mujoco":
                    angles = mujoco_angles(scene, step_s, substeps)
                else:
                    angles = split_angles(scene, scheme, step_s, substeps)
                error = float(np.max(np.abs(angles - reference)))
                rows.append(
                    {
                        "scheme": scheme,
                        "timestep_s": step_s,
                        "substeps": substeps,
                        "max_angle_error_rad": error,
                    }
                )
                print(f"{scheme:24s} {step_s:g} s: max |Δθ| {error:.3e} rad", flush=True)
    report = {"hydromj": hydromj.__version__, "rows": rows}
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n")


if __name__ == "__main__":
    main()
