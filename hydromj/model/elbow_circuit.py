"""The elbow's own declaration read in the one vocabulary of machines: a model whose one
hydraulic actuator names an elbow parameter preset (``<text name="hydromj:valve"
data="sarcos_elbow"/>`` and its ``hydromj:valve:FIELD`` overrides, the shipped elbow scenes')
is a one-branch circuit, and a circuit's loader reads it as one:

- the supply: an ideal one (``supply ideal_210bar``) at the preset's supply and return
  pressures, with its oil (bulk modulus, air, density, laminar transition, proof pressure);
- the branch: a jet-pipe valve (``sarcos_jet_pipe``) with every field of the preset's torque
  motor, jet pipe, receivers and lines, on a vane (``sarcos_vane``) of the preset's
  displacement, chamber volume and leakage, its travel the hinge's range and its middle the
  range's; no seal friction of its own (the elbow's is its joint's ``frictionloss``, which
  MuJoCo keeps); folded with the rotor and shaft the scene declares
  (``hydromj:valve:rotor:*``, the same words in both vocabularies).

The translation is made on the model's spec before it compiles (:func:`declare_as_circuit`):
the elbow's words for its actuator are replaced by the circuit's and a supply actuator
(:data:`SUPPLY_ACTUATOR`, gear 0, one activation) is added; the files stay as written.

On the folded elbow (every shipped scene) the circuit's plant and the elbow's agree to
rounding. A vane that is not folded (``models/sarcos_elbow/elbow_rigid.xml``) is coupled to
its hinge as a circuit couples a cylinder (its chambers following the hinge within the step,
its torque from the step's end pressures), where the elbow's plant holds the vane over the
step: the two then differ by their discretisations (measured under the paper's controller
for 2 s: 7.5e-5 of the angle's swing, 1.1e-4 of the supply pressure). The tendon-shafted
elbow (``elbow_tendon.xml``) is refused by the circuit's step check: its vane's end stops
against the light rotor need a shorter step."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import mujoco

from hydromj.circuit_params import JetPipeValveParams, SupplyParams
from hydromj.errors import SceneError
from hydromj.model.mjcf import custom_text
from hydromj.params import HydraulicParams
from hydromj.presets import PRESETS

SUPPLY_ACTUATOR = "supply"
"""The name of the supply actuator the translation adds."""
VANE_FIELDS = ("displacement_m3_per_rad", "chamber_volume_m3", "leakage_m3_per_s_pa")
"""The elbow's fields that are its vane's (the rest are its supply's and its valve's)."""
SUPPLY_FIELDS = tuple(
    f.name
    for f in dataclasses.fields(SupplyParams)
    if f.name in {g.name for g in dataclasses.fields(HydraulicParams)}
)
"""The elbow's fields that are its supply's: its pressures and its oil."""


def elbow_actuator(model: mujoco.MjModel) -> str | None:
    """The name of ``model``'s hydraulic actuator where it is declared in the elbow's words
    (its one ``dyntype="user"`` actuator naming an elbow preset, :data:`~hydromj.presets.
    PRESETS`), else None."""
    user = [
        i for i in range(model.nactuator) if model.actuator_dyntype[i] == mujoco.mjtDyn.mjDYN_USER
    ]
    if len(user) != 1:
        return None
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, user[0]) or ""
    words = (custom_text(model, f"hydromj:{name}") or "").split()
    return name if len(words) == 1 and words[0] in PRESETS else None


def declare_as_circuit(
    spec: mujoco.MjSpec,
    actuator: str,
    hydraulics: HydraulicParams,
    hinge_range_rad: Sequence[float],
) -> None:
    """Rewrite ``spec`` (a model whose ``actuator`` the elbow's words declare with
    ``hydraulics``, its preset with the model's overrides, on a hinge of range
    ``hinge_range_rad`` [rad]) in the circuit's words, in place (module docstring)."""
    if any(a.name == SUPPLY_ACTUATOR for a in spec.actuators):
        raise SceneError(
            f"actuator {actuator!r} is declared in the elbow's words, read as a circuit's with "
            f"a supply actuator {SUPPLY_ACTUATOR!r}; the model already has an actuator of "
            "that name: rename it"
        )
    low, high = (float(v) for v in hinge_range_rad)
    if not high > low:
        raise SceneError(
            f"actuator {actuator!r}: its hinge has no range, and a vane's travel is the range "
            'its hinge turns through: give the joint range="LOW HIGH" [rad]'
        )
    own = f"hydromj:{actuator}"
    for text in [t for t in spec.texts if t.name == own]:
        spec.delete(text)
    rotor = f"{own}:rotor:"
    for numeric in [n for n in spec.numerics if n.name.startswith(own + ":")]:
        if not numeric.name.startswith(rotor):
            spec.delete(numeric)
    valve = JetPipeValveParams.from_hydraulic(hydraulics)
    numbers = {f"hydromj:{SUPPLY_ACTUATOR}:{k}": getattr(hydraulics, k) for k in SUPPLY_FIELDS}
    numbers |= {f"{own}:valve:{f.name}": getattr(valve, f.name) for f in dataclasses.fields(valve)}
    vane = {k: getattr(hydraulics, k) for k in VANE_FIELDS}
    vane |= {
        "travel_rad": high - low,
        "mid_angle_rad": 0.5 * (low + high),
        "coulomb_friction_nm": 0.0,
        "viscous_friction_nm_s_rad": 0.0,
    }
    numbers |= {f"{own}:vane:{k}": v for k, v in vane.items()}
    spec.add_text(name=f"hydromj:{SUPPLY_ACTUATOR}", data="supply ideal_210bar")
    spec.add_text(name=own, data="vane sarcos_vane sarcos_jet_pipe")
    for name, value in numbers.items():
        spec.add_numeric(name=name, data=[float(value)], size=1)
    supply = spec.add_actuator(
        name=SUPPLY_ACTUATOR,
        target=next(a.target for a in spec.actuators if a.name == actuator),
        trntype=mujoco.mjtTrn.mjTRN_JOINT,
        dyntype=mujoco.mjtDyn.mjDYN_USER,
        gaintype=mujoco.mjtGain.mjGAIN_USER,
        biastype=mujoco.mjtBias.mjBIAS_USER,
        actdim=1,
    )
    supply.gear[0] = 0.0
