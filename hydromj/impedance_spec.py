"""The paper's impedance controller on a machine's vanes, as a run description holds it:
``impedance.NAME.GROUP.FIELD`` per vane ``NAME`` (:class:`~hydromj.sim.machine_control.
JointImpedance`), any key naming a vane putting the controller on it:

- ``impedance.NAME.variant``: ``paper`` or ``robust``;
- ``impedance.NAME.trajectory.kind`` and ``.FIELD``: the desired hinge angle over time, the
  elbow's kinds (:data:`~hydromj.control.trajectories.TRAJECTORIES`);
- ``impedance.NAME.desired_torque.kind`` and ``.FIELD`` (:data:`~hydromj.control.
  trajectories.TORQUE_PROFILES`);
- ``impedance.NAME.impedance.FIELD`` (eq. 19, :class:`~hydromj.control.impedance_filter.
  ImpedanceParams`) and ``impedance.NAME.feedback.FIELD`` (eq. 23, :class:`~hydromj.control.
  feedback.FeedbackGains`).

A kind given anew starts its group from that kind's defaults, as the elbow's
:class:`~hydromj.spec.RunSpec` does; every value is checked where it lands, by name."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from hydromj.control.feedback import FeedbackGains
from hydromj.control.impedance_controller import VARIANTS, check_variant
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.control.trajectories import TORQUE_PROFILES, TRAJECTORIES
from hydromj.errors import ParameterError, unknown_choice
from hydromj.params import field_names, replace_checked
from hydromj.sim.machine_control import JointImpedance
from hydromj.text_formats import field_comment

KINDED: dict[str, tuple[str, dict[str, type]]] = {
    "trajectory": ("trajectory", TRAJECTORIES),
    "desired_torque": ("contact_torque", TORQUE_PROFILES),
}
"""The groups of one of several kinds: the :class:`JointImpedance` field and the kinds."""
PLAIN: dict[str, tuple[str, type]] = {
    "impedance": ("impedance", ImpedanceParams),
    "feedback": ("gains", FeedbackGains),
}
"""The groups of one parameter class: the :class:`JointImpedance` field and the class."""
KEYS = (
    "impedance.NAME.variant, impedance.NAME.trajectory.kind|FIELD, "
    "impedance.NAME.desired_torque.kind|FIELD, impedance.NAME.impedance.FIELD, "
    "impedance.NAME.feedback.FIELD"
)

Setups = tuple[tuple[str, JointImpedance], ...]


def _kind_name(group: str, value: Any) -> str:
    _, kinds = KINDED[group]
    return next(name for name, cls in kinds.items() if type(value) is cls)


def changed(setups: Setups, key: str, text: str, number) -> Setups:
    """``setups`` with the change ``key`` (``impedance.NAME.…``) = ``text``; ``number``
    parses a number naming the key."""
    _, name, *rest = key.split(".")
    if not name or not rest:
        raise ParameterError(f"--set {key}: unknown; a vane's impedance controller takes {KEYS}")
    own = dict(setups)
    setup = own.get(name, JointImpedance())
    if rest == ["variant"]:
        check_variant(text.strip())
        setup = dataclasses.replace(setup, variant=text.strip())
    elif len(rest) == 2 and rest[0] in KINDED:
        attr, kinds = KINDED[rest[0]]
        if rest[1] == "kind":
            if text.strip() not in kinds:
                raise ParameterError(f"--set {unknown_choice(key, text.strip(), kinds)}")
            setup = dataclasses.replace(setup, **{attr: kinds[text.strip()]()})
        else:
            setup = dataclasses.replace(
                setup, **{attr: _replaced(getattr(setup, attr), rest[1], key, text, number)}
            )
    elif len(rest) == 2 and rest[0] in PLAIN:
        attr, _ = PLAIN[rest[0]]
        setup = dataclasses.replace(
            setup, **{attr: _replaced(getattr(setup, attr), rest[1], key, text, number)}
        )
    else:
        raise ParameterError(f"--set {key}: unknown; a vane's impedance controller takes {KEYS}")
    own[name] = setup
    return tuple(own.items())


def _replaced(owner: Any, field: str, key: str, text: str, number) -> Any:
    try:
        return replace_checked(owner, {field: number(key, text)})
    except ParameterError as exc:
        raise ParameterError(f"--set {key}: {exc}") from None


def to_dict(setups: Setups) -> dict[str, Any]:
    """Each vane's controller as plain data: every group whole, a kinded one with its kind."""
    data: dict[str, Any] = {}
    for name, setup in setups:
        table: dict[str, Any] = {"variant": setup.variant}
        for group, (attr, _) in KINDED.items():
            value = getattr(setup, attr)
            table[group] = {"kind": _kind_name(group, value), **dataclasses.asdict(value)}
        for group, (attr, _) in PLAIN.items():
            table[group] = dataclasses.asdict(getattr(setup, attr))
        data[name] = table
    return data


def changes_from(data: Any, as_text) -> dict[str, str]:
    """The ``--set`` changes that rebuild :func:`to_dict`'s data (a kind before its fields;
    a partial table: the defaults for the rest), every name kept so an unknown one is
    refused by name; ``as_text`` writes a value as ``--set`` takes it."""
    if not isinstance(data, Mapping):
        raise ParameterError("[impedance] must be a table of vanes, each a table of groups")
    changes: dict[str, str] = {}
    for name, table in data.items():
        if not isinstance(table, Mapping):
            raise ParameterError(f"[impedance.{name}] must be a table (variant and its groups)")
        for group, value in table.items():
            prefix = f"impedance.{name}.{group}"
            if isinstance(value, Mapping):
                items = sorted(value.items(), key=lambda item: item[0] != "kind")
                for field, given in items:
                    changes[f"{prefix}.{field}"] = as_text(f"{prefix}.{field}", given)
            else:
                changes[prefix] = as_text(prefix, value)
    return changes


def comment(path: tuple[str, ...], name: str, setups: Setups) -> str:
    """The TOML comment of field ``name`` of table ``path`` (``("impedance", NAME[, GROUP])``)."""
    own = dict(setups)
    if len(path) == 2 and name == "variant":
        return f"  # {' | '.join(VARIANTS)}: the feed-forward along θ_I (the paper) or θ_I^free"
    if len(path) != 3 or path[1] not in own:
        return ""
    group = path[2]
    if group in KINDED:
        attr, kinds = KINDED[group]
        if name == "kind":
            return f"  # {' | '.join(kinds)}"
        return field_comment(type(getattr(own[path[1]], attr)), name)
    if group in PLAIN:
        return field_comment(PLAIN[group][1], name)
    return ""


def value(setups: Setups, key: str) -> Any:
    """The present value of an ``impedance.NAME.…`` key (None: no controller on NAME)."""
    _, name, *rest = key.split(".")
    setup = dict(setups).get(name)
    if setup is None:
        return None
    if rest == ["variant"]:
        return setup.variant
    if len(rest) == 2 and rest[0] in KINDED:
        owner = getattr(setup, KINDED[rest[0]][0])
        if rest[1] == "kind":
            return _kind_name(rest[0], owner)
        if rest[1] in field_names(type(owner)):
            return getattr(owner, rest[1])
    if len(rest) == 2 and rest[0] in PLAIN and rest[1] in field_names(PLAIN[rest[0]][1]):
        return getattr(getattr(setup, PLAIN[rest[0]][0]), rest[1])
    raise ParameterError(f"{key}: not a parameter of this run ({KEYS})")
