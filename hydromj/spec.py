"""The run description: everything that makes one run, in one frozen, serialisable object.

The CLI (``--spec FILE``, ``--set GROUP.NAME=VALUE``), the Python API and study workers all
edit the same :class:`RunSpec`; :meth:`RunSpec.build` turns it into a ready
:class:`~hydromj.sim.Simulation`, deriving the controller's model from the spec's own plant,
once. TOML and JSON round-trip it exactly (floats are written as their shortest exact
``repr``), and :meth:`RunSpec.key` hashes its content the same way on every machine.

Groups (each a parameter dataclass, so unit, range and source come from ``param()``):

=============== ==========================================================================
``hydraulics``  the plant's :class:`~hydromj.params.HydraulicParams` (default: the scene's)
``impedance``   the impedance filter, eq. 19 (:class:`~hydromj.control.ImpedanceParams`)
``feedback``    eq. 23's gains and the current limit (:class:`~hydromj.control.FeedbackGains`)
``model``       changes to the controller's nominal reduced model (eqs. 9-10), by field
``pd``          the plain PD servo's gains (:class:`~hydromj.control.PDGains`)
``trajectory``  θ_d(t): ``kind`` (``cycloid`` | ``step`` | ``in_out`` | ``ramp`` | ``sine``)
``desired_torque`` τ_d(t) of eq. 19: ``kind`` (``constant`` | ``ramp``) and its parameters
``run``         duration, rates, MuJoCo step (default: the scene's), fast path
``environment`` the fields of the environment the scene was written from (changing one
                rebuilds it; None for a hand-made scene)
=============== ==========================================================================
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

from hydromj.control import (
    TORQUE_PROFILES,
    TRAJECTORIES,
    FeedbackGains,
    ImpedanceController,
    ImpedanceParams,
    PDGains,
    PDServo,
    ReducedModel,
)
from hydromj.control.base import Controller
from hydromj.control.impedance_controller import VARIANTS, check_variant
from hydromj.environments.base import Environment
from hydromj.errors import HydromjError, ParameterError, did_you_mean, unknown_choice
from hydromj.model.catalog import resolve_scene
from hydromj.model.mjcf import scene_digest
from hydromj.params import (
    HydraulicParams,
    check_value,
    field_names,
    is_flag,
    replace_checked,
)
from hydromj.sim.run_config import RunConfig
from hydromj.sim.scene import DEFAULT_SCENE, Scene, load_scene
from hydromj.text_formats import (
    field_comment,
    parse_json,
    parse_toml,
    read_description,
    toml_value,
)

CONTROLLERS = ("impedance", "pd")
"""The controller kinds: the paper's impedance controller, or the plain PD servo."""
PARAMETER_GROUPS: dict[str, type] = {
    "hydraulics": HydraulicParams,
    "impedance": ImpedanceParams,
    "feedback": FeedbackGains,
    "model": ReducedModel,
    "pd": PDGains,
    "run": RunConfig,
}
"""The groups held as a whole parameter set (``model`` as changes to the nominal one)."""
GROUP_ORDER = (
    "trajectory",
    "desired_torque",
    "hydraulics",
    "impedance",
    "feedback",
    "model",
    "pd",
    "run",
)
KINDED: dict[str, dict[str, type]] = {
    "trajectory": TRAJECTORIES,
    "desired_torque": TORQUE_PROFILES,
}
"""The groups that are one of several kinds, each with its own fields."""
DEFAULT_KINDS = {"trajectory": "cycloid", "desired_torque": "constant"}
ENVIRONMENT = "environment"
CONTROLLER_GROUPS = ("impedance", "feedback", "pd", "model")
"""The controller's groups, also spelled ``controller.GROUP.FIELD`` (every machine's form)."""
SUPPLY_FIELDS = ("supply_pressure_pa", "return_pressure_pa")
"""The elbow's ideal supply, also spelled ``supply.FIELD`` (a circuit's form)."""
TOP_LEVEL = ("scene", "controller", "variant")
FORMAT_VERSION = 1
"""Written into every TOML/JSON file; a file of another version is refused."""

Changes = tuple[tuple[str, float], ...]


def _kind(group: str, value: Any) -> str:
    for kind, cls in KINDED[group].items():
        if type(value) is cls:
            return kind
    raise ParameterError(
        f"{group} {value!r} is not one of the kinds {', '.join(sorted(KINDED[group]))}"
    )


