"""The plant as one ODE for SciPy's stiff solvers: the truth hydraulics (the very same
right-hand side) coupled to the scene's mechanics written out, and optionally the paper's
wall as the closed-form law of the scene's contact.

Mechanics: vane and link on one axis joined by the shaft spring-damper, vane damping,
gravity ``W sin θ``. Coulomb friction is left out: MuJoCo's dry friction is a soft
constraint with no exact ODE twin, so comparisons switch it off on both sides. The wall of
``scenes/torsional_wall.xml`` (a flat face met by the tip at lever ``r``, penetration
``r sin δ``, force along the face normal) gives ``τ_e = −(K_e / 2) sin 2δ`` for
``δ = θ − θ_e > 0``: ``K_e δ`` for small δ.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from hydromj.control.base import Measurement
from hydromj.errors import DivergenceError, SceneError
from hydromj.hydraulics import N_STATES, pack_parameters, rhs, state_scale
from hydromj.hydraulics.layout import CHAMBER1_PRESSURE, CHAMBER2_PRESSURE, TIP_POSITION
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.params import HydraulicParams
from hydromj.sim.mechanics import link_mechanics
from hydromj.sim.scene import Scene

VANE, VANE_SPEED, THETA, OMEGA = range(N_STATES, N_STATES + 4)
"""Indices of the mechanical states after the hydraulic block."""


def frictionless(scene: Scene) -> Scene:
    """``scene`` with its joints' Coulomb friction off, on a copy of its compiled model (the
    file untouched): MuJoCo's soft dry friction has no exact ODE twin, so comparisons with
    :class:`PlantODE` take it out of both."""
    import copy
    import dataclasses

    model = copy.copy(scene.model)
    model.dof_frictionloss[:] = 0.0
    return dataclasses.replace(scene, model=model)


class PlantODE:
    """``dx/dt = f(t, x, current)`` of hydraulics + mechanics (+ wall) for ``solve_ivp``."""

    def __init__(
        self,
        scene: Scene,
        hydraulics: HydraulicParams | None = None,
        wall: tuple[float, float] | None = None,
    ) -> None:
        self.params = hydraulics or scene.actuator.params
        self.mech = link_mechanics(scene)
        # One hinge (the rigid elbow): the vane is the link; else a vane and a link joined
        # by the shaft tendon.
        self.rigid = scene.actuator.dof_adr == scene.elbow_dof_adr and scene.actuator.rotor is None
        if not self.rigid and not (
            self.mech.vane_inertia_kg_m2 > 0 and self.mech.shaft_stiffness_nm_rad > 0
        ):
            raise SceneError(
                f"scene {scene.name}: the SciPy reference integrates one hinge, a vane and a "
                "link coupled by a shaft tendon named 'shaft', or a folded actuator's rotor on "
                "the link; this scene has none of them"
            )
        self.vector = pack_parameters(self.params)
        self.scale = state_scale(self.params)
        self.wall = wall  # (K_e [N·m/rad], θ_e [rad]) or None
        self._dydt = np.empty(N_STATES)
        self._inputs = np.zeros(3)

    def initial_state(self) -> np.ndarray:
        """At rest, θ = 0, hydraulics at the null-point steady state (as the loop starts)."""
        return np.concatenate([held_vane_state(self.params, 0.0), np.zeros(4)])

    def atol(self, relative: float) -> np.ndarray:
        """Absolute tolerances: ``relative`` times each state's typical magnitude."""
        return np.concatenate([self.scale * relative, [relative * 10.0] * 4])

    def contact_torque(self, theta_rad: float) -> float:
        """τ_e [N·m] the wall applies to the link (0 without a wall or apart from it)."""
        if self.wall is None:
            return 0.0
        stiffness, angle = self.wall
        depth = theta_rad - angle
        return -0.5 * stiffness * math.sin(2.0 * depth) if depth > 0 else 0.0

    def measure(self, time_s: float, x: np.ndarray) -> Measurement:
        """What the controller's sensors read in state ``x`` (as ``Simulation.measure``)."""
        return Measurement(
            time_s,
            float(x[THETA]),
            float(x[OMEGA]),
            float(x[CHAMBER1_PRESSURE]),
            float(x[CHAMBER2_PRESSURE]),
            self.contact_torque(x[THETA]),
        )

    def load_pressure(self, x: np.ndarray) -> float:
        return float(x[CHAMBER1_PRESSURE] - x[CHAMBER2_PRESSURE])

    def f(self, _t: float, x: np.ndarray, current_a: float) -> np.ndarray:
        m = self.mech
        inputs = self._inputs
        inputs[0], inputs[1], inputs[2] = current_a, x[VANE], x[VANE_SPEED]
        rhs(x[:N_STATES], inputs, self.vector, self._dydt)
        twist = m.shaft_stiffness_nm_rad * (x[VANE] - x[THETA]) + m.shaft_damping_nm_s_rad * (
            x[VANE_SPEED] - x[OMEGA]
        )
        torque = self.params.displacement_m3_per_rad * self.load_pressure(x)
        if self.rigid:  # one body: the vane's states are the link's, moved alike
            link_acc = (
                torque
                - m.vane_damping_nm_s_rad * x[OMEGA]
                - m.gravity_torque_nm * math.sin(x[THETA])
                + self.contact_torque(x[THETA])
            ) / m.link_inertia_kg_m2
            vane_acc = link_acc
        else:
            vane_acc = (torque - m.vane_damping_nm_s_rad * x[VANE_SPEED] - twist) / (
                m.vane_inertia_kg_m2
            )
            link_acc = (
                twist - m.gravity_torque_nm * math.sin(x[THETA]) + self.contact_torque(x[THETA])
            ) / m.link_inertia_kg_m2
        out = np.empty(N_STATES + 4)
        out[:N_STATES] = self._dydt
        out[VANE], out[VANE_SPEED], out[THETA], out[OMEGA] = (
            x[VANE_SPEED],
            vane_acc,
            x[OMEGA],
            link_acc,
        )
        return out


