"""Watching a scene live: MuJoCo's viewer on the running controller and hydraulics.

:mod:`~hydromj.view.session` paces the ticks to the wall clock and reads the keys,
:mod:`~hydromj.view.live_runs` puts the elbow's and the machines' runs behind one interface,
:mod:`~hydromj.view.overlay` writes the numbers shown over the scene, and
:mod:`~hydromj.view.window` is MuJoCo's passive viewer behind the small :class:`Screen`
interface the session draws on (a test draws on its own).
"""

from hydromj.view.live_runs import ElbowLive, LiveRun, MachineLive, live_run
from hydromj.view.session import LiveSession, Screen, ViewSettings

__all__ = [
    "ElbowLive",
    "LiveRun",
    "LiveSession",
    "MachineLive",
    "Screen",
    "ViewSettings",
    "live_run",
]
