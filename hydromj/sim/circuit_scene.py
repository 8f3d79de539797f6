"""Models with a hydraulic circuit: find the supply and the cylinders an MJCF model declares,
and check the contract the callbacks rely on (on what MuJoCo compiled).

Declared through ``<custom>``, one ``<text>`` per hydraulic actuator:

- ``<text name="hydromj:ACTUATOR" data="supply PRESET"/>``: the circuit's supply, declared
  once (``actdim="1"``: its pressure; it drives nothing, give it ``gear="0"``); its fields
  overridden by ``<numeric name="hydromj:ACTUATOR:FIELD" data="..."/>``
  (:class:`~hydromj.circuit_params.SupplyParams`; ``ideal`` as 0 or 1);
- ``<text name="hydromj:ACTUATOR" data="cylinder CYLINDER_PRESET VALVE_PRESET"/>``: a
  cylinder and its spool valve (``actdim="4"``: spool position and speed, cap and rod
  pressures; one control, the valve's current [A]) on a slide joint or along a spatial
  tendon between two sites (the force along the line, MuJoCo's moment the lever arm);
  fields by ``hydromj:ACTUATOR:cylinder:FIELD`` and ``hydromj:ACTUATOR:valve:FIELD``;
- ``<text name="hydromj:ACTUATOR" data="vane VANE_PRESET VALVE_PRESET"/>``: a rotary vane
  and its spool valve (``actdim="4"``) on any hinge (gear 1), as the cylinder in angular
  units; fields by ``hydromj:ACTUATOR:vane:FIELD`` and ``hydromj:ACTUATOR:valve:FIELD``.
  With ``actdim="6"`` and every ``hydromj:ACTUATOR:rotor:FIELD``
  (:class:`~hydromj.params.RotorParams`) the vane is *folded*: its rotor and the shaft to the
  hinge ride in the circuit's implicit block (:mod:`hydromj.hydraulics.circuit_rotor`; its
  activation then ends with the rotor's angle and rate), MuJoCo turns the hinge by the
  shaft's torque.

A ``VALVE_PRESET`` of a jet pipe (``sarcos_jet_pipe``,
:data:`~hydromj.presets.JET_PIPE_PRESETS`) gives a branch the elbow's jet-pipe servovalve with
its torque motor and lines (:class:`~hydromj.circuit_params.JetPipeValveParams`): ``actdim="9"``
(the elbow's nine states, its chambers the actuator's cap and rod sides; ``"11"`` folded),
drawing from the circuit's supply as a spool valve does.

Every hydraulic actuator is ``dyntype="user" gaintype="user" biastype="user"``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import mujoco
import numpy as np

from hydromj.bridge.blocks import unactuated
from hydromj.bridge.circuit_blocks import (
    MAX_BRANCHES,
    Branch,
    CircuitMember,
    CircuitSpec,
)
from hydromj.circuit_params import CylinderParams, SupplyParams, VaneParams
from hydromj.environments.base import Environment
from hydromj.environments.builder import check_environment
from hydromj.environments.registry import declared_environment
from hydromj.errors import ParameterError, SceneError
from hydromj.hydraulics.circuit_layout import ROTOR_STATES, valve_states
from hydromj.hydraulics.step_limits import FRICTION_STEP_LIMIT, shaft_step_problem
from hydromj.model.catalog import resolve_scene
from hydromj.model.elbow_circuit import declare_as_circuit, elbow_actuator
from hydromj.model.mjcf import (
    check_radians,
    compile_model,
    custom_numbers,
    custom_text,
    include_tree,
    start_pose,
)
from hydromj.model.vocabulary import ENVIRONMENT_CLAIMS, check_custom_names, circuit_claims
from hydromj.params import RotorParams, field_names, is_flag, replace_checked
from hydromj.presets import circuit_preset, valve_class
from hydromj.sim.scene import (
    ROTOR_KEY,
    actuator_params,
    actuator_rotor,
    check_callback_settings,
    check_valve_settings,
)

STEP_LIMIT = 0.5
"""The largest ``omega dt`` a run may take for a rod's stiffest mode (its oil column, or its
end stop, against the mass MuJoCo moves with it): MuJoCo steps the mechanics explicitly in
the cylinder's force, which is stable below 2 and accurate well below; the folded elbow's
shaft has the same bound (:data:`~hydromj.hydraulics.step_limits.ROTOR_STEP_LIMIT`)."""


@dataclasses.dataclass(frozen=True)
class CircuitScene:
    """A compiled model with a circuit that satisfies the contract."""

    name: str
    path: Path
    model: mujoco.MjModel
    circuit: CircuitSpec
    timestep_declared: bool
    environment: Environment | None = None  # what it was built from (None: hand-made)


def load_circuit_scene(name_or_path: str | Path) -> CircuitScene:
    """Find, compile and check a model with a circuit; :class:`SceneError` names what is
    wrong."""
    path = resolve_scene(name_or_path)
    files, declared = include_tree(path)
    check_radians(files)
    model = compile_model(path)
    elbow = elbow_actuator(model)
    if elbow is not None:  # the elbow's declaration, read in the circuit's words
        model = _elbow_as_circuit(path, model, elbow)
    if not math.isfinite(model.opt.timestep) or model.opt.timestep <= 0:
        raise SceneError(f"scene {path.name}: timestep must be positive")
    circuit = circuit_from_model(model)
    from hydromj.model.vocabulary import arm_claims, declares_arm

    arm = declares_arm(model)
    claims = circuit_claims(circuit, servos=not arm) + (arm_claims(model, circuit) if arm else [])
    check_custom_names(model, claims + list(ENVIRONMENT_CLAIMS), path.name)
    environment = declared_environment(model, path.name)
    if environment is not None:  # a scene written from an environment's numbers is them
        check_environment(path, environment)
    return CircuitScene(path.stem, path, model, circuit, declared, environment)


def _elbow_as_circuit(path: Path, model: mujoco.MjModel, actuator: str) -> mujoco.MjModel:
    """``model`` (compiled from ``path``) compiled again with its ``actuator``, declared in
    the elbow's words, declared as a one-branch circuit
    (:func:`~hydromj.model.elbow_circuit.declare_as_circuit`): the elbow's preset and
    overrides read by the elbow's own reader, the hinge's range its vane's travel."""
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator)
    joint = int(model.actuator_trnid[i, 0])
    hinge = model.jnt_range[joint] if model.jnt_limited[joint] else (0.0, 0.0)
    hydraulics = actuator_params(model, actuator)
    return compile_model(
        path, edit=lambda spec: declare_as_circuit(spec, actuator, hydraulics, hinge)
    )


