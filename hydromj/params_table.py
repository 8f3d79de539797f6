"""The parameter table of a run (``hydromj params``): every group of a
:class:`~hydromj.RunSpec` with value, unit, allowed range and source, the mechanics read
from the compiled scene, the controller's nominal model and a few derived quantities."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

from hydromj.hydraulics.steady_state import no_load_flow_m3_s
from hydromj.params import describe, field_info
from hydromj.presets import circuit_preset
from hydromj.sim.mechanics import link_mechanics

if TYPE_CHECKING:
    from hydromj.spec import RunSpec


def _rows(
    obj: Any, preset: Any = None, preset_name: str = ""
) -> list[tuple[str, Any, str, str, str]]:
    """The table's rows of a parameter set. A value the field's default holds shows that
    default's source; one a preset (``preset``, called ``preset_name``) sets shows the
    preset; any other, that the scene or ``--set`` set it. (The arm's valve showed 1256.6
    rad/s beside "estimate: 40 Hz", the default's source, where its preset says 200 Hz.)"""
    defaults = {f.name: f.default for f in dataclasses.fields(obj)}
    rows = []
    for name, value, info in describe(obj):
        default = defaults.get(name, dataclasses.MISSING)
        if default is dataclasses.MISSING or _same(value, default):
            source = info.source
        elif preset is not None and _same(value, getattr(preset, name)):
            source = f"preset {preset_name!r} (hydromj.presets); default {_text(default)}: "
            source += info.source
        else:
            source = f"set by the scene or --set; default {_text(default)}: {info.source}"
        rows.append((name, value, info.unit, info.allowed, source))
    return rows


def _same(a: Any, b: Any) -> bool:
    return a == b or (isinstance(a, float) and isinstance(b, float) and a != a and b != b)


def _text(value: Any) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def _line(name: str, value: Any, unit: str, allowed: str, source: str) -> str:
    if isinstance(value, bool):
        text = str(value).lower()
    elif value is None:
        text = "none"
    else:
        text = value if isinstance(value, str) else f"{value:.6g}"
    return f"{name:32s} {text:<12s} {unit:12s} {allowed:20s} {source}"


def _machine_run_rows(spec, scene_timestep_s: float) -> list[str]:
    """A circuit's or an arm's run settings (the ones its description takes: ``run.*``),
    each with its unit, range and meaning (:class:`~hydromj.sim.run_config.RunConfig`'s)."""
    from hydromj.sim.run_config import RunConfig

    info = field_info(RunConfig)
    fast = "the compiled tick loop; false: the Python loop, the same rows"
    rows = [
        ("duration_s", spec.duration_s, "simulated time of the run"),
        ("control_rate_hz", spec.control_rate_hz, "the controller's fixed rate, ZOH"),
        (
            "timestep_s",
            spec.timestep_s if spec.timestep_s is not None else scene_timestep_s,
            "MuJoCo step" + ("" if spec.timestep_s is not None else ": the scene's own"),
        ),
        ("fast_path", spec.fast_path, fast),
    ]
    lines = ["# run (--set run.*)"]
    for name, value, meaning in rows:
        lines.append(_line(name, value, info[name].unit, info[name].allowed, meaning))
    return lines


def parameter_table(spec: RunSpec) -> list[str]:
    """The lines of the table, section headers starting with ``#``."""
    scene = spec.load_scene()
    hp = spec.hydraulics
    assert hp is not None
    mech = link_mechanics(scene)
    header = _line("name", "value", "unit", "allowed", "source")
    lines = [f"# {scene.name}: {spec.controller} controller, actuator {scene.actuator.name!r}"]
    lines.append(header.rstrip())
    kind = spec.kind_of("trajectory")
    torque = type(spec.desired_torque).__name__
    name = scene.actuator.name
    sections: list[tuple[str, Any]] = [
        (f"hydraulics: the plant (--set hydraulics.* or hydraulics.{name}.*)", hp),
        ("impedance: eq. 19 (--set impedance.* or controller.impedance.*)", spec.impedance),
        (
            "feedback: eq. 23 and the current limit (--set feedback.* or controller.feedback.*)",
            spec.feedback,
        ),
        ("pd: the plain PD servo (--set pd.* or controller.pd.*)", spec.pd),
        (f"trajectory: {kind} (--set trajectory.*)", spec.trajectory),
        (
            f"desired_torque: {torque}, tau_d of eq. 19 (--set desired_torque.*)",
            spec.desired_torque,
        ),
        ("run (--set run.*)", spec.run),
    ]
    if spec.environment is not None:
        env = spec.environment
        sections.append((f"environment: {env.kind} (--set environment.*)", env))
    rotor = scene.actuator.rotor
    if rotor is not None:
        where = f"hydromj:{scene.actuator.name}:rotor:*"
        title = f"rotor: the vane rotor and shaft in the actuator's block (the MJCF's {where})"
        sections.insert(1, (title, rotor))
    for title, obj in sections:
        lines.append(f"# {title}")
        lines += [_line(*row) for row in _rows(obj) if row[1] is not None]
    lines.append("# mechanics, read from the compiled MJCF (edit the scene to change them)")
    lines += [_line(name, value, unit, "", source) for name, value, unit, _, source in _rows(mech)]
    changed = ", ".join(name for name, _ in spec.model) or "none"
    lines.append(
        f"# model: the impedance controller's reduced model, eqs. 9-10, derived from the plant "
        f"(--set model.*; changed: {changed})"
    )
    lines += [_line(*row) for row in _rows(spec.nominal_model(scene))]
    q = no_load_flow_m3_s(hp, hp.rated_current_a)
    lines.append("# derived")
    derived = [
        ("stall_torque_nm", hp.stall_torque_nm, "N·m", "", "D_v (P_S - P_R)"),
        ("no_load_flow_at_rated_m3_s", q, "m^3/s", "", f"{q * 6e4:.2f} L/min"),
        ("no_load_speed_at_rated_rad_s", q / hp.displacement_m3_per_rad, "rad/s", "", "Q / D_v"),
        (
            "hydraulic_frequency_rad_s",
            hp.hydraulic_natural_frequency_rad_s(mech.link_inertia_kg_m2),
            "rad/s",
            "",
            "sqrt(4 beta D_v^2 / (V_t J)), rigid shaft",
        ),
        (
            "valve_bandwidth_hz",
            hp.valve_natural_frequency_rad_s / (2 * math.pi),
            "Hz",
            "",
            "tip natural frequency",
        ),
    ]
    lines += [_line(*row) for row in derived]
    return lines


def circuit_parameter_table(spec) -> list[str]:
    """The table of a circuit scene's run (a :class:`~hydromj.machine_spec.MachineSpec`):
    the supply, each actuator's cylinder or vane and its valve, the servo, with what
    ``--set`` names."""
    from hydromj.sim.circuit_scene import UNITS

    scene = spec.circuit_scene()
    circuit = scene.circuit
    count = len(circuit.branches)
    lines = [f"# {scene.name}: hydraulic circuit, {count} actuators on one supply"]
    lines.append(_line("name", "value", "unit", "allowed", "source").rstrip())
    presets = _preset_names(scene.model, circuit)
    sections: list[tuple[str, Any]] = [
        (f"supply: actuator {circuit.supply_member.name!r} (--set supply.*)", circuit.supply)
    ]
    for b in circuit.branches:
        name, kind = b.member.name, b.actuator.kind
        sections.append((f"{name}: {kind} (--set hydraulics.{name}.{kind}.*)", b.actuator))
        sections.append((f"{name}: valve (--set hydraulics.{name}.valve.*)", b.valve))
        if b.rotor is not None:
            sections.append(
                (f"{name}: folded rotor and shaft (--set hydraulics.{name}.rotor.*)", b.rotor)
            )
    arm = getattr(spec, "loop_gains", None) is not None  # an ArmSpec: its controller's sets
    if arm:
        space = spec.value("controller.space")
        sections += [
            (
                f"controller: the {spec.variant} variant in {space} space, the wrench from "
                f"the {spec.force_source} (--set controller.space=joint|task, "
                "controller.variant=paper|robust, controller.force_source=sensor|pressures; "
                "controller=servos: position servos instead)",
                None,
            ),
            ("joint impedance, per joint (--set controller.joint.*)", spec.joint_impedance),
            ("task impedance, per axis (--set controller.task.*)", spec.task_impedance),
            ("feedback, loop gains per joint (--set controller.feedback.*)", spec.loop_gains),
            ("inverse kinematics (--set controller.kinematics.*)", spec.kinematics),
            ("nominal model against the plant (--set nominal.*)", spec.nominal),
            ("payload, in the plant only (--set payload.*)", spec.payload),
            ("surface's contact (--set surface.*)", spec.surface_params()),
        ]
    else:
        sections.append(
            (
                "servo: each actuator's position loop (--set servo.* or controller.servo.*)",
                spec.servo,
            )
        )
        for name, setup in spec.impedance:
            sections += [
                (
                    f"{name}: the paper's impedance controller, the {setup.variant} variant "
                    f"(--set impedance.{name}.variant=paper|robust)",
                    None,
                ),
                (f"{name}: trajectory (--set impedance.{name}.trajectory.*)", setup.trajectory),
                (
                    f"{name}: desired contact torque (--set impedance.{name}.desired_torque.*)",
                    setup.contact_torque,
                ),
                (
                    f"{name}: impedance, eq. 19 (--set impedance.{name}.impedance.*)",
                    setup.impedance,
                ),
                (f"{name}: feedback, eq. 23 (--set impedance.{name}.feedback.*)", setup.gains),
            ]
    for title, obj in sections:
        lines.append(f"# {title}")
        if obj is not None:
            preset_name = presets.get(id(obj), "")
            preset = circuit_preset(type(obj), preset_name) if preset_name else None
            lines += [_line(*row) for row in _rows(obj, preset, preset_name)]
    lines += _machine_run_rows(spec, scene.model.opt.timestep)
    lines.append("# derived")
    s = circuit.supply
    for b in circuit.branches:
        v = b.actuator.branch_values()
        units = UNITS[b.actuator.kind]
        stall = v["cap_area"] * (s.supply_pressure_pa - s.return_pressure_pa)
        lines.append(
            _line(f"{b.member.name}.push_at_supply", stall, units["force"], "", "A1 (P_S - P_R)")
        )
        if b.valve.kind == "jet_pipe":
            from hydromj.hydraulics.steady_state import valve_flow_gain

            elbow = b.valve.hydraulic_params(s)
            drop = s.supply_pressure_pa - s.return_pressure_pa
            flow = valve_flow_gain(elbow) * b.valve.rated_current_a * math.sqrt(drop)
            source = "K i_r sqrt(P_S - P_R) / A1: the jet pipe's fitted no-load flow"
        else:
            flow, source = b.valve.rated_flow_m3_s, "Q_rated / A1"
        lines.append(
            _line(
                f"{b.member.name}.rated_speed",
                flow / v["cap_area"],
                f"{units['position']}/s",
                "",
                source,
            )
        )
    return lines


def _preset_names(model, circuit) -> dict[int, str]:
    """The preset each of a circuit's parameter sets starts from, by the set's ``id``: what
    the scene's ``<text name="hydromj:NAME" data="KIND PRESET [VALVE_PRESET]">`` names."""
    from hydromj.model.mjcf import custom_text

    def words(name: str) -> list[str]:
        return (custom_text(model, f"hydromj:{name}") or "").split()

    found = {}
    supply = words(circuit.supply_member.name)
    if len(supply) == 2:
        found[id(circuit.supply)] = supply[1]
    for b in circuit.branches:
        declared = words(b.member.name)
        if len(declared) == 3:
            found[id(b.actuator)], found[id(b.valve)] = declared[1], declared[2]
    return found
