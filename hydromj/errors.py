"""Every error hydromj raises on purpose derives from :class:`HydromjError`."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class HydromjError(Exception):
    """Base class: the CLI turns any of these into one clear line and a non-zero exit."""


class ParameterError(HydromjError, ValueError):
    """A parameter is unknown, not finite, or outside its allowed range."""


class InfeasibleError(ParameterError):
    """A design point the plant cannot hold at rest (no contact, or a load pressure beyond
    the valve): a verdict of the design rule, not a failure of the command."""


class SceneError(HydromjError):
    """A scene cannot be found, does not compile, or breaks the scene contract."""


class CallbackError(HydromjError, RuntimeError):
    """The hydraulic actuator callbacks are not installed (MuJoCo would run on silently)."""


class DivergenceError(HydromjError, RuntimeError):
    """The simulation produced a non-finite or non-physical state, or MuJoCo raised a warning."""

    def __init__(self, message: str, time_s: float) -> None:
        super().__init__(message)
        self.time_s = time_s


class ReachError(HydromjError, RuntimeError):
    """An arm's reference left what its joints can do: beyond a vane's travel, or a task
    pose the inverse kinematics cannot meet (the run stops, its recording kept)."""


class OutputError(HydromjError, OSError):
    """An output file cannot be written."""


class RenderError(HydromjError, RuntimeError):
    """Offscreen rendering cannot start here (no GL backend): the message says what to
    install."""


class ViewerError(HydromjError, RuntimeError):
    """MuJoCo's viewer cannot open here (no display): the message says what to do."""


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """``"did you mean NAME? "`` for the choices closest to a mistyped ``word`` (difflib's
    ratio 0.6 and above, at most three), or ``""`` when none is close."""
    close = difflib.get_close_matches(str(word), list(choices), n=3)
    return f"did you mean {' or '.join(close)}? " if close else ""


def unknown_choice(what: str, value: object, known: Iterable[str]) -> str:
    """The message for a ``value`` of ``what`` that is none of ``known``: what it is, the
    nearest spellings, every choice."""
    known = list(known)
    return f"{what} {value!r} unknown; {did_you_mean(str(value), known)}known: {', '.join(known)}"