def _new_kind(group: str, kind: Any) -> Any:
    if kind not in KINDED[group]:
        raise ParameterError(unknown_choice(f"{group}.kind", kind, KINDED[group]))
    return KINDED[group][kind]()


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run, completely: scene, controller kind, and every parameter group.

    ``hydraulics`` None takes the scene's (its preset and ``<numeric>`` overrides), and
    ``run`` None a :class:`~hydromj.sim.RunConfig` at the scene's timestep; both are filled
    in on creation, so a spec, once made, no longer depends on what the scene file says of
    them. ``model`` holds changes to the controller's nominal reduced model (which
    :meth:`build` derives from this spec's plant); ``environment`` the fields of the
    environment the scene was written from (None: the scene's own MJCF, nothing settable),
    filled in from the scene like the hydraulics.
    """

    scene: str = DEFAULT_SCENE
    controller: str = "impedance"
    variant: str = "paper"  # the impedance controller's: paper | robust (controller.variant)
    trajectory: Any = dataclasses.field(default_factory=lambda: _new_kind("trajectory", "cycloid"))
    desired_torque: Any = dataclasses.field(
        default_factory=lambda: _new_kind("desired_torque", "constant")
    )
    hydraulics: HydraulicParams | None = None
    impedance: ImpedanceParams = dataclasses.field(default_factory=ImpedanceParams)
    feedback: FeedbackGains = dataclasses.field(default_factory=FeedbackGains)
    model: Changes = ()
    pd: PDGains = dataclasses.field(default_factory=PDGains)
    run: RunConfig | None = None
    environment: Any = None

    def __post_init__(self) -> None:
        # Normalise and fill in (the dataclass is frozen: set through object.__setattr__).
        scene = str(self.scene) if isinstance(self.scene, Path) else self.scene
        if not isinstance(scene, str) or not scene:
            raise ParameterError(f"scene must be a built-in name or an MJCF path, got {scene!r}")
        object.__setattr__(self, "scene", scene)
        if self.controller not in CONTROLLERS:
            raise ParameterError(unknown_choice("controller", self.controller, CONTROLLERS))
        check_variant(self.variant)
        for group in KINDED:
            _kind(group, getattr(self, group))
        for group, cls in PARAMETER_GROUPS.items():
            value = getattr(self, group)
            if group == "model" or (value is None and group in ("hydraulics", "run")):
                continue
            if not isinstance(value, cls):
                raise ParameterError(f"{group} must be a {cls.__name__}, got {value!r}")
        object.__setattr__(self, "model", _changes(ReducedModel, "model", self.model))
        if self.environment is not None and not isinstance(self.environment, Environment):
            raise ParameterError(f"environment must be an Environment, got {self.environment!r}")
        if self.hydraulics is None or self.run is None:
            loaded = load_scene(scene)
            if self.environment is None:
                object.__setattr__(self, "environment", loaded.environment)
            if self.hydraulics is None:
                object.__setattr__(self, "hydraulics", loaded.actuator.params)
            run = self.run or RunConfig()
            if run.timestep_s is None and loaded.timestep_declared:
                run = run.for_timestep(loaded.model.opt.timestep)
            object.__setattr__(self, "run", run)

    # Editing -----------------------------------------------------------------------------
    def with_changes(self, changes: Mapping[str, Any]) -> RunSpec:
        """A new spec with ``changes`` applied, ``--set``'s semantics: keys ``GROUP.NAME``
        or a bare ``NAME`` unique among the groups, numbers (or their text) as values;
        ``controller``, ``trajectory.kind`` and ``desired_torque.kind`` take a kind's name
        (a new kind starts from its defaults). Every value is validated; the message names
        the key."""
        spec = self
        grouped: dict[str, dict[str, Any]] = {}
        for given, value in changes.items():
            key = self.canonical_key(given)
            if key == "controller":
                spec = dataclasses.replace(spec, controller=str(value))
            elif key in ("controller.variant", "variant"):
                spec = dataclasses.replace(spec, variant=str(value))
            elif key.endswith(".kind") and key[: -len(".kind")] in KINDED:
                group = key[: -len(".kind")]
                spec = dataclasses.replace(spec, **{group: _new_kind(group, value)})
            elif key == "scene":
                raise ParameterError(
                    "scene: not a parameter; make a new RunSpec(scene=...) (the scene's "
                    "hydraulics and timestep are then taken afresh)"
                )
            else:
                group, name = spec._locate(key)
                grouped.setdefault(group, {})[name] = (key, value)
        for group, items in grouped.items():
            spec = spec._apply(group, items)
        return spec

    def canonical_key(self, key: str) -> str:
        """A ``--set`` key in the grammar every machine shares, as this spec stores it:
        ``controller.GROUP.FIELD`` is ``GROUP.FIELD`` (the controller's groups: impedance,
        feedback, pd, model); ``hydraulics.NAME.FIELD``, ``NAME`` the scene's one hydraulic
        actuator, is ``hydraulics.FIELD``; ``supply.supply_pressure_pa`` and
        ``supply.return_pressure_pa`` are the jet-pipe valve's (``hydraulics.``), its supply
        ideal. Any other key is returned as given."""
        parts = key.split(".")
        if parts[0] == "controller" and len(parts) == 3 and parts[1] in CONTROLLER_GROUPS:
            return f"{parts[1]}.{parts[2]}"
        if parts[0] == "supply" and len(parts) == 2:
            if parts[1] in SUPPLY_FIELDS:
                return f"hydraulics.{parts[1]}"
            raise ParameterError(
                f"{key}: the elbow's jet-pipe valve draws from an ideal supply, set by "
                f"supply.{' and supply.'.join(SUPPLY_FIELDS)} (a pumped supply for it is a "
                "circuit scene's: hydromj scenes)"
            )
        if parts[0] == "hydraulics" and len(parts) == 3:
            path = resolve_scene(self.scene)
            name = _actuator_name(str(path), scene_digest(path))
            if parts[1] != name:
                raise ParameterError(
                    f"{key}: scene {self.scene!r} has one hydraulic actuator, {name!r} "
                    f"(hydraulics.{name}.FIELD, or hydraulics.FIELD)"
                )
            return f"hydraulics.{parts[2]}"
        return key

    def kind_of(self, group: str) -> str:
        """The kind of a kinded group (``trajectory``, ``desired_torque``)."""
        return _kind(group, getattr(self, group))

    def value(self, key: str) -> Any:
        """The present value of a ``--set`` key (``GROUP.NAME`` or a unique ``NAME``,
        ``controller``, ``controller.variant``, ``GROUP.kind``); a ``model`` field is the
        nominal model's (after this spec's changes)."""
        key = self.canonical_key(key)
        if key == "controller":
            return self.controller
        if key in ("controller.variant", "variant"):
            return self.variant
        if key.endswith(".kind") and key[: -len(".kind")] in KINDED:
            group = key[: -len(".kind")]
            return _kind(group, getattr(self, group))
        group, name = self._locate(key)
        owner = self.nominal_model() if group == "model" else getattr(self, group)
        if owner is None or name not in field_names(type(owner)):
            raise ParameterError(f"{key}: not a parameter of this spec")
        return getattr(owner, name)

    def _groups(self) -> dict[str, type | None]:
        """Every group by name with its parameter class (None: nothing settable)."""
        environment = type(self.environment) if self.environment is not None else None
        kinded = {group: type(getattr(self, group)) for group in KINDED}
        return {**PARAMETER_GROUPS, **kinded, ENVIRONMENT: environment}

    def _locate(self, key: str) -> tuple[str, str]:
        groups = self._groups()
        group, dot, name = key.rpartition(".")
        if dot:
            if group not in groups:
                raise ParameterError(
                    f"{key}: unknown group {group!r}; {did_you_mean(group, groups)}"
                    f"known: {', '.join(groups)}"
                )
            return group, name
        owners = [g for g, cls in groups.items() if cls is not None and key in field_names(cls)]
        if len(owners) > 1:
            spelled = " or ".join(f"{g}.{key}" for g in owners)
            raise ParameterError(f"{key}: ambiguous parameter; say {spelled}")
        if not owners:
            every = [f"{g}.{f}" for g, cls in groups.items() if cls for f in field_names(cls)]
            close = difflib.get_close_matches(key, [*every, *(e.split(".")[1] for e in every)])
            hint = f"did you mean {', '.join(close)}? " if close else ""
            raise ParameterError(
                f"{key}: unknown parameter; {hint}groups: {', '.join(groups)} "
                "(`hydromj params` lists every name)"
            )
        return owners[0], key

    def _apply(self, group: str, items: dict[str, tuple[str, Any]]) -> RunSpec:
        cls = self._groups()[group]
        if cls is None:
            key = next(iter(items.values()))[0]
            raise ParameterError(
                f"{key}: scene {self.scene!r} has no settable environment (it was not written "
                "from one: no hydromj:environment kind)"
            )
        values = {name: parse_value(cls, name, key, value) for name, (key, value) in items.items()}
        if group == "model":
            merged = dict(self.model)
            merged.update(values)
            return dataclasses.replace(self, model=tuple(sorted(merged.items())))
        current = getattr(self, group)
        try:
            return dataclasses.replace(self, **{group: replace_checked(current, values)})
        except ParameterError as exc:
            keys = ", ".join(key for key, _ in items.values())
            raise ParameterError(f"{keys}: {exc}") from None

    # Building ----------------------------------------------------------------------------
    def load_scene(self) -> Scene:
        """The spec's scene, compiled and checked."""
        return load_scene(self.scene)

    def parameter_lines(self) -> list[str]:
        """``hydromj params``: every parameter of this run, its value, unit, allowed range and
        source, and the mechanics read from the compiled scene (headers start with ``#``)."""
        from hydromj.params_table import parameter_table

        return parameter_table(self)

    def nominal_model(self, scene: Scene | None = None) -> ReducedModel:
        """The impedance controller's reduced model: the nominal one of this spec's plant
        (:func:`hydromj.sim.mechanics.nominal_reduced_model`), then ``model``'s changes.
        A plant the nominal model cannot be derived from is named by its hydraulics."""
        from hydromj.sim.mechanics import nominal_reduced_model

        scene = scene or self.load_scene()
        try:
            nominal = nominal_reduced_model(scene, self.hydraulics)
        except (HydromjError, ArithmeticError, ValueError) as exc:
            changed = self.changed_hydraulics(scene)
            which = ", ".join(f"hydraulics.{n}={v:g}" for n, v in changed.items()) or "the scene's"
            raise ParameterError(
                f"{which}: the controller's nominal model (eqs. 9-10) cannot be derived from "
                f"this plant: {exc}"
            ) from None
        return replace_checked(nominal, dict(self.model))  # each change checked already

    def changed_hydraulics(self, scene: Scene | None = None) -> dict[str, float]:
        """The hydraulic fields that differ from the scene's own."""
        own = (scene or self.load_scene()).actuator.params
        return {
            f.name: getattr(self.hydraulics, f.name)
            for f in dataclasses.fields(HydraulicParams)
            if getattr(self.hydraulics, f.name) != getattr(own, f.name)
        }

    def make_controller(
        self, scene: Scene | None = None, model: ReducedModel | None = None
    ) -> Controller:
        """The controller this spec runs, its model derived from this spec's plant (or
        ``model``, already derived)."""
        if self.controller == "pd":
            return PDServo(self.trajectory, self.pd)
        model = model or self.nominal_model(scene)
        return ImpedanceController(
            self.trajectory,
            model,
            self.impedance,
            self.feedback,
            self.desired_torque,
            self.variant,
        )

    def ticks_compiled(self) -> bool:
        """Whether this run takes the compiled tick loop, read without building it: the fast
        path and the compiled loop on, no environment with a Python driver, no Python MuJoCo
        callback (:func:`hydromj.sim.compiled_loop.refusal` decides for a built simulation;
        this agrees with it for every built-in kind)."""
        from hydromj.bridge.hub import python_callbacks
        from hydromj.environments.base import Environment

        env = self.environment
        driven = env is not None and type(env).driver is not Environment.driver
        return (
            self.run.fast_path and self.run.compiled_loop and not driven and not python_callbacks()
        )

    def build(self):
        """A ready :class:`~hydromj.sim.Simulation` of this run (its scene compiled once)."""
        from hydromj.sim.simulation import Simulation

        scene = self.load_scene()
        if self.environment is not None and self.environment != scene.environment:
            from hydromj.sim.scene import rebuilt_scene

            scene = rebuilt_scene(scene, self.environment)
        controller = self.make_controller(scene)
        return Simulation(scene, controller, self.run, self.hydraulics, self.to_dict())

    # Serialising -------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Plain data (str, float, bool, nested dicts): JSON and TOML are written from it."""
        assert self.hydraulics is not None and self.run is not None  # filled in on creation
        kinded = {
            group: {
                "kind": _kind(group, getattr(self, group)),
                **dataclasses.asdict(getattr(self, group)),
            }
            for group in KINDED
        }
        return {
            "format": FORMAT_VERSION,
            "scene": self.scene,
            "controller": self.controller,
            "variant": self.variant,
            **kinded,
            "hydraulics": dataclasses.asdict(self.hydraulics),
            "impedance": dataclasses.asdict(self.impedance),
            "feedback": dataclasses.asdict(self.feedback),
            "model": dict(self.model),
            "pd": dataclasses.asdict(self.pd),
            "run": {k: v for k, v in dataclasses.asdict(self.run).items() if v is not None},
            ENVIRONMENT: {}
            if self.environment is None
            else {"kind": self.environment.kind, **self.environment.fields()},
        }

    @classmethod
    def of_scene(cls, scene: str) -> RunSpec:
        """The run of ``scene`` as it stands, before any change."""
        return cls(scene=scene)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], base_dir: Path | None = None) -> RunSpec:
        """The spec of :meth:`to_dict`'s data, or of a partial one: a group may list only
        some fields (the rest: the scene's hydraulics and timestep, the defaults
        otherwise). A relative scene path is taken from ``base_dir`` when it is there."""
        data = dict(data)
        version = data.pop("format", FORMAT_VERSION)
        if version != FORMAT_VERSION:
            raise ParameterError(
                f"format = {version!r}: this hydromj reads format {FORMAT_VERSION}"
            )
        known = (*TOP_LEVEL, *GROUP_ORDER, ENVIRONMENT)
        unknown = [k for k in data if k not in known]
        if unknown:
            raise ParameterError(
                f"unknown key(s) {', '.join(unknown)}; {did_you_mean(unknown[0], known)}"
                f"known: {', '.join(known)}"
            )
        for group in (*GROUP_ORDER, ENVIRONMENT):
            if not isinstance(data.get(group, {}), Mapping):
                raise ParameterError(f"[{group}] must be a table of NAME = VALUE")
        scene = data.get("scene", DEFAULT_SCENE)
        if base_dir is not None and isinstance(scene, str):
            scene = _relative_scene(scene, base_dir)
        kinded = {group: dict(data.get(group, {})) for group in KINDED}
        spec = cls(
            scene=scene,
            controller=data.get("controller", "impedance"),
            variant=data.get("variant", "paper"),
            **{
                group: _new_kind(group, table.pop("kind", DEFAULT_KINDS[group]))
                for group, table in kinded.items()
            },
        )
        changes = {f"{g}.{k}": v for g, table in kinded.items() for k, v in table.items()}
        environment = dict(data.get(ENVIRONMENT, {}))
        kind = environment.pop("kind", None)
        if kind is not None and (spec.environment is None or kind != spec.environment.kind):
            has = spec.environment.kind if spec.environment is not None else "no settable one"
            raise ParameterError(f"environment.kind = {kind!r}, but scene {spec.scene!r} has {has}")
        for group in GROUP_ORDER:
            if group in KINDED:
                continue
            changes.update({f"{group}.{k}": v for k, v in data.get(group, {}).items()})
        changes.update({f"{ENVIRONMENT}.{k}": v for k, v in environment.items()})
        return spec.with_changes(changes)

    def to_json(self) -> str:
        """JSON of :meth:`to_dict` (floats exact), indented."""
        return json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n"

    @classmethod
    def from_json(cls, text: str, base_dir: Path | None = None) -> RunSpec:
        """The spec :meth:`to_json` wrote."""
        return cls.from_dict(parse_json(text), base_dir)

    def to_toml(self) -> str:
        """TOML of :meth:`to_dict`: one table per group, each value commented with its unit,
        allowed range and source."""
        data = self.to_dict()
        lines = [
            "# hydromj run description: `hydromj run --spec THIS_FILE` runs it. SI units.",
            "# Any group may list only some of its fields; the rest take their defaults.",
            f"format = {FORMAT_VERSION}",
            f"scene = {toml_value(data['scene'])}",
            f"controller = {toml_value(data['controller'])}  # {' | '.join(CONTROLLERS)}",
            f"variant = {toml_value(data['variant'])}  # {' | '.join(VARIANTS)}: the impedance "
            "controller's feed-forward along θ_I (the paper) or θ_I^free (contact-robust)",
        ]
        groups = self._groups()
        for group in (*GROUP_ORDER, ENVIRONMENT):
            lines += ["", f"[{group}]"]
            if group == "model":
                lines.append(
                    "# changes to the controller's nominal reduced model, derived from the "
                    "plant (`hydromj params` lists it)"
                )
            if group == ENVIRONMENT:
                lines.append(
                    "# the scene's environment (its kind is the scene's); changing a field "
                    "rebuilds it"
                    if self.environment is not None
                    else "# this scene's environment is its own MJCF: nothing settable here"
                )
            for name, value in data[group].items():
                comment = field_comment(groups[group], name)
                if name == "kind" and group in KINDED:
                    comment = f"  # {' | '.join(KINDED[group])}"
                lines.append(f"{name} = {toml_value(value)}{comment}")
        return "\n".join(lines) + "\n"

    @classmethod
    def from_toml(cls, path: Path | str) -> RunSpec:
        """The spec in a TOML (or, by its ``.json`` suffix, JSON) file."""
        path = Path(path)
        text = read_description(path)
        try:
            if path.suffix == ".json":
                return cls.from_json(text, path.parent)
            return cls.from_dict(parse_toml(text), path.parent)
        except ParameterError as exc:
            raise ParameterError(f"{path.name}: {exc}") from None

    RUN_WORDS: ClassVar[str] = "an elbow's run"
    """What it describes, in a refusal's words."""
    FLAG_KEYS: ClassVar[dict[str, str | None]] = {
        "controller": "controller",
        "trajectory": "trajectory.kind",
        "pin_model": None,
    }
    """The command line's own flags it takes (``--controller``, ``--trajectory``,
    ``--pin-model``), each the key it sets (None: a sweep's, no key)."""
    DESIGN_RULE: ClassVar[str] = "contact"
    """What ``hydromj design`` judges of it: eq. 18's contact over a K_e range, then the
    whole loop at the scene's contact (:func:`hydromj.design.report.design_report`)."""

    @classmethod
    def kind_name(cls) -> None:
        """The ``kind`` its descriptions carry: none (the elbow's, the first; a circuit's
        and an arm's carry theirs, :meth:`MachineSpec.kind_name
        <hydromj.machine_spec.MachineSpec.kind_name>`)."""
        return None

    def key(self) -> str:
        """A stable hash of the content (hex, 20 digits): equal specs of equal scenes give
        equal keys in every process and on every machine. It covers the spec and the content
        of the scene file and of everything it includes (:func:`~hydromj.model.mjcf.
        scene_digest`): edit the model or the scene, and the key changes."""
        canonical = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        scene = scene_digest(resolve_scene(self.scene))
        return hashlib.sha256(f"{canonical}\n{scene}".encode()).hexdigest()[:20]