def _member(model: mujoco.MjModel, i: int) -> CircuitMember:
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) or f"#{i}"
    return CircuitMember(i, name, int(model.actuator_actadr[i]), int(model.actuator_ctrladr[i]))


def _overrides(model: mujoco.MjModel, prefix: str, cls: type) -> dict[str, float | bool]:
    """The numeric overrides under ``prefix`` for the fields of ``cls`` (flags as 0 or 1)."""
    changes: dict[str, float | bool] = {}
    for key, value in custom_numbers(model, prefix).items():
        if ":" in key:
            continue  # a nested group's (cylinder:, valve:)
        if key in field_names(cls) and is_flag(cls, key):
            if value not in (0.0, 1.0):
                raise ParameterError(f"{cls.__name__}.{key} must be 0 or 1, got {value:g}")
            changes[key] = value == 1.0
        else:
            changes[key] = value
    return changes


def _params(model, prefix: str, cls: type, preset_name: str, name: str):
    try:
        return replace_checked(circuit_preset(cls, preset_name), _overrides(model, prefix, cls))
    except ParameterError as exc:
        raise SceneError(f"actuator {name!r}: {exc}") from None


def _check_user(model: mujoco.MjModel, i: int, name: str, actdim: int, what: str) -> None:
    if (
        model.actuator_gaintype[i] != mujoco.mjtGain.mjGAIN_USER
        or model.actuator_biastype[i] != mujoco.mjtBias.mjBIAS_USER
    ):
        raise SceneError(f'actuator {name!r} needs gaintype="user" and biastype="user"')
    if model.actuator_actnum[i] != actdim:
        raise SceneError(
            f'actuator {name!r} ({what}) needs actdim="{actdim}", has {model.actuator_actnum[i]}'
        )
    if model.actuator_ctrlnum[i] != 1:
        raise SceneError(
            f"actuator {name!r} takes {model.actuator_ctrlnum[i]} controls; a {what} takes one"
        )