Solver = Callable[..., Any]
"""``solve(f, span, x, args)``: a configured ``scipy.integrate.solve_ivp``."""


class ReferencePlant:
    """:class:`PlantODE` behind the loop's plant interface: each controller period is one
    call of ``solve`` with the current held (ZOH), so SciPy's solvers run the same loop, the
    same controller and the same sinks as the MuJoCo plant. ``evaluations`` counts the
    right-hand-side calls of every tick."""

    signal_names: tuple[str, ...] = ()
    pose_names: tuple[str, ...] = ()
    joint_name = "elbow"  # its traces' names: the shipped elbow's joint and actuator
    actuator_name = "valve"

    def __init__(self, ode: PlantODE, solve: Solver, period_s: float, name: str = "") -> None:
        self.ode = ode
        self.solve = solve
        self.period_s = period_s
        self.name = name
        self.reset()

    def reset(self) -> None:
        self.x = self.ode.initial_state()
        self.tick = 0
        self.current_a = 0.0
        self.evaluations: list[int] = []

    @property
    def time_s(self) -> float:
        return self.tick * self.period_s

    def measure(self) -> Measurement:
        return self.ode.measure(self.time_s, self.x)

    def apply(self, current_a: float) -> None:
        self.current_a = current_a

    def actuator_state(self) -> tuple[float, float, float]:
        x = self.x
        return float(x[VANE]), float(x[VANE_SPEED]), float(x[TIP_POSITION])

    def signals(self) -> tuple[float, ...]:
        return ()

    def pose(self) -> tuple[float, ...]:
        return ()

    def advance(self) -> None:
        t0 = self.time_s
        sol = self.solve(self.ode.f, (t0, t0 + self.period_s), self.x, (self.current_a,))
        if not sol.success:
            raise DivergenceError(f"solve_ivp failed at t = {t0:.6g} s: {sol.message}", t0)
        self.evaluations.append(int(sol.nfev))
        self.x = sol.y[:, -1]
        self.tick += 1

    def metadata(self) -> dict[str, Any]:
        return {"scene": self.name, "plant": "SciPy reference (PlantODE)"}
