"""The design rule for the arm: its whole loop linearised as it runs, at a settled contact.

The state of the loop at a tick is MuJoCo's (joint angles and rates, every actuator's
activation: the supply, each spool and its rate, each chamber's pressure; the sensors' last
readings, which lag the state by a step) and the controller's (every impedance filter, its
force-rate filter and washout, the task space's last joint solution). One tick maps it to
the next: the controller's update, then MuJoCo's steps through the hydraulic callbacks,
the contact as MuJoCo's solver makes it. The rule differences that map centrally (the very
code a run runs, in joint or task space, for N joints), finds the settled contact as its
fixed point (Newton from the run's state at the settling time), and judges the Jacobian's
eigenvalues there: stable when all lie inside the unit circle, *smooth* when every
oscillatory mode is also damped by :data:`~hydromj.design.full_loop.DAMPING_FLOOR`.

It speaks for small motions about a held contact: contact loss, the valves' current limit
and the spools' stroke are where a large motion leaves it.
"""

from __future__ import annotations

import dataclasses

from hydromj.design.machine_loop import Judged, linearised
from hydromj.sim.arm_run import ArmRun


@dataclasses.dataclass(frozen=True)
class ArmLoopVerdict(Judged):
    """The linearised arm loop at its settled contact."""

    stable: bool
    spectral_radius: float
    frequency_hz: float  # of the least damped oscillatory mode
    damping_ratio: float  # of that mode (continuous equivalent; < 0: growing)
    wrench: tuple[float, float, float]  # the settled wrench from outside [N, N, N·m]
    states: int  # the loop's moving states
    residual: float  # the fixed point's scaled residual


def arm_loop_verdict(run: ArmRun, settle_s: float) -> ArmLoopVerdict:
    """Run ``run`` to ``settle_s`` (its setpoints held from there on), find the loop's fixed
    point by Newton from the state averaged over the run's last
    :data:`~hydromj.design.machine_loop.AVERAGED_S`, and judge its linearisation
    (:func:`~hydromj.design.machine_loop.linearised`); :class:`InfeasibleError` when no
    fixed point is found."""
    linear = linearised(run, settle_s, "the arm's loop", "settled contact")
    wrench = tuple(float(v) for v in run.measurement().wrench)
    radius, frequency, damping = linear.modes()
    return ArmLoopVerdict(
        radius < 1.0, radius, frequency, damping, wrench, int(linear.keep.sum()), linear.residual
    )