def _check_vane_transmission(model: mujoco.MjModel, i: int, name: str) -> None:
    joint = int(model.actuator_trnid[i, 0])
    if (
        model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT
        or model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_HINGE
    ):
        raise SceneError(f"vane {name!r} must drive a hinge joint (its shaft turns the hinge)")
    if model.actuator_gear[i, 0] != 1.0:
        raise SceneError(f"vane {name!r} must have gear 1 (its torque is D_v (P1 - P2))")


def _check_transmission(model: mujoco.MjModel, i: int, name: str) -> None:
    kind = model.actuator_trntype[i]
    if kind == mujoco.mjtTrn.mjTRN_JOINT:
        joint = int(model.actuator_trnid[i, 0])
        if model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_SLIDE:
            raise SceneError(
                f"cylinder {name!r} drives a joint that is not a slide: put it on a slide "
                "joint, or along a spatial tendon between two sites (the lever arm then "
                "comes from MuJoCo's moment)"
            )
    elif kind != mujoco.mjtTrn.mjTRN_TENDON:
        raise SceneError(
            f"cylinder {name!r}: its transmission must be a slide joint or a spatial tendon"
        )
    if model.actuator_gear[i, 0] == 0.0:
        raise SceneError(f"cylinder {name!r} has gear 0: it would push nothing")


def _branch_rotor(
    model: mujoco.MjModel, i: int, name: str, kind: str, states: int
) -> RotorParams | None:
    """A vane's rotor and shaft if it is folded (``actdim`` its valve's ``states`` and two,
    and every ``hydromj:ACTUATOR:rotor:FIELD``, :class:`~hydromj.params.RotorParams`), else
    None; a cylinder declaring one is refused."""
    if kind != "vane":
        if custom_numbers(model, f"hydromj:{name}:{ROTOR_KEY}"):
            raise SceneError(
                f"cylinder {name!r} declares a rotor (hydromj:{name}:rotor:...): only a vane "
                "folds its rotor and shaft into the circuit's block"
            )
        return None
    actdim = int(model.actuator_actnum[i])
    return actuator_rotor(model, name, actdim, states, states + ROTOR_STATES)


_ACTUATOR_KINDS = {
    "cylinder": (CylinderParams, _check_transmission),
    "vane": (VaneParams, _check_vane_transmission),
}
"""Each actuator kind's parameters and the transmission check it takes."""