@functools.lru_cache(maxsize=64)
def _actuator_name(path: str, digest: str) -> str:
    """The hydraulic actuator's name of the scene at ``path`` (content ``digest``: an edit
    of any of its files is another entry), compiled once."""
    return load_scene(path).actuator.name


def parse_value(cls: type, name: str, key: str, value: Any) -> Any:
    """One ``--set`` value for field ``name`` of ``cls``: a bool for a flag, else a number
    (text is parsed); unknown names and bad values name ``key``."""
    if name not in field_names(cls):
        raise ParameterError(
            f"{key}: unknown parameter {name!r} for {cls.__name__}; "
            f"{did_you_mean(name, field_names(cls))}known: {', '.join(field_names(cls))}"
        )
    if is_flag(cls, name):
        text = str(value).strip().lower()
        if isinstance(value, bool):
            return value
        if text in ("true", "1", "1.0", "yes"):
            return True
        if text in ("false", "0", "0.0", "no"):
            return False
        raise ParameterError(f"{key}: {value!r} is not true or false")
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ParameterError(f"{key}: {value!r} is not a number") from None
    if isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    try:
        return check_value(cls, name, value)
    except ParameterError as exc:
        raise ParameterError(f"{key}: {exc}") from None


def _changes(cls: type, group: str, changes: Any) -> Changes:
    """``(name, value)`` pairs, sorted, each checked against ``cls``'s field."""
    items = changes.items() if isinstance(changes, Mapping) else changes
    try:
        checked = {str(n): parse_value(cls, str(n), f"{group}.{n}", v) for n, v in items}
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError(f"{group} must be pairs of NAME, VALUE, got {changes!r}") from None
    return tuple(sorted(checked.items()))


def _relative_scene(scene: str, base_dir: Path) -> str:
    """A relative scene path read from the spec file's folder when the file is there (a
    built-in name and an absolute path stay as they are)."""
    path = Path(scene)
    if path.suffix == "" or path.is_absolute() or not (base_dir / path).is_file():
        return scene
    return str(base_dir / path)
