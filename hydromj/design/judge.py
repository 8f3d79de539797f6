"""The full-loop rule applied to a run: a spec's contact judged where it runs (the MuJoCo scene,
linearised and kicked: :mod:`~hydromj.design.linearise`, :mod:`~hydromj.design.kick`) or, where no
environment of the scene can hold it, on the hand-built plant
(:func:`~hydromj.design.full_loop.hand_built_verdict`); and the search for the stiffness, torque
gain and damping ranges the rule admits (:func:`full_loop_design`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from hydromj.design.full_loop import (
    Contact,
    LoopVerdict,
    contact_statics,
    hand_built_verdict,
    infeasible_verdict,
    rule_model,
    settled_torque,
    spec_contact,
)
from hydromj.design.linearise import mujoco_loop_point
from hydromj.errors import InfeasibleError, ParameterError
from hydromj.sim.reference import PlantODE
from hydromj.sim.scene import Scene

if TYPE_CHECKING:
    from hydromj.spec import RunSpec


def full_loop_verdict(
    spec: RunSpec,
    contact: Contact | None = None,
    start: np.ndarray | None = None,
    kick: bool = True,
) -> LoopVerdict:
    """The full-loop rule's verdict on ``spec`` (impedance controller) at its settled
    contact: the loop linearised as it runs in MuJoCo (:mod:`hydromj.design.linearise`)
    wherever the scene holds the contact, ``contact`` (when given) set into its environment,
    and (``kick``) that settled contact kicked in the scene with every relay in place
    (:mod:`hydromj.design.kick`); the hand-built plant (:func:`hand_built_verdict`, linear only)
    where no environment of the scene can take it (a K_e given for free space, a paddle
    judged at or above its face's stiffness)."""
    return judge(spec, contact, start, kick=kick)[0]


MUJOCO_PLANT = "the MuJoCo scene"
HAND_BUILT_PLANT = "hand-built (the contact a spring and damper)"


def judge(
    spec: RunSpec,
    contact: Contact | None = None,
    start: np.ndarray | None = None,
    scene: Scene | None = None,
    kick: bool = True,
) -> tuple[LoopVerdict, np.ndarray | None, str]:
    """:func:`full_loop_verdict`, the settled state it linearised about (None where there is
    none) and the plant it judged (:data:`MUJOCO_PLANT` or :data:`HAND_BUILT_PLANT`). A
    search passes the state on as the next point's ``start``, and the scene it loaded once
    (``scene``); it judges the linear loop alone (``kick=False``)."""
    if spec.controller != "impedance":
        raise ParameterError("the full-loop rule judges the impedance controller")
    judged = in_scene(spec, contact)
    if judged is None:
        return hand_built_verdict(spec, contact, scene=scene), None, HAND_BUILT_PLANT
    problem = static_problem(judged, scene)
    if problem:  # the statics say it first, and surely: no search for a fixed point
        return infeasible_verdict(problem), None, MUJOCO_PLANT
    return (*mujoco_loop_point(judged, start, kick), MUJOCO_PLANT)


def static_problem(spec: RunSpec, scene: Scene | None = None) -> str:
    """Why the plant cannot hold ``spec``'s settled contact at rest (eq. 19's torque into
    the stiffness the link feels, against what the valve holds at its rated current), or
    "" where it can (``scene``: the spec's, loaded already)."""
    ode = PlantODE(scene or spec.load_scene(), spec.hydraulics)
    try:
        contact_statics(ode, spec_contact(spec), settled_torque(spec))
    except InfeasibleError as exc:
        return str(exc)
    return ""


def in_scene(spec: RunSpec, contact: Contact | None) -> RunSpec | None:
    """``spec`` with ``contact`` set into its environment (through
    :meth:`~hydromj.environments.Environment.contact_changes`: a face's own stiffness, angle
    and damping; a paddle's spring and angle), or None where the scene cannot hold it."""
    env = spec.environment
    if env is None or env.face_body is None:
        return None
    if contact is None or contact == spec_contact(spec):
        return spec
    changes = env.contact_changes(
        contact.stiffness_nm_rad, contact.angle_rad, contact.damping_nm_s_rad
    )
    if changes is None:
        return None
    return spec.with_changes({f"environment.{k}": v for k, v in changes.items()})


def _last_true(test, lo: float, hi: float, iterations: int = 18) -> float:
    """The largest x in [lo, hi] (geometric bisection) where ``test`` still holds, given it
    holds at ``lo`` and fails at ``hi``."""
    for _ in range(iterations):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if test(mid) else (lo, mid)
    return lo


@dataclasses.dataclass(frozen=True)
class FullLoopDesign:
    """The full-loop rule over a K_e range: the worst point, and how far the design goes."""

    worst: LoopVerdict  # the least damped over the range
    worst_stiffness_nm_rad: float
    smooth_up_to_nm_rad: float  # K_e beyond which contact stops being smooth (nan: never)
    stable_up_to_nm_rad: float  # ... stops being stable
    largest_torque_gain: float  # K_f that keeps the top of the range smooth (nan: none)
    damping_range_nm_s_rad: tuple[float, float]  # B_d that keeps it smooth (nan: none;
    # inf: no upper edge within the search)
    judged: tuple[tuple[float, LoopVerdict], ...] = ()  # (K_e, verdict) over the range
    plant: str = "the MuJoCo scene"  # what was linearised over the range
    edge_plant: str = "the MuJoCo scene"  # ... in the K_e edges (past a paddle's face: hand-built)
    gain_plant: str = "the MuJoCo scene"  # ... in the K_f and B_d searches

    @property
    def smooth(self) -> bool:
        """The worst point's linear loop is smooth."""
        return self.worst.smooth

    @property
    def settles(self) -> bool:
        """The contact comes to rest at every point of the range (smooth or quiet)."""
        return self.worst.settles


SEARCH_STIFFNESS_NM_RAD = (1.0, 1e5)
SEARCH_TORQUE_GAIN = (1e-3, 1e5)
SEARCH_DAMPING_NM_S_RAD = (1e-2, 1e5)


RANK = {"infeasible": 0, "unstable": 1, "oscillatory": 2, "quiet": 3, "smooth": 4}
"""Verdicts from worst to best: the worst point of a range is the lowest."""
RANGE_POINTS = 9
"""Log-spaced K_e at which a range is judged."""


def full_loop_design(
    spec: RunSpec,
    contact: Contact,
    top_stiffness_nm_rad: float,
    progress: Callable[[str], None] | None = None,
) -> FullLoopDesign:
    """Judge ``spec``'s impedance over K_e from ``contact.stiffness_nm_rad`` to
    ``top_stiffness_nm_rad`` (:data:`RANGE_POINTS` log-spaced points), then search K_e, K_f
    and B_d for the edges of the smooth region (geometric bisection on the full-loop
    verdict; a point the plant cannot hold counts as not smooth). ``progress(stage)`` is
    told each stage as it starts (the searches take seconds)."""
    say = progress or (lambda stage: None)

    scene = spec.load_scene()
    model = rule_model(spec, scene)  # the hand-built plant is the same at every point
    in_mujoco = in_scene(spec, contact) is not None
    settled: list = [None]  # the last settled state: the next point's start (continuation)
    plants: dict[str, set[str]] = {}  # the plants each stage judged
    stage = ["range"]

    def at(run_spec: RunSpec, stiffness: float, kick: bool = False) -> LoopVerdict:
        changed = dataclasses.replace(contact, stiffness_nm_rad=stiffness)
        if not in_mujoco:
            result, state, plant = (
                hand_built_verdict(run_spec, changed, scene=scene, model=model),
                None,
                HAND_BUILT_PLANT,
            )
        else:
            result, state, plant = judge(run_spec, changed, settled[0], scene, kick)
        plants.setdefault(stage[0], set()).add(plant)
        if state is not None:
            settled[0] = state
        return result

    def plant_of(*stages: str) -> str:
        used = set().union(*(plants.get(name, set()) for name in stages))
        return " and ".join(sorted(used)) or HAND_BUILT_PLANT

    lo, hi = contact.stiffness_nm_rad, top_stiffness_nm_rad
    say("the K_e range")
    grid = np.geomspace(lo, hi, RANGE_POINTS) if hi > lo else np.array([lo])
    judged = [(at(spec, float(k), kick=True), float(k)) for k in grid]
    worst, worst_k = min(judged, key=lambda v: (RANK[v[0].state], v[0].damping_ratio))

    def edge(test, low: float, high: float) -> float:
        if not test(low):
            return math.nan
        return math.inf if test(high) else _last_true(test, low, high)

    say("the K_e edges")
    stage[0] = "edges"
    k_min, k_max = SEARCH_STIFFNESS_NM_RAD
    smooth_k = edge(lambda k: at(spec, k).smooth, k_min, k_max)
    stable_k = edge(lambda k: at(spec, k).stable, k_min, k_max)

    def with_gain(kf: float):
        return spec.with_changes({"impedance.torque_gain": kf})

    say("the largest K_f")
    stage[0] = "gains"
    kf_min, kf_max = SEARCH_TORQUE_GAIN
    # From the design's own K_f where it is smooth there (smoothness need not hold all the
    # way down: a small K_f can leave a mode less damped), else from the bottom.
    own_kf = spec.impedance.torque_gain
    smooth_here = judged[-1][0].smooth and kf_min < own_kf < kf_max
    largest_kf = edge(
        lambda kf: at(with_gain(kf), hi).smooth, own_kf if smooth_here else kf_min, kf_max
    )

    def with_damping(bd: float):
        return spec.with_changes({"impedance.damping_nm_s_rad": bd})

    say("the B_d range")
    bd_min, bd_max = SEARCH_DAMPING_NM_S_RAD
    grid_bd = np.geomspace(bd_min, bd_max, 29)
    smooth_bd = [float(b) for b in grid_bd if at(with_damping(float(b)), hi).smooth]
    if smooth_bd:
        first, last = smooth_bd[0], smooth_bd[-1]

        def smooth_at(bd: float) -> bool:
            return at(with_damping(bd), hi).smooth

        # The lower edge: the smallest B_d still smooth (bisected on 1/B_d); none within the
        # search is 0 and none above it inf.
        low_edge = (
            0.0
            if first <= grid_bd[0]
            else 1.0 / _last_true(lambda inv: smooth_at(1.0 / inv), 1.0 / first, 1.0 / bd_min)
        )
        high_edge = math.inf if last >= grid_bd[-1] else _last_true(smooth_at, last, bd_max)
        damping_range = (low_edge, high_edge)
    else:
        damping_range = (math.nan, math.nan)
    return FullLoopDesign(
        worst,
        worst_k,
        smooth_k,
        stable_k,
        largest_kf,
        damping_range,
        tuple((k, v) for v, k in judged),
        plant_of("range"),
        plant_of("edges"),
        plant_of("gains"),
    )


def range_wording(points: Sequence[tuple[float, str]], unit: str = "N·m/rad") -> str:
    """Sub-ranges of verdicts over judged points ``(K_e, state)``, in order: "smooth over
    the whole range" only when every point is; else e.g. "smooth 50-171, oscillatory
    171-222, unstable 222-300" (a boundary: the first point of the next verdict)."""
    if len({state for _, state in points}) == 1:
        return f"{points[0][1]} over the whole range"
    runs: list[list] = []
    for k, state in points:
        if runs and runs[-1][0] == state:
            runs[-1][2] = k
        else:
            if runs:
                runs[-1][2] = k  # the run ends where the next one starts
            runs.append([state, k, k])
    return ", ".join(f"{state} {a:.4g}-{b:.4g}" for state, a, b in runs) + f" {unit}"