def circuit_from_model(model: mujoco.MjModel) -> CircuitSpec:
    """The circuit ``model`` declares, checked: one supply, one to
    :data:`~hydromj.bridge.circuit_blocks.MAX_BRANCHES` cylinders, each as the module says."""
    supplies: list[tuple[CircuitMember, SupplyParams]] = []
    branches: list[Branch] = []
    for i in range(model.nactuator):
        if model.actuator_dyntype[i] != mujoco.mjtDyn.mjDYN_USER:
            continue
        member = _member(model, i)
        name = member.name
        words = (custom_text(model, f"hydromj:{name}") or "").split()
        if not words:
            raise SceneError(
                f"actuator {name!r} (dyntype user) names no hydraulic kind: add <custom><text "
                f'name="hydromj:{name}" data="cylinder boom_70_40 proportional_60lpm"/> '
                '(or data="supply ideal_210bar")'
            )
        if words[0] == "supply" and len(words) == 2:
            _check_user(model, i, name, 1, "supply")
            check_callback_settings(model, i, name)  # its group disabled froze the supply
            supplies.append(
                (member, _params(model, f"hydromj:{name}:", SupplyParams, words[1], name))
            )
        elif words[0] in _ACTUATOR_KINDS and len(words) == 3:
            kind = words[0]
            cls, check_transmission = _ACTUATOR_KINDS[kind]
            valve_cls = valve_class(words[2])
            states = valve_states(valve_cls.kind)
            rotor = _branch_rotor(model, i, name, kind, states)
            _check_user(model, i, name, states if rotor is None else states + ROTOR_STATES, kind)
            check_transmission(model, i, name)
            actuator = _params(model, f"hydromj:{name}:{kind}:", cls, words[1], name)
            valve = _params(model, f"hydromj:{name}:valve:", valve_cls, words[2], name)
            check_valve_settings(model, i, member.ctrl_adr, name, valve.rated_current_a)
            branches.append(Branch(member, valve, actuator, rotor))
        else:
            raise SceneError(
                f"actuator {name!r}: hydromj:{name} says {' '.join(words)!r}; expected "
                "'supply PRESET', 'cylinder CYLINDER_PRESET VALVE_PRESET' or "
                "'vane VANE_PRESET VALVE_PRESET'"
            )
    if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 and (supplies or branches):
        raise SceneError(
            'a hydraulic circuit needs MuJoCo to step activations by Euler (integrator "Euler", '
            '"implicit" or "implicitfast"): under "RK4" its callbacks would run four times a '
            "step"
        )
    if len(supplies) != 1:
        raise SceneError(
            f"a model with cylinders declares exactly one supply actuator, found {len(supplies)}"
        )
    if not 1 <= len(branches) <= MAX_BRANCHES:
        raise SceneError(
            f"a circuit feeds 1 to {MAX_BRANCHES} cylinders, the model has {len(branches)}"
        )
    ((supply_member, supply),) = supplies
    spec = CircuitSpec(supply_member, supply, tuple(branches))
    check_travel(model, spec)
    return spec


UNITS = {
    "cylinder": {
        "position": "m",
        "force": "N",
        "stiffness": "N/m",
        "mass": "kg",
        "word": "extension",
        "mounting": "retracted_length_m",
    },
    "vane": {
        "position": "rad",
        "force": "N·m",
        "stiffness": "N·m/rad",
        "mass": "kg·m^2",
        "word": "angle",
        "mounting": "mid_angle_rad",
    },
}
"""How each actuator kind speaks: its position's and force's units, and its mounting field."""


def extensions(model: mujoco.MjModel, data: mujoco.MjData, spec: CircuitSpec) -> np.ndarray:
    """Each actuator's position along its travel in ``data`` (its actuator length less the
    retracted: a cylinder's extension [m], a vane's angle from one end [rad])."""
    return np.array(
        [
            data.actuator_length[b.member.actuator_id]
            - b.actuator.branch_values()["retracted_length"]
            for b in spec.branches
        ]
    )


def check_travel(model: mujoco.MjModel, spec: CircuitSpec) -> None:
    """Every actuator starts within its travel, and a joint's range keeps both chambers'
    volumes positive."""
    model = unactuated(model)
    data = mujoco.MjData(model)
    start_pose(model, data)
    mujoco.mj_forward(model, data)
    for b, x in zip(spec.branches, extensions(model, data, spec), strict=True):
        v = b.actuator.branch_values()
        units = UNITS[b.actuator.kind]
        name, unit, kind = b.member.name, units["position"], b.actuator.kind
        if not 0.0 <= x <= v["stroke"]:
            raise SceneError(
                f"{kind} {name!r} starts at {units['word']} {x:.4g} {unit}, outside its travel "
                f"[0, {v['stroke']:g}] {unit}: set hydromj:{name}:{kind}:{units['mounting']} "
                "to where it is mounted"
            )
        i = b.member.actuator_id
        if model.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_JOINT:
            joint = int(model.actuator_trnid[i, 0])
            if model.jnt_limited[joint]:
                gear = model.actuator_gear[i, 0]
                ends = sorted(gear * model.jnt_range[joint] - v["retracted_length"])
                low = -v["cap_dead"] / v["cap_area"]
                high = v["stroke"] + v["rod_dead"] / v["rod_area"]
                sides = []
                if ends[0] <= low:
                    sides.append(
                        f"down to {ends[0]:.4g} {unit} (the cap side empties at {low:.4g})"
                    )
                if ends[1] >= high:
                    sides.append(f"up to {ends[1]:.4g} {unit} (the rod side empties at {high:.4g})")
                if sides:
                    raise SceneError(
                        f"{kind} {name!r}: its joint's range reaches {units['word']}s "
                        f"{' and '.join(sides)}, so a chamber's volume would not stay positive: "
                        "narrow the range or set the mounting"
                    )


def check_circuit_step(model: mujoco.MjModel, spec: CircuitSpec, timestep_s: float) -> None:
    """Refuse a step too long for an actuator at the model's initial pose: its stiffest mode
    (its oil column ``beta (A1^2/V1 + A2^2/V2)`` or its end stop) above :data:`STEP_LIMIT`,
    or its seal friction's damping above :data:`FRICTION_STEP_LIMIT`, against the mass (or
    inertia) MuJoCo moves with it (``1 / (J M^-1 J^T)`` along the actuator). A folded vane's
    oil column, stops and seals act on its rotor inside the block: MuJoCo steps its shaft
    alone (:func:`_check_shaft_step`)."""
    model = unactuated(model)
    data = mujoco.MjData(model)
    start_pose(model, data)
    mujoco.mj_forward(model, data)
    moment = np.zeros((model.nu, model.nv))
    mujoco.mju_sparse2dense(
        moment, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind
    )
    for b, x in zip(spec.branches, extensions(model, data, spec), strict=True):
        row = moment[b.member.actuator_id]
        solved = np.zeros((1, model.nv))
        mujoco.mj_solveM(model, data, solved, row[None, :])
        mass = 1.0 / float(row @ solved[0])
        units = UNITS[b.actuator.kind]
        if b.rotor is not None:
            _check_shaft_step(b, mass, timestep_s)
            continue
        v = b.actuator.branch_values()
        beta = spec.supply.bulk_modulus_pa
        v1 = v["cap_dead"] + v["cap_area"] * x
        v2 = v["rod_dead"] + v["rod_area"] * (v["stroke"] - x)
        damping = v["coulomb"] / v["friction_velocity"] + v["viscous"]
        if damping * timestep_s / mass >= FRICTION_STEP_LIMIT:
            raise SceneError(
                f"{b.actuator.kind} {b.member.name!r}: its seal friction ({damping:.3g} "
                f"{units['force']}·s/{units['position']} at rest, against {mass:.3g} "
                f"{units['mass']}) needs a step below {FRICTION_STEP_LIMIT * mass / damping:.3g} "
                f"s; the run's is {timestep_s:.3g} s (or raise its friction speed)"
            )
        for what, stiffness in (
            ("oil column", beta * (v["cap_area"] ** 2 / v1 + v["rod_area"] ** 2 / v2)),
            ("end stop", v["stop_stiffness"]),
        ):
            omega = math.sqrt(stiffness / mass)
            if omega * timestep_s >= STEP_LIMIT:
                raise SceneError(
                    f"{b.actuator.kind} {b.member.name!r}: its {what} ({stiffness:.3g} "
                    f"{units['stiffness']} against {mass:.3g} {units['mass']}, {omega:.4g} "
                    f"rad/s) needs a step below {STEP_LIMIT / omega:.3g} s; the run's is "
                    f"{timestep_s:.3g} s"
                )


def _check_shaft_step(branch, inertia: float, timestep_s: float) -> None:
    """A folded vane's shaft against the link MuJoCo turns with it (``inertia`` [kg·m^2]),
    as the folded elbow's (:func:`~hydromj.hydraulics.step_limits.shaft_step_problem`)."""
    rotor = branch.rotor
    problem = shaft_step_problem(
        rotor.shaft_stiffness_nm_rad, rotor.shaft_damping_nm_s_rad, inertia, timestep_s
    )
    if problem is not None:
        raise SceneError(f"vane {branch.member.name!r}: {problem}")
